//! Configuration: defaults, `--set` overrides, and the bad-input fixtures of
//! `tests/fixtures/bad/`, each with the error text it must produce
//! (`# expect:` line) when read as a scene or a variant (`# as:` line).

use std::path::{Path, PathBuf};

use mpsbench::config::{ConfigError, RunConfig, Variant};
use mpsbench::scenes::SceneConfig;

const TANK: &str = "benchmarks/tank.toml";

fn directive(text: &str, key: &str) -> String {
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("# {key}: ")))
        .unwrap_or_else(|| panic!("fixture lacks `# {key}:`"))
        .trim()
        .to_string()
}

#[test]
fn every_bad_fixture_gives_its_error() {
    let dir = Path::new("tests/fixtures/bad");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "fixtures missing");
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let expect = directive(&text, "expect");
        let err = match directive(&text, "as").as_str() {
            "scene" => RunConfig::load(&f, None, &[]),
            _ => RunConfig::load(Path::new(TANK), Some(&f), &[]),
        }
        .expect_err(&format!("{} must be refused", f.display()))
        .to_string();
        assert!(
            err.contains(&expect),
            "{}: error\n  {err}\nlacks\n  {expect}",
            f.display()
        );
        assert!(
            err.contains(&f.display().to_string()),
            "{}: error does not name the file: {err}",
            f.display()
        );
    }
}

#[test]
fn missing_file_is_named() {
    let err = RunConfig::load(Path::new("no/such/scene.toml"), None, &[]).unwrap_err();
    assert!(matches!(err, ConfigError::Read { .. }));
    assert!(err.to_string().contains("no/such/scene.toml"));
}

#[test]
fn shipped_default_variant_equals_builtin_defaults() {
    let cfg = RunConfig::load(
        Path::new(TANK),
        Some(Path::new("variants/default.toml")),
        &[],
    )
    .unwrap();
    assert_eq!(cfg.variant, Variant::default());
}

/// Every shipped variant file but `default.toml` (the full, commented list)
/// holds only what it changes from the defaults, so a reader sees what the
/// variant is; a key restated at its default value fails, unless a shipped
/// scene's `[variant]` table sets that key otherwise: then the file pins
/// it against the scene (WC-MPS keeps rule F1 and the clamp on the ogee).
#[test]
fn variant_files_hold_only_what_they_change() {
    let defaults = toml::Table::try_from(Variant::default()).unwrap();
    let mut pinned = std::collections::HashSet::new();
    for b in std::fs::read_dir("benchmarks").unwrap() {
        let p = b.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let t: toml::Table = toml::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            if let Some(toml::Value::Table(v)) = t.get("variant") {
                pinned.extend(v.keys().cloned());
            }
        }
    }
    let same = |a: &toml::Value, b: &toml::Value| match (a, b) {
        (toml::Value::Integer(x), toml::Value::Float(y))
        | (toml::Value::Float(y), toml::Value::Integer(x)) => *x as f64 == *y,
        _ => a == b,
    };
    for v in std::fs::read_dir("variants").unwrap() {
        let p = v.unwrap().path();
        if p.extension().is_none_or(|e| e != "toml") || p.ends_with("default.toml") {
            continue;
        }
        let t: toml::Table = toml::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        for (k, val) in &t {
            if k == "name" || pinned.contains(k) {
                continue;
            }
            let d = &defaults[k];
            if let (toml::Value::Table(sub), toml::Value::Table(dsub)) = (val, d) {
                for (kk, vv) in sub {
                    assert!(
                        !same(vv, &dsub[kk]),
                        "{}: {k}.{kk} = {vv} is the default",
                        p.display()
                    );
                }
            } else {
                assert!(!same(val, d), "{}: {k} = {val} is the default", p.display());
            }
        }
    }
}

#[test]
fn shipped_variants_and_scene_parse() {
    for v in std::fs::read_dir("variants").unwrap() {
        let p = v.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            RunConfig::load(Path::new(TANK), Some(&p), &[]).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}

#[test]
fn set_overrides_scene_and_variant_keys() {
    let sets: Vec<String> = [
        "t_end=1.0",
        "kernel=wendland",
        "h_over_l0=20",
        "collision.enabled=false",
        "dt=0.0005",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let cfg = RunConfig::load(Path::new(TANK), None, &sets).unwrap();
    let SceneConfig::Tank(t) = &cfg.scene else {
        panic!("tank.toml is a tank scene")
    };
    assert_eq!(t.t_end, 1.0);
    assert_eq!(t.h_over_l0, 20.0);
    assert_eq!(mpsbench::config::enum_name(&cfg.variant.kernel), "wendland");
    assert!(!cfg.variant.collision.enabled);
    assert_eq!(cfg.variant.dt, Some(0.0005));
}

#[test]
fn set_refuses_unknown_keys_and_bad_values() {
    let load = |s: &str| {
        RunConfig::load(Path::new(TANK), None, &[s.to_string()])
            .unwrap_err()
            .to_string()
    };
    let e = load("t_edn=1");
    assert!(
        e.contains("unknown key `t_edn`") && e.contains("t_end"),
        "{e}"
    );
    let e = load("kernel=gauss");
    assert!(
        e.contains("--set kernel=gauss") && e.contains("`wendland`"),
        "{e}"
    );
    let e = load("beta=2");
    assert!(
        e.contains("key `beta` = 2") && e.contains("with --set overrides"),
        "{e}"
    );
    let e = load("noequals");
    assert!(e.contains("expected key=value"), "{e}");
}

/// A scene's `[variant]` table sets defaults that the variant file and
/// `--set` override, in that order, and `variant_sources` says which layer
/// gave each value (issue 18, item 3).
#[test]
fn scene_variant_defaults_yield_to_the_variant_file_and_to_set() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.toml");
    let tank = std::fs::read_to_string(TANK).unwrap();
    std::fs::write(
        &scene,
        format!("{tank}\n[variant]\ntolerance = 1e-7\nbeta = 0.95\ncfl = 0.15\n"),
    )
    .unwrap();
    let variant = dir.path().join("variant.toml");
    std::fs::write(&variant, "name = \"mine\"\nbeta = 0.9\ncfl = 0.1\n").unwrap();

    // Scene defaults alone.
    let c = RunConfig::load(&scene, None, &[]).unwrap();
    assert_eq!(c.variant.tolerance, 1e-7);
    assert_eq!(c.variant.beta, 0.95);
    assert_eq!(c.variant_sources["beta"], "scene");
    assert_eq!(c.variant_sources["kernel"], "default");

    // scene < variant file < --set.
    let c = RunConfig::load(&scene, Some(&variant), &["cfl=0.05".into()]).unwrap();
    assert_eq!(c.variant.tolerance, 1e-7, "scene default kept");
    assert_eq!(c.variant.beta, 0.9, "variant file over scene");
    assert_eq!(c.variant.cfl, 0.05, "--set over both");
    assert_eq!(c.variant.name, "mine");
    let src = &c.variant_sources;
    assert_eq!(
        (
            src["tolerance"].as_str(),
            src["beta"].as_str(),
            src["cfl"].as_str()
        ),
        ("scene", "variant", "set")
    );

    // A bad key in the scene's [variant] names the scene file and the table.
    std::fs::write(&scene, format!("{tank}\n[variant]\nbetta = 0.9\n")).unwrap();
    let err = RunConfig::load(&scene, None, &[]).unwrap_err().to_string();
    assert!(
        err.contains("scene.toml") && err.contains("[variant]") && err.contains("betta"),
        "{err}"
    );
}

/// The ogee scene files carry what the ogee needs, so a run without
/// `--variant` uses curve-conforming walls and the tight PPE tolerance.
#[test]
fn ogee_scenes_default_to_curved_walls_and_a_tight_tolerance() {
    for f in ["benchmarks/ogee_a.toml", "benchmarks/ogee_b.toml"] {
        let c = RunConfig::load(Path::new(f), None, &[]).unwrap();
        assert_eq!(c.variant.wall, mpsbench::config::WallKind::Curved, "{f}");
        assert!(c.variant.tolerance <= 1e-8, "{f}");
        assert_eq!(c.variant_sources["wall"], "scene", "{f}");
    }
}
