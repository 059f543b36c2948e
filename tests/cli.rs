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
    assert!(sum <= wall * 1.0001 && sum >= 0.8 * wall, "{sum} vs {wall}");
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
            "only the ogee scene",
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
