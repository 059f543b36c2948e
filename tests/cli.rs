//! The `mpsbench` binary as a user runs it.

use std::process::Command;

fn mpsbench() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mpsbench"))
}

#[test]
fn run_writes_all_results() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tank");
    let st = mpsbench()
        .args([
            "run",
            "benchmarks/tank.toml",
            "--variant",
            "variants/default.toml",
        ])
        .args(["--set", "h_over_l0=10", "--set", "t_end=0.3", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let stdout = String::from_utf8_lossy(&st.stdout);
    assert!(stdout.contains("pressure_l2_rel"), "{stdout}");
    for f in [
        "resolved.toml",
        "metrics.json",
        "timeseries.csv",
        "pressure_vs_depth.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    for k in [
        "scene",
        "variant",
        "particles",
        "steps",
        "t_end",
        "wall_seconds",
        "particle_steps_per_second",
        "cpu_seconds",
        "peak_rss_bytes",
        "particle_steps",
        "threads",
        "courant_max",
        "phase_seconds",
        "phase_cpu_seconds",
        "cpu_ms_per_particle_per_unit_time",
        "ppe_iterations_mean",
        "diverged",
        "diverged_reason",
        "pressure_l2_rel",
        "pressure_linf_rel",
        "pressure_noise_rel",
        "max_speed",
        "surface_drift_rel",
    ] {
        assert!(m.get(k).is_some(), "metrics.json lacks {k}");
    }
    // One entry per phase, and the phases account for the run's wall time.
    let phases = m["phase_seconds"].as_object().unwrap();
    for ph in mpsbench::timing::Phase::ALL {
        assert!(
            phases.contains_key(ph.name()),
            "phase {} missing",
            ph.name()
        );
    }
    let sum: f64 = phases.values().map(|v| v.as_f64().unwrap()).sum();
    let wall = m["wall_seconds"].as_f64().unwrap();
    assert!(sum <= wall * 1.0001, "{sum} vs {wall}");
    // And of its CPU time: the run's own threads' clocks do not run while
    // the machine is busy with something else, so unlike the wall time
    // (a CI run beside other tests once had 80 % of it in the phases) this
    // share does not depend on the load. The 20 % is the loop's own work
    // between the phases and the clock reads.
    let phases_cpu = m["phase_cpu_seconds"].as_object().unwrap();
    let sum_cpu: f64 = phases_cpu.values().map(|v| v.as_f64().unwrap()).sum();
    let cpu = m["cpu_seconds"].as_f64().unwrap();
    assert!(
        sum_cpu <= cpu * 1.0001 && sum_cpu >= 0.8 * cpu,
        "{sum_cpu} vs {cpu}"
    );
    let resolved = std::fs::read_to_string(out.join("resolved.toml")).unwrap();
    assert!(resolved.contains("h_over_l0 = 10"), "{resolved}");
    let svg = std::fs::read_to_string(out.join("pressure_vs_depth.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("circle"));
    // No temporary folder is left beside the result.
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 1, "{left:?}");
}

/// Every bad scene and variant fixture through the binary: one `error:`
/// line naming the file, exit code 2, no panic, nothing written.
#[test]
fn bad_input_fails_cleanly_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let mut cases: Vec<Vec<String>> = vec![
        vec![
            "run".into(),
            "benchmarks/tank.toml".into(),
            "--set".into(),
            "beta=1.5".into(),
        ],
        vec!["run".into(), "no_such_file.toml".into()],
    ];
    let mut files: Vec<_> = std::fs::read_dir("tests/fixtures/bad")
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    for f in files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "toml"))
    {
        let text = std::fs::read_to_string(f).unwrap();
        let f = f.display().to_string();
        if text.contains("# as: scene") {
            cases.push(vec!["run".into(), f]);
        } else {
            cases.push(vec![
                "run".into(),
                "benchmarks/tank.toml".into(),
                "--variant".into(),
                f,
            ]);
        }
    }
    assert!(cases.len() >= 30);
    for args in cases {
        let st = mpsbench()
            .args(&args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(
            st.status.code(),
            Some(2),
            "{args:?} must fail with exit code 2"
        );
        let err = String::from_utf8_lossy(&st.stderr);
        assert!(
            err.starts_with("error: ") && err.trim_end().lines().count() <= 12,
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {out:?}");
    }
}

#[test]
fn refuses_to_replace_a_folder_that_is_not_a_result() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("precious.txt"), "data").unwrap();
    let st = mpsbench()
        .args([
            "run",
            "benchmarks/tank.toml",
            "--set",
            "h_over_l0=10",
            "--set",
            "t_end=0.2",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!st.status.success());
    assert!(dir.path().join("precious.txt").exists());
}

#[test]
fn help_explains_every_option() {
    let st = mpsbench().args(["run", "--help"]).output().unwrap();
    let h = String::from_utf8_lossy(&st.stdout);
    for opt in ["--variant", "--set", "--out", "--threads"] {
        assert!(h.contains(opt), "run --help lacks {opt}");
    }
}

/// `--reference`: a malformed profile or a scene without a profile is an
/// error naming the file, with nothing written.
#[test]
fn bad_reference_profiles_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    for (scene, csv, expect) in [
        (
            "benchmarks/ogee_b.toml",
            "tests/fixtures/bad/profile_one_column.csv",
            "line 3: `0.5`: expected two numbers",
        ),
        (
            "benchmarks/tank.toml",
            "tests/fixtures/bad/profile_one_column.csv",
            "the tank scene has no free-surface profile to compare (only ogee)",
        ),
        (
            "benchmarks/ogee_b.toml",
            "no_such_profile.csv",
            "cannot read",
        ),
    ] {
        let st = mpsbench()
            .args(["run", scene, "--reference", csv, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        assert_eq!(st.status.code(), Some(2), "{scene} {csv}: {err}");
        assert!(err.contains(expect) && err.contains(csv), "{err}");
        assert!(!out.exists());
    }
}

fn tank_quick(out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    mpsbench()
        .args(["run", "benchmarks/tank.toml", "--set", "h_over_l0=10"])
        .args(["--set", "t_end=0.2"])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// `--out` replaces only a folder mpsbench wrote, whose marker lists every
/// file in it; anything else is refused (exit 2) and left as it was,
/// unless `--force`.
#[test]
fn out_replaces_only_what_mpsbench_wrote() {
    let dir = tempfile::tempdir().unwrap();
    // A folder that merely has a metrics.json is not ours.
    let other = dir.path().join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("metrics.json"), "{\"a\":1}").unwrap();
    std::fs::write(other.join("notes.csv"), "data").unwrap();
    let st = tank_quick(&other, &[]);
    let err = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(2), "{err}");
    assert!(err.contains(".mpsbench-run.json"), "{err}");
    assert_eq!(
        std::fs::read_to_string(other.join("notes.csv")).unwrap(),
        "data"
    );
    assert_eq!(
        std::fs::read_to_string(other.join("metrics.json")).unwrap(),
        "{\"a\":1}"
    );
    // Our own folder is replaced, twice over.
    let ours = dir.path().join("ours");
    for _ in 0..2 {
        let st = tank_quick(&ours, &[]);
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
    }
    let marker = std::fs::read_to_string(ours.join(".mpsbench-run.json")).unwrap();
    assert!(marker.contains("\"metrics.json\"") && marker.contains("\"program\": \"mpsbench\""));
    // A file of the user's in it makes it not ours any more.
    std::fs::write(ours.join("mine.txt"), "keep").unwrap();
    let st = tank_quick(&ours, &[]);
    let err = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(2), "{err}");
    assert!(err.contains("mine.txt"), "{err}");
    assert!(ours.join("mine.txt").is_file() && ours.join("metrics.json").is_file());
    // --force replaces it, everything in it.
    let st = tank_quick(&other, &["--force"]);
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    assert!(!other.join("notes.csv").exists() && other.join(".mpsbench-run.json").is_file());
    // A target without a folder name of its own is refused before running.
    let st = mpsbench()
        .current_dir(dir.path())
        .arg("run")
        .arg(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benchmarks/tank.toml"))
        .args(["--out", "."])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(2), "{err}");
    assert!(err.contains("does not end in a folder name"), "{err}");
    // Nothing is left beside the results.
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// Bad command-line input the fixtures of tests/config.rs cannot reach:
/// each exits 2 with one `error:` naming what is wrong, and writes nothing.
#[test]
fn bad_command_lines_are_refused_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let cases: &[(&[&str], &str)] = &[
        (&["run", "tests/fixtures"], "Is a directory"),
        (
            &["run", "benchmarks/tank.toml", "--threads", "999"],
            "--threads 999: allowed 1..=",
        ),
        (
            &["run", "benchmarks/tank.toml", "--threads", "0"],
            "--threads 0: allowed 1..=",
        ),
        // 2e3 x 4e5 particles: terabytes, refused before any allocation.
        (
            &[
                "run",
                "benchmarks/tank.toml",
                "--set",
                "width=400",
                "--set",
                "h_over_l0=2000",
            ],
            "does not fit this machine",
        ),
        (
            &[
                "run",
                "benchmarks/ogee_b.toml",
                "--reference",
                "tests/fixtures/bad/profile_outside.csv",
            ],
            "0 of its 3 points lie in the profile's range",
        ),
        (
            &["run", "benchmarks/tank.toml", "--progress-every=-1"],
            "--progress-every -1",
        ),
    ];
    for (args, expect) in cases {
        let st = mpsbench()
            .args(*args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        assert_eq!(st.status.code(), Some(2), "{args:?}: {err}");
        let last = err.lines().last().unwrap_or("");
        assert!(
            last.starts_with("error: ") && last.contains(expect),
            "{args:?}: {err}"
        );
        assert!(!out.exists(), "{args:?} wrote {out:?}");
        // An OS error is said once, not once per level of the error chain.
        assert!(err.matches("os error").count() <= 1, "{err}");
    }
}

/// `table --keys` with a key no folder has is a typo: exit 2 and a
/// suggestion, not a column of "-".
#[test]
fn table_refuses_an_unknown_key() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    assert!(tank_quick(&out, &[]).status.success());
    let st = mpsbench()
        .arg("table")
        .arg(&out)
        .args(["--keys", "pressure_l2_rel,presure_l2_rel"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(2), "{err}");
    assert!(
        err.contains("`presure_l2_rel`") && err.contains("did you mean `pressure_l2_rel`"),
        "{err}"
    );
}

/// `table --keys` reads one probe of a per-probe metric as `FAMILY.NAME`
/// and a sweep point's axis values from `point.json`.
#[test]
fn table_reads_probe_entries_and_point_axes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(
        out.join("metrics.json"),
        r#"{"probe_peak_star": {"P1": 1.25, "S1": 0.5}, "steps": 7}"#,
    )
    .unwrap();
    std::fs::write(
        out.join("point.json"),
        r#"{"id": "x", "point": {"a_over_l0": 50, "steps": 99}}"#,
    )
    .unwrap();
    let st = mpsbench()
        .arg("table")
        .arg(&out)
        .args(["--keys", "probe_peak_star.S1,a_over_l0,steps"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&st.stdout);
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    // The metric wins over a point value of the same name.
    assert!(text.contains("| t | 0.5000 | 50 | 7 |"), "{text}");
}

/// More frames than steps: one per step, and a warning; progress lines go
/// to a stderr that is not a terminal; a run with warnings does not say a
/// bare "ok".
#[test]
fn frames_are_capped_at_the_steps_and_progress_is_logged() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f");
    let st = tank_quick(
        &out,
        &["--frames", "100000", "--progress-every", "0.000001"],
    );
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(st.status.success(), "{err}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let (steps, written) = (
        m["steps"].as_u64().unwrap(),
        m["frames_written"].as_u64().unwrap(),
    );
    assert_eq!(written, steps, "one frame per step");
    assert_eq!(
        std::fs::read_dir(out.join("frames")).unwrap().count() as u64,
        steps
    );
    assert!(
        err.contains(&format!("wrote {steps} frames, at most one per step")),
        "{err}"
    );
    assert!(
        err.contains("progress: t = ") && err.contains("particle-steps/s"),
        "{err}"
    );
    assert!(err.contains("estimate: "), "{err}");
    let stdout = String::from_utf8_lossy(&st.stdout);
    let warned = m["warnings"]
        .as_object()
        .unwrap()
        .values()
        .any(|v| v.as_u64() > Some(0));
    assert_eq!(stdout.contains("ok with warnings"), warned, "{stdout}");
    // Provenance in every run, not only in sweeps.
    let p = &m["provenance"];
    for k in [
        "git_commit",
        "git_dirty",
        "cpu_model",
        "cores",
        "threads",
        "config_hash",
    ] {
        assert!(p.get(k).is_some(), "provenance lacks {k}: {p}");
    }
}
