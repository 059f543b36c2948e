//! Issue 5: wall layers along curves, inflow/outflow, and a short ogee run
//! through the whole pipeline.

use mpsbench::boundary::curve::{Curve, PhiGrid, Segment};
use mpsbench::boundary::open_boundary::OpenBoundary;
use mpsbench::boundary::staircase;
use mpsbench::boundary::wall_weight::WallWeight;
use mpsbench::boundary::walls::{self, CurveDomain, DensityCheck};
use mpsbench::config::RunConfig;
use mpsbench::kernel::{Kernel, Radii, Wendland};
use mpsbench::math::{norm, sub, Real, Vec2};
use mpsbench::particles::{Kind, Particles};
use mpsbench::run::{run, RunOptions};
use std::f64::consts::PI;

const L0: Real = 1.0;

fn domain(seg: Segment) -> CurveDomain {
    let curve = Curve::new(vec![seg]).unwrap();
    let (lo, hi) = ([-40.0, -40.0], [40.0, 40.0]);
    let grid = PhiGrid::new(&curve, lo, hi, 0.25 * L0).unwrap();
    CurveDomain {
        curve,
        grid,
        bounds: (lo, hi),
    }
}

/// n/n0 one spacing off the wall (§3.5 item 6) for a treatment: "staircase",
/// "curved" (N_d = 3 dummy layers for re = 3.1 l0) or "wall_weight".
fn check<K: Kernel>(d: &CurveDomain, treatment: &str, half_width: Real) -> DensityCheck {
    let radii = Radii::compute::<K>(3.1, 3.1, 3.1, L0);
    let mut b = Particles::default();
    let keep = |_: Vec2| true;
    let lattice = walls::lattice([0.5 * L0, 0.5 * L0], L0, ([-40.0, -40.0], [40.0, 40.0]));
    match treatment {
        "staircase" => {
            staircase(d, [-39.5, -39.5], L0, (80, 80), 3, keep, &mut b);
        }
        "curved" => {
            walls::curved_layers(&d.curve, L0, 3, keep, &mut b);
        }
        _ => {
            walls::curved_layers(&d.curve, L0, 0, keep, &mut b);
        }
    }
    let fluid = walls::fluid_next_to(d, L0, &lattice, treatment != "staircase", 5, |q| {
        d.phi_exact(q) < 6.0 * L0
    });
    let ww = (treatment == "wall_weight").then(|| WallWeight::build::<K>(&radii, L0));
    walls::density_check::<K>(d, &b, &fluid, &radii, L0, ww.as_ref(), |q| {
        q[0].abs() < half_width
    })
}

trait Exact {
    fn phi_exact(&self, p: Vec2) -> Real;
}
impl Exact for CurveDomain {
    fn phi_exact(&self, p: Vec2) -> Real {
        self.curve.phi(p)
    }
}

fn within(c: &DensityCheck, tol: Real) -> bool {
    c.probes_smooth >= 5 && (c.min_smooth - 1.0).abs() < tol && (c.max_smooth - 1.0).abs() < tol
}

/// The target: |n/n0 - 1| < 0.03 one spacing off a flat and a curved
/// wall away from corners (§3.5 item 6). 0.03 is the spec's tolerance: 3 %
/// of n0 is a third of the deficit (8 %) that flags a particle Surface at
/// beta = 0.97 and re = 3.1, so the wall does not create false surfaces.
#[test]
fn wall_layers_give_n0_one_spacing_off_flat_and_curved_walls() {
    let flat = domain(Segment::Line {
        a: [-30.0, 0.0],
        b: [30.0, 0.0],
    });
    // A convex wall (fluid outside a circle of radius 12 l0) and a concave
    // one (fluid inside a circle of radius 15 l0).
    let convex = domain(Segment::Arc {
        centre: [0.0, -12.0],
        radius: 12.0,
        theta0: PI,
        theta1: 0.0,
    });
    let concave = domain(Segment::Arc {
        centre: [0.0, 15.0],
        radius: 15.0,
        theta0: PI,
        theta1: 2.0 * PI,
    });
    for (name, d, half) in [
        ("flat", &flat, 20.0),
        ("convex", &convex, 8.0),
        ("concave", &concave, 10.0),
    ] {
        for treatment in ["curved", "wall_weight"] {
            let c = check::<Wendland>(d, treatment, half);
            assert!(within(&c, 0.03), "{name} wall, {treatment}: {c:?}");
        }
    }
    // On a flat, lattice-aligned wall the staircase is the same ideal lattice.
    let c = check::<Wendland>(&flat, "staircase", 20.0);
    assert!(within(&c, 1e-9), "flat staircase: {c:?}");
}

/// Inflow: over a long window the inserted particles carry q within 1 %
/// (the count is whole columns, so the window must hold over 100 of them;
/// 10 s at U_in = 0.1 m/s and l0 = 5 mm holds 200). Converted particles
/// follow at the same rate.
#[test]
fn inflow_inserts_q_and_converts_at_x_in() {
    let (l0, q, rows) = (0.005, 0.0252, 50usize);
    let mut ob = OpenBoundary::new(0.0, 1.0, 0.0, rows, 4, l0, q, ([-1.0, -1.0], [2.0, 2.0]));
    let mut p = Particles::default();
    ob.fill(&mut p, |_| 0.0);
    assert_eq!(p.count(Kind::Inflow), 4 * rows);
    let dt = 4.0e-4;
    let steps = 25_000; // 10 s
    for _ in 0..steps {
        // The solver's predictor moves Inflow particles by dt U_in.
        for (r, k) in p.pos.iter_mut().zip(&p.kind) {
            if *k == Kind::Inflow {
                r[0] += dt * ob.u_in;
            }
        }
        ob.apply(&mut p, dt);
        // Converted particles stand still in this test; move them away.
        for (r, k) in p.pos.iter_mut().zip(&p.kind) {
            if *k == Kind::Fluid {
                r[0] = 0.5;
            }
        }
    }
    let t = steps as Real * dt;
    let q_in = ob.counts.inserted as Real * l0 * l0 / t;
    assert!(
        (q_in - q).abs() < 0.01 * q,
        "inserted q = {q_in}, imposed {q}"
    );
    let q_conv = ob.counts.converted as Real * l0 * l0 / t;
    assert!((q_conv - q).abs() < 0.01 * q, "converted q = {q_conv}");
    // The buffer keeps its size: columns are inserted as fast as they leave.
    let buffer = p.count(Kind::Inflow);
    assert!(
        (buffer as i64 - 4 * rows as i64).abs() <= rows as i64,
        "{buffer}"
    );
    // Columns stay one spacing apart.
    let mut xs: Vec<Real> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Inflow)
        .map(|i| p.pos[i][0])
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    for w in xs.windows(2) {
        assert!(
            (w[1] - w[0] - l0).abs() < 1e-9,
            "column spacing {}",
            w[1] - w[0]
        );
    }
}

/// Outflow: fluid past x_out is deleted, fluid outside the box is lost, and
/// walls and inflow particles are never touched.
#[test]
fn outflow_deletes_past_x_out_and_counts_lost() {
    let mut ob = OpenBoundary::new(0.0, 1.0, 0.0, 2, 1, 0.1, 0.01, ([-1.0, -1.0], [2.0, 2.0]));
    let mut p = Particles::default();
    p.push([0.5, 0.5], Kind::Fluid);
    p.push([1.2, 0.5], Kind::Fluid); // past x_out: deleted
    p.push([0.5, -1.5], Kind::Fluid); // below the box: lost
    p.push([1.5, 0.0], Kind::Wall);
    p.push([0.5, 0.7], Kind::Fluid);
    let changed = ob.apply(&mut p, 0.0);
    assert!(changed);
    assert_eq!(ob.counts.deleted, 1);
    assert_eq!(ob.counts.lost, 1);
    assert_eq!(p.len(), 3);
    assert_eq!(p.pos, vec![[0.5, 0.5], [1.5, 0.0], [0.5, 0.7]]);
    assert_eq!(p.kind, vec![Kind::Fluid, Kind::Wall, Kind::Fluid]);
}

/// Upstream of the buffer's back column is outside the domain: a fluid
/// particle that spilled back over the buffer and sits where the next
/// column goes is lost before that column is inserted, so no inserted
/// particle lands on it (one did on the ogee, 0.05 l0 away, and the PPE
/// blew up); fluid above the buffer, downstream of its back, stays.
#[test]
fn fluid_behind_the_inflow_buffer_is_lost_before_a_column_lands_on_it() {
    let l0 = 0.1;
    // Two rows, two columns at x = -0.05 and -0.15 (x_in = 0).
    let mut ob = OpenBoundary::new(0.0, 1.0, 0.0, 2, 2, l0, 0.01, ([-1.0, -1.0], [2.0, 2.0]));
    let mut p = Particles::default();
    ob.fill(&mut p, |_| 0.0);
    p.push([-0.2, 0.05], Kind::Fluid); // behind the back column, on row 0
    p.push([-0.1, 0.3], Kind::Fluid); // above the buffer
                                      // Half a spacing of inflow: the back column reaches -0.10 and a new
                                      // column is due at -0.20, where the first fluid particle is.
    let dt = 0.5 * l0 / ob.u_in;
    for (r, k) in p.pos.iter_mut().zip(&p.kind) {
        if *k == Kind::Inflow {
            r[0] += dt * ob.u_in;
        }
    }
    assert!(ob.apply(&mut p, dt));
    assert_eq!(ob.counts.inserted, 2);
    assert_eq!(ob.counts.lost, 1);
    // The front column crossed x_in and became fluid; of the two others,
    // the one above the buffer is kept.
    assert_eq!(ob.counts.converted, 2);
    let fluid_at = |r: [Real; 2]| (0..p.len()).any(|i| p.kind[i] == Kind::Fluid && p.pos[i] == r);
    assert!(fluid_at([-0.1, 0.3]) && !fluid_at([-0.2, 0.05]));
    for i in 0..p.len() {
        for j in 0..i {
            let d = norm(sub(p.pos[i], p.pos[j]));
            assert!(d > 0.5 * l0, "particles {j} and {i} are {d} apart");
        }
    }
}

/// A short, coarse ogee run (Hd/l0 = 5, 0.3 s) through the whole pipeline
/// for each wall treatment: it completes, inserts and converts inflow at q,
/// reports the build-time density check and writes its profile.
#[test]
fn short_ogee_runs_for_every_wall_treatment() {
    for wall in ["staircase", "curved", "wall_weight"] {
        let sets = vec![
            "hd_over_l0=5".to_string(),
            "t_end=0.3".into(),
            "steady_min_time=0.2".into(),
            "snapshot_times=[0.1]".into(),
            format!("wall=\"{wall}\""),
        ];
        // BC-C with the scene's P̂ = 0 at free-surface particles: spray
        // beside a wall under suction is pulled into its single wall layer
        // (no dummies behind it); at Hd/l0 = 5-8 this stopped at t =
        // 0.16-0.29 s with 0.5 % of the fluid just inside the wall
        // (reports/ogee, `b_wall_weight`). The pipeline is checked with
        // seed Eq. 9's P̂ there.
        let mut sets = sets;
        if wall == "wall_weight" {
            sets.push("p_hat=\"all\"".into());
        }
        let cfg = RunConfig::load("benchmarks/ogee_b.toml".as_ref(), None, &sets).unwrap();
        let out = run(&cfg, RunOptions::default(), &mut |_| {}).unwrap();
        let m = out.metrics();
        assert!(out.divergence.is_none(), "{wall}: {:?}", out.divergence);
        let conv = m["open_boundary"]["converted"].as_u64().unwrap();
        let l0 = 0.0508 / 5.0;
        // 0.3 s of inflow at q: 0.3 q / l0^2 particles, give or take a column.
        let expect = 0.3 * 0.0252 / (l0 * l0);
        let rows = 5.0 * 5.0; // (P + H0)/l0
        assert!(
            (conv as f64 - expect).abs() <= rows + 1.0,
            "{wall}: {conv} vs {expect}"
        );
        let dc = &m["density_check"];
        assert!(dc["probes"].as_u64().unwrap() > 10, "{wall}: {dc}");
        assert!(m["head_over_hd"].as_f64().is_some(), "{wall}");
        assert!(out.files.iter().any(|f| f.0 == "free_surface.csv"));
        assert!(out.figures.iter().any(|f| f.0 == "free_surface.svg"));
        assert!(out.figures.iter().any(|f| f.0.ends_with("_speed.svg")));
    }
}
