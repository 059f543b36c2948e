//! Renumbering the particles in cell order (`reorder_interval`) changes the
//! memory layout and the summation order: the state after a step is the
//! permuted state of a step without renumbering, to round-off, and a whole
//! run gives the same metrics within the solver tolerance. The collision
//! model (§2.3) is a sequential sweep over pairs in index order, so once
//! it acts the renumbering also changes the order of its impulses (not
//! round-off); the dam-break checks below stay in the collision-free start
//! of the collapse and assert that no collision happened.
//!
//! Also here, as it shares the set-up: the neighbour list that one step
//! passes to the next (built at r* with a skin) holds every pair the next
//! step needs.

use std::path::Path;

use mpsbench::boundary::BoxDomain;
use mpsbench::config::{RunConfig, SolverKind, Variant};
use mpsbench::kernel::Wendland;
use mpsbench::math::{norm2, sub};
use mpsbench::neighbors::{naive_neighbors, CellList};
use mpsbench::operators::MinPressure;
use mpsbench::particles::{Flag, Kind};
use mpsbench::run::{run, RunOptions};
use mpsbench::scenes::dam_break::DamBreakConfig;
use mpsbench::scenes::Scene;
use mpsbench::solver::Solver;

type S = Solver<Wendland, MinPressure, BoxDomain>;

/// A coarse dam break (a/l0 = 10, 506 particles) with the direct solver,
/// so that the pressure does not depend on the ordering through the IC(0)
/// preconditioner or the iteration count, only through round-off.
fn dam(reorder_interval: usize) -> S {
    let c = DamBreakConfig {
        a_over_l0: 10.0,
        ..Default::default()
    };
    let v = Variant {
        solver: SolverKind::Direct,
        reorder_interval,
        ..Variant::default()
    };
    c.solver::<Wendland, MinPressure>(&v)
}

/// Largest differences in position (/l0), velocity (/sqrt(2 g H)) and
/// pressure (/rho g H) between particle `k` of `b` and particle `order[k]`
/// of `a`, with the kinds equal.
fn max_diff(a: &S, b: &S, order: &[usize]) -> (f64, f64, f64) {
    let (pa, pb) = (&a.particles, &b.particles);
    assert_eq!(pa.len(), pb.len());
    let (l0, u, p) = (a.params.l0, a.params.u_ref, 1000.0 * 9.81 * 0.1143);
    let (mut dr, mut du, mut dp) = (0.0f64, 0.0f64, 0.0f64);
    for (k, &i) in order.iter().enumerate() {
        assert_eq!(pb.kind[k], pa.kind[i]);
        dr = dr.max(norm2(sub(pb.pos[k], pa.pos[i])).sqrt() / l0);
        du = du.max(norm2(sub(pb.vel[k], pa.vel[i])).sqrt() / u);
        dp = dp.max((pb.pressure[k] - pa.pressure[i]).abs() / p);
    }
    (dr, du, dp)
}

#[test]
fn a_step_is_equivariant_under_the_cell_order_permutation() {
    // The same 40 steps (the column has started to collapse), then one more
    // step, once as is and once after renumbering in cell order.
    let (mut a, mut b) = (dam(0), dam(0));
    for _ in 0..40 {
        a.step();
        b.step();
        assert_eq!(a.last.collisions, 0);
    }
    let mut cells = CellList::default();
    cells.build(&a.particles.pos, a.params.l0);
    let order: Vec<usize> = cells.sorted().iter().map(|&i| i as usize).collect();
    assert!(
        order.iter().enumerate().any(|(k, &i)| k != i),
        "the cell order differs from the initial one"
    );
    b.reorder();
    // The renumbering itself is exact.
    assert_eq!(max_diff(&a, &b, &order), (0.0, 0.0, 0.0));
    for k in [Kind::Fluid, Kind::Wall, Kind::Dummy] {
        assert_eq!(a.particles.count(k), b.particles.count(k));
    }
    assert!(a.step().is_none() && b.step().is_none());
    assert_eq!(a.last.collisions + b.last.collisions, 0);
    // One step: summation order only. Measured differences are 3e-16
    // (position), 6e-17 (velocity) and 1e-15 (pressure) of the scales;
    // 1e-12 leaves room for other compilers and CPUs and is far below what
    // a wrong neighbour or a stale array would give (order 1e-3 and up).
    let (dr, du, dp) = max_diff(&a, &b, &order);
    assert!(
        dr < 1e-12 && du < 1e-12 && dp < 1e-12,
        "{dr:e} {du:e} {dp:e}"
    );
    assert_eq!(a.last.surface, b.last.surface);
    assert_eq!(a.last.ppe_unknowns, b.last.ppe_unknowns);
}

#[test]
fn a_run_with_renumbering_matches_one_without() {
    // 60 steps with a renumbering every 7 (at steps 0, 7, ..., 56) against
    // none: the particles are matched by position (distinct particles stay
    // > 0.3 l0 apart, round-off moves them by ~1e-12 l0).
    let (mut a, mut b) = (dam(0), dam(7));
    for _ in 0..60 {
        assert!(a.step().is_none() && b.step().is_none());
        assert_eq!(a.last.collisions + b.last.collisions, 0);
    }
    let pa = &a.particles;
    let order: Vec<usize> = b
        .particles
        .pos
        .iter()
        .map(|r| {
            let (mut best, mut d2) = (usize::MAX, f64::MAX);
            for (i, q) in pa.pos.iter().enumerate() {
                let d = norm2(sub(*q, *r));
                if d < d2 {
                    (best, d2) = (i, d);
                }
            }
            best
        })
        .collect();
    let mut seen = vec![false; pa.len()];
    for &i in &order {
        assert!(!seen[i], "two particles matched the same one");
        seen[i] = true;
    }
    assert!(
        order.iter().enumerate().any(|(k, &i)| k != i),
        "the run did renumber"
    );
    // Round-off grows over 60 steps (measured: 1e-14, 4e-15, 3e-14 of the
    // scales) but stays many orders below a physical difference (1e-3).
    let (dr, du, dp) = max_diff(&a, &b, &order);
    assert!(
        dr < 1e-10 && du < 1e-10 && dp < 1e-10,
        "{dr:e} {du:e} {dp:e}"
    );
    assert_eq!(a.t, b.t);
}

#[test]
fn tank_metrics_do_not_depend_on_renumbering() {
    // ICCG at tolerance 1e-8: the ordering changes the IC(0) factor and the
    // iterates, not the converged pressure beyond the solver tolerance
    // (measured: pressure_l2_rel 0.0785308703 both ways, a difference of
    // 4e-11); 1e-6 on metrics of 0.003-0.08.
    let metric = |interval: &str, key: &str| {
        let sets: Vec<String> = ["h_over_l0=10", "t_end=0.3", interval]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let cfg = RunConfig::load(Path::new("benchmarks/tank.toml"), None, &sets).unwrap();
        let opt = RunOptions {
            threads: Some(1),
            ..RunOptions::default()
        };
        let out = run(&cfg, opt, &mut |_| {}).unwrap();
        out.metrics()[key].as_f64().unwrap()
    };
    for key in ["pressure_l2_rel", "pressure_noise_rel"] {
        let (a, b) = (
            metric("reorder_interval=0", key),
            metric("reorder_interval=5", key),
        );
        assert!(
            (a - b).abs() < 1e-6,
            "{key}: {b} with renumbering, {a} without"
        );
    }
}

#[test]
fn a_reused_neighbour_list_holds_every_pair_within_re() {
    // 300 steps of the coarse dam break (collapse, collisions, the run-up
    // on the far wall). Whenever the solver says the list will be reused,
    // every pair within re_max at the present positions must be in it;
    // the O(N^2) search is the reference. Renumbering invalidates it.
    let mut s = dam(20);
    let re_max = s.params.radii.re_max();
    let mut reused = 0;
    for step in 0..300 {
        assert!(s.step().is_none(), "diverged at step {step}");
        if !s.neighbours_current() {
            continue;
        }
        reused += 1;
        let (pos, kind, nbr) = (&s.particles.pos, &s.particles.kind, s.geometry().nbr);
        for i in (0..pos.len()).filter(|&i| kind[i] == Kind::Fluid) {
            for j in naive_neighbors(pos, i, re_max) {
                assert!(
                    nbr.of(i).contains(&j),
                    "step {step}: pair ({i}, {j}) missing"
                );
            }
        }
    }
    // The correction moves particles by far less than the skin in most
    // steps (median 0.002 l0 against 0.025 l0 at H/l0 = 100).
    assert!(reused > 200, "reused in {reused} of 300 steps");
    s.reorder();
    assert!(!s.neighbours_current());
}

#[test]
fn the_interior_set_from_the_gradient_pass_matches_the_end_of_step() {
    // I-MPS takes the interior set (Inner fluid with no Surface, wall or
    // dummy particle within 1.5 l0) from the gradient pass at r*; the
    // correction then moves the particles. In a step after which the
    // neighbour list is reusable, no particle moved more than skin / 2, so
    // no pair distance changed by more than the skin: a particle may
    // differ from the O(N^2) test at the end-of-step positions only if a
    // boundary particle lies within the skin of 1.5 l0 from it.
    let mut s = dam(20);
    let (l0, skin) = (s.params.l0, s.params.skin());
    let (mut checked, mut interior_seen, mut differ) = (0, 0, 0);
    for step in 0..300 {
        assert!(s.step().is_none(), "diverged at step {step}");
        let p = &s.particles;
        assert!((0..p.len()).all(|i| p.kind[i] == Kind::Fluid || !s.interior[i]));
        if !s.neighbours_current() {
            continue;
        }
        checked += 1;
        for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid) {
            let boundary = |j: u32| {
                let j = j as usize;
                !(p.kind[j] == Kind::Fluid && p.flag[j] != Flag::Surface)
            };
            let near = naive_neighbors(&p.pos, i, 1.5 * l0 + skin);
            let d = |j: u32| norm2(sub(p.pos[j as usize], p.pos[i])).sqrt();
            let boundary_near = near.iter().any(|&j| boundary(j) && d(j) < 1.5 * l0);
            let want = p.flag[i] == Flag::Inner && !boundary_near;
            interior_seen += s.interior[i] as usize;
            if s.interior[i] != want {
                differ += 1;
                assert!(
                    near.iter()
                        .any(|&j| boundary(j) && (d(j) - 1.5 * l0).abs() <= skin),
                    "step {step}, particle {i}: interior {} unexplained",
                    s.interior[i]
                );
            }
        }
    }
    assert!(
        checked > 200 && interior_seen > 0,
        "{checked} steps, {interior_seen}"
    );
    eprintln!("{differ} particle-steps differ, each explained by the move");
}
