//! 2-D dam break on a dry bed against Martin & Moyce (1952)
//! (docs/method.md §6.2): a water column a wide and n^2 a high at the left
//! wall of a tank, released at t = 0. Measured: the surge front Z = x_f/a
//! against T = n t sqrt(g/a), the residual column H = eta/(n^2 a) against
//! tau = t sqrt(g/a), pressures at wall probes, and particle snapshots.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

use super::dam_break_reference::{buchner, martin_moyce};
pub use super::dam_break_reference::{interpolate, series_error, SeriesError};
use super::impact::{Experiment, BUCHNER_SHAPE};
use super::probes::{water_level, ProbeRecord};
pub use super::probes::{Probe, ProbeSampling, WaveGauge};
use crate::boundary::{dummy_layers, BoxDomain};
use crate::config::{ConfigError, Variant, WallKind};
use crate::diagnostics::Limits;
use crate::kernel::Kernel;
use crate::math::{norm2, sub, Real, Vec2, G};
use crate::neighbors::NeighborList;
use crate::operators::GradientForm;
use crate::particles::{Kind, Particles};
use crate::plot;
use crate::run::{drive, RunContext, RunError, RunOutput};
use crate::scenes::{particles_of, Scene, SceneInfo};
use crate::solver::{Params, Solver, RHO};

/// Scene keys of `benchmarks/dam_break.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DamBreakConfig {
    /// a: initial column width (m); Martin & Moyce: 2.25 in.
    pub column_width: f64,
    /// n^2 a: initial column height (m).
    pub column_height: f64,
    /// Inner length of the tank (m).
    pub tank_length: f64,
    /// Height of the tank walls (m).
    pub tank_height: f64,
    /// Resolution a/l0.
    pub a_over_l0: f64,
    pub t_end: f64,
    /// Time between samples (s).
    pub sample_interval: f64,
    /// Nondimensional times T of the pressure snapshots.
    pub snapshot_times: Vec<f64>,
    pub pressure_probes: Vec<Probe>,
    /// When probes and gauges are read: "interval" (every sample_interval)
    /// or "every_step".
    pub probe_sampling: ProbeSampling,
    /// The reading whose first exceedance is a probe's impact time, as a
    /// fraction of rho g times the column height.
    pub probe_threshold: f64,
    /// Water levels, one time-series column each (`h_NAME`, m).
    pub wave_gauges: Vec<WaveGauge>,
    /// The experiment the run is compared with: "martin_moyce_1952" (front
    /// and column) or "buchner_2002" (the pressure at 0.2 H on the
    /// downstream wall, docs/method.md §6.2.3).
    pub experiment: Experiment,
    /// The probes compared with Buchner's record (with "buchner_2002").
    pub reference_probes: Vec<String>,
    /// Random initial displacement of the fluid, in units of l0 (stress tests).
    pub perturbation: f64,
    /// Seed of that displacement.
    pub seed: u64,
}

const A: f64 = 0.05715;

impl Default for DamBreakConfig {
    fn default() -> Self {
        DamBreakConfig {
            column_width: A,
            column_height: 2.0 * A,
            tank_length: 4.0 * A,
            tank_height: 3.0 * A,
            a_over_l0: 40.0,
            t_end: 0.3,
            sample_interval: 0.001,
            snapshot_times: vec![1.0, 2.0, 3.0, 4.5],
            pressure_probes: vec![
                Probe {
                    name: "P1".into(),
                    x: 4.0 * A,
                    y: 0.2 * A,
                    diameter: None,
                },
                Probe {
                    name: "P2".into(),
                    x: 4.0 * A,
                    y: 0.0,
                    diameter: None,
                },
            ],
            probe_sampling: ProbeSampling::Interval,
            probe_threshold: 0.05,
            wave_gauges: Vec::new(),
            experiment: Experiment::MartinMoyce1952,
            reference_probes: Vec::new(),
            perturbation: 0.0,
            seed: 1,
        }
    }
}

impl DamBreakConfig {
    /// n^2 = column height / a.
    pub fn n2(&self) -> f64 {
        self.column_height / self.column_width
    }

    /// T = n t sqrt(g/a).
    pub fn big_t(&self, t: f64) -> f64 {
        self.n2().sqrt() * t * (G / self.column_width).sqrt()
    }

    /// tau = t sqrt(g/a).
    pub fn tau(&self, t: f64) -> f64 {
        t * (G / self.column_width).sqrt()
    }
}

impl Scene for DamBreakConfig {
    const INFO: SceneInfo = SceneInfo {
        name: "dam_break",
        headline: "front_rmse_z_shifted",
        resolution_key: "a_over_l0",
        report_metrics: &[
            "front_rmse_z_shifted",
            "front_rmse_z",
            "column_rmse_h_shifted",
            "column_rmse_h",
        ],
        convergence_metrics: &["front_rmse_z_shifted", "front_rmse_z"],
        takes_profile: false,
    };
    type Domain = BoxDomain;

    fn l0(&self) -> f64 {
        self.column_width / self.a_over_l0
    }

    fn water_height(&self) -> f64 {
        self.column_height
    }

    fn t_end(&self) -> f64 {
        self.t_end
    }

    /// Buchner's runs are judged by their probes against his record.
    fn headline(&self) -> &'static str {
        match self.experiment {
            Experiment::MartinMoyce1952 => Self::INFO.headline,
            Experiment::Buchner2002 => "probe_reference_rmse",
        }
    }

    fn set_resolution(&mut self, h_over_l0: f64) {
        self.a_over_l0 = h_over_l0 * self.column_width / self.column_height;
    }

    fn particles_estimate(&self, wall_rows: f64) -> f64 {
        let wall = self.tank_length + 2.0 * self.tank_height;
        let area = self.column_width * self.column_height;
        particles_of(area, wall, self.l0(), wall_rows)
    }

    fn solver<K: Kernel, Gr: GradientForm>(&self, variant: &Variant) -> Solver<K, Gr, BoxDomain> {
        solver(self, variant)
    }

    fn run<K: Kernel, Gr: GradientForm>(&self, ctx: RunContext) -> Result<RunOutput, RunError> {
        run::<K, Gr>(self, ctx)
    }

    fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        let bad = |key: &str, value: String, allowed: &str| {
            Err(ConfigError::invalid(origin, key, value, allowed))
        };
        let pos = |v: f64| v > 0.0 && v.is_finite();
        for (k, v) in [
            ("column_width", self.column_width),
            ("column_height", self.column_height),
            ("t_end", self.t_end),
            ("sample_interval", self.sample_interval),
        ] {
            if !pos(v) {
                return bad(k, v.to_string(), "allowed: a positive number");
            }
        }
        if !(self.a_over_l0 >= 4.0 && self.a_over_l0 <= 1000.0) {
            return bad(
                "a_over_l0",
                self.a_over_l0.to_string(),
                "allowed: 4 <= a_over_l0 <= 1000",
            );
        }
        // column_height and tank_length need not be whole numbers of l0:
        // the walls stand at their true position and the fluid fills the
        // lattice points inside the column (docs/method.md §6.2.2).
        let l0 = self.l0();
        if self.column_height < 2.0 * l0 {
            return bad(
                "column_height",
                self.column_height.to_string(),
                "allowed: column_height >= 2 l0 (l0 = column_width / a_over_l0)",
            );
        }
        if self.tank_length < self.column_width + 2.0 * l0 || !self.tank_length.is_finite() {
            return bad(
                "tank_length",
                self.tank_length.to_string(),
                "allowed: tank_length >= column_width + 2 l0",
            );
        }
        if self.tank_height.is_nan() || self.tank_height < self.column_height {
            return bad(
                "tank_height",
                self.tank_height.to_string(),
                "allowed: tank_height >= column_height",
            );
        }
        if self.sample_interval > self.t_end {
            return bad(
                "sample_interval",
                self.sample_interval.to_string(),
                "allowed: sample_interval <= t_end",
            );
        }
        if let Some(t) = self
            .snapshot_times
            .iter()
            .find(|t| !(**t > 0.0 && t.is_finite()))
        {
            return bad(
                "snapshot_times",
                t.to_string(),
                "allowed: positive nondimensional times T",
            );
        }
        let show = |p: &Probe| {
            let d = p
                .diameter
                .map_or(String::new(), |d| format!(", diameter = {d}"));
            format!("{{ name = \"{}\", x = {}, y = {}{d} }}", p.name, p.x, p.y)
        };
        for (k, p) in self.pressure_probes.iter().enumerate() {
            let inside = (-l0..=self.tank_length + l0).contains(&p.x)
                && (-l0..=self.tank_height).contains(&p.y);
            if !inside || p.name.is_empty() {
                return bad(
                    "pressure_probes",
                    show(p),
                    "allowed: a named point on or inside the tank walls",
                );
            }
            if self.pressure_probes[..k].iter().any(|q| q.name == p.name) {
                return bad("pressure_probes", show(p), "allowed: names used once");
            }
            if let Some(d) = p.diameter {
                if !(d > 0.0 && d <= self.tank_height) {
                    return bad(
                        "pressure_probes",
                        show(p),
                        "allowed: 0 < diameter <= tank_height (m)",
                    );
                }
                if p.nearest_face(self.tank_length).1 > 0.5 * l0 {
                    return bad(
                        "pressure_probes",
                        show(p),
                        "allowed: a probe with a diameter lies on a wall face \
                         (x = 0, x = tank_length or y = 0, within l0/2)",
                    );
                }
            }
        }
        if !(self.probe_threshold.is_finite() && self.probe_threshold >= 0.0) {
            return bad(
                "probe_threshold",
                self.probe_threshold.to_string(),
                "allowed: probe_threshold >= 0 (a fraction of rho g column_height)",
            );
        }
        for (k, g) in self.wave_gauges.iter().enumerate() {
            let ok = !g.name.is_empty()
                && g.x > 0.0
                && g.x < self.tank_length
                && !self.wave_gauges[..k].iter().any(|h| h.name == g.name);
            if !ok {
                return bad(
                    "wave_gauges",
                    format!("{{ name = \"{}\", x = {} }}", g.name, g.x),
                    "allowed: named once, 0 < x < tank_length",
                );
            }
        }
        if self.experiment == Experiment::Buchner2002 {
            self.validate_buchner(origin)?;
        }
        if !(0.0..=0.3).contains(&self.perturbation) {
            return bad(
                "perturbation",
                self.perturbation.to_string(),
                "allowed: 0 <= perturbation <= 0.3 (in units of l0)",
            );
        }
        Ok(())
    }
}

impl DamBreakConfig {
    /// Buchner's record fits only his geometry: a column twice as wide as
    /// high, a tank 5.366 H long, each reference probe on the downstream
    /// wall at 0.2 H (within l0/2).
    fn validate_buchner(&self, origin: &str) -> Result<(), ConfigError> {
        let bad = |key: &str, value: String, allowed: String| {
            Err(ConfigError::Invalid {
                origin: origin.into(),
                key: key.into(),
                value,
                allowed,
            })
        };
        let (h, (shape, length, height)) = (self.column_height, BUCHNER_SHAPE);
        let off = |a: f64, b: f64| (a - b).abs() > 1e-3 * b;
        if off(h / self.column_width, shape) || off(self.tank_length / h, length) {
            return bad(
                "experiment",
                "\"buchner_2002\"".into(),
                format!(
                    "allowed with Buchner's geometry: column_height = {shape} column_width, \
                     tank_length = {length} column_height (within 0.1 %)"
                ),
            );
        }
        if self.reference_probes.is_empty() {
            return bad(
                "reference_probes",
                "[]".into(),
                "allowed: the names of one or more pressure_probes (experiment = \"buchner_2002\")"
                    .into(),
            );
        }
        for name in &self.reference_probes {
            let at = self.pressure_probes.iter().find(|p| &p.name == name);
            let l0 = self.l0();
            let placed = at.is_some_and(|p| {
                (p.x - self.tank_length).abs() <= 0.5 * l0 && (p.y - height * h).abs() <= 0.5 * l0
            });
            if !placed {
                return bad(
                    "reference_probes",
                    format!("\"{name}\""),
                    format!(
                        "allowed: a pressure_probes name, at x = tank_length, y = {height} \
                         column_height (within l0/2)"
                    ),
                );
            }
        }
        Ok(())
    }

    /// The tank as a domain, its walls `nd` dummy layers thick behind the
    /// wall row.
    fn domain(&self, nd: usize) -> BoxDomain {
        BoxDomain {
            width: self.tank_length,
            top: self.tank_height,
            thickness: (nd + 1) as Real * self.l0(),
        }
    }
}

/// The column at rest with hydrostatic pressure, the tank walls around it
/// (without `dummies`, BC-C, the wall row alone).
pub fn build(c: &DamBreakConfig, nd: usize, dummies: bool) -> Particles {
    c.domain(nd).water_column(
        (c.column_width, c.column_height),
        c.l0(),
        nd,
        c.perturbation,
        c.seed,
        dummies,
    )
}

/// Union-find root with path halving.
fn root(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        parent[i as usize] = parent[parent[i as usize] as usize];
        i = parent[i as usize];
    }
    i
}

/// The main cluster: the largest connected component of the fluid-fluid
/// graph with link length 1.5 l0 (docs/method.md §6.2), from a neighbour list
/// that holds every pair closer than the link. Returns a mask over particles.
pub fn main_cluster(pos: &[Vec2], kind: &[Kind], nbr: &NeighborList, link: Real) -> Vec<bool> {
    let n = pos.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    for i in 0..n {
        if kind[i] != Kind::Fluid {
            continue;
        }
        for &j in nbr.of(i) {
            let j = j as usize;
            if kind[j] == Kind::Fluid && norm2(sub(pos[j], pos[i])) < link * link {
                let (a, b) = (root(&mut parent, i as u32), root(&mut parent, j as u32));
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
    }
    let mut size = vec![0usize; n];
    for (i, k) in kind.iter().enumerate() {
        if *k == Kind::Fluid {
            size[root(&mut parent, i as u32) as usize] += 1;
        }
    }
    let best = (0..n)
        .max_by_key(|&r| (size[r], std::cmp::Reverse(r)))
        .unwrap_or(0);
    (0..n)
        .map(|i| kind[i] == Kind::Fluid && root(&mut parent, i as u32) as usize == best)
        .collect()
}

/// Front x_f = max x + l0/2 and column eta = max y + l0/2 at x < 1.5 l0,
/// over the main cluster.
fn front_and_column(p: &Particles, cluster: &[bool], l0: Real) -> (Real, Real) {
    let (mut xf, mut eta) = (0.0f64, 0.0f64);
    for (r, _) in p.pos.iter().zip(cluster).filter(|(_, c)| **c) {
        xf = xf.max(r[0] + 0.5 * l0);
        if r[0] < 1.5 * l0 {
            eta = eta.max(r[1] + 0.5 * l0);
        }
    }
    (xf, eta)
}

/// What the dam break accumulates as it goes (a checkpoint holds it): the
/// front and column series in the reference's units, the probe records, the
/// snapshots taken.
#[derive(Serialize, Deserialize)]
struct DamState {
    front: Vec<(f64, f64)>,
    column: Vec<(f64, f64)>,
    probes: Vec<ProbeRecord>,
    snaps: Vec<Snapshot>,
}

#[derive(Serialize, Deserialize)]
struct Snapshot {
    big_t: f64,
    points: Vec<(f64, f64, f64)>,
    walls: Vec<(f64, f64)>,
}

/// The dam-break solver at t = 0 (particles, domain, limits), as `run`
/// starts it ([`Scene::solver`]).
fn solver<K: Kernel, Gr: GradientForm>(
    c: &DamBreakConfig,
    variant: &Variant,
) -> Solver<K, Gr, BoxDomain> {
    let l0 = c.l0();
    let u_ref = (2.0 * G * c.column_height).sqrt();
    let params = Params::new::<K>(variant, l0, 0.0, u_ref);
    let nd = dummy_layers(params.radii.re_max() / l0);
    let particles = build(c, nd, variant.wall != WallKind::WallWeight);
    let fluid = particles.count(Kind::Fluid) as f64;
    let h = (c.column_height / l0).round() * l0;
    // E_av = E_p(0) - E_p,min: the column spread over the whole floor.
    let depth_min = c.column_width * h / c.tank_length;
    let mass = RHO * l0 * l0 * fluid;
    let limits = Limits {
        u_cap: 3.0 * u_ref,
        e_available: mass * G * 0.5 * (h - depth_min),
        l0,
        fixed_dt: variant.dt.is_some(),
    };
    Solver::new(particles, params, c.domain(nd), limits).with_wall_model(variant.wall)
}

/// Runs the dam break with kernel `K` and gradient form `Gr` ([`Scene::run`]).
fn run<K: Kernel, Gr: GradientForm>(
    c: &DamBreakConfig,
    ctx: RunContext,
) -> Result<RunOutput, RunError> {
    let l0 = c.l0();
    let mut solver = solver::<K, Gr>(c, ctx.variant);
    let re_lap = solver.params.radii.lap.re;
    let state = DamState {
        front: vec![(0.0, 1.0)],
        column: vec![(0.0, 1.0)],
        probes: vec![ProbeRecord::default(); c.pressure_probes.len()],
        snaps: Vec::new(),
    };
    let threshold = c.probe_threshold * RHO * G * c.column_height;
    let mut scratch = Vec::new();
    let mut targets: Vec<f64> = c.snapshot_times.clone();
    targets.sort_by(f64::total_cmp);
    let mut columns: Vec<String> = vec!["front_z".into(), "column_h".into()];
    columns.extend(c.pressure_probes.iter().map(|p| format!("p_{}", p.name)));
    columns.extend(c.wave_gauges.iter().map(|g| format!("h_{}", g.name)));
    let cols: Vec<&str> = columns.iter().map(String::as_str).collect();
    let sample = |s: &Solver<K, Gr, BoxDomain>, st: &mut DamState| {
        let DamState {
            front,
            column,
            probes,
            snaps,
        } = st;
        let p = &s.particles;
        let cluster = main_cluster(&p.pos, &p.kind, &s.nbr, 1.5 * l0);
        let (xf, eta) = front_and_column(p, &cluster, l0);
        let (bt, tau) = (c.big_t(s.t), c.tau(s.t));
        front.push((bt, xf / c.column_width));
        column.push((tau, eta / c.column_height));
        let mut row = vec![xf / c.column_width, eta / c.column_height];
        for (pr, rec) in c.pressure_probes.iter().zip(probes.iter_mut()) {
            let v = pr.read::<K>(p, c.tank_length, l0, re_lap);
            rec.add(s.t, v, threshold);
            row.push(v);
        }
        for g in &c.wave_gauges {
            row.push(water_level(p, g.x, 0.0, l0, &mut scratch));
        }
        while snaps.len() < targets.len() && bt >= targets[snaps.len()] {
            snaps.push(Snapshot {
                big_t: bt,
                points: (0..p.len())
                    .filter(|&i| p.kind[i] == Kind::Fluid)
                    .map(|i| (p.pos[i][0], p.pos[i][1], p.pressure[i]))
                    .collect(),
                walls: (0..p.len())
                    .filter(|&i| p.kind[i] == Kind::Wall)
                    .map(|i| (p.pos[i][0], p.pos[i][1]))
                    .collect(),
            });
        }
        row
    };
    // Every step: an interval of 0 (run::drive_until).
    let interval = match c.probe_sampling {
        ProbeSampling::Interval => c.sample_interval,
        ProbeSampling::EveryStep => 0.0,
    };
    let (mut out, st) = drive(&mut solver, c.t_end, interval, &cols, ctx, state, sample)?;
    let DamState {
        front,
        column,
        probes,
        snaps,
    } = st;
    let z_wall = c.tank_length / c.column_width;
    match c.experiment {
        Experiment::MartinMoyce1952 => martin_moyce(c, &front, &column, &mut out),
        Experiment::Buchner2002 => buchner(c, &mut out),
    }
    // The first time the front reaches the downstream wall, in T.
    let impact = front
        .iter()
        .find(|f| f.1 >= z_wall - l0 / c.column_width)
        .map(|f| f.0);
    // Per probe, keyed by its name.
    let per_probe = |f: &dyn Fn(&ProbeRecord) -> Option<Real>| -> BTreeMap<String, Option<Real>> {
        c.pressure_probes
            .iter()
            .zip(&probes)
            .map(|(pr, r)| (pr.name.clone(), f(r)))
            .collect()
    };
    let metrics = DamBreakMetrics {
        big_t_final: c.big_t(solver.t),
        wall_impact_big_t: impact,
        probe_peaks: per_probe(&|r| Some(r.peak)),
        probe_peak_time: per_probe(&|r| r.peak_time),
        probe_impact_time: per_probe(&|r| r.first_exceedance),
        probe_impulse: per_probe(&|r| Some(r.impulse)),
    };
    out.scene_metrics.extend(crate::run::metric_map(&metrics));
    let pmax = RHO * G * c.column_height;
    for (k, s) in snaps.iter().enumerate() {
        let name = format!("snapshot_T{}.svg", fmt_t(targets[k]));
        out.figures.push((
            name,
            plot::particles_coloured(
                &format!(
                    "Dam break at T = {:.2} (t = {:.4} s): pressure",
                    s.big_t,
                    s.big_t / c.big_t(1.0)
                ),
                &s.points,
                &s.walls,
                0.0,
                pmax,
                "pressure (Pa)",
            ),
        ));
    }
    Ok(out)
}

/// What every dam break reports besides its experiment's comparison: the
/// final T, when the front first reached the downstream wall (T, `None`
/// before), and per pressure probe (by name) its peak (Pa), the time of
/// the peak and of the first exceedance of the threshold (s), and its
/// impulse (Pa s).
#[derive(Serialize)]
struct DamBreakMetrics {
    big_t_final: Real,
    wall_impact_big_t: Option<Real>,
    probe_peaks: BTreeMap<String, Option<Real>>,
    probe_peak_time: BTreeMap<String, Option<Real>>,
    probe_impact_time: BTreeMap<String, Option<Real>>,
    probe_impulse: BTreeMap<String, Option<Real>>,
}

fn fmt_t(t: f64) -> String {
    if t.fract() == 0.0 {
        format!("{}", t as i64)
    } else {
        format!("{t}")
    }
}
