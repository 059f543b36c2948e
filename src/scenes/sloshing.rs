//! Sloshing tank (docs/method.md §6.8): water of mean depth h in a closed
//! tank of width L, released from rest with its surface in the first
//! standing mode, y_s(x) = h + a cos(k x), k = pi / L. Linear theory
//! (small k a) has the surface swing as a cos(k x) cos(omega t) with
//! omega^2 = g k tanh(k h); the period 2 pi / omega is the scene's exact
//! answer, and the decay of the swing measures the method's damping
//! (inviscid theory has none).
//!
//! The scene is also the worked example of "adding a scene"
//! (docs/architecture.md): this file and one line of the registry.

use serde::{Deserialize, Serialize};

use crate::boundary::{dummy_layers, BoxDomain};
use crate::config::{ConfigError, Variant, WallKind};
use crate::diagnostics::Limits;
use crate::kernel::Kernel;
use crate::math::{Real, G};
use crate::operators::GradientForm;
use crate::particles::{Kind, Particles};
use crate::plot;
use crate::run::{drive, metric_map, RunContext, RunError, RunOutput};
use crate::scenes::{particles_of, Scene, SceneInfo};
use crate::solver::{Params, Solver, RHO};

/// Scene keys of `benchmarks/sloshing.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SloshingConfig {
    /// L: inner width of the tank (m).
    pub width: f64,
    /// h: mean water depth (m).
    pub depth: f64,
    /// Height of the side walls above the floor (m).
    pub wall_height: f64,
    /// a / h: the initial amplitude of the mode over the depth.
    pub amplitude_over_depth: f64,
    /// Resolution h/l0.
    pub h_over_l0: f64,
    /// End of the run (s).
    pub t_end: f64,
    /// Time between samples (s).
    pub sample_interval: f64,
}

impl Default for SloshingConfig {
    fn default() -> Self {
        SloshingConfig {
            width: 1.0,
            depth: 0.5,
            wall_height: 0.8,
            amplitude_over_depth: 0.1,
            h_over_l0: 20.0,
            t_end: 3.0,
            sample_interval: 0.005,
        }
    }
}

impl SloshingConfig {
    /// k = pi / L, the first mode's wavenumber.
    pub fn k(&self) -> f64 {
        std::f64::consts::PI / self.width
    }

    /// The linear period 2 pi / omega, omega^2 = g k tanh(k h).
    pub fn period_exact(&self) -> f64 {
        let k = self.k();
        2.0 * std::f64::consts::PI / (G * k * (k * self.depth).tanh()).sqrt()
    }

    /// The tank as a domain, its walls `nd` dummy layers thick.
    fn domain(&self, nd: usize) -> BoxDomain {
        BoxDomain {
            width: self.width,
            top: self.wall_height,
            thickness: (nd + 1) as Real * self.l0(),
        }
    }
}

impl Scene for SloshingConfig {
    const INFO: SceneInfo = SceneInfo {
        name: "sloshing",
        headline: "period_rel_err",
        resolution_key: "h_over_l0",
        report_metrics: &["period_rel_err", "amplitude_last_rel"],
        convergence_metrics: &["period_rel_err"],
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

    fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        let bad = |key: &str, value: f64, allowed: &str| {
            Err(ConfigError::invalid(origin, key, value, allowed))
        };
        let pos = |v: f64| v > 0.0 && v.is_finite();
        for (k, v) in [
            ("width", self.width),
            ("depth", self.depth),
            ("h_over_l0", self.h_over_l0),
            ("t_end", self.t_end),
            ("sample_interval", self.sample_interval),
        ] {
            if !pos(v) {
                return bad(k, v, &format!("allowed: {k} > 0"));
            }
        }
        let cells = self.width / self.l0();
        if (cells - cells.round()).abs() > 1e-6 {
            return bad(
                "width",
                self.width,
                "allowed: a whole number of spacings l0 = depth / h_over_l0",
            );
        }
        if !(0.0..=0.5).contains(&self.amplitude_over_depth) {
            return bad(
                "amplitude_over_depth",
                self.amplitude_over_depth,
                "allowed: 0 <= amplitude_over_depth <= 0.5 (the linear regime is a/h << 1)",
            );
        }
        let crest = self.depth * (1.0 + self.amplitude_over_depth);
        if self.wall_height.is_nan() || self.wall_height < crest + 2.0 * self.l0() {
            return bad(
                "wall_height",
                self.wall_height,
                "allowed: wall_height >= h (1 + a/h) + 2 l0 (the crest stays inside)",
            );
        }
        Ok(())
    }

    fn solver<K: Kernel, Gr: GradientForm>(&self, variant: &Variant) -> Solver<K, Gr, BoxDomain> {
        let l0 = self.l0();
        // No gravity ramp: the fluid starts in hydrostatic balance under
        // its own tilted surface.
        let params = Params::new::<K>(variant, l0, 0.0, (G * self.depth).sqrt());
        let nd = dummy_layers(params.radii.re_max() / l0);
        let particles = build(self, nd, variant.wall != WallKind::WallWeight);
        let mass = RHO * l0 * l0 * particles.count(Kind::Fluid) as f64;
        // The mode's potential energy, rho g a^2 L / 4 per unit length,
        // and the still tank's floor.
        let a = self.amplitude_over_depth * self.depth;
        let limits = Limits {
            u_cap: 3.0 * (2.0 * G * self.depth).sqrt(),
            e_available: RHO * G * a * a * self.width / 4.0 + 1e-3 * mass * G * self.depth,
            l0,
            fixed_dt: variant.dt.is_some(),
        };
        Solver::new(particles, params, self.domain(nd), limits).with_wall_model(variant.wall)
    }

    fn run<K: Kernel, Gr: GradientForm>(&self, ctx: RunContext) -> Result<RunOutput, RunError> {
        let mut s = self.solver::<K, Gr>(ctx.variant);
        let a0 = mode_amplitude(&s.particles, self);
        let (mut out, ()) = drive(
            &mut s,
            self.t_end,
            self.sample_interval,
            &["eta1", "eta_left"],
            ctx,
            (),
            |s, _| {
                let tops = column_tops(&s.particles, self);
                let eta_left = tops.first().copied().unwrap_or(Real::NAN) - self.depth;
                vec![project(&tops, self), eta_left]
            },
        )?;
        let col = out.timeseries.header.iter().position(|h| h == "eta1");
        let series: Vec<(f64, f64)> = match col {
            Some(k) => out.timeseries.rows.iter().map(|r| (r[0], r[k])).collect(),
            None => Vec::new(),
        };
        let swing = Swing::of(&series);
        let exact = self.period_exact();
        let metrics = SloshingMetrics {
            period_exact: exact,
            period: swing.period,
            period_rel_err: swing.period.map(|p| p / exact - 1.0),
            half_periods: swing.crossings.saturating_sub(1),
            amplitude_initial: a0,
            amplitude_last_rel: swing.last_extreme.map(|e| e / a0),
            ka: self.k() * self.amplitude_over_depth * self.depth,
        };
        out.scene_metrics = metric_map(&metrics);
        out.figures
            .push(("eta1.svg".into(), figure(self, a0, &series)));
        Ok(out)
    }
}

/// The scene's metrics (docs/method.md §6.8); `None` (null) where eta1
/// crossed zero fewer than twice.
#[derive(Serialize)]
struct SloshingMetrics {
    /// Linear theory's 2 pi / omega (s).
    period_exact: f64,
    /// Twice the mean spacing of eta1's zero crossings (s).
    period: Option<f64>,
    /// period / period_exact - 1 (the headline).
    period_rel_err: Option<f64>,
    /// Half-periods between the first and the last crossing.
    half_periods: usize,
    /// eta1 at t = 0 (m), the lattice's version of a.
    amplitude_initial: f64,
    /// The largest |eta1| between the last two crossings over eta1(0).
    amplitude_last_rel: Option<f64>,
    /// k a, the wave's steepness (linear theory wants k a << 1).
    ka: f64,
}

/// The fluid on the lattice ((i + 1/2) l0, (j + 1/2) l0) below y_s(x) = h +
/// a cos(k x), the walls around it, all at the hydrostatic pressure of
/// their column's surface. Without `dummies` (BC-C) the wall row alone.
fn build(c: &SloshingConfig, nd: usize, dummies: bool) -> Particles {
    let l0 = c.l0();
    let a = c.amplitude_over_depth * c.depth;
    let surface = |x: Real| c.depth + a * (c.k() * x.clamp(0.0, c.width)).cos();
    let nx = (c.width / l0).round() as usize;
    let mut p = Particles::default();
    for i in 0..nx {
        let x = (i as Real + 0.5) * l0;
        let ny = (surface(x) / l0).round() as usize;
        for j in 0..ny {
            p.push([x, (j as Real + 0.5) * l0], Kind::Fluid);
        }
    }
    c.domain(nd).add_walls(l0, nd, &mut p);
    if !dummies {
        p.retain(|_, k| k != Kind::Dummy);
    }
    for (r, pr) in p.pos.iter().zip(p.pressure.iter_mut()) {
        let ys = (surface(r[0]) / l0).round() * l0;
        *pr = (RHO * G * (ys - r[1])).max(0.0);
    }
    p
}

/// Per lattice column of width l0, the highest fluid particle's y plus l0/2
/// (the column's surface; NaN where a column holds none).
fn column_tops(p: &Particles, c: &SloshingConfig) -> Vec<Real> {
    let l0 = c.l0();
    let nx = (c.width / l0).round() as usize;
    let mut top = vec![Real::NAN; nx];
    for (r, k) in p.pos.iter().zip(&p.kind) {
        if *k == Kind::Fluid && r[0] >= 0.0 && r[0] < c.width {
            let i = ((r[0] / l0) as usize).min(nx - 1);
            let y = r[1] + 0.5 * l0;
            if top[i].is_nan() || y > top[i] {
                top[i] = y;
            }
        }
    }
    top
}

/// eta1: the first mode's amplitude, (2 / N) sum over columns of y_top
/// cos(k x). The mean level drops out (the cosines over the columns sum to
/// zero), so the projection needs no volume bookkeeping.
fn project(tops: &[Real], c: &SloshingConfig) -> Real {
    let l0 = c.l0();
    let n = tops.len() as Real;
    let sum: Real = tops
        .iter()
        .enumerate()
        .filter(|(_, y)| y.is_finite())
        .map(|(i, y)| y * (c.k() * (i as Real + 0.5) * l0).cos())
        .sum();
    2.0 * sum / n
}

fn mode_amplitude(p: &Particles, c: &SloshingConfig) -> Real {
    project(&column_tops(p, c), c)
}

/// The swing read off eta1(t): its zero crossings, the period from the
/// first crossing to the last, and the largest |eta1| between the last two.
///
/// Column tops flicker by a fraction of l0, so eta1 may cross zero several
/// times within a few steps; a crossing counts once the signal has gone
/// from beyond `band` on one side to beyond it on the other, and its time
/// is the zero of the least-squares line through the samples in between
/// (near a zero a cosine is nearly straight, and the flicker averages out).
/// `band` is a tenth of |eta1| at the first sample.
#[derive(Debug, PartialEq)]
pub struct Swing {
    pub crossings: usize,
    pub period: Option<f64>,
    pub last_extreme: Option<f64>,
}

impl Swing {
    pub fn of(series: &[(f64, f64)]) -> Swing {
        let band = 0.1 * series.first().map_or(0.0, |s| s.1.abs());
        // (index of the first sample past the band, time of the crossing)
        let mut at: Vec<(usize, f64)> = Vec::new();
        // The last sample beyond the band, and on which side.
        let mut last_out: Option<(usize, bool)> = None;
        for (i, &(_, e)) in series.iter().enumerate() {
            if !e.is_finite() || e.abs() <= band {
                continue;
            }
            let side = e > 0.0;
            if let Some((k, was)) = last_out {
                if was != side {
                    if let Some(t) = zero_of_line(&series[k..=i]) {
                        at.push((i, t));
                    }
                }
            }
            last_out = Some((i, side));
        }
        let n = at.len();
        let period = (n >= 2).then(|| 2.0 * (at[n - 1].1 - at[0].1) / (n - 1) as f64);
        let last_extreme = (n >= 2).then(|| {
            series[at[n - 2].0..=at[n - 1].0]
                .iter()
                .map(|s| s.1.abs())
                .fold(0.0, f64::max)
        });
        Swing {
            crossings: n,
            period,
            last_extreme,
        }
    }
}

/// The t where the least-squares line through `points` is zero (`None`
/// when the line is flat).
fn zero_of_line(points: &[(f64, f64)]) -> Option<f64> {
    let n = points.len() as f64;
    let (mt, me) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (ste, stt) = points.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mt) * (p.1 - me), b + (p.0 - mt) * (p.0 - mt))
    });
    let slope = ste / stt;
    (slope.is_finite() && slope != 0.0).then(|| mt - me / slope)
}

/// eta1 / a0 against t / T_exact, over the linear cos(omega t).
fn figure(c: &SloshingConfig, a0: f64, series: &[(f64, f64)]) -> String {
    let t = c.period_exact();
    let sim: Vec<(f64, f64)> = series.iter().map(|(s, e)| (s / t, e / a0)).collect();
    let n = 200;
    let exact: Vec<(f64, f64)> = (0..=n)
        .map(|i| {
            let x = c.t_end / t * i as f64 / n as f64;
            (x, (2.0 * std::f64::consts::PI * x).cos())
        })
        .collect();
    plot::lines_over_points(
        "Sloshing tank: first-mode amplitude",
        "t / T (T = 2 pi / omega, linear theory)",
        "eta1 / a0",
        &[("mpsbench".to_string(), sim)],
        ("linear theory cos(omega t)", &exact),
    )
}
