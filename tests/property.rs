//! Property tests (bounded case counts): the configuration reader never
//! panics on arbitrary text, and random valid scenes and variants build and
//! run a few steps without a panic (a divergence is an allowed outcome).

use std::path::Path;

use mpsbench::config::{RunConfig, Variant};
use mpsbench::run::{run, RunOptions};
use mpsbench::scenes::SceneConfig;
use proptest::prelude::*;

fn parse_any(text: &str) {
    let _ = toml::from_str::<Variant>(text).map(|v| v.validate("prop"));
    if let Ok(t) = text.parse::<toml::Table>() {
        let _ = SceneConfig::from_table(t, Path::new("prop.toml")).map(|s| s.validate("prop"));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn parser_never_panics_on_random_text(text in "\\PC{0,200}") {
        parse_any(&text);
    }

    #[test]
    fn parser_never_panics_on_near_toml(
        key in prop::sample::select(vec!["scene", "kernel", "beta", "width", "h_over_l0", "a_over_l0", "collision", "dt", "pressure_probes", "t_end"]),
        value in prop::sample::select(vec!["\"tank\"", "\"dam_break\"", "1e400", "-0.0", "nan", "[1, 2]", "{ x = 1 }", "\"\"", "true", "0", "[[1]]", "inf"]),
        extra in "[a-z_]{0,8} = [0-9.]{0,5}",
    ) {
        parse_any(&format!("{key} = {value}\n{extra}\n"));
        parse_any(&format!("scene = \"tank\"\n{key} = {value}\n"));
        parse_any(&format!("scene = \"dam_break\"\n{key} = {value}\n"));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn random_valid_configs_run_without_panic(
        dam in any::<bool>(),
        kernel in prop::sample::select(vec!["standard", "wendland", "bspline", "poly3"]),
        gradient in prop::sample::select(vec!["min_pressure", "toyoda"]),
        solver in prop::sample::select(vec!["iccg", "jacobi_cg", "direct"]),
        beta in 0.8f64..0.99,
        cfl in 0.05f64..1.0,
        res in 6u32..11,
        perturbation in 0.0f64..0.2,
        seed in 0u64..1000,
    ) {
        let scene = if dam { "benchmarks/dam_break.toml" } else { "benchmarks/tank.toml" };
        let mut sets = vec![
            format!("kernel={kernel}"), format!("gradient={gradient}"), format!("solver={solver}"),
            format!("beta={beta}"), format!("cfl={cfl}"), format!("perturbation={perturbation}"),
            format!("seed={seed}"), "t_end=0.03".to_string(),
        ];
        if dam {
            sets.push(format!("a_over_l0={res}"));
            sets.push("snapshot_times=[0.5]".into());
        } else {
            // Widths must be whole spacings: W = H.
            sets.push(format!("h_over_l0={res}"));
            sets.push("t_ramp=0.01".into());
        }
        let cfg = RunConfig::load(Path::new(scene), None, &sets).expect("valid by construction");
        let out = run(&cfg, RunOptions { threads: Some(1), frames: 1, reference: None, resume: None }, &mut |_| {}).unwrap();
        prop_assert!(out.metrics().contains_key("diverged"));
        prop_assert_eq!(out.frames.len(), 1);
    }
}
