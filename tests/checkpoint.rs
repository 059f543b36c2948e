//! Checkpoints: a run stopped at a random step and resumed from its
//! checkpoint ends exactly as the run that never stopped (the time series
//! to the bit, every metric but the timing keys, every figure and file),
//! on every scene and both pressure models; a checkpoint of another
//! configuration, or a damaged one, is refused.

use mpsbench::checkpoint::Checkpoint;
use mpsbench::config::RunConfig;
use mpsbench::particles::SplitMix64;
use mpsbench::run::{run_observed, Observer, Progress, RunError, RunOptions, RunOutput};
use serde_json::Value;

/// Takes one checkpoint, when the time loop asks for the `at`-th time
/// (once per step, so after step `at`).
struct CutAt {
    at: usize,
    asked: usize,
    state: Option<Vec<u8>>,
}

impl CutAt {
    fn at(at: usize) -> Self {
        CutAt {
            at,
            asked: 0,
            state: None,
        }
    }
    fn never() -> Self {
        CutAt::at(0)
    }
}

impl Observer for CutAt {
    fn checkpoint_due(&mut self) -> bool {
        self.asked += 1;
        self.asked == self.at
    }
    fn checkpoint(&mut self, _at: Progress, state: &[u8]) {
        self.state = Some(state.to_vec());
    }
}

fn config(scene: &str, variant: Option<&str>, sets: &[&str]) -> RunConfig {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    RunConfig::load(scene.as_ref(), variant.map(AsRef::as_ref), &sets).unwrap()
}

fn run_with(
    cfg: &RunConfig,
    resume: Option<&[u8]>,
    observer: &mut dyn Observer,
) -> Result<RunOutput, RunError> {
    let opts = RunOptions {
        threads: Some(1),
        frames: 2,
        reference: None,
        resume,
    };
    run_observed(cfg, opts, observer)
}

/// Metrics that time the run (or describe the process), which a resumed
/// run cannot reproduce.
fn timing_key(k: &str) -> bool {
    k.contains("seconds")
        || k.starts_with("particle_steps_per")
        || k.starts_with("fluid_particle_steps_per")
        || k.starts_with("cpu_ms_per")
        || k == "peak_rss_bytes"
        || k == "provenance"
}

/// Everything of `b` equals `a`, the timing keys aside; series compared
/// bit for bit.
fn assert_same(a: &RunOutput, b: &RunOutput, what: &str) {
    assert_eq!(a.timeseries.header, b.timeseries.header, "{what}: header");
    assert_eq!(
        a.timeseries.rows.len(),
        b.timeseries.rows.len(),
        "{what}: rows"
    );
    for (k, (ra, rb)) in a.timeseries.rows.iter().zip(&b.timeseries.rows).enumerate() {
        let bits = |r: &[f64]| r.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(ra), bits(rb), "{what}: series row {k}");
    }
    assert_eq!(a.scene_metrics, b.scene_metrics, "{what}: scene metrics");
    for (k, v) in &a.run_metrics {
        if !timing_key(k) {
            assert_eq!(Some(v), b.run_metrics.get(k), "{what}: metric {k}");
        }
    }
    assert_eq!(a.figures, b.figures, "{what}: figures");
    assert_eq!(a.files, b.files, "{what}: files");
    assert_eq!(a.frames.len(), b.frames.len(), "{what}: frames");
    for (fa, fb) in a.frames.iter().zip(&b.frames) {
        assert_eq!(fa.t.to_bits(), fb.t.to_bits(), "{what}: frame time");
        assert_eq!(fa.pos, fb.pos, "{what}: frame at t = {}", fa.t);
        assert_eq!(fa.pressure, fb.pressure, "{what}: frame at t = {}", fa.t);
    }
}

/// Runs `cfg` through, then again with a checkpoint after a step drawn at
/// random (seeded) from the second half of the run's steps, then from that
/// checkpoint: all three must agree.
fn check_resume(cfg: &RunConfig, seed: u64, what: &str) {
    let whole = run_with(cfg, None, &mut CutAt::never()).unwrap();
    let steps = whole.run_metrics["steps"].as_u64().unwrap() as usize;
    assert!(steps > 10, "{what}: {steps} steps, too short to cut");
    // In the second half, where the tank averages (every scene keeps
    // state from its first sample on).
    let at = steps / 2 + (SplitMix64(seed).next_u64() as usize) % (steps / 2 - 1);
    let mut cut = CutAt::at(at);
    let with_checkpoint = run_with(cfg, None, &mut cut).unwrap();
    assert_same(
        &whole,
        &with_checkpoint,
        &format!("{what}, taking a checkpoint"),
    );
    let state = cut.state.expect("a checkpoint was taken");
    let resumed = run_with(cfg, Some(&state), &mut CutAt::never()).unwrap();
    assert_same(
        &whole,
        &resumed,
        &format!("{what}, resumed after step {at}"),
    );
    let resumed_flag = |o: &RunOutput| o.run_metrics["provenance"]["resumed"].clone();
    assert_eq!(resumed_flag(&whole), Value::Bool(false));
    assert_eq!(resumed_flag(&resumed), Value::Bool(true));
}

#[test]
fn a_resumed_dam_break_ends_as_the_uninterrupted_one() {
    let cfg = config(
        "benchmarks/dam_break.toml",
        None,
        &["a_over_l0=10", "t_end=0.25"],
    );
    check_resume(&cfg, 1, "dam break");
}

#[test]
fn a_resumed_wall_weight_dam_break_ends_as_the_uninterrupted_one() {
    // BC-C on the box: two faces and a corner term in the tank's corners.
    let cfg = config(
        "benchmarks/dam_break.toml",
        None,
        &["a_over_l0=10", "t_end=0.25", "wall=wall_weight"],
    );
    check_resume(&cfg, 3, "wall-weight dam break");
}

#[test]
fn a_resumed_wcmps_tank_ends_as_the_uninterrupted_one() {
    // WC-MPS with density diffusion carries the evolved n from step to step.
    let cfg = config(
        "benchmarks/tank.toml",
        Some("variants/wcmps_delta.toml"),
        &[
            "h_over_l0=12",
            "t_end=0.1",
            "t_ramp=0.03",
            "sample_interval=0.002",
        ],
    );
    check_resume(&cfg, 2, "WC-MPS tank");
}

#[test]
fn a_resumed_ogee_ends_as_the_uninterrupted_one() {
    // Open boundaries, curved walls with their guard, kept suction, and the
    // scene's averages and steady-state detector.
    let cfg = config(
        "benchmarks/ogee_a.toml",
        Some("variants/seed.toml"),
        &[
            "hd_over_l0=5",
            "t_end=0.3",
            "steady_min_time=0.1",
            "steady_window=0.05",
            "average_window=0.1",
            "negative_pressure=\"keep\"",
        ],
    );
    check_resume(&cfg, 3, "ogee");
}

#[test]
fn a_state_of_another_scene_is_refused() {
    let dam = config(
        "benchmarks/dam_break.toml",
        None,
        &["a_over_l0=10", "t_end=0.05"],
    );
    let mut cut = CutAt::at(3);
    run_with(&dam, None, &mut cut).unwrap();
    let state = cut.state.take().unwrap();
    let tank = config(
        "benchmarks/tank.toml",
        None,
        &["h_over_l0=8", "t_end=0.05", "t_ramp=0.02"],
    );
    let err = run_with(&tank, Some(&state), &mut CutAt::never())
        .expect_err("a dam-break state does not resume a tank");
    assert!(matches!(err, RunError::Resume(_)), "{err}");
    let err = run_with(&dam, Some(&state[..state.len() / 2]), &mut cut)
        .expect_err("half a state does not decode");
    assert!(err.to_string().contains("does not decode"), "{err}");
}

#[test]
fn a_checkpoint_file_keeps_its_configuration_and_refuses_damage() {
    let cfg = config("benchmarks/tank.toml", None, &["h_over_l0=8"]);
    let ck = Checkpoint {
        format: mpsbench::checkpoint::FORMAT,
        version: env!("CARGO_PKG_VERSION").into(),
        commit: mpsbench::checkpoint::build_commit(),
        run_id: mpsbench::harness::sweep::run_id(&cfg),
        config_json: serde_json::to_string(&cfg).unwrap(),
        frames: 0,
        reference: None,
        threads: None,
        every_seconds: 1.0,
        t: 0.5,
        step: 7,
        timeseries_bytes: 10,
        frames_written: Vec::new(),
        state: vec![1, 2, 3],
    };
    let path = std::path::Path::new("x/checkpoint.bin");
    let bytes = ck.encode();
    let back = Checkpoint::decode(&bytes, path).unwrap();
    back.check_build(path).unwrap();
    let cfg2 = back.config(path).unwrap();
    assert_eq!(cfg2.scene, cfg.scene);
    assert_eq!(cfg2.variant, cfg.variant);
    // Cut short, not a checkpoint at all, or a configuration that is not
    // the one it was saved with.
    let short = Checkpoint::decode(&bytes[..bytes.len() - 2], path).unwrap_err();
    assert!(short.to_string().contains("damaged"), "{short}");
    let other = Checkpoint::decode(b"{\"a\": 1}", path).unwrap_err();
    assert!(
        other.to_string().contains("not an mpsbench checkpoint"),
        "{other}"
    );
    let mut edited = back.clone();
    edited.config_json = edited.config_json.replace("\"beta\":0.97", "\"beta\":0.9");
    assert_ne!(edited.config_json, back.config_json, "the edit took");
    let e = edited.config(path).unwrap_err();
    assert!(e.to_string().contains("hashes to"), "{e}");
    let mut old = back;
    old.version = "0.0.1".into();
    let e = old.check_build(path).unwrap_err();
    assert!(
        e.to_string()
            .contains("resume with the binary that wrote it"),
        "{e}"
    );
    let v: Value = serde_json::from_str(&old.config_json).unwrap();
    assert!(v.get("scene").is_some());
}

// ---- The command line: a real process killed with SIGKILL ----

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn mpsbench() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mpsbench"))
}

/// The dam break of these tests: about a second of CPU at a/l0 = 20.
const DAM: [&str; 4] = ["--set", "a_over_l0=20", "--threads", "1"];

/// Waits for a file `name` inside a folder of `parent` whose name starts
/// with `prefix`; `None` if `child` ends first.
fn wait_for(
    child: &mut std::process::Child,
    parent: &Path,
    prefix: &str,
    name: &str,
) -> Option<PathBuf> {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(120) {
        if let Ok(entries) = std::fs::read_dir(parent) {
            for e in entries.flatten() {
                let f = e.path().join(name);
                if e.file_name().to_string_lossy().starts_with(prefix) && f.is_file() {
                    return Some(f);
                }
            }
        }
        if child.try_wait().unwrap().is_some() {
            return None;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    None
}

/// Kills `child` (SIGKILL: no destructor, no clean-up) once its first
/// checkpoint exists, after a further pause drawn from `seed`, so that the
/// kill falls at a random step after the checkpoint.
fn kill_after_checkpoint(mut child: std::process::Child, parent: &Path, prefix: &str, seed: u64) {
    let found = wait_for(&mut child, parent, prefix, "checkpoint.bin");
    assert!(found.is_some(), "the run ended before its first checkpoint");
    std::thread::sleep(Duration::from_millis(SplitMix64(seed).next_u64() % 200));
    child.kill().unwrap();
    child.wait().unwrap();
}

fn metrics(dir: &Path) -> serde_json::Map<String, Value> {
    serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap()
}

/// The two result folders hold the same results, the timing keys aside.
fn assert_same_folders(a: &Path, b: &Path) {
    let ts = |d: &Path| std::fs::read_to_string(d.join("timeseries.csv")).unwrap();
    assert_eq!(ts(a), ts(b), "timeseries.csv");
    let (ma, mb) = (metrics(a), metrics(b));
    for (k, v) in &ma {
        if !timing_key(k) && k != "run_id" {
            assert_eq!(Some(v), mb.get(k), "metric {k}");
        }
    }
    for f in ["front.svg", "column.svg"] {
        let read = |d: &Path| std::fs::read_to_string(d.join(f)).unwrap();
        assert_eq!(read(a), read(b), "{f}");
    }
}

#[test]
fn a_killed_run_resumes_to_the_same_results() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, cut) = (dir.path().join("whole"), dir.path().join("cut"));
    let st = mpsbench()
        .args(["run", "benchmarks/dam_break.toml"])
        .args(DAM)
        .arg("--out")
        .arg(&whole)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let child = mpsbench()
        .args(["run", "benchmarks/dam_break.toml"])
        .args(DAM)
        .args(["--checkpoint-every", "0.1", "--out"])
        .arg(&cut)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    kill_after_checkpoint(child, dir.path(), ".cut.running-", 7);
    assert!(!cut.exists(), "a killed run leaves no result folder");
    let st = mpsbench()
        .arg("run")
        .arg("--resume")
        .arg(&cut)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(st.status.success(), "{err}");
    assert!(err.contains("resuming"), "{err}");
    assert_same_folders(&whole, &cut);
    // The folder holds results only; the checkpoint went with the run.
    assert!(!cut.join("checkpoint.bin").exists());
    // Nothing left to resume now.
    let st = mpsbench()
        .arg("run")
        .arg("--resume")
        .arg(&cut)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(2), "{err}");
    assert!(err.contains("no checkpoint to resume from"), "{err}");
}

#[test]
fn resume_takes_no_scene_options() {
    let st = mpsbench()
        .args(["run", "--resume", "x", "--set", "t_end=1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(2), "{err}");
    assert!(err.contains("cannot be used with"), "{err}");
    let st = mpsbench()
        .args([
            "run",
            "benchmarks/tank.toml",
            "--checkpoint-every=-1",
            "--out",
            "x",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(2), "{err}");
    assert!(err.contains("--checkpoint-every -1: allowed"), "{err}");
}

/// Runs the one-run sweep through into `whole`, and into `cut` killed
/// after its first checkpoint; `damage` then spoils that checkpoint or
/// not. Runs `cut` again and returns its stderr, after checking that both
/// folders hold the same results.
fn killed_sweep(seed: u64, damage: bool) -> String {
    let dir = tempfile::tempdir().unwrap();
    let (whole, cut) = (dir.path().join("whole"), dir.path().join("cut"));
    let sweep = |out: &Path, extra: &[&str]| {
        let mut c = mpsbench();
        c.args(["sweep", "tests/fixtures/sweeps/one_dam_break.toml", "--out"])
            .arg(out)
            .args(extra);
        c
    };
    let st = sweep(&whole, &[]).output().unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let mut child = sweep(&cut, &["--checkpoint-every", "0.1"])
        .stderr(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let ck = wait_for(&mut child, &cut.join("runs"), ".", "checkpoint.bin");
    kill_after_checkpoint(child, &cut.join("runs"), ".", seed);
    if damage {
        let ck = ck.expect("a checkpoint");
        let bytes = std::fs::read(&ck).unwrap();
        std::fs::write(&ck, &bytes[..bytes.len() / 2]).unwrap();
    }
    let st = sweep(&cut, &["--checkpoint-every", "0.1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr).into_owned();
    assert!(st.status.success(), "{err}");
    let id = |d: &Path| {
        let runs: Vec<_> = std::fs::read_dir(d.join("runs"))
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(runs.len(), 1, "{runs:?}: the run's folder only");
        runs[0].clone()
    };
    let (a, b) = (id(&whole), id(&cut));
    assert_eq!(a, b);
    assert_same_folders(&whole.join("runs").join(&a), &cut.join("runs").join(&b));
    err
}

#[test]
fn a_killed_sweep_resumes_its_half_done_run() {
    let err = killed_sweep(11, false);
    assert!(err.contains("resumed from its checkpoint"), "{err}");
}

#[test]
fn a_sweep_starts_a_run_again_when_its_checkpoint_is_damaged() {
    let err = killed_sweep(13, true);
    assert!(err.contains("its checkpoint cannot be used"), "{err}");
    assert!(!err.contains("resumed from"), "{err}");
}
