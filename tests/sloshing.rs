//! The sloshing tank (docs/method.md §6.8) against linear standing-wave
//! theory, and the swing detector on an exact cosine.

use std::path::Path;

use mpsbench::config::RunConfig;
use mpsbench::run::{run, RunOptions};
use mpsbench::scenes::sloshing::Swing;

/// On a sampled a cos(2 pi t / T) e^{-t/tau}, the zero crossings give T
/// back to the interpolation error of 5 ms samples, and the last extreme
/// is the envelope there; with a flicker of +-4 % of a on every other
/// sample (column tops jumping a row), the crossings still count once each
/// and the period moves by less than 0.5 %.
#[test]
fn swing_reads_period_and_decay_off_a_damped_cosine() {
    let (t_period, tau) = (1.2, 3.0);
    let series = |flicker: f64| -> Vec<(f64, f64)> {
        (0..=600)
            .map(|i| {
                let t = i as f64 * 0.005;
                let e = (2.0 * std::f64::consts::PI * t / t_period).cos() * (-t / tau).exp();
                let jitter = if i % 2 == 1 { flicker } else { 0.0 };
                (t, 0.05 * (e + jitter))
            })
            .collect()
    };
    let s = Swing::of(&series(0.0));
    assert_eq!(s.crossings, 5, "{s:?}");
    // Damping shifts the crossings of cos x e^{-t/tau} by arctan(T / (2 pi
    // tau)) / omega each, the same for all, so the spacing stays T / 2.
    assert!((s.period.unwrap() / t_period - 1.0).abs() < 1e-3, "{s:?}");
    // The extreme between the crossings at 2.1 and 2.7 s sits near t = 2.4.
    let env = 0.05 * (-2.4f64 / tau).exp();
    assert!((s.last_extreme.unwrap() / env - 1.0).abs() < 0.02, "{s:?}");
    let noisy = Swing::of(&series(0.04));
    assert_eq!(noisy.crossings, 5, "{noisy:?}");
    assert!(
        (noisy.period.unwrap() / t_period - 1.0).abs() < 5e-3,
        "{noisy:?}"
    );
}

fn period_error(h_over_l0: f64) -> (f64, f64) {
    let sets = vec![format!("h_over_l0={h_over_l0}")];
    let cfg = RunConfig::load(Path::new("benchmarks/sloshing.toml"), None, &sets).unwrap();
    let opts = RunOptions {
        threads: Some(1),
        ..RunOptions::default()
    };
    let out = run(&cfg, opts, &mut |_| {}).unwrap();
    assert!(out.divergence.is_none(), "h/l0 = {h_over_l0}: diverged");
    let m = out.metrics();
    assert_eq!(
        m["half_periods"], 4,
        "h/l0 = {h_over_l0}: two periods in 3 s"
    );
    let err = m["period_rel_err"].as_f64().unwrap();
    let left = m["amplitude_last_rel"].as_f64().unwrap();
    (err, left)
}

/// The first mode swings with linear theory's period, nearer it at the
/// finer resolution. Measured at this commit (one thread): -5.5 % at
/// h/l0 = 20 and -2.7 % at 30 (-2.3 % at 40, not run here), so the bounds
/// are the convergence itself and 4 % at 30, which a wrong dispersion
/// relation (the shallow-water omega = k sqrt(g h) is 24 % off here), a
/// wrong mode or a wrong g would break. The swing keeps 38-47 % of its
/// first amplitude after two periods: the method's damping (inviscid
/// theory has none; water's viscosity takes well under 1 % here); the
/// check is that it neither grows nor dies.
#[test]
fn first_mode_period_converges_to_linear_theory() {
    let (e20, a20) = period_error(20.0);
    let (e30, a30) = period_error(30.0);
    assert!(e30.abs() < e20.abs(), "{e20} at 20, {e30} at 30");
    assert!(e30.abs() < 0.04, "{e30} at 30");
    for a in [a20, a30] {
        assert!(a > 0.2 && a < 1.0, "amplitude left {a}");
    }
}
