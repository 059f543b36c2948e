//! Wall treatments on the box of the tank and the dam break: `curved` is the
//! staircase there by construction (flat walls on the lattice), and
//! `wall_weight` (BC-C, one wall row plus tables) is a treatment of its
//! own, judged against the analytic hydrostatic pressure and Martin &
//! Moyce's front.

use std::path::Path;

use mpsbench::config::RunConfig;
use mpsbench::run::{run, RunOptions, RunOutput};

fn run_box(scene: &str, sets: &[&str]) -> RunOutput {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let cfg = RunConfig::load(Path::new(scene), None, &sets).unwrap();
    let opts = RunOptions {
        threads: Some(1),
        ..RunOptions::default()
    };
    let out = run(&cfg, opts, &mut |_| {}).unwrap();
    assert!(
        out.divergence.is_none(),
        "{scene} {sets:?}: {:?}",
        out.divergence
    );
    out
}

fn metric(out: &RunOutput, key: &str) -> f64 {
    out.metrics()[key]
        .as_f64()
        .unwrap_or_else(|| panic!("metric {key} missing"))
}

const TANK: &str = "benchmarks/tank.toml";
const DAM: &str = "benchmarks/dam_break.toml";

#[test]
fn curved_walls_are_the_staircase_on_the_box() {
    for (scene, sets) in [
        (TANK, &["h_over_l0=10", "t_end=0.3"][..]),
        (DAM, &["a_over_l0=10", "t_end=0.08"][..]),
    ] {
        let with = |wall: &str| {
            let mut s = sets.to_vec();
            let w = format!("wall={wall}");
            s.push(&w);
            run_box(scene, &s)
        };
        let (a, b) = (with("staircase"), with("curved"));
        assert_eq!(a.timeseries.rows, b.timeseries.rows, "{scene}");
        assert_eq!(a.scene_metrics, b.scene_metrics, "{scene}");
    }
}

#[test]
fn wall_weight_tank_is_hydrostatic_without_dummies() {
    let sets = ["h_over_l0=10", "t_end=1.0"];
    let stair = run_box(TANK, &sets);
    let ww = run_box(TANK, &[sets[0], sets[1], "wall=wall_weight"]);
    assert_eq!(metric(&ww, "dummy_particles"), 0.0);
    assert_eq!(
        metric(&ww, "wall_particles"),
        metric(&stair, "wall_particles")
    );
    assert_ne!(stair.timeseries.rows, ww.timeseries.rows);
    // The bounds of `coarse_tank_is_hydrostatic` (tests/tank.rs): 0.12 is
    // the l0/2 offset of the top row (0.087) plus noise, 0.05 the noise and
    // discretisation error against the physical surface; a wall term of the
    // wrong sign or size (the missing dummies are 8 % of n0 one spacing
    // from a wall) fails them.
    let l2 = metric(&ww, "pressure_l2_rel");
    assert!(l2 < 0.12, "pressure_l2_rel = {l2}");
    let l2h = metric(&ww, "pressure_l2_rel_surface_half_l0");
    assert!(l2h < 0.05, "pressure_l2_rel_surface_half_l0 = {l2h}");
    // The side wall carries the hydrostatic force rho g H^2 / 2 to within
    // the staircase's own error plus 5 % (measured 8 % vs 10 %).
    let side = metric(&ww, "side_wall_force_rel_err").abs();
    let side_stair = metric(&stair, "side_wall_force_rel_err").abs();
    assert!(side < side_stair + 0.05, "{side} vs staircase {side_stair}");
    assert!(metric(&ww, "max_speed") < 0.3);
}

#[test]
fn wall_weight_dam_break_follows_the_experiment() {
    let sets = ["a_over_l0=10", "t_end=0.3"];
    let stair = run_box(DAM, &sets);
    let ww = run_box(DAM, &[sets[0], sets[1], "wall=wall_weight"]);
    assert_eq!(metric(&ww, "dummy_particles"), 0.0);
    assert_ne!(stair.timeseries.rows, ww.timeseries.rows);
    // Z = x_f/a is read to a spacing, l0/a = 0.1 at a/l0 = 10: an RMSE
    // (time shift removed) against Martin & Moyce below 1.5 spacings.
    let e = metric(&ww, "front_rmse_z_shifted");
    assert!(e < 0.15, "front_rmse_z_shifted = {e}");
    // The front reaches the far wall (T ~ 3.3 in the experiment's run-out).
    let t = metric(&ww, "wall_impact_big_t");
    assert!((2.8..3.8).contains(&t), "wall impact at T = {t}");
}
