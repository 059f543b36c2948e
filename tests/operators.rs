//! Kernel reference values and operator exactness on an interior lattice
//! particle (docs/method.md §1.4 unit tests (i)-(iii)). These fail if a kernel,
//! n0 or lambda is wrong.

use mpsbench::kernel::{CubicSpline, Kernel, Poly3, RefValues, Standard, Wendland};
use mpsbench::math::Vec2;
use mpsbench::neighbors::NeighborList;
use mpsbench::operators::{self, DummyGradient, Geometry, MinPressure, PHatRule, Toyoda};
use mpsbench::particles::{Flag, Kind};

/// Wendland with the seed's printed constant 7/(pi re^2); the table in §1.4
/// lists n0 with it, while the code uses C = 1 (the constant cancels).
fn wendland_const(re: f64) -> f64 {
    7.0 / (std::f64::consts::PI * re * re)
}

/// Cubic spline with sigma = 10/(7 pi h^2), h = re/2.
fn spline_const(re: f64) -> f64 {
    let h = re / 2.0;
    10.0 / (7.0 * std::f64::consts::PI * h * h)
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

/// The table of docs/method.md §1.4 (l0 = 1), to the 6-7 digits it prints.
#[test]
fn reference_values_match_the_table() {
    let table: [(&str, f64, usize, f64, f64); 9] = [
        ("std", 2.1, 12, 6.539697, 1.388351),
        ("std", 3.1, 28, 18.976417, 2.448472),
        ("std", 4.0, 44, 35.609223, 3.707100),
        ("wen", 2.1, 12, 0.526902, 1.161418),
        ("wen", 3.1, 28, 0.772795, 1.728198),
        ("wen", 4.0, 44, 0.861945, 2.576841),
        ("spl", 2.1, 12, 0.589316, 1.196809),
        ("spl", 3.1, 28, 0.814143, 1.879048),
        ("spl", 4.0, 44, 0.886276, 2.855163),
    ];
    for (k, re, count, n0, lambda) in table {
        let (rv, c) = match k {
            "std" => (RefValues::compute::<Standard>(re, 1.0), 1.0),
            "wen" => (RefValues::compute::<Wendland>(re, 1.0), wendland_const(re)),
            _ => (RefValues::compute::<CubicSpline>(re, 1.0), spline_const(re)),
        };
        assert_eq!(rv.count, count, "{k} re={re}: neighbour count");
        // The table prints 6 decimals: rounding allows 5e-7 absolute.
        assert!(
            (rv.n0 * c - n0).abs() <= 5e-7,
            "{k} re={re}: n0 {} vs {n0}",
            rv.n0 * c
        );
        assert!(
            (rv.lambda - lambda).abs() <= 5e-7,
            "{k} re={re}: lambda {} vs {lambda}",
            rv.lambda
        );
    }
}

#[test]
fn lambda_scales_with_l0_squared() {
    let a = RefValues::compute::<Standard>(3.1, 1.0);
    let b = RefValues::compute::<Standard>(3.1, 0.01);
    assert!(close(b.lambda, a.lambda * 1e-4, 1e-12));
    assert!(close(b.n0, a.n0, 1e-12));
    assert!(close(b.re, 0.031, 1e-12));
}

mod common;
use common::{gradient, lattice};

/// The neighbours within `re` of particle 0 (the only one the tests read).
fn neighbours_of_0(pos: &[Vec2], re: f64) -> NeighborList {
    common::neighbours(pos, re, |i| i == 0)
}

fn check_kernel<K: Kernel>() {
    let l0 = 0.01;
    for re in [2.1, 3.1, 4.0] {
        let pos = lattice(6, l0);
        let kind = vec![Kind::Fluid; pos.len()];
        let nbr = neighbours_of_0(&pos, re * l0);
        let g = Geometry {
            pos: &pos,
            kind: &kind,
            nbr: &nbr,
        };
        let rv = RefValues::compute::<K>(re, l0);
        // Laplacian of |r|^2 is 2d = 4.
        let r2: Vec<f64> = pos.iter().map(|p| p[0] * p[0] + p[1] * p[1]).collect();
        let lap = operators::laplacian_at::<K>(g, &rv, &r2, 0);
        assert!(
            (lap - 4.0).abs() < 1e-9,
            "{} re={re}: lap |r|^2 = {lap}",
            K::NAME
        );
        // Gradient of a x + b y is (a, b), in both gradient forms (Toyoda is
        // consistent on a full symmetric lattice because sum r w / r^2 = 0).
        let (a, b, c) = (3.0, -2.0, 7.0);
        let phi: Vec<f64> = pos.iter().map(|p| a * p[0] + b * p[1] + c).collect();
        let gm = gradient::<K, MinPressure>(g, &rv, &phi, 0);
        assert!(
            (gm[0] - a).abs() < 1e-9 && (gm[1] - b).abs() < 1e-9,
            "{} re={re}: G1 {gm:?}",
            K::NAME
        );
        let gt = gradient::<K, Toyoda>(g, &rv, &phi, 0);
        assert!(
            (gt[0] - a).abs() < 1e-9 && (gt[1] - b).abs() < 1e-9,
            "{} re={re}: G2 {gt:?}",
            K::NAME
        );
        // Divergence of u = (x, y) is d = 2, of a rotation it is 0.
        let u: Vec<Vec2> = pos.to_vec();
        let div = operators::divergence_at::<K>(g, &rv, &u, 0);
        assert!((div - 2.0).abs() < 1e-9, "{} re={re}: div {div}", K::NAME);
        let rot: Vec<Vec2> = pos.iter().map(|p| [-p[1], p[0]]).collect();
        assert!(operators::divergence_at::<K>(g, &rv, &rot, 0).abs() < 1e-9);
        // A wrong lambda (the integral one) must break the Laplacian test.
        let wrong = RefValues {
            lambda: rv.lambda * 0.7,
            ..rv
        };
        assert!((operators::laplacian_at::<K>(g, &wrong, &r2, 0) - 4.0).abs() > 0.5);
    }
}

#[test]
fn standard_kernel_operators_are_exact() {
    check_kernel::<Standard>();
}

#[test]
fn wendland_kernel_operators_are_exact() {
    check_kernel::<Wendland>();
}

#[test]
fn spline_kernel_operators_are_exact() {
    check_kernel::<CubicSpline>();
}

#[test]
fn poly3_kernel_operators_are_exact() {
    check_kernel::<Poly3>();
}

#[test]
fn kernels_vanish_at_the_support_radius() {
    for re in [2.1, 3.1] {
        assert_eq!(Standard::w(re, re), 0.0);
        assert_eq!(Wendland::w(re, re), 0.0);
        assert_eq!(CubicSpline::w(re, re), 0.0);
        assert_eq!(Poly3::w(re, re), 0.0);
        assert!(Wendland::w(0.999 * re, re) > 0.0 && CubicSpline::w(0.999 * re, re) > 0.0);
        assert!(Poly3::w(0.999 * re, re) > 0.0);
        // (1 - r/re)^3 at r = re/2 is 1/8.
        assert!((Poly3::w(0.5 * re, re) - 0.125).abs() < 1e-15);
    }
}

/// D2's effective g·r: D1's g·r plus c_i n_i·r, per particle; with c = 0
/// it is D1's. On top of a convex crest (n up, a dummy below: n·r < 0) a
/// sheet moving fast enough (c > g) sees its dummy's pressure fall below
/// its own instead of rise: the suction that bends the sheet.
#[test]
fn centripetal_dummy_term_adds_to_gravity() {
    use mpsbench::operators::{dummy_pressure, Centripetal};
    let f = Centripetal {
        c: vec![0.0, 20.0],
        n: vec![[0.0, 1.0], [0.0, 1.0]],
    };
    let g = [0.0, -9.81];
    let below = [0.0, -0.01];
    assert_eq!(f.g_dot_r(g, 0, below), 9.81 * 0.01);
    let gr = f.g_dot_r(g, 1, below);
    assert!((gr - (9.81 - 20.0) * 0.01).abs() < 1e-15, "{gr}");
    // A particle at P = 0 then sees its dummy at 0 (the floor of D1), one
    // under suction sees it lower still, never below its own pressure.
    assert_eq!(dummy_pressure(0.0, 1000.0 * gr), 0.0);
    assert_eq!(dummy_pressure(-50.0, 1000.0 * gr), -50.0);
    let d1 = dummy_pressure(-50.0, 1000.0 * f.g_dot_r(g, 0, below));
    assert!((d1 - (-50.0 + 98.1)).abs() < 1e-9, "{d1}");
}

/// `p_hat = "fluid"` (docs/method.md §2.5.1): a sheet one row thick on a
/// flat wall whose particles carry suction. Particle 0 sits in the fluid
/// row y = 0, the wall row is at y = -l0, dummies fill y = -2 l0 .. -4 l0,
/// nothing lies above (the sheet's free side), no gravity (so D1 gives the
/// dummies P_i). The fluid is at P = 0, the wall at -1.
///
/// G1 over fluid and walls takes P̂ = -1 from the wall, so the fluid row
/// and the dummies weigh +1 and the wall row 0: the dummies push the
/// particle up, off the wall. Over the fluid only, P̂ = 0: the wall row
/// weighs -1 and pulls it down. `SurfaceZero` is G1 until a fluid
/// neighbour is Surface, then takes P̂ = 0 as well; `SurfaceOnly` only
/// when the particle itself is. The sign of the normal
/// component is the whole point, and the tangential one vanishes by
/// symmetry (round-off).
#[test]
fn p_hat_over_fluid_lets_a_wall_under_suction_hold_a_thin_sheet() {
    let l0 = 0.01;
    let re = 3.1;
    let mut pos = vec![[0.0, 0.0]];
    let mut kind = vec![Kind::Fluid];
    for j in 0..=4i64 {
        for i in -6..=6i64 {
            if (i, j) == (0, 0) {
                continue;
            }
            pos.push([i as f64 * l0, -(j as f64) * l0]);
            kind.push(match j {
                0 => Kind::Fluid,
                1 => Kind::Wall,
                _ => Kind::Dummy,
            });
        }
    }
    let phi: Vec<f64> = kind
        .iter()
        .map(|k| if *k == Kind::Wall { -1.0 } else { 0.0 })
        .collect();
    let nbr = neighbours_of_0(&pos, re * l0);
    let g = Geometry {
        pos: &pos,
        kind: &kind,
        nbr: &nbr,
    };
    let rv = RefValues::compute::<Wendland>(re, l0);
    let dummy = DummyGradient::Hydrostatic {
        rho: 1000.0,
        gravity: [0.0, 0.0],
    };
    let grad = |rule| {
        operators::gradient_at::<Wendland, MinPressure>(g, &rv, &phi, 0, dummy, rule, |_, _| {})
    };
    let (all, p_hat_all) = grad(PHatRule::All);
    let (fluid, p_hat_fluid) = grad(PHatRule::Fluid);
    assert_eq!((p_hat_all, p_hat_fluid), (-1.0, 0.0));
    // SurfaceZero: G1 unless a fluid neighbour (or i) is Surface, then 0.
    let inner = vec![Flag::Inner; pos.len()];
    let (g_inner, p_hat_inner) = grad(PHatRule::SurfaceZero(&inner));
    assert_eq!((g_inner, p_hat_inner), (all, -1.0));
    let mut top = inner.clone();
    top[7] = Flag::Surface; // the fluid particle at (l0, 0)
    assert_eq!(pos[7], [l0, 0.0]);
    let (g_top, p_hat_top) = grad(PHatRule::SurfaceZero(&top));
    assert_eq!(p_hat_top, 0.0);
    assert!(g_top[1] > 0.0, "beside a Surface particle: {g_top:?}");
    // SurfaceOnly: G1 beside a Surface particle, 0 only at one.
    assert_eq!(grad(PHatRule::SurfaceOnly(&top)), (all, -1.0));
    let mut own = inner.clone();
    own[0] = Flag::Surface;
    let (g_own, p_hat_own) = grad(PHatRule::SurfaceOnly(&own));
    assert_eq!(p_hat_own, 0.0);
    assert!(g_own[1] > 0.0, "at a Surface particle: {g_own:?}");
    // The acceleration is -grad P / rho: up (off the wall) where grad_y < 0.
    assert!(all[1] < 0.0, "G1 over fluid and walls: {all:?}");
    assert!(fluid[1] > 0.0, "G1 over fluid: {fluid:?}");
    for gr in [all, fluid] {
        assert!(gr[0].abs() < 1e-9 * gr[1].abs(), "tangential part {gr:?}");
    }
}
