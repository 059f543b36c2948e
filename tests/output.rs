//! Writing results: the time series and frames streamed while a run goes,
//! and the folder moved into place only when it ends.

use std::path::Path;

use mpsbench::config::RunConfig;
use mpsbench::output::{RunWriter, MARKER};
use mpsbench::run::{run_observed, RunOptions};

fn tank() -> RunConfig {
    RunConfig::load(
        Path::new("benchmarks/tank.toml"),
        None,
        &["h_over_l0=10".into(), "t_end=0.3".into()],
    )
    .unwrap()
}

/// The short tank run into a writer for `target`, with `frames` frames:
/// (writer, configuration, what the run produced).
fn run_into(target: &Path, frames: usize) -> (RunWriter, RunConfig, mpsbench::run::RunOutput) {
    let cfg = tank();
    let mut w = RunWriter::create(target, false).unwrap();
    let opts = RunOptions {
        threads: Some(1),
        frames,
        reference: None,
        resume: None,
    };
    let out = run_observed(&cfg, opts, &mut w).unwrap();
    (w, cfg, out)
}

/// Before `finish` the working folder already holds every sampled row and
/// every frame (a killed run keeps them); after it the target holds the
/// same series, and the working folder is gone.
#[test]
fn rows_and_frames_reach_the_disk_before_the_run_ends() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("r");
    let (w, cfg, out) = run_into(&target, 3);
    // Streamed, so the run kept no frame in memory.
    assert!(out.frames.is_empty());
    let work = w.working_dir().to_path_buf();
    assert!(!target.exists());
    let streamed = std::fs::read_to_string(work.join("timeseries.csv")).unwrap();
    assert_eq!(streamed.lines().count(), out.timeseries.rows.len() + 1);
    assert_eq!(std::fs::read_dir(work.join("frames")).unwrap().count(), 3);
    w.finish(&cfg, &out).unwrap();
    assert!(!work.exists());
    let last = std::fs::read_to_string(target.join("timeseries.csv")).unwrap();
    assert_eq!(streamed, last, "the streamed series is the final one");
    assert!(target.join(MARKER).is_file() && target.join("frames.pvd").is_file());
}

/// A writer dropped without `finish` (an error on the way) leaves nothing.
#[test]
fn an_unfinished_writer_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("r");
    let w = RunWriter::create(&target, false).unwrap();
    let work = w.working_dir().to_path_buf();
    assert!(work.is_dir());
    drop(w);
    assert!(!work.exists() && !target.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// The resource estimate counts the particles a run has from the scene
/// geometry alone: exact to a lattice row for the boxes (tank, dam
/// break), and within the 25 % the ogee's reservoir-plus-sheet shape allows
/// (measured 16-18 % high at Hd/l0 = 10 and 20).
#[test]
fn the_estimate_counts_the_particles_a_run_has() {
    use mpsbench::resources::estimate;
    for (scene, sets, tol) in [
        ("benchmarks/tank.toml", vec!["t_end=0.2"], 0.01),
        ("benchmarks/tank.toml", vec!["t_end=0.2", "width=1.5"], 0.01),
        ("benchmarks/dam_break.toml", vec!["t_end=0.01"], 0.01),
        (
            "benchmarks/ogee_b.toml",
            vec!["t_end=0.05", "t_ramp=0.01", "steady_min_time=0.02"],
            0.25,
        ),
    ] {
        let sets: Vec<String> = sets.into_iter().map(String::from).collect();
        let cfg = RunConfig::load(Path::new(scene), None, &sets).unwrap();
        let est = estimate(&cfg, 0);
        let opts = RunOptions {
            threads: Some(1),
            ..Default::default()
        };
        let m = mpsbench::run::run(&cfg, opts, &mut |_| {})
            .unwrap()
            .metrics();
        let n = m["particles"].as_f64().unwrap();
        let steps = m["steps"].as_f64().unwrap();
        let rel = (est.particles - n).abs() / n;
        assert!(
            rel <= tol,
            "{scene} {sets:?}: estimate {} against {n}",
            est.particles
        );
        assert!(
            est.steps_at_least <= steps,
            "{scene}: at least {} steps, ran {steps}",
            est.steps_at_least
        );
    }
}

/// A result that cannot be moved into place (here: a user file appeared in
/// the target during the run) is kept beside it under `.NAME.failed-PID`,
/// named in the error, not deleted; the user's file is untouched.
#[test]
fn a_result_that_cannot_be_moved_in_is_kept() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("r");
    let (w, cfg, out) = run_into(&target, 0);
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("notes.txt"), "mine").unwrap();
    let err = w.finish(&cfg, &out).unwrap_err().to_string();
    assert!(
        err.contains("refusing to replace it") && err.contains(".failed-"),
        "{err}"
    );
    let kept: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().contains(".r.failed-"))
        .collect();
    assert_eq!(kept.len(), 1);
    assert!(kept[0].join("timeseries.csv").is_file());
    assert_eq!(
        std::fs::read_to_string(target.join("notes.txt")).unwrap(),
        "mine"
    );
}
