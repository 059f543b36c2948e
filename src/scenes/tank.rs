//! Hydrostatic tank (docs/method.md §6.1): still water of depth H in a tank of
//! width W, walls as the variant says (`wall`). The analytic pressure rho g (y_s - y) makes
//! it the first accuracy and noise check of every variant.

use serde::{Deserialize, Serialize};

use crate::boundary::{dummy_layers, BoxDomain};
use crate::config::ConfigError;
use crate::config::{DummyPressure, LaplacianKind, Variant, WallKind};
use crate::diagnostics::Limits;
use crate::kernel::Kernel;
use crate::kernel::{Radii, Standard};
use crate::math::{norm2, sub, Real, G};
use crate::neighbors::{CellList, NeighborList};
use crate::operators::GradientForm;
use crate::operators::{self, Geometry};
use crate::particles::{Flag, Kind, Particles};
use crate::plot::{self, Scatter};
use crate::ppe::{Assembly, Entry, PpeInputs, Rows, Source};
use crate::run::{drive, RunContext, RunError, RunOutput};
use crate::scenes::{particles_of, Scene, SceneInfo};
use crate::solver::{Params, Solver, RHO};

/// Scene keys of `benchmarks/tank.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TankConfig {
    /// W: inner width of the tank (m).
    pub width: f64,
    /// H: water depth (m).
    pub depth: f64,
    /// Height of the side walls above the floor (m); at least the depth.
    pub wall_height: f64,
    /// Resolution H/l0.
    pub h_over_l0: f64,
    /// End of the run (s).
    pub t_end: f64,
    /// t_ramp: gravity ramp time (s), docs/method.md §3.7.
    pub t_ramp: f64,
    /// Time between samples of the probes and the time series (s).
    pub sample_interval: f64,
    /// Random initial displacement of the fluid, in units of l0 (stress tests).
    pub perturbation: f64,
    /// Seed of that displacement.
    pub seed: u64,
    /// a: horizontal acceleration of the tank (m/s², toward +x), steady
    /// after the ramp. In the tank's frame the body force is (-a, -g),
    /// ramped with gravity over t_ramp, and still water has a plane surface
    /// of slope dy_s/dx = -a/g and the pressure rho [g (y_s - y) - a (x -
    /// W/2)], y_s the level at mid-width (docs/method.md §6.1). 0: the
    /// still tank.
    pub acceleration: f64,
}

impl Default for TankConfig {
    fn default() -> Self {
        TankConfig {
            width: 0.4,
            depth: 0.4,
            wall_height: 0.5,
            h_over_l0: 40.0,
            t_end: 5.0,
            t_ramp: 0.1,
            sample_interval: 0.01,
            perturbation: 0.0,
            seed: 1,
            acceleration: 0.0,
        }
    }
}

impl Scene for TankConfig {
    const INFO: SceneInfo = SceneInfo {
        name: "tank",
        headline: "pressure_l2_rel",
        resolution_key: "h_over_l0",
        report_metrics: &[
            "pressure_l2_rel",
            "pressure_noise_rel",
            "max_speed",
            "pressure_linf_rel",
        ],
        convergence_metrics: &["pressure_l2_rel", "pressure_noise_rel"],
        takes_profile: false,
    };
    type Domain = BoxDomain;

    fn l0(&self) -> f64 {
        self.depth / self.h_over_l0
    }

    fn water_height(&self) -> f64 {
        self.depth
    }

    fn t_end(&self) -> f64 {
        self.t_end
    }

    fn set_resolution(&mut self, h_over_l0: f64) {
        self.h_over_l0 = h_over_l0;
    }

    fn particles_estimate(&self, wall_rows: f64) -> f64 {
        let wall = self.width + 2.0 * self.wall_height;
        particles_of(self.width * self.depth, wall, self.l0(), wall_rows)
    }

    fn solver<K: Kernel, Gr: GradientForm>(&self, variant: &Variant) -> Solver<K, Gr, BoxDomain> {
        solver(self, variant)
    }

    fn run<K: Kernel, Gr: GradientForm>(&self, ctx: RunContext) -> Result<RunOutput, RunError> {
        run::<K, Gr>(self, ctx)
    }

    fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        let bad = |key: &str, value: f64, allowed: &str| {
            Err(ConfigError::invalid(origin, key, value, allowed))
        };
        if !(self.width > 0.0 && self.width.is_finite()) {
            return bad("width", self.width, "allowed: width > 0 (m)");
        }
        if !(self.depth > 0.0 && self.depth.is_finite()) {
            return bad("depth", self.depth, "allowed: depth > 0 (m)");
        }
        if self.wall_height.is_nan() || self.wall_height < self.depth {
            return bad(
                "wall_height",
                self.wall_height,
                "allowed: wall_height >= depth (m)",
            );
        }
        if !(self.h_over_l0 >= 4.0 && self.h_over_l0 <= 2000.0) {
            return bad(
                "h_over_l0",
                self.h_over_l0,
                "allowed: 4 <= h_over_l0 <= 2000 (l0 = depth / h_over_l0 > 0)",
            );
        }
        let cols = self.width / self.l0();
        if (cols - cols.round()).abs() > 1e-6 || cols < 4.0 {
            return bad(
                "width",
                self.width,
                "allowed: a whole number (>= 4) of spacings l0 = depth / h_over_l0",
            );
        }
        if !(self.t_end > 0.0 && self.t_end.is_finite()) {
            return bad("t_end", self.t_end, "allowed: t_end > 0 (s)");
        }
        if !(self.t_ramp >= 0.0 && self.t_ramp < self.t_end) {
            return bad("t_ramp", self.t_ramp, "allowed: 0 <= t_ramp < t_end (s)");
        }
        if !(self.sample_interval > 0.0 && self.sample_interval <= self.t_end) {
            return bad(
                "sample_interval",
                self.sample_interval,
                "allowed: 0 < sample_interval <= t_end (s)",
            );
        }
        // The tilted surface stays above half the depth and below the
        // tops of the walls (a^2 < g^2 too: the slope stays below 1).
        let rise = 0.5 * self.width * self.acceleration.abs() / G;
        if !(self.acceleration.is_finite()
            && rise < 0.5 * self.depth
            && self.depth + rise < self.wall_height
            && self.acceleration.abs() < G)
        {
            return bad(
                "acceleration",
                self.acceleration,
                "allowed: |acceleration| < g with the tilted surface's rise W |a| / (2 g) below depth/2 and below wall_height - depth (m/s²)",
            );
        }
        if !(0.0..=0.3).contains(&self.perturbation) {
            return bad(
                "perturbation",
                self.perturbation,
                "allowed: 0 <= perturbation <= 0.3 (in units of l0)",
            );
        }
        Ok(())
    }
}

/// The tank as a domain, its walls `nd` dummy layers thick behind the wall row.
pub fn domain(c: &TankConfig, nd: usize) -> BoxDomain {
    BoxDomain {
        width: c.width,
        top: c.wall_height,
        thickness: (nd + 1) as Real * c.l0(),
    }
}

/// Fluid on the lattice ((i + 1/2) l0, (j + 1/2) l0), walls and dummies below
/// and beside it, all at rest with the hydrostatic pressure rho g (H - y).
/// Without `dummies` (BC-C) the wall row alone.
pub fn build(c: &TankConfig, nd: usize, dummies: bool) -> Particles {
    domain(c, nd).water_column(
        (c.width, c.depth),
        c.l0(),
        nd,
        c.perturbation,
        c.seed,
        dummies,
    )
}

/// Time averages of the §6.1 metrics over the second half of the run.
/// What the tank accumulates over the second half of the run (a
/// checkpoint holds it).
#[derive(Default, Serialize, Deserialize)]
struct Accum {
    samples: usize,
    l2: f64,
    l2_half: f64,
    linf: f64,
    noise: f64,
    wall_l2: f64,
    max_speed: f64,
    rms_speed: f64,
    surface_drift: f64,
    density_drift: f64,
    side_force: f64,
    probe: Vec<f64>,
    /// Sum of the surface slopes (the accelerated tank; absent in
    /// checkpoints of the still tank written before it).
    #[serde(default)]
    slope: f64,
}

/// Instantaneous tank measurements of one sample.
struct Sample {
    surface: f64,
    slope: f64,
    l2: f64,
    l2_half: f64,
    linf: f64,
    noise: f64,
    wall_l2: f64,
    max_speed: f64,
    rms_speed: f64,
    side_force: f64,
    probe: f64,
}

/// y_s: mean over columns of width l0 at least re_lap from the side walls of
/// the highest fluid particle's y (docs/method.md §6.1), and the
/// least-squares slope of those column tops against the column centres
/// (the accelerated tank's tilt; 0 with fewer than 2 columns).
fn surface_height(p: &Particles, width: Real, l0: Real, re_lap: Real) -> (Real, Real) {
    let nx = (width / l0).round() as usize;
    let skip = (re_lap / l0).ceil() as usize;
    let mut top = vec![Real::MIN; nx];
    for (r, k) in p.pos.iter().zip(&p.kind) {
        if *k == Kind::Fluid && r[0] >= 0.0 && r[0] < width {
            let c = ((r[0] / l0) as usize).min(nx - 1);
            top[c] = top[c].max(r[1]);
        }
    }
    let first = skip.min(nx / 2);
    let cols: Vec<(Real, Real)> = top[first..nx - first]
        .iter()
        .enumerate()
        .filter(|(_, v)| **v > Real::MIN)
        .map(|(k, v)| ((first + k) as Real + 0.5, *v))
        .collect();
    let n = cols.len().max(1) as Real;
    let mean = cols.iter().map(|c| c.1).sum::<Real>() / n;
    let xm = cols.iter().map(|c| c.0).sum::<Real>() / n;
    let (sxy, sxx) = cols.iter().fold((0.0, 0.0), |(a, b), &(x, y)| {
        (a + (x - xm) * (y - mean), b + (x - xm) * (x - xm))
    });
    let slope = if sxx > 0.0 { sxy / (sxx * l0) } else { 0.0 };
    (mean, slope)
}

fn measure<K: Kernel, Gr: GradientForm>(s: &Solver<K, Gr, BoxDomain>, c: &TankConfig) -> Sample {
    let p = &s.particles;
    let l0 = s.params.l0;
    let re_lap = s.params.radii.lap.re;
    let (ys, slope) = surface_height(p, c.width, l0, re_lap);
    let rgh = RHO * G * c.depth;
    // The accelerated tank's tilt: rho a (x - W/2), 0 in the still tank.
    let (a, mid) = (c.acceleration, 0.5 * c.width);
    let tilt = |x: Real| RHO * a * (x - mid);
    let (mut e2, mut e2h, mut a2, mut a2h, mut linf) = (0.0, 0.0, 0.0, 0.0, 0.0f64);
    let (mut sy, mut sp, mut syy, mut syp, mut m) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..p.len() {
        if !s.interior[i] {
            continue;
        }
        let (y, pr) = (p.pos[i][1], p.pressure[i]);
        let pa = RHO * G * (ys - y) - tilt(p.pos[i][0]);
        let pah = RHO * G * (ys + 0.5 * l0 - y) - tilt(p.pos[i][0]);
        e2 += (pr - pa).powi(2);
        a2 += pa * pa;
        e2h += (pr - pah).powi(2);
        a2h += pah * pah;
        linf = linf.max((pr - pa).abs() / rgh);
        // The noise fit sees the pressure without the tilt's x part.
        let pr = pr + tilt(p.pos[i][0]);
        sy += y;
        sp += pr;
        syy += y * y;
        syp += y * pr;
        m += 1.0;
    }
    // Noise: std of the residual of the least-squares line p_fit(y).
    let fit = (m * syp - sy * sp) / (m * syy - sy * sy);
    let icpt = (sp - fit * sy) / m;
    let mut res2 = 0.0;
    for i in 0..p.len() {
        if s.interior[i] {
            let (y, pr) = (p.pos[i][1], p.pressure[i] + tilt(p.pos[i][0]));
            res2 += (pr - (icpt + fit * y)).powi(2);
        }
    }
    // Wall particles below the surface, and the force on the left side wall.
    let (mut w2, mut wa2, mut force) = (0.0, 0.0, 0.0);
    for i in 0..p.len() {
        let pa = RHO * G * (ys - p.pos[i][1]) - tilt(p.pos[i][0]);
        if p.kind[i] != Kind::Wall || pa <= 0.0 {
            continue;
        }
        w2 += (p.pressure[i] - pa).powi(2);
        wa2 += pa * pa;
        if p.pos[i][0] < 0.0 && p.pos[i][1] > 0.0 {
            force += p.pressure[i] * l0;
        }
    }
    // Bottom probe: kernel-weighted fluid pressure within re_lap of (W/2, l0/2).
    let probe_at = [0.5 * c.width, 0.5 * l0];
    let (mut pw, mut ww) = (0.0, 0.0);
    let (mut umax, mut u2, mut nf) = (0.0f64, 0.0, 0.0);
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        let w = K::w(norm2(sub(p.pos[i], probe_at)).sqrt(), re_lap);
        pw += w * p.pressure[i];
        ww += w;
        let sp2 = norm2(p.vel[i]);
        umax = umax.max(sp2.sqrt());
        u2 += sp2;
        nf += 1.0;
    }
    let uref = (G * c.depth).sqrt();
    // The depth at the left wall: y_s + (W/2) a/g on the tilted surface.
    let h_left = ys + mid * a / G;
    Sample {
        surface: ys,
        slope,
        l2: (e2 / a2).sqrt(),
        l2_half: (e2h / a2h).sqrt(),
        linf,
        noise: (res2 / m).sqrt() / rgh,
        wall_l2: (w2 / wa2).sqrt(),
        max_speed: umax / uref,
        rms_speed: (u2 / nf).sqrt() / uref,
        side_force: force / (0.5 * RHO * G * h_left * h_left) - 1.0,
        probe: if ww > 0.0 { pw / ww } else { 0.0 },
    }
}

/// The tank solver at t = 0 (particles, domain, limits), as `run` starts
/// it ([`Scene::solver`]).
fn solver<K: Kernel, Gr: GradientForm>(
    c: &TankConfig,
    variant: &Variant,
) -> Solver<K, Gr, BoxDomain> {
    let l0 = c.l0();
    let mut params = Params::new::<K>(variant, l0, c.t_ramp, (G * c.depth).sqrt());
    params.frame_acceleration = [c.acceleration, 0.0];
    let nd = dummy_layers(params.radii.re_max() / l0);
    let particles = build(c, nd, variant.wall != WallKind::WallWeight);
    let fluid = particles.count(Kind::Fluid) as f64;
    let domain = domain(c, nd);
    let mass = RHO * l0 * l0 * fluid;
    // The accelerated tank releases rho g (a/g)^2 W^3 / 24 per unit length
    // going from the flat start to the tilted surface (0 when still).
    let tilt_energy = RHO * G * (c.acceleration / G).powi(2) * c.width.powi(3) / 24.0;
    let limits = Limits {
        u_cap: 3.0 * (2.0 * G * c.depth).sqrt(),
        // Still water has no potential energy to release; the floor (PROJ)
        // corresponds to an RMS speed of about 0.045 sqrt(gH).
        e_available: 1e-3 * mass * G * c.depth + tilt_energy,
        l0,
        fixed_dt: variant.dt.is_some(),
    };
    Solver::new(particles, params, domain, limits).with_wall_model(variant.wall)
}

/// Runs the tank with kernel `K` and gradient form `Gr` ([`Scene::run`]).
fn run<K: Kernel, Gr: GradientForm>(
    c: &TankConfig,
    ctx: RunContext,
) -> Result<RunOutput, RunError> {
    let l0 = c.l0();
    let mut solver = solver::<K, Gr>(c, ctx.variant);
    let (y0, _) = surface_height(&solver.particles, c.width, l0, solver.params.radii.lap.re);
    let t_avg = 0.5 * c.t_end;
    let columns = [
        "surface_y",
        "p_bottom_probe",
        "pressure_l2_rel",
        "pressure_noise_rel",
        "density_drift",
    ];
    let (mut out, acc) = drive(
        &mut solver,
        c.t_end,
        c.sample_interval,
        &columns,
        ctx,
        Accum::default(),
        |s, acc| {
            let m = measure(s, c);
            if s.t >= t_avg - 1e-12 {
                acc.samples += 1;
                acc.l2 += m.l2;
                acc.l2_half += m.l2_half;
                acc.linf += m.linf;
                acc.noise += m.noise;
                acc.wall_l2 += m.wall_l2;
                acc.max_speed += m.max_speed;
                acc.rms_speed += m.rms_speed;
                acc.surface_drift += (m.surface - y0) / c.depth;
                acc.density_drift += s.last.density_drift;
                acc.side_force += m.side_force;
                acc.slope += m.slope;
                acc.probe.push(m.probe);
            }
            vec![m.surface, m.probe, m.l2, m.noise, s.last.density_drift]
        },
    )?;
    out.scene_metrics = crate::run::metric_map(&TankMetrics::of(&acc, c, t_avg));
    out.figures
        .push(("pressure_vs_depth.svg".into(), pressure_figure(&solver, c)));
    out.figures
        .push(("drift.svg".into(), drift_figure(&out, c)));
    Ok(out)
}

/// The tank's metrics (docs/method.md §6.1), averaged over the second half
/// of the run; `None` (null in `metrics.json`) when no sample fell there.
/// Pressures are relative to rho g H.
#[derive(Serialize)]
struct TankMetrics {
    pressure_l2_rel: Option<f64>,
    /// Against the surface raised by l0/2 (the physical one).
    pressure_l2_rel_surface_half_l0: Option<f64>,
    pressure_linf_rel: Option<f64>,
    pressure_noise_rel: Option<f64>,
    wall_pressure_l2_rel: Option<f64>,
    max_speed: Option<f64>,
    rms_speed: Option<f64>,
    surface_drift_rel: Option<f64>,
    density_drift: Option<f64>,
    side_wall_force_rel_err: Option<f64>,
    probe_bottom_mean_rel: Option<f64>,
    probe_bottom_std_rel: Option<f64>,
    /// The accelerated tank's tilt and its exact -a/g (absent when still).
    #[serde(skip_serializing_if = "Option::is_none")]
    surface_slope: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    surface_slope_exact: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    surface_slope_rel_err: Option<f64>,
    averaging_window_s: [f64; 2],
    averaging_samples: usize,
}

impl TankMetrics {
    fn of(acc: &Accum, c: &TankConfig, t_avg: f64) -> Self {
        let k = acc.samples.max(1) as f64;
        let some = acc.samples > 0;
        let avg = |v: f64| some.then_some(v / k);
        let n = acc.probe.len().max(1) as f64;
        let probe_mean = acc.probe.iter().sum::<f64>() / n;
        let probe_var = acc
            .probe
            .iter()
            .map(|v| (v - probe_mean).powi(2))
            .sum::<f64>()
            / n;
        let rgh = RHO * G * c.depth;
        // The tilt against its exact value -a/g (§6.1): the slope of the
        // column tops averaged over the window, relative.
        let exact = (c.acceleration != 0.0).then_some(-c.acceleration / G);
        TankMetrics {
            pressure_l2_rel: avg(acc.l2),
            pressure_l2_rel_surface_half_l0: avg(acc.l2_half),
            pressure_linf_rel: avg(acc.linf),
            pressure_noise_rel: avg(acc.noise),
            wall_pressure_l2_rel: avg(acc.wall_l2),
            max_speed: avg(acc.max_speed),
            rms_speed: avg(acc.rms_speed),
            surface_drift_rel: avg(acc.surface_drift),
            density_drift: avg(acc.density_drift),
            side_wall_force_rel_err: avg(acc.side_force),
            probe_bottom_mean_rel: some.then_some(probe_mean / rgh),
            probe_bottom_std_rel: some.then_some(probe_var.sqrt() / rgh),
            surface_slope: exact.and(avg(acc.slope)),
            surface_slope_exact: exact,
            surface_slope_rel_err: exact.and_then(|e| avg(acc.slope).map(|s| s / e - 1.0)),
            averaging_window_s: [t_avg, c.t_end],
            averaging_samples: acc.samples,
        }
    }
}

/// The long-run drift: surface height change / H, <n/n0> - 1 and the
/// pressure error against time, from the time series.
fn drift_figure(out: &RunOutput, c: &TankConfig) -> String {
    let col = |name: &str| out.timeseries.header.iter().position(|h| h == name);
    let (Some(ys), Some(l2), Some(dn)) = (
        col("surface_y"),
        col("pressure_l2_rel"),
        col("density_drift"),
    ) else {
        return String::new();
    };
    let y0 = out.timeseries.rows.first().map(|r| r[ys]).unwrap_or(0.0);
    // From the end of the gravity ramp on: the start-up transient would
    // set the y-scale and flatten the drift the figure is for.
    let series = |f: &dyn Fn(&[f64]) -> f64| {
        out.timeseries
            .rows
            .iter()
            .filter(|r| r[0] >= c.t_ramp - 1e-12)
            .map(|r| (r[0], f(r)))
            .collect::<Vec<_>>()
    };
    let lines = vec![
        (
            "(y_s - y_s(first sample)) / H".to_string(),
            series(&|r| (r[ys] - y0) / c.depth),
        ),
        ("<n/n0> - 1 (interior)".to_string(), series(&|r| r[dn])),
        ("pressure_l2_rel".to_string(), series(&|r| r[l2])),
    ];
    plot::lines_over_points(
        "Hydrostatic tank: drift against time (t >= t_ramp)",
        "t (s)",
        "relative value",
        &lines,
        ("", &[]),
    )
}

/// Fluid particles' pressure against height over the analytic line.
fn pressure_figure<K: Kernel, Gr: GradientForm>(
    s: &Solver<K, Gr, BoxDomain>,
    c: &TankConfig,
) -> String {
    let p = &s.particles;
    let (ys, _) = surface_height(p, c.width, s.params.l0, s.params.radii.lap.re);
    let mut interior = Vec::new();
    let mut other = Vec::new();
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        let pt = (p.pressure[i] / 1000.0, p.pos[i][1]);
        if s.interior[i] {
            interior.push(pt);
        } else if p.flag[i] != Flag::Ignored {
            other.push(pt);
        }
    }
    let line = vec![(RHO * G * ys / 1000.0, 0.0), (0.0, ys)];
    plot::scatter_with_line(
        &format!(
            "Hydrostatic tank, t = {:.2} s: pressure against height",
            s.t
        ),
        "pressure p (kPa)",
        "height y (m)",
        &[
            Scatter {
                label: "interior fluid",
                points: &interior,
                colour: (31, 119, 180),
            },
            Scatter {
                label: "near wall / surface",
                points: &other,
                colour: (255, 127, 14),
            },
        ],
        Some(("analytic rho g (y_s - y)", &line)),
    )
}

/// A PPE assembled as the solver does it, on a still tank of the default
/// size at resolution `h_over_l0` whose fluid is displaced by a deterministic
/// pseudo-random 5 % of l0 (so the density source is not zero). For tests of
/// the linear solvers and for the benches; `Standard` kernel, radii 2.1/2.1/3.1.
pub fn example_ppe(h_over_l0: f64) -> Assembly {
    example_ppe_at(h_over_l0, Rows::Sorted).0
}

/// [`example_ppe`] with the positions of its unknowns (row order) and l0;
/// A stored as `rows` says ([`Rows`]), with the solver's f32 entries, so
/// that callers need not name the entry type.
pub fn example_ppe_at(h_over_l0: f64, rows: Rows) -> (Assembly, Vec<crate::math::Vec2>, f64) {
    example_ppe_of(h_over_l0, rows)
}

/// [`example_ppe_at`] with matrix entries of type `V` (f64: the unrounded
/// matrix, for measuring what the solver's f32 entries cost).
pub fn example_ppe_of<V: Entry>(
    h_over_l0: f64,
    rows: Rows,
) -> (Assembly<V>, Vec<crate::math::Vec2>, f64) {
    let c = TankConfig {
        h_over_l0,
        ..TankConfig::default()
    };
    let l0 = c.l0();
    let mut p = build(&c, 3, true);
    for i in 0..p.len() {
        if p.kind[i] == Kind::Fluid {
            let s = (i as f64 * 12.9898).sin() * 43758.5453;
            p.pos[i][0] += 0.05 * l0 * (s - s.floor() - 0.5);
            p.pos[i][1] += 0.05 * l0 * ((s * 7.0).fract() - 0.5);
        }
    }
    let radii = Radii::compute::<Standard>(2.1, 2.1, 3.1, l0);
    let mut cells = CellList::default();
    cells.build(&p.pos, radii.re_max());
    let mut nbr = NeighborList::default();
    nbr.build(&cells, &p.pos, radii.re_max(), |i| p.kind[i].has_pressure());
    let geo = Geometry {
        pos: &p.pos,
        kind: &p.kind,
        nbr: &nbr,
    };
    let mut n = vec![0.0; p.len()];
    operators::number_density::<Standard>(geo, radii.n.re, |i| p.kind[i].has_pressure(), &mut n);
    // Rule F1 with the default beta.
    let beta = Variant::default().beta;
    let flag: Vec<Flag> = (0..p.len())
        .map(|i| {
            if n[i] < beta * radii.n.n0 {
                Flag::Surface
            } else {
                Flag::Inner
            }
        })
        .collect();
    let mut asm = Assembly::new(rows);
    asm.assemble::<Standard>(
        geo,
        PpeInputs {
            flag: &flag,
            n: &n,
            radii: &radii,
            rho: RHO,
            dt: 1e-3,
            compressibility: 1e-9,
            relaxation: 1.0,
            source: Source::Density,
            laplacian: LaplacianKind::Standard,
            dummy: DummyPressure::Hydrostatic,
            p_prev: &p.pressure,
            gravity: [0.0, -G],
            wall_rhs: None,
            centripetal: None,
        },
    );
    let at = asm.particle_of.iter().map(|&i| p.pos[i as usize]).collect();
    (asm, at, l0)
}
