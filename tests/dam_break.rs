//! Dam break: the front filter, the nondimensionalisation against the
//! reference files' conventions, the error metric, a short whole run and the
//! VTU frames; probes, sensors and gauges; tanks off the lattice; the
//! Buchner (2002) scene against its record.

use std::path::Path;

use mpsbench::config::RunConfig;
use mpsbench::neighbors::{CellList, NeighborList};
use mpsbench::particles::Kind;
use mpsbench::reference::{self, MM52_COLUMN, MM52_COLUMN_TABLE6, MM52_FRONT, MM52_FRONT_TABLE2};
use mpsbench::run::{run, RunOptions};
use mpsbench::scenes::dam_break::{interpolate, main_cluster, series_error, DamBreakConfig};
use mpsbench::scenes::Scene;
use mpsbench::vtu;

#[test]
fn front_filter_ignores_an_isolated_particle_far_ahead() {
    let l0 = 0.01;
    let mut pos: Vec<[f64; 2]> = (0..10)
        .flat_map(|i| (0..5).map(move |j| [i as f64 * l0, j as f64 * l0]))
        .collect();
    pos.push([0.5, 0.0]); // a stray particle 40 l0 ahead of the front
    let kind = vec![Kind::Fluid; pos.len()];
    let mut cells = CellList::default();
    cells.build(&pos, 2.0 * l0);
    let mut nbr = NeighborList::default();
    nbr.build(&cells, &pos, 2.0 * l0, |_| true);
    let cluster = main_cluster(&pos, &kind, &nbr, 1.5 * l0);
    assert!(
        !cluster[pos.len() - 1],
        "the stray particle is not in the main cluster"
    );
    assert_eq!(cluster.iter().filter(|c| **c).count(), 50);
    let xf = pos
        .iter()
        .zip(&cluster)
        .filter(|(_, c)| **c)
        .map(|(p, _)| p[0])
        .fold(0.0, f64::max);
    assert!((xf - 9.0 * l0).abs() < 1e-12);
}

#[test]
fn nondimensionalisation_matches_the_reference_files() {
    // Files: T = n t sqrt(g/a) (= t sqrt(2g/a) for n^2 = 2), tau = t sqrt(g/a).
    let c = DamBreakConfig::default();
    assert!((c.n2() - 2.0).abs() < 1e-12);
    let (g, a, t): (f64, f64, f64) = (9.81, 0.05715, 0.1);
    assert!((c.big_t(t) - t * (2.0 * g / a).sqrt()).abs() < 1e-12);
    assert!((c.tau(t) - t * (g / a).sqrt()).abs() < 1e-12);
    // a = 2.25 in of the Table 2 series.
    assert!((c.column_width - 2.25 * 0.0254).abs() < 1e-12);
    let front = reference::series(MM52_FRONT, MM52_FRONT_TABLE2, "T", "Z").unwrap();
    assert_eq!(front.len(), 15);
    assert_eq!(front[0], (0.41, 1.11));
    let col = reference::series(MM52_COLUMN, MM52_COLUMN_TABLE6, "tau", "H").unwrap();
    assert_eq!(col[0], (0.56, 0.94));
    assert!(front.windows(2).all(|w| w[0].0 < w[1].0) && col.windows(2).all(|w| w[0].0 < w[1].0));
}

#[test]
fn the_error_metric_finds_a_known_shift() {
    // A simulated front that is the reference moved 0.2 earlier in T.
    let reference = vec![(1.0, 1.5), (2.0, 2.0), (3.0, 3.0)];
    let sim: Vec<(f64, f64)> = (0..400)
        .map(|k| k as f64 * 0.01)
        .map(|t| (t, interp_ref(&reference, t + 0.2)))
        .collect();
    let e = series_error(&sim, &reference, |_, _| true);
    assert!(e.rmse.unwrap() > 0.05);
    assert!(e.rmse_shifted.unwrap() < 1e-9, "{e:?}");
    assert!((e.shift.unwrap() + 0.2).abs() < 1e-9);
    assert_eq!(e.points_used, vec![1.0, 2.0, 3.0]);
}

fn interp_ref(r: &[(f64, f64)], t: f64) -> f64 {
    interpolate(r, t.clamp(r[0].0, r[r.len() - 1].0)).unwrap()
}

#[test]
fn short_dam_break_runs_and_writes_frames() {
    let sets: Vec<String> = ["a_over_l0=10", "t_end=0.08", "snapshot_times=[1.0]"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let cfg = RunConfig::load(Path::new("benchmarks/dam_break.toml"), None, &sets).unwrap();
    let out = run(
        &cfg,
        RunOptions {
            threads: Some(2),
            frames: 3,
            reference: None,
            resume: None,
        },
        &mut |_| {},
    )
    .unwrap();
    assert!(out.divergence.is_none(), "{:?}", out.divergence);
    let m = out.metrics();
    // By T = 1.5 (t = 0.08 s) the front has moved but not reached the wall.
    let z = out.timeseries.rows.last().unwrap()[5];
    assert!(z > 1.1 && z < 3.0, "front Z = {z}");
    assert!(m["front_rmse_z"].as_f64().is_some());
    assert!(m["probe_peaks"]["P1"].as_f64().is_some());
    assert!(out.figures.iter().any(|f| f.0 == "snapshot_T1.svg"));
    assert_eq!(out.frames.len(), 3);
    // The last frame round-trips through the VTU writer.
    let f = &out.frames[2];
    let back = vtu::read_vtu(&vtu::vtu(f)).expect("parses");
    assert_eq!(back.points, f.pos.len());
    assert_eq!(back.arrays["position"].len(), 3 * f.pos.len());
    assert_eq!(back.arrays["velocity"].len(), 3 * f.pos.len());
    for name in ["pressure", "number_density", "kind", "surface"] {
        assert_eq!(back.arrays[name].len(), f.pos.len(), "{name}");
    }
    let i = f
        .pressure
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap()
        .0;
    assert!((back.arrays["pressure"][i] - f.pressure[i]).abs() <= 1e-12 * f.pressure[i].abs());
    assert_eq!(back.arrays["position"][3 * i], f.pos[i][0]);
}

#[test]
fn malformed_reference_csvs_are_refused_with_the_column_named() {
    let text = std::fs::read_to_string("tests/fixtures/bad/reference_missing_column.csv").unwrap();
    let e = reference::series(&text, "MM52_x", "T", "Z")
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing column `Z`"), "{e}");
    let text = std::fs::read_to_string("tests/fixtures/bad/reference_text_in_number.csv").unwrap();
    let e = reference::series(&text, "MM52_x", "T", "Z")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("column `T`") && e.contains("`abc` is not a number") && e.contains("line 4"),
        "{e}"
    );
    // The compiled-in KO96 file parses too.
    assert!(
        !reference::series(reference::KO96_FRONT, "KO96_pysph", "T", "Z")
            .unwrap()
            .is_empty()
    );
}

/// The side walls end at the tank's top: a splash beside a wall line but
/// above its top is in the air (phi > 0), the same point below the top is
/// inside the wall, and across the top phi is continuous above the opening
/// and changes sign at a wall's top face. Before this,
/// the walls were infinitely tall in phi and the H/l0 = 100 dam break
/// stopped by the penetration rule when its run-up (about twice the tank
/// height) passed a spacing beside the far wall above its top.
#[test]
fn open_top_walls_end_at_the_tank_height() {
    use mpsbench::boundary::{BoxDomain, Domain};
    let (w, top, l0) = (0.2286, 0.17145, 0.05715 / 50.0);
    let d = BoxDomain {
        width: w,
        top,
        thickness: 4.0 * l0,
    };
    // One spacing beside the far wall line, above and below the top.
    let above = d.phi([w + l0, top + 100.0 * l0]);
    assert!(
        (above - 100.0 * l0).abs() < 1e-12,
        "above the wall top: {above}"
    );
    let below = d.phi([w + l0, top - 10.0 * l0]);
    assert!((below + l0).abs() < 1e-12, "inside the wall: {below}");
    // Above the opening: the distance to the nearer top corner.
    let p = [0.25 * w, top + 3.0 * l0];
    let corner = (p[0] * p[0] + 9.0 * l0 * l0).sqrt();
    assert!((d.phi(p) - corner).abs() < 1e-12);
    // Across y = top: continuous inside, a sign change at a wall's top.
    for x in [0.3 * l0, 0.5 * w, w - 2.0 * l0, w + 0.7 * l0, -1.5 * l0] {
        let (a, b) = (d.phi([x, top - 1e-9]), d.phi([x, top + 1e-9]));
        assert!(
            (a - b).abs() < 1e-8 || (a <= 0.0 && b >= 0.0),
            "x = {x}: {a} vs {b}"
        );
    }
}

/// A particle that flew over a side wall and came down beside the tank is
/// outside the walls (lost), not inside them: below the top and farther
/// than the wall's thickness from the fluid region. Inside the wall band,
/// above the top and in the tank it is not.
#[test]
fn beside_the_tank_is_outside_the_walls() {
    use mpsbench::boundary::{BoxDomain, Domain};
    let (w, top, l0) = (0.2286, 0.17145, 0.05715 / 50.0);
    let d = BoxDomain {
        width: w,
        top,
        thickness: 4.0 * l0,
    };
    for (p, outside) in [
        ([w + 4.5 * l0, 0.5 * top], true),
        ([-30.0 * l0, 0.1 * top], true),
        ([0.5 * w, -5.0 * l0], true),
        ([w + 3.5 * l0, 0.5 * top], false),
        ([-l0, 0.5 * top], false),
        ([w + 30.0 * l0, top + l0], false),
        ([0.5 * w, 0.5 * top], false),
    ] {
        assert_eq!(d.outside_walls(p), outside, "{p:?}, phi {}", d.phi(p));
    }
}

/// A fluid particle that has come down beside the tank (over the far wall,
/// below its top) is lost, not a penetration: a step with one such particle
/// warns of a lost particle and goes on. Before the walls had a thickness
/// it read as 10 l0 inside the wall, and the penetration rule (deeper than
/// l0) stopped the run.
#[test]
fn a_particle_beside_the_tank_is_lost_not_inside_the_wall() {
    use mpsbench::boundary::Domain;
    use mpsbench::kernel::Wendland;
    use mpsbench::operators::MinPressure;
    let c = DamBreakConfig {
        a_over_l0: 10.0,
        ..Default::default()
    };
    let mut s = c.solver::<Wendland, MinPressure>(&mpsbench::config::Variant::default());
    let l0 = s.params.l0;
    let i = (0..s.particles.len())
        .find(|&i| s.particles.kind[i] == Kind::Fluid)
        .unwrap();
    // Beside the far wall's outer face, half-way up, at rest.
    s.particles.pos[i] = [c.tank_length + 10.0 * l0, 0.5 * c.tank_height];
    s.particles.vel[i] = [0.0, 0.0];
    assert!(s.domain.outside_walls(s.particles.pos[i]));
    let stop = s.step();
    assert!(stop.is_none(), "{stop:?}");
    let w = &s.guard.warnings;
    assert_eq!((w.lost, w.penetration), (1, 0), "{w:?}");
}

/// Probes with a diameter, every-step sampling and wave gauges on a short
/// run (a/l0 = 10, t = 0.05 s, T = 1.0):
/// * one time-series row per step;
/// * the gauge inside the column reads the column height at the first step
///   (the lattice top plus l0/2; particles have moved by far less than l0)
///   and, like Martin & Moyce's H(tau), has dropped by t = 0.05 s; the gauge
///   at x = 0.1 m, beyond the front (Z about 1.4, x = 0.08 m), reads 0;
/// * a sensor on the right wall, not yet reached, reads 0 and has no impact
///   time; the left-wall sensor under the column is wet from the first step;
/// * each probe's peak and impulse in metrics.json are the maximum and the
///   trapezoidal integral of its own time-series column.
#[test]
fn sensors_every_step_and_wave_gauges() {
    let out = short_run(&[
        "a_over_l0=10",
        "t_end=0.05",
        "probe_sampling=\"every_step\"",
        "pressure_probes=[{name=\"S\", x=0.0, y=0.011, diameter=0.0114}, \
         {name=\"R\", x=0.2286, y=0.011, diameter=0.0114}]",
        "wave_gauges=[{name=\"G\", x=0.01}, {name=\"F\", x=0.1}]",
    ]);
    let m = out.metrics();
    let ts = &out.timeseries;
    assert_eq!(ts.rows.len() as u64, m["steps"].as_u64().unwrap());
    let col = |name: &str| ts.header.iter().position(|h| h == name).unwrap();
    let (g, f, s, r) = (col("h_G"), col("h_F"), col("p_S"), col("p_R"));
    let (first, last) = (&ts.rows[0], ts.rows.last().unwrap());
    let (h, l0) = (0.1143, 0.05715 / 10.0);
    assert!((first[g] - h).abs() < 0.1 * l0, "{}", first[g]);
    assert!(last[g] < h - l0, "{}", last[g]);
    assert_eq!(last[f], 0.0);
    assert!(ts.rows.iter().all(|row| row[r] == 0.0));
    assert!(m["probe_impact_time"]["R"].is_null());
    assert_eq!(m["probe_impact_time"]["S"].as_f64(), Some(first[0]));
    let peak = ts.rows.iter().map(|row| row[s]).fold(f64::MIN, f64::max);
    assert_eq!(m["probe_peaks"]["S"].as_f64(), Some(peak));
    let impulse: f64 = ts
        .rows
        .windows(2)
        .map(|w| 0.5 * (w[0][s] + w[1][s]) * (w[1][0] - w[0][0]))
        .sum();
    let got = m["probe_impulse"]["S"].as_f64().unwrap();
    assert!((got - impulse).abs() < 1e-9 * impulse, "{got} vs {impulse}");
}

/// A probe with a diameter off every wall face, a doubled probe name and a
/// gauge outside the tank are refused, the key named.
#[test]
fn bad_probes_and_gauges_are_refused() {
    for (set, key) in [
        (
            "pressure_probes=[{name=\"S\", x=0.1, y=0.05, diameter=0.01}]",
            "pressure_probes",
        ),
        (
            "pressure_probes=[{name=\"S\", x=0.0, y=0.01}, {name=\"S\", x=0.0, y=0.02}]",
            "pressure_probes",
        ),
        (
            "pressure_probes=[{name=\"S\", x=0.0, y=0.01, diameter=-1.0}]",
            "pressure_probes",
        ),
        ("wave_gauges=[{name=\"G\", x=0.5}]", "wave_gauges"),
        ("probe_sampling=\"sometimes\"", "probe_sampling"),
    ] {
        let e = RunConfig::load(
            Path::new("benchmarks/dam_break.toml"),
            None,
            &[set.to_string()],
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains(key), "{set}: {e}");
    }
}

/// A tank whose length is not a whole number of spacings (docs/method.md
/// §6.2.2): for lengths of 10.0-10.9 l0, the right wall row stands l0/2
/// behind the true face like the left one and the floor; no two wall or
/// dummy particles are closer than the spacing (no overlap at the seam);
/// the floor's top row is the fluid's lattice, without a gap, on to beneath
/// the right wall; every wall row is a
/// Wall and the solid is N_d + 1 layers thick on all three sides. At a
/// whole number of spacings the build is the lattice one, unchanged.
#[test]
fn walls_of_a_tank_off_the_lattice() {
    use mpsbench::boundary::BoxDomain;
    use mpsbench::particles::Particles;
    let (l0, nd) = (0.01, 3usize);
    for tenth in 0..10 {
        let w = (10.0 + 0.1 * tenth as f64) * l0;
        let d = BoxDomain {
            width: w,
            top: 6.0 * l0,
            thickness: (nd + 1) as f64 * l0,
        };
        let mut p = Particles::default();
        d.add_walls(l0, nd, &mut p);
        let n = p.len();
        for i in 0..n {
            for j in 0..i {
                let r = ((p.pos[i][0] - p.pos[j][0]).powi(2) + (p.pos[i][1] - p.pos[j][1]).powi(2))
                    .sqrt();
                assert!(r > 0.999 * l0, "w = {w}: {:?} and {:?}", p.pos[i], p.pos[j]);
            }
        }
        let near = |a: f64, b: f64| (a - b).abs() < 1e-9;
        let at = |k: Kind, f: &dyn Fn([f64; 2]) -> bool| {
            (0..n).filter(|&i| p.kind[i] == k && f(p.pos[i])).count()
        };
        // Wall rows: x = -l0/2 and x = w + l0/2 up to the top, y = -l0/2.
        let right_rows = at(Kind::Wall, &|r| near(r[0], w + 0.5 * l0) && r[1] > 0.0);
        let left_rows = at(Kind::Wall, &|r| near(r[0], -0.5 * l0) && r[1] > 0.0);
        assert_eq!(right_rows, left_rows, "w = {w}");
        assert_eq!(
            right_rows, 6,
            "w = {w}: a wall row at y = (j + 1/2) l0 < top"
        );
        assert!(at(Kind::Wall, &|r| r[0] > 0.0 && r[0] < w + l0 && r[1] > 0.0) == right_rows);
        // The floor's top row, sorted: spaced l0 from the left corner to
        // beneath the right wall's solid.
        let mut floor: Vec<f64> = (0..n)
            .filter(|&i| near(p.pos[i][1], -0.5 * l0))
            .map(|i| p.pos[i][0])
            .collect();
        floor.sort_by(f64::total_cmp);
        assert!(
            floor.windows(2).all(|g| near(g[1] - g[0], l0)),
            "w = {w}: {floor:?}"
        );
        assert!(
            *floor.last().unwrap() > w + (nd as f64 - 0.5) * l0,
            "w = {w}"
        );
        // Solid N_d + 1 layers thick: the deepest layer beside and below.
        assert!(p.pos.iter().any(|r| near(r[0], w + (nd as f64 + 0.5) * l0)));
        assert!(p.pos.iter().any(|r| near(r[1], -(nd as f64 + 0.5) * l0)));
    }
}

/// A dam break in a tank that is not a whole number of spacings long (the
/// proportions of Buchner's, 5.366 H with H = a/2) and a column height
/// that is not one either: accepted, and a short run stays sound (its
/// sensor on the off-lattice right wall reads the dry wall, 0).
#[test]
fn a_dam_break_off_the_lattice_runs() {
    let out = short_run(&[
        "a_over_l0=10",
        "t_end=0.05",
        "tank_length=0.15333",
        "column_height=0.05",
        "snapshot_times=[]",
        "pressure_probes=[{name=\"P1\", x=0.15333, y=0.01, diameter=0.01}]",
    ]);
    let m = out.metrics();
    assert!(m["front_rmse_z"].as_f64().is_some());
    assert_eq!(m["probe_peaks"]["P1"].as_f64(), Some(0.0));
}

/// A one-thread run of benchmarks/dam_break.toml with `sets`, checked not to
/// have diverged.
fn short_run(sets: &[&str]) -> mpsbench::run::RunOutput {
    run_scene("benchmarks/dam_break.toml", sets)
}

/// A one-thread run of a scene file with `sets`, checked not to have diverged.
fn run_scene(file: &str, sets: &[&str]) -> mpsbench::run::RunOutput {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let cfg = RunConfig::load(Path::new(file), None, &sets).unwrap();
    let opts = RunOptions {
        threads: Some(1),
        frames: 0,
        reference: None,
        resume: None,
    };
    let out = run(&cfg, opts, &mut |_| {}).unwrap();
    assert!(out.divergence.is_none(), "{:?}", out.divergence);
    out
}

/// The Buchner (2002) scene (docs/method.md §6.2.3).
const BUCHNER: &str = "benchmarks/dam_break_buchner.toml";

fn load_buchner(sets: &[&str]) -> Result<RunConfig, String> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    RunConfig::load(Path::new(BUCHNER), None, &sets).map_err(|e| e.to_string())
}

/// The scene file at H/l0 = 10 over the whole record (t* to 7.5): both
/// reference probes are compared at all 95 points of the record. The
/// impact cannot come before Ritter's ideal-fluid front, which runs at
/// 2 sqrt(gH) and reaches the wall 3.366 H away at t* = 1.68; the
/// experiment's is at t* = 2.48. The plateau after the impact lies between
/// 0 and the initial hydrostatic pressure at the floor (p* = 1).
#[test]
fn buchner_scene_runs_against_the_record() {
    let out = run_scene(BUCHNER, &["a_over_l0=20", "snapshot_times=[]"]);
    let m = out.metrics();
    let t_exp = m["reference_impact_time_star"].as_f64().unwrap();
    assert!((t_exp - 2.48).abs() < 0.005, "{t_exp}");
    for p in ["P1", "S1"] {
        assert_eq!(m["probe_reference_points"][p].as_u64(), Some(95), "{p}");
        assert!(m["probe_reference_rmse"][p].as_f64().unwrap() > 0.0, "{p}");
        let t = m["probe_impact_time_star"][p].as_f64().unwrap();
        assert!(t > 3.366 / 2.0, "{p}: impact at t* = {t}");
        let plateau = m["probe_plateau_star"][p].as_f64().unwrap();
        assert!(plateau > 0.0 && plateau < 1.0, "{p}: plateau {plateau}");
    }
    assert!(
        m.get("front_rmse_z").is_none(),
        "no Martin & Moyce comparison"
    );
    assert!(out.figures.iter().any(|f| f.0 == "probe_S1.svg"));
}

/// Another column shape, a reference probe that is not on the downstream
/// wall at 0.2 H, and an unknown probe name are refused, the key named.
#[test]
fn buchner_needs_his_geometry_and_probe() {
    for (sets, key) in [
        (vec!["column_height=0.5"], "experiment"),
        (
            vec![
                "tank_length=3.3",
                "pressure_probes=[{name=\"P1\", x=3.3, y=0.12}]",
                "reference_probes=[\"P1\"]",
            ],
            "experiment",
        ),
        (vec!["reference_probes=[\"P9\"]"], "reference_probes"),
        (vec!["reference_probes=[]"], "reference_probes"),
    ] {
        let e = load_buchner(&sets).unwrap_err();
        assert!(e.contains(key), "{sets:?}: {e}");
    }
    let e = load_buchner(&[
        "pressure_probes=[{name=\"P1\", x=3.2196, y=0.3}]",
        "reference_probes=[\"P1\"]",
    ])
    .unwrap_err();
    assert!(
        e.contains("reference_probes") && e.contains("0.2 column_height"),
        "{e}"
    );
}

/// Issue 22 item 6, the genuine penetration. At H/l0 = 25 with Toyoda's
/// gradient the jet tip of this perturbed Buchner column (one of six such
/// ensemble members, three of the default at H/l0 = 50 among them) goes
/// into the downstream wall at the impact. In the member analysed from its
/// frames (the default, H/l0 = 50, seed 4) a free-surface particle (P = 0,
/// and the dry wall is Surface too, so no pressure stops it) met the wall
/// midway between two wall particles, 0.485 l0 from each, at the edge of
/// the 0.5 l0 pair collision, at 4.3 m/s, and went more than a spacing in;
/// the penetration rule of docs/method.md §6.5 stops the run. The collision
/// against the wall surface (the default) stops it at the surface.
#[test]
fn the_jet_does_not_go_through_the_downstream_wall() {
    let sets = [
        "a_over_l0=50",
        "gradient=\"toyoda\"",
        "perturbation=0.02",
        "seed=2",
        "t_end=0.66",
        "snapshot_times=[]",
    ];
    let load = |extra: &str| {
        let mut s: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        s.push(extra.to_string());
        RunConfig::load(Path::new(BUCHNER), None, &s).unwrap()
    };
    let opts = || RunOptions {
        threads: Some(1),
        frames: 0,
        reference: None,
        resume: None,
    };
    let without = run(&load("collision.walls=false"), opts(), &mut |_| {}).unwrap();
    let d = without
        .divergence
        .expect("the pair collision alone lets it through");
    assert!(d.reason.contains("inside the wall"), "{d:?}");
    assert!(d.time > 0.6 && d.time < 0.65, "{d:?}");
    let with = run(&load("collision.walls=true"), opts(), &mut |_| {}).unwrap();
    assert!(with.divergence.is_none(), "{:?}", with.divergence);
}
