//! The sweep harness: expansion (zip, exclude), stable run ids, shards,
//! bad sweep files, and kill-then-resume ending with the same results as an
//! uninterrupted sweep.

use std::collections::HashSet;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use mpsbench::harness::report::is_timing_column;
use mpsbench::harness::sweep::{shard, Plan, SweepFile};

fn plan(path: &str) -> Plan {
    SweepFile::read(Path::new(path))
        .unwrap()
        .expand(Path::new(path))
        .unwrap()
}

#[test]
fn expansion_applies_zip_and_exclude() {
    let p = plan("tests/fixtures/sweeps/small.toml");
    assert_eq!(p.runs.len(), 6);
    for r in &p.runs {
        let get = |k: &str| {
            r.point
                .iter()
                .find(|(pk, _)| pk == k)
                .map(|(_, v)| v.to_string())
                .unwrap()
        };
        assert!(
            !(get("kernel") == "\"standard\"" && get("beta") == "0.9"),
            "excluded run present"
        );
        // The zip keys move together.
        assert_eq!(get("re_n"), get("re_grad"));
        assert_eq!(r.config.variant.re_n, r.config.variant.re_grad);
    }
    let ids: HashSet<&String> = p.runs.iter().map(|r| &r.id).collect();
    assert_eq!(ids.len(), 6, "ids are distinct");
}

/// An axis of variant files: each run loads its file, and its point names
/// the file's stem under `variant`.
#[test]
fn a_variants_axis_loads_each_file() {
    use mpsbench::config::SourceKind;
    let p = plan("tests/fixtures/sweeps/variant_files.toml");
    assert_eq!(p.runs.len(), 4);
    assert_eq!(p.axes[0], "variant");
    for r in &p.runs {
        let name = r.point[0].1.as_str().unwrap();
        let expect = if name == "hs" {
            SourceKind::HigherOrder
        } else {
            SourceKind::Density
        };
        assert_eq!(r.config.variant.name, name);
        assert_eq!(r.config.variant.source, expect, "{name}");
    }
}

/// A scene's own zip group varies its keys together for that scene only.
#[test]
fn a_scene_zip_applies_to_its_scene_only() {
    use mpsbench::config::PressureKind;
    let p = plan("tests/fixtures/sweeps/scene_zip.toml");
    let scene =
        |r: &&mpsbench::harness::sweep::PlannedRun| r.scene_file.to_string_lossy().into_owned();
    let tank: Vec<_> = p
        .runs
        .iter()
        .filter(|r| scene(r).contains("tank"))
        .collect();
    let dam: Vec<_> = p
        .runs
        .iter()
        .filter(|r| scene(r).contains("dam_break"))
        .collect();
    assert_eq!((tank.len(), dam.len()), (2, 1));
    let models: Vec<_> = tank
        .iter()
        .map(|r| {
            let v = &r.config.variant;
            (v.pressure, v.density_diffusion, v.beta)
        })
        .collect();
    assert_eq!(
        models,
        [
            (PressureKind::Implicit, 0.0, 0.97),
            (PressureKind::WeaklyCompressible, 0.1, 0.6)
        ]
    );
    assert!(dam[0].point.is_empty());
}

#[test]
fn run_ids_do_not_depend_on_key_order() {
    let a: HashSet<String> = plan("tests/fixtures/sweeps/small.toml")
        .runs
        .into_iter()
        .map(|r| r.id)
        .collect();
    let b: HashSet<String> = plan("tests/fixtures/sweeps/small_reordered.toml")
        .runs
        .into_iter()
        .map(|r| r.id)
        .collect();
    assert_eq!(a, b);
}

#[test]
fn shards_partition_the_plan() {
    let p = plan("tests/fixtures/sweeps/small.toml");
    for n in 1..=7 {
        let mut seen = Vec::new();
        for k in 1..=n {
            seen.extend(shard(&p.runs, k, n).into_iter().map(|r| r.id.clone()));
        }
        seen.sort();
        let mut all: Vec<String> = p.runs.iter().map(|r| r.id.clone()).collect();
        all.sort();
        assert_eq!(seen, all, "n = {n}: each run exactly once");
    }
}

#[test]
fn bad_sweep_files_name_the_key() {
    let mut files: Vec<_> = std::fs::read_dir("tests/fixtures/sweeps/bad")
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 6);
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let expect = text
            .lines()
            .find_map(|l| l.strip_prefix("# expect: "))
            .unwrap()
            .trim()
            .to_string();
        let err = SweepFile::read(&f)
            .and_then(|s| s.expand(&f))
            .expect_err("must be refused")
            .to_string();
        assert!(
            err.contains(&expect),
            "{}: {err}\nlacks: {expect}",
            f.display()
        );
        assert!(
            err.contains(&f.display().to_string()),
            "{}: error does not name the file",
            f.display()
        );
    }
}

fn mpsbench() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mpsbench"))
}

/// results.csv without the columns that legitimately change between runs.
fn stable_results(dir: &Path) -> Vec<Vec<String>> {
    let st = mpsbench().arg("report").arg(dir).output().unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let mut rd = csv::Reader::from_path(dir.join("results.csv")).unwrap();
    let header: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !is_timing_column(&header[i]))
        .collect();
    let mut rows = vec![keep.iter().map(|&i| header[i].clone()).collect::<Vec<_>>()];
    for r in rd.records() {
        let r = r.unwrap();
        rows.push(keep.iter().map(|&i| r[i].to_string()).collect());
    }
    rows
}

#[test]
fn a_killed_sweep_resumes_to_the_same_results() {
    let tmp = tempfile::tempdir().unwrap();
    let (killed, whole) = (tmp.path().join("killed"), tmp.path().join("whole"));
    let sweep = "tests/fixtures/sweeps/small.toml";
    let mut child = mpsbench()
        .args(["sweep", sweep, "--jobs", "1", "--out"])
        .arg(&killed)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill it as soon as the first run is complete (or give up after 60 s).
    let start = Instant::now();
    let complete = |d: &Path| {
        std::fs::read_dir(d.join("runs"))
            .map(|it| {
                // A temporary folder (".<id>.tmp-<pid>") holds a metrics.json
                // before it is renamed into place: it does not count.
                it.filter_map(|e| e.ok())
                    .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
                    .filter(|e| e.path().join("metrics.json").is_file())
                    .count()
            })
            .unwrap_or(0)
    };
    while complete(&killed) == 0 && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = complete(&killed);
    assert!(
        (1..6).contains(&done),
        "the kill must land mid-sweep ({done} of 6 complete)"
    );
    // No half-valid result: every folder under runs/ is complete.
    for e in std::fs::read_dir(killed.join("runs")).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            name.starts_with('.') || p.join("metrics.json").is_file(),
            "half-written run folder {name}"
        );
    }
    let resumed = mpsbench()
        .args(["sweep", sweep, "--jobs", "1", "--out"])
        .arg(&killed)
        .output()
        .unwrap();
    assert!(resumed.status.success());
    // The killed run's working folder (.ID.running-PID) is cleared away.
    let hidden: Vec<String> = std::fs::read_dir(killed.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "{hidden:?}");
    let msg = String::from_utf8_lossy(&resumed.stdout);
    assert!(
        msg.contains(&format!("{} runs done", 6 - done))
            && msg.contains(&format!("{done} already complete")),
        "{msg}"
    );
    let st = mpsbench()
        .args(["sweep", sweep, "--jobs", "2", "--out"])
        .arg(&whole)
        .output()
        .unwrap();
    assert!(st.status.success());
    assert_eq!(stable_results(&killed), stable_results(&whole));
    let report = std::fs::read_to_string(whole.join("report.md")).unwrap();
    assert!(report.contains("Pareto front") && report.contains("tank_pareto.svg"));
    assert!(whole.join("tank_pareto.svg").is_file());
}

#[test]
fn slurm_writes_a_job_array_script() {
    let tmp = tempfile::tempdir().unwrap();
    let st = mpsbench()
        .args([
            "slurm",
            "tests/fixtures/sweeps/small.toml",
            "--shards",
            "3",
            "--out",
        ])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert!(st.status.success());
    let script = std::fs::read_to_string(tmp.path().join("sweep.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=1-3"));
    assert!(script.contains("--shard ${SLURM_ARRAY_TASK_ID}/3"));
    assert!(String::from_utf8_lossy(&st.stdout).contains("sbatch"));
}

#[test]
fn a_scaling_point_keeps_its_fastest_repeat() {
    use mpsbench::config::RunConfig;
    use mpsbench::harness::scaling;
    let cfg = RunConfig::load(Path::new("benchmarks/tank.toml"), None, &[]).unwrap();
    let cfg = scaling::at_resolution(&cfg, 12.0);
    let p = scaling::measure_best(&cfg, 1, 3, 3, 0);
    // The same deterministic work three times: the same steps and
    // iterations whichever repeat is kept, and the kept one is the fastest.
    let one = scaling::measure(&cfg, 1, 3, 0);
    assert_eq!(p.steps, 3);
    assert_eq!(
        (p.particles, p.ppe_iterations_mean),
        (one.particles, one.ppe_iterations_mean)
    );
    assert_eq!(p.cpu_seconds_repeats.len(), 3);
    let fastest = p
        .cpu_seconds_repeats
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    assert_eq!(p.cpu_seconds, fastest);
    assert!(p.cpu_seconds > 0.0);
}

/// A one-thread run's `cpu_seconds` counts its own threads only. A
/// bystander thread in the same process (as the other run of
/// `sweep --jobs 2` is) spins for the whole run; the run's one thread can
/// accrue at most its wall time of CPU, so `cpu_seconds <= wall_seconds`
/// is a hard bound, not a timing: with the process clock the run recorded
/// the bystander's CPU too, up to twice its wall time on two cores. The
/// slack (2 % + 5 ms) covers the pool's start and the clocks' read-out.
#[test]
fn cpu_seconds_of_a_run_exclude_the_run_beside_it() {
    use mpsbench::config::RunConfig;
    use mpsbench::run::{run, RunOptions};
    use std::sync::atomic::{AtomicBool, Ordering};
    let cfg = RunConfig::load(
        Path::new("benchmarks/tank.toml"),
        None,
        &["h_over_l0=16".into(), "t_end=0.6".into()],
    )
    .unwrap();
    let stop = AtomicBool::new(false);
    let m = std::thread::scope(|s| {
        s.spawn(|| {
            while !stop.load(Ordering::Relaxed) {
                std::hint::spin_loop();
            }
        });
        let opts = RunOptions {
            threads: Some(1),
            ..Default::default()
        };
        let m = run(&cfg, opts, &mut |_| {}).unwrap().metrics();
        stop.store(true, Ordering::Relaxed);
        m
    });
    let cpu = m["cpu_seconds"].as_f64().unwrap();
    let wall = m["wall_seconds"].as_f64().unwrap();
    assert!(cpu > 0.01, "the run is too short to time: {cpu} CPU-s");
    assert!(
        cpu <= 1.02 * wall + 0.005,
        "one thread recorded {cpu} CPU-s in {wall} s of wall time"
    );
}

/// A sweep into a folder that holds a complete run this sweep does not plan
/// (another configuration) is refused, naming it; `--fresh` removes it and
/// runs what is missing; `report` reads only the planned runs.
/// `mpsbench sweep` of the small fixture sweep into `out` with `args`;
/// panics with its stderr unless the exit code is `code`.
fn small_sweep(out: &Path, args: &[&str], code: i32) -> String {
    let st = mpsbench()
        .args(["sweep", "tests/fixtures/sweeps/small.toml", "--jobs", "1"])
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr).into_owned();
    assert_eq!(st.status.code(), Some(code), "{args:?}: {err}");
    err
}

#[test]
fn a_sweep_refuses_runs_of_another_configuration() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("s");
    small_sweep(&out, &["--shard", "1/6"], 0);
    let runs = out.join("runs");
    let first = std::fs::read_dir(&runs)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.join("metrics.json").is_file())
        .unwrap();
    // A run of another configuration: a copy under an id the plan lacks.
    let foreign = runs.join("00000000deadbeef");
    std::fs::create_dir(&foreign).unwrap();
    for e in std::fs::read_dir(&first).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, foreign.join(p.file_name().unwrap())).unwrap();
    }
    let err = small_sweep(&out, &["--shard", "2/6"], 2);
    assert!(
        err.contains("00000000deadbeef") && err.contains("--fresh"),
        "{err}"
    );
    // The report leaves it out, and says so.
    let st = mpsbench().arg("report").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(
        st.status.success() && err.contains("left out: 00000000deadbeef"),
        "{err}"
    );
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        2,
        "header and the one planned run: {csv}"
    );
    small_sweep(&out, &["--shard", "2/6", "--fresh"], 0);
    assert!(!foreign.exists() && first.join("metrics.json").is_file());
}

/// The metric names the report's tables, the one-line summary and the
/// scenes' headlines refer to are strings: a misspelt one would leave a
/// column empty without a word. Every scene, run briefly, writes each name
/// it is referred to by (the value may be null after so short a run). The
/// Buchner dam break is checked for its headline only: the sweep report's
/// dam-break tables are Martin & Moyce's (a Buchner run's errors are maps
/// per probe, which the impact reports tabulate themselves).
#[test]
fn every_metric_the_report_names_is_written_by_its_scene() {
    use mpsbench::config::RunConfig;
    use mpsbench::harness::report::scene_metrics;
    use mpsbench::run::{run, RunOptions};
    let mut covered = std::collections::BTreeSet::new();
    for (file, sets) in [
        ("benchmarks/tank.toml", &["h_over_l0=10", "t_end=0.3"][..]),
        (
            "benchmarks/dam_break.toml",
            &["a_over_l0=10", "t_end=0.08"][..],
        ),
        (
            "benchmarks/dam_break_buchner.toml",
            &["a_over_l0=10", "t_end=0.1"][..],
        ),
        (
            "benchmarks/ogee_b.toml",
            &["hd_over_l0=5", "t_end=0.2", "steady_min_time=0.1"][..],
        ),
        (
            "benchmarks/sloshing.toml",
            &["h_over_l0=10", "t_end=0.3"][..],
        ),
    ] {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let cfg = RunConfig::load(Path::new(file), None, &sets).unwrap();
        let opts = RunOptions {
            threads: Some(1),
            ..RunOptions::default()
        };
        let m = run(&cfg, opts, &mut |_| {}).unwrap().metrics();
        covered.insert(cfg.scene.name());
        let (head, table) = scene_metrics(cfg.scene.name());
        let convergence = cfg.scene.info().convergence_metrics;
        let report: Vec<&str> = if file.ends_with("buchner.toml") {
            Vec::new()
        } else {
            std::iter::once(head)
                .chain(table.iter().copied())
                .chain(convergence.iter().copied())
                .collect()
        };
        for name in std::iter::once(cfg.scene.headline()).chain(report) {
            assert!(m.contains_key(name), "{file}: no metric `{name}`");
        }
    }
    let registered: std::collections::BTreeSet<&str> =
        mpsbench::scenes::SCENES.iter().map(|s| s.name).collect();
    assert_eq!(covered, registered, "every registered scene is checked");
}
