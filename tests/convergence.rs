//! Convergence of the MPS operators (docs/method.md §1): the gradient (both
//! forms) and the Laplacian of a smooth field at one particle, on a regular
//! and on a perturbed lattice, at l0 = L/16 .. L/128 with the radii fixed in
//! units of l0. The observed order p (error ~ l0^p, least squares over the
//! four spacings) must lie in the band stored in
//! `tests/convergence_tolerances.toml`, each band with the measurement that
//! set it. On the regular lattice every operator is second order (the
//! symmetric stencil cancels the odd terms); on a lattice perturbed by a
//! fixed fraction of l0 the MPS operators are not consistent: the gradient
//! error stops falling (p about 0) and the Laplacian's grows (p about -1).
//! A change that makes an operator first order on the regular lattice
//! leaves its band.

use std::f64::consts::PI;

use mpsbench::harness::convergence::log_slope;
use mpsbench::kernel::{CubicSpline, Kernel, RefValues, Standard, Wendland};
use mpsbench::math::Vec2;
use mpsbench::neighbors::{CellList, NeighborList};
use mpsbench::operators::{self, DummyGradient, Geometry, MinPressure, PHatRule, Toyoda};
use mpsbench::particles::Kind;

const L: f64 = 1.0;
const X0: Vec2 = [0.31, 0.17];
const RE: f64 = 3.1;

fn f(p: Vec2) -> f64 {
    let k = 2.0 * PI / L;
    (k * p[0]).sin() * (k * p[1]).cos()
}

fn grad_f(p: Vec2) -> Vec2 {
    let k = 2.0 * PI / L;
    [
        k * (k * p[0]).cos() * (k * p[1]).cos(),
        -k * (k * p[0]).sin() * (k * p[1]).sin(),
    ]
}

fn lap_f(p: Vec2) -> f64 {
    let k = 2.0 * PI / L;
    -2.0 * k * k * f(p)
}

/// A (2m+1)^2 lattice of spacing l0 around X0 (particle 0 at X0), the others
/// displaced by up to `eps` l0 in each direction: the same relative
/// displacements at every l0 (a fixed seed), so only l0 changes.
fn lattice(l0: f64, eps: f64) -> Vec<Vec2> {
    let m = 5i64;
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut pos = vec![X0];
    for j in -m..=m {
        for i in -m..=m {
            if (i, j) != (0, 0) {
                let (dx, dy) = (eps * uniform(), eps * uniform());
                pos.push([X0[0] + (i as f64 + dx) * l0, X0[1] + (j as f64 + dy) * l0]);
            }
        }
    }
    pos
}

/// Errors of (G1 gradient, G2 gradient, Laplacian) at particle 0.
fn errors<K: Kernel>(l0: f64, eps: f64) -> [f64; 3] {
    let pos = lattice(l0, eps);
    let kind = vec![Kind::Fluid; pos.len()];
    let mut nbr = NeighborList::default();
    nbr.search(&mut CellList::default(), &pos, RE * l0, |i| i == 0);
    let g = Geometry {
        pos: &pos,
        kind: &kind,
        nbr: &nbr,
    };
    let rv = RefValues::compute::<K>(RE, l0);
    let phi: Vec<f64> = pos.iter().map(|&p| f(p)).collect();
    let exact = grad_f(X0);
    let err = |v: Vec2| ((v[0] - exact[0]).powi(2) + (v[1] - exact[1]).powi(2)).sqrt();
    let (g1, _) = operators::gradient_at::<K, MinPressure>(
        g,
        &rv,
        &phi,
        0,
        DummyGradient::Skip,
        PHatRule::All,
        |_, _| {},
    );
    let (g2, _) = operators::gradient_at::<K, Toyoda>(
        g,
        &rv,
        &phi,
        0,
        DummyGradient::Skip,
        PHatRule::All,
        |_, _| {},
    );
    let lap = operators::laplacian_at::<K>(g, &rv, &phi, 0);
    [err(g1), err(g2), (lap - lap_f(X0)).abs()]
}

/// Observed orders of the three operators for one kernel and lattice.
fn orders<K: Kernel>(eps: f64) -> [f64; 3] {
    let spacings = [L / 16.0, L / 32.0, L / 64.0, L / 128.0];
    let e: Vec<[f64; 3]> = spacings.iter().map(|&l0| errors::<K>(l0, eps)).collect();
    [0, 1, 2].map(|k| {
        let pts: Vec<(f64, f64)> = spacings.iter().zip(&e).map(|(&h, e)| (h, e[k])).collect();
        log_slope(&pts).expect("four spacings").0
    })
}

#[derive(serde::Deserialize)]
struct Band {
    kernel: String,
    lattice: String,
    operator: String,
    /// The order measured when the band was set (for the reader).
    #[allow(dead_code)]
    measured: f64,
    order_min: f64,
    order_max: f64,
}

#[derive(serde::Deserialize)]
struct SceneBand {
    scene: String,
    metric: String,
    resolutions: Vec<f64>,
    #[allow(dead_code)]
    measured: f64,
    order_min: f64,
    order_max: f64,
}

#[derive(serde::Deserialize)]
struct Tolerances {
    band: Vec<Band>,
    scene_band: Vec<SceneBand>,
}

fn tolerances() -> Tolerances {
    let text = std::fs::read_to_string("tests/convergence_tolerances.toml").unwrap();
    toml::from_str(&text).unwrap()
}

/// The tank's pressure error falls with l0 at its stored order (t_end = 1 s
/// keeps the three runs to about 4 CPU-s).
#[test]
fn the_tank_pressure_error_converges_at_its_stored_order() {
    use mpsbench::config::RunConfig;
    use mpsbench::run::{run, RunOptions};
    for b in tolerances().scene_band {
        assert_eq!(b.scene, "tank");
        let pts: Vec<(f64, f64)> = b
            .resolutions
            .iter()
            .map(|h| {
                let sets = [format!("h_over_l0={h}"), "t_end=1.0".to_string()];
                let cfg =
                    RunConfig::load(std::path::Path::new("benchmarks/tank.toml"), None, &sets)
                        .unwrap();
                let opts = RunOptions {
                    threads: Some(1),
                    ..Default::default()
                };
                let m = run(&cfg, opts, &mut |_| {}).unwrap().metrics();
                (1.0 / h, m[&b.metric].as_f64().unwrap())
            })
            .collect();
        let (p, _) = log_slope(&pts).unwrap();
        println!("tank {}: {pts:?}, order {p:.3}", b.metric);
        assert!(
            (b.order_min..=b.order_max).contains(&p),
            "tank {}: order {p:.3} outside [{}, {}] ({pts:?})",
            b.metric,
            b.order_min,
            b.order_max
        );
    }
}

#[test]
fn operators_converge_at_their_stored_orders() {
    let tol = tolerances();
    let mut measured = Vec::new();
    for (lattice, eps) in [("regular", 0.0), ("perturbed", 0.1)] {
        for (kernel, o) in [
            ("standard", orders::<Standard>(eps)),
            ("wendland", orders::<Wendland>(eps)),
            ("bspline", orders::<CubicSpline>(eps)),
        ] {
            for (op, p) in ["gradient_min_pressure", "gradient_toyoda", "laplacian"]
                .iter()
                .zip(o)
            {
                measured.push((kernel, lattice, *op, p));
            }
        }
    }
    // Printed for `cargo test --release --test convergence -- --nocapture`,
    // the run that sets the bands.
    for m in &measured {
        println!("{} {} {}: order {:.3}", m.0, m.1, m.2, m.3);
    }
    assert_eq!(tol.band.len(), measured.len(), "one band per measurement");
    for (kernel, lattice, op, p) in measured {
        let b = tol
            .band
            .iter()
            .find(|b| b.kernel == kernel && b.lattice == lattice && b.operator == op)
            .unwrap_or_else(|| panic!("no band for {kernel} {lattice} {op}"));
        assert!(
            (b.order_min..=b.order_max).contains(&p),
            "{kernel} {lattice} {op}: order {p:.3} outside [{}, {}]",
            b.order_min,
            b.order_max
        );
    }
}
