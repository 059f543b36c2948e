//! The pressure-noise variants of Khayyer & Gotoh (docs/method.md §1.3.1,
//! §2.4.1) on cases with a known answer: the kernel derivatives they rest
//! on, the higher-order source HS (the exact rate of n), the
//! error-compensating source ECS, the higher-order Laplacian HL and the
//! CMPS gradient.

use mpsbench::config::Variant;
use mpsbench::kernel::{CubicSpline, Kernel, Poly3, RefValues, Standard, Wendland};
use mpsbench::math::Vec2;
use mpsbench::operators::{self, Cmps, Geometry, MinPressure, Toyoda};
use mpsbench::particles::Kind;
use mpsbench::ppe::Source;

mod common;
use common::{gradient, lattice, neighbours};

/// A deterministic pseudo-random number in [-1, 1) (a small LCG).
fn jitter(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// dw/dr and d²w/dr² of every kernel against central differences of w,
/// away from the r = 0 singularity and from the B-spline's knot at re/2
/// (where d²w jumps): the error of a central difference with step h is
/// O(h²) w''' ~ 1e-8 relative here.
fn check_derivatives<K: Kernel>() {
    let re = 3.1;
    let h = 1e-5;
    for k in 1..60 {
        let r = 0.3 + k as f64 * 0.045;
        if r >= re - 2.0 * h || (r - re / 2.0).abs() < 2.0 * h {
            continue;
        }
        let dw = (K::w(r + h, re) - K::w(r - h, re)) / (2.0 * h);
        let d2w = (K::w(r + h, re) - 2.0 * K::w(r, re) + K::w(r - h, re)) / (h * h);
        let scale = K::w(0.3, re).abs();
        assert!(
            (K::dw(r, re) - dw).abs() < 1e-6 * scale,
            "{} r={r}: dw {} vs {dw}",
            K::NAME,
            K::dw(r, re)
        );
        assert!(
            (K::d2w(r, re) - d2w).abs() < 1e-3 * scale,
            "{} r={r}: d2w {} vs {d2w}",
            K::NAME,
            K::d2w(r, re)
        );
    }
    assert_eq!(K::dw(re, re), 0.0);
    assert_eq!(K::d2w(re + 0.1, re), 0.0);
}

#[test]
fn kernel_derivatives_match_finite_differences() {
    check_derivatives::<Standard>();
    check_derivatives::<Wendland>();
    check_derivatives::<CubicSpline>();
    check_derivatives::<Poly3>();
}

/// HS: at rest, and for any rigid translation, Dn/Dt = 0 on the lattice;
/// for an arbitrary motion it is the derivative of n along it, checked by
/// moving the particles by eps u and differencing n (eps = 1e-7 l0: the
/// difference's O(eps) error is ~1e-7 of Dn/Dt).
fn check_rate<K: Kernel>() {
    let l0 = 0.01;
    let re = 3.1 * l0;
    let mut pos = lattice(5, l0);
    let mut s = 7u64;
    for p in pos.iter_mut().skip(1) {
        p[0] += 0.1 * l0 * jitter(&mut s);
        p[1] += 0.1 * l0 * jitter(&mut s);
    }
    let kind = vec![Kind::Fluid; pos.len()];
    let nbr = neighbours(&pos, re, |i| i == 0);
    let g = Geometry {
        pos: &pos,
        kind: &kind,
        nbr: &nbr,
    };
    let rest = vec![[0.0, 0.0]; pos.len()];
    assert_eq!(operators::number_density_rate_at::<K>(g, re, &rest, 0), 0.0);
    let shift = vec![[0.3, -1.2]; pos.len()];
    assert!(operators::number_density_rate_at::<K>(g, re, &shift, 0).abs() < 1e-9);
    let vel: Vec<Vec2> = (0..pos.len())
        .map(|_| [jitter(&mut s), jitter(&mut s)])
        .collect();
    let rate = operators::number_density_rate_at::<K>(g, re, &vel, 0);
    let n_at = |eps: f64| -> f64 {
        let p0 = [pos[0][0] + eps * vel[0][0], pos[0][1] + eps * vel[0][1]];
        nbr.of(0)
            .iter()
            .map(|&j| {
                let j = j as usize;
                let pj = [pos[j][0] + eps * vel[j][0], pos[j][1] + eps * vel[j][1]];
                let d = ((pj[0] - p0[0]).powi(2) + (pj[1] - p0[1]).powi(2)).sqrt();
                if d > 0.0 {
                    K::w(d, re)
                } else {
                    0.0
                }
            })
            .sum()
    };
    let eps = 1e-7 * l0;
    let fd = (n_at(eps) - n_at(-eps)) / (2.0 * eps);
    assert!(
        (rate - fd).abs() <= 1e-6 * fd.abs().max(rate.abs()),
        "{}: Dn/Dt {rate} vs the difference of n {fd}",
        K::NAME
    );
}

#[test]
fn hs_rate_is_the_derivative_of_the_number_density() {
    check_rate::<Standard>();
    check_rate::<Wendland>();
    check_rate::<CubicSpline>();
}

/// Every source term is zero for a lattice at rest with n = n0, and each
/// asks for positive pressure (b > 0) under compression: n above n0 or
/// growing.
#[test]
fn sources_vanish_at_rest_and_push_back_compression() {
    let (n0, dt, src) = (18.9, 1e-3, 0.2 / 1e-6);
    let zero = [0.0];
    let n_rest = [n0];
    let sources = [
        Source::Density,
        Source::DivergenceDensity {
            div: &zero,
            n_old: &n_rest,
        },
        Source::HigherOrder { rate: &zero },
        Source::ErrorCompensating {
            rate: &zero,
            rate_old: &zero,
            n_old: &n_rest,
        },
    ];
    for s in sources {
        assert_eq!(s.at(0, n0, n0, dt, src), 0.0);
    }
    // Compression: n 1 % above n0 and growing by 1 % of n0 per step.
    let growing = [0.01 * n0 / dt];
    let dense = [1.01 * n0];
    let hs = Source::HigherOrder { rate: &growing }.at(0, dense[0], n0, dt, src);
    let ecs = Source::ErrorCompensating {
        rate: &growing,
        rate_old: &growing,
        n_old: &dense,
    }
    .at(0, dense[0], n0, dt, src);
    assert!(hs > 0.0 && Source::Density.at(0, dense[0], n0, dt, src) > 0.0);
    // ECS = HS + 0.01 HS + 0.01 (0.01/dt^2): both error terms are second
    // order, 1 % and 1 % here.
    let expect = hs * 1.01 + 0.01 * 0.01 / (dt * dt);
    assert!(
        (ecs - expect).abs() < 1e-9 * expect,
        "ECS {ecs} vs {expect}"
    );
}

/// HL with the lattice normalisation a_HL: exact for |r|² (4) and x² (2),
/// zero for a linear field, on an interior lattice particle, for every
/// kernel. The paper's 1/n0 in its place gives 4.25 for x² with the
/// standard kernel at re = 2.1 l0 (a lattice sum computed apart), which is
/// the departure docs/method.md §2.4.1 records.
#[test]
fn hl_is_exact_for_quadratics_with_the_lattice_normalisation() {
    fn check<K: Kernel>() {
        let l0 = 0.01;
        for re in [2.1, 3.1, 4.0] {
            let pos = lattice(6, l0);
            let kind = vec![Kind::Fluid; pos.len()];
            let nbr = neighbours(&pos, re * l0, |i| i == 0);
            let g = Geometry {
                pos: &pos,
                kind: &kind,
                nbr: &nbr,
            };
            let rv = RefValues::compute::<K>(re, l0);
            let r2: Vec<f64> = pos.iter().map(|p| p[0] * p[0] + p[1] * p[1]).collect();
            let x2: Vec<f64> = pos.iter().map(|p| p[0] * p[0]).collect();
            let lin: Vec<f64> = pos.iter().map(|p| 3.0 * p[0] - 2.0 * p[1] + 1.0).collect();
            let at = |f: &[f64]| operators::laplacian_hl_at::<K>(g, &rv, f, 0);
            assert!(
                (at(&r2) - 4.0).abs() < 1e-9,
                "{} re={re}: {}",
                K::NAME,
                at(&r2)
            );
            assert!(
                (at(&x2) - 2.0).abs() < 1e-9,
                "{} re={re}: {}",
                K::NAME,
                at(&x2)
            );
            assert!(at(&lin).abs() < 1e-9, "{} re={re}: {}", K::NAME, at(&lin));
        }
    }
    check::<Standard>();
    check::<Wendland>();
    check::<CubicSpline>();
    let rv = RefValues::compute::<Standard>(2.1, 1.0);
    let paper = 2.0 / (rv.a_hl * rv.n0);
    assert!(
        (paper - 4.25).abs() < 0.01,
        "the paper's 1/n0 gives {paper}"
    );
}

/// The gradient of every form at every particle of a jittered cloud (all
/// fluid, no walls, one n0): sum_i <grad P>_i n0/d is the sum of the pair
/// forces, zero for the symmetric pair factors (Toyoda, CMPS) and not for
/// the min-pressure form.
fn total_force<G: mpsbench::operators::GradientForm>(pos: &[Vec2], p: &[f64], re: f64) -> Vec2 {
    let kind = vec![Kind::Fluid; pos.len()];
    let nbr = neighbours(pos, re, |_| true);
    let g = Geometry {
        pos,
        kind: &kind,
        nbr: &nbr,
    };
    let rv = RefValues::compute::<Wendland>(re / 0.01, 0.01);
    let field: Vec<f64> = if G::SHIFTED {
        let mut q = vec![0.0; pos.len()];
        operators::shift_by_min(g, re, p, |_| true, &mut q);
        q
    } else {
        p.to_vec()
    };
    let mut sum = [0.0, 0.0];
    for i in 0..pos.len() {
        let gr = gradient::<Wendland, G>(g, &rv, &field, i);
        sum[0] += gr[0];
        sum[1] += gr[1];
    }
    sum
}

#[test]
fn cmps_conserves_momentum_pairwise() {
    let l0 = 0.01;
    let mut pos = lattice(4, l0);
    let mut s = 11u64;
    for p in pos.iter_mut() {
        p[0] += 0.2 * l0 * jitter(&mut s);
        p[1] += 0.2 * l0 * jitter(&mut s);
    }
    let p: Vec<f64> = pos
        .iter()
        .map(|r| 1000.0 * (1.0 + r[1] / l0) + 50.0 * jitter(&mut s))
        .collect();
    let re = 3.1 * l0;
    // A gradient term is ~1e3 Pa / l0 = 1e5; the sums cancel to round-off.
    let cmps = total_force::<Cmps>(&pos, &p, re);
    let toyoda = total_force::<Toyoda>(&pos, &p, re);
    let g1 = total_force::<MinPressure>(&pos, &p, re);
    assert!(cmps[0].abs() + cmps[1].abs() < 1e-6, "CMPS {cmps:?}");
    assert!(
        toyoda[0].abs() + toyoda[1].abs() < 1e-6,
        "Toyoda {toyoda:?}"
    );
    assert!(g1[0].abs() + g1[1].abs() > 1e3, "G1 {g1:?}");
}

/// The printed CMPS pair factor (P_i + P_j) - (P̂_i + P̂_j) cancels a linear
/// field in the interior of a regular lattice: there P - P̂ is the same
/// constant at every particle, so Q_i + Q_j is uniform and its gradient
/// zero, while G1 returns the field's gradient. This is why the still tank
/// diverges with `gradient = "cmps"` (docs/method.md §1.3.1).
#[test]
fn printed_cmps_cancels_a_linear_field_on_a_regular_lattice() {
    let l0 = 0.01;
    let pos = lattice(8, l0);
    let re = 3.1 * l0;
    let kind = vec![Kind::Fluid; pos.len()];
    let nbr = neighbours(&pos, re, |_| true);
    let g = Geometry {
        pos: &pos,
        kind: &kind,
        nbr: &nbr,
    };
    let rv = RefValues::compute::<Wendland>(3.1, l0);
    let p: Vec<f64> = pos.iter().map(|r| 3.0 * r[0] - 2.0 * r[1] + 7.0).collect();
    let mut q = vec![0.0; pos.len()];
    operators::shift_by_min(g, re, &p, |_| true, &mut q);
    let c = gradient::<Wendland, Cmps>(g, &rv, &q, 0);
    let m = gradient::<Wendland, MinPressure>(g, &rv, &p, 0);
    assert!(c[0].abs() + c[1].abs() < 1e-9, "CMPS {c:?}");
    assert!(
        (m[0] - 3.0).abs() < 1e-9 && (m[1] + 2.0).abs() < 1e-9,
        "G1 {m:?}"
    );
}

/// The new keys are validated against what they cannot be combined with.
#[test]
fn new_keys_refuse_what_they_cannot_do() {
    let v = |extra: &str| -> Result<Variant, String> {
        let v: Variant = toml::from_str(extra).map_err(|e| e.to_string())?;
        v.validate("test.toml").map_err(|e| e.to_string())?;
        Ok(v)
    };
    assert!(v("source = \"higher_order\"").is_ok());
    assert!(v(
        "source = \"error_compensating\"\nlaplacian = \"higher_order\"\ngradient = \"cmps\""
    )
    .is_ok());
    let e = v("laplacian = \"higher_order\"\nwall = \"wall_weight\"").unwrap_err();
    assert!(e.contains("laplacian"), "{e}");
    let e = v("pressure = \"weakly_compressible\"\nsource = \"higher_order\"").unwrap_err();
    assert!(
        e.contains("source") && e.contains("weakly_compressible"),
        "{e}"
    );
    let e = v("laplacian = \"fourth_order\"").unwrap_err();
    assert!(e.contains("fourth_order"), "{e}");
}
