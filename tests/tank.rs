//! Whole-run checks on a coarse hydrostatic tank (H/l0 = 10, 1 s): the run
//! stays stable, the pressure is hydrostatic, results are reproducible and
//! independent of the thread count.

use std::path::Path;

use mpsbench::config::RunConfig;
use mpsbench::run::{run, RunOptions};

fn coarse(extra: &[&str]) -> RunConfig {
    let mut sets: Vec<String> = vec!["h_over_l0=10".into(), "t_end=1.0".into()];
    sets.extend(extra.iter().map(|s| s.to_string()));
    RunConfig::load(Path::new("benchmarks/tank.toml"), None, &sets).unwrap()
}

/// Run options with `n` threads and no frames.
fn threads(n: usize) -> RunOptions<'static> {
    RunOptions {
        threads: Some(n),
        ..RunOptions::default()
    }
}

fn metric(out: &mpsbench::run::RunOutput, key: &str) -> f64 {
    out.metrics()[key]
        .as_f64()
        .unwrap_or_else(|| panic!("metric {key} missing"))
}

#[test]
fn coarse_tank_is_hydrostatic() {
    let out = run(&coarse(&[]), threads(2), &mut |_| {}).unwrap();
    assert!(out.divergence.is_none(), "{:?}", out.divergence);
    // At H/l0 = 10 the top row sits delta = l0/2 below the physical surface.
    // A constant offset delta against rho g (y_s - y) has a relative L2 error
    // of sqrt(3) delta / H = 0.087, so 0.12 leaves room for noise while any
    // wrong sign or scale of the pressure (errors of order 1) fails.
    let l2 = metric(&out, "pressure_l2_rel");
    assert!(l2 < 0.12, "pressure_l2_rel = {l2}");
    // Against the physical surface y_s + l0/2 only noise and discretisation
    // error remain: a few percent.
    let l2h = metric(&out, "pressure_l2_rel_surface_half_l0");
    assert!(l2h < 0.05, "pressure_l2_rel_surface_half_l0 = {l2h}");
    // Spurious speeds stay well below the gravity-wave speed sqrt(gH).
    assert!(metric(&out, "max_speed") < 0.3);
    assert!(metric(&out, "ppe_iterations_mean") > 1.0);
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let cfg = coarse(&["t_end=0.3"]);
    let a = run(&cfg, threads(1), &mut |_| {}).unwrap();
    let b = run(&cfg, threads(2), &mut |_| {}).unwrap();
    assert_eq!(a.timeseries.rows, b.timeseries.rows);
    assert_eq!(metric(&a, "pressure_l2_rel"), metric(&b, "pressure_l2_rel"));
}

#[test]
fn every_solver_gives_the_same_physics() {
    let base = run(
        &coarse(&["t_end=0.3", "solver=direct"]),
        threads(1),
        &mut |_| {},
    )
    .unwrap();
    for s in ["iccg", "iccg_two_level", "jacobi_two_level", "jacobi_cg"] {
        let cfg = coarse(&["t_end=0.3", &format!("solver={s}")]);
        let out = run(&cfg, threads(1), &mut |_| {}).unwrap();
        // Default tolerance 1e-6 on the residual: at H/l0 = 10 the PPE is
        // well conditioned, so pressures agree to ~1e-5 relative, far below
        // the 1e-3 allowed here on an error metric of order 0.05.
        let (a, b) = (
            metric(&base, "pressure_l2_rel"),
            metric(&out, "pressure_l2_rel"),
        );
        assert!((a - b).abs() < 1e-3, "{s}: {b} vs direct {a}");
    }
}

#[test]
fn a_blown_up_run_is_recorded_as_diverged() {
    // A fixed dt of 0.05 s moves particles more than l0 per step: the guard
    // must stop the run and say why, not panic.
    let out = run(&coarse(&["dt=0.05", "t_ramp=0"]), threads(1), &mut |_| {}).unwrap();
    assert_eq!(out.metrics()["diverged"], serde_json::json!(true));
    let d = out.divergence.expect("must diverge");
    assert!(!d.reason.is_empty() && d.step > 0);
}

#[test]
fn the_coarse_correction_saves_iterations_on_a_finer_tank() {
    // H/l0 = 60 (about 4 400 particles), 0.1 s (about 60 steps) from the
    // hydrostatic start. The coarse-grid correction targets the error that
    // is smooth over the tank, which IC(0) damps slowest and which grows in
    // weight with H/l0; measured here 1.5-2x fewer iterations from H/l0 =
    // 60 up (README, "Performance"); 0.85 leaves room for the variations
    // between machines' rounding.
    let its = |solver: &str| {
        let sets = [
            "h_over_l0=60".to_string(),
            "t_end=0.1".into(),
            "t_ramp=0".into(),
            format!("solver={solver}"),
        ];
        let cfg = RunConfig::load(Path::new("benchmarks/tank.toml"), None, &sets).unwrap();
        let out = run(&cfg, threads(1), &mut |_| {}).unwrap_or_else(|e| panic!("{e:#}"));
        metric(&out, "ppe_iterations_mean")
    };
    let (ic, two) = (its("iccg"), its("iccg_two_level"));
    eprintln!("iterations per step: iccg {ic}, iccg_two_level {two}");
    assert!(two < 0.85 * ic, "iccg_two_level {two} vs iccg {ic}");
}

/// D2 (`dummy_pressure = "centripetal"`) adds kappa |u_t|^2 n·r to D1's
/// g·r; the tank's walls are flat (kappa = 0), so the run must be D1's to
/// the bit.
#[test]
fn centripetal_dummies_are_hydrostatic_on_flat_walls() {
    let d1 = run(&coarse(&["t_end=0.3"]), threads(1), &mut |_| {}).unwrap();
    let d2 = run(
        &coarse(&["t_end=0.3", "dummy_pressure=centripetal"]),
        threads(1),
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(d1.timeseries.rows, d2.timeseries.rows);
}

/// A tank accelerating horizontally at a = g/4: in its frame the body force
/// is (-a, -g), and still water settles with the plane surface of slope
/// -a/g and the pressure rho [g (y_s - y) - a (x - W/2)] (an exact solution,
/// docs/method.md §6.1). The acceleration ramps up over 1 s, longer than the
/// first sloshing period (0.71 s), and the second half of the 5 s run is
/// averaged, so little sloshing is left. Both wall treatments: on the side
/// walls the body force now has a normal part, which BC-C's tables carry.
#[test]
fn an_accelerated_tank_tilts_its_surface_by_a_over_g() {
    for wall in ["staircase", "wall_weight"] {
        let cfg = RunConfig::load(
            Path::new("benchmarks/tank.toml"),
            None,
            &[
                "h_over_l0=20".into(),
                "acceleration=2.4525".into(),
                "t_ramp=1.0".into(),
                format!("wall={wall}"),
            ],
        )
        .unwrap();
        let out = run(&cfg, threads(1), &mut |_| {}).unwrap();
        assert!(out.divergence.is_none(), "{wall}: {:?}", out.divergence);
        assert_eq!(metric(&out, "surface_slope_exact"), -0.25);
        // The slope of the 12 interior column tops, each read to a
        // fraction of l0: l0/8 of error in the rise across their 11 l0 is
        // 0.011 in slope, 4.5 % of 0.25 (measured 0.2 % and 0.8 %).
        let e = metric(&out, "surface_slope_rel_err");
        assert!(e.abs() < 0.05, "{wall}: surface slope off by {e}");
        // The still tank's bound against the physical surface (above).
        let l2h = metric(&out, "pressure_l2_rel_surface_half_l0");
        assert!(
            l2h < 0.05,
            "{wall}: pressure_l2_rel_surface_half_l0 = {l2h}"
        );
    }
}
