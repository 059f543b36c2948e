//! The scaling study (issue 8): cost per step against the particle count N
//! for a scene at a ladder of resolutions, the share of each phase, peak
//! memory per particle and the log-log slope of cost per step against N.
//!
//! Each point builds the scene's solver at one resolution, takes
//! `warmup` steps (buffers grow to size), resets the phase timers and times
//! `steps` more. At 10^6 particles only a few steps fit, so a point measures
//! cost per step at the start of the run (for the dam break the column has
//! barely moved; the pressure solve is warm-started from the hydrostatic
//! initial state). Points run in ascending N in one process, so the
//! high-water mark of the resident set after a point's first measurement
//! is that point's peak, as long as N grows from point to point by more
//! than the extra the previous point's repeats left (about 1.3x; the
//! ladders of `regenerate.sh` grow 3-5x).

use serde::Serialize;
use serde_json::{json, Value};

use crate::boundary::Domain;
use crate::config::RunConfig;
use crate::kernel::Kernel;
use crate::math::G;
use crate::operators::GradientForm;
use crate::particles::Kind;
use crate::run::{with_types, Monomorphic};
use crate::scenes::{Scene, SceneVisitor};
use crate::solver::Solver;
use crate::timing::{self, Phase, PhaseTimes};
use std::marker::PhantomData;

/// One measured resolution.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    pub scene: String,
    /// H/l0 (tank) or column height / l0 (dam break).
    pub h_over_l0: f64,
    pub particles: usize,
    pub fluid_particles: usize,
    pub threads: usize,
    /// Timed steps (after the warm-up).
    pub steps: usize,
    /// CPU seconds of the timed steps: the fastest of `cpu_seconds_repeats`.
    pub cpu_seconds: f64,
    /// CPU seconds of each repeat of the point ([`measure_best`]).
    pub cpu_seconds_repeats: Vec<f64>,
    pub wall_seconds: f64,
    pub dt_mean: f64,
    pub ppe_iterations_mean: f64,
    pub courant_max: f64,
    /// CPU seconds per phase over the timed steps.
    pub phase_cpu_seconds: Vec<(String, f64)>,
    /// High-water mark of the process resident set after this point (bytes).
    pub peak_rss_bytes: u64,
    /// That mark less the resident set before the study started (bytes).
    pub peak_rss_above_start_bytes: u64,
}

impl Point {
    /// CPU seconds per step.
    pub fn cpu_per_step(&self) -> f64 {
        self.cpu_seconds / self.steps.max(1) as f64
    }

    /// The slowest repeat's CPU seconds over the fastest's (1 with one).
    pub fn repeat_spread(&self) -> f64 {
        let slowest = self.cpu_seconds_repeats.iter().copied().fold(0.0, f64::max);
        slowest / self.cpu_seconds.max(1e-12)
    }

    /// Particle-steps (all particles) per CPU-second.
    pub fn particle_steps_per_cpu_second(&self) -> f64 {
        self.particles as f64 / self.cpu_per_step().max(1e-12)
    }

    /// CPU-ms per particle to advance one unit of t sqrt(g/H) at the
    /// measured mean dt; `h` is the water height (m).
    pub fn cpu_ms_per_particle_per_unit_time(&self, h: f64) -> f64 {
        let steps_per_unit = (h / G).sqrt() / self.dt_mean.max(1e-300);
        1e3 * self.cpu_per_step() * steps_per_unit / self.particles.max(1) as f64
    }

    pub fn to_json(&self, h: f64) -> Value {
        let mut v = serde_json::to_value(self).unwrap_or(Value::Null);
        if let Value::Object(m) = &mut v {
            m.insert("cpu_seconds_per_step".into(), json!(self.cpu_per_step()));
            m.insert(
                "particle_steps_per_cpu_second".into(),
                json!(self.particle_steps_per_cpu_second()),
            );
            m.insert(
                "cpu_ms_per_particle_per_unit_time".into(),
                json!(self.cpu_ms_per_particle_per_unit_time(h)),
            );
            m.insert(
                "peak_rss_above_start_bytes_per_particle".into(),
                json!(self.peak_rss_above_start_bytes as f64 / self.particles.max(1) as f64),
            );
        }
        v
    }
}

/// Current resident set of this process (bytes), from /proc/self/statm;
/// 0 where that file does not exist.
pub fn current_rss_bytes() -> u64 {
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| s.split_whitespace().nth(1)?.parse::<u64>().ok())
        .map(|pages| pages * 4096)
        .unwrap_or(0)
}

/// The configuration at resolution `h_over_l0`: H/l0, H the scene's
/// initial water height ([`Scene::set_resolution`]).
pub fn at_resolution(cfg: &RunConfig, h_over_l0: f64) -> RunConfig {
    let mut c = cfg.clone();
    c.scene.set_resolution(h_over_l0);
    c
}

/// Measures one point `repeats` times from a fresh solver (the same work
/// each time: the run is deterministic) and keeps the fastest, with every
/// repeat's CPU seconds in `cpu_seconds_repeats` (at least one measurement,
/// whatever `repeats` says). On a shared machine other
/// jobs only ever add time, so the fastest repeat is the best estimate of
/// the point's own cost; one repeat is what [`measure`] gives. The peak
/// resident set is the first repeat's: later ones build their solver
/// while the allocator still holds the freed buffers of the last, which
/// raised the peak by 200-240 bytes per particle at 1.3-2.2e4 particles
/// (measured: the dam break at 1.3e4, 959 against 725-752 in one-repeat
/// runs).
pub fn measure_best(
    cfg: &RunConfig,
    warmup: usize,
    steps: usize,
    repeats: usize,
    rss_start: u64,
) -> Point {
    let first = measure(cfg, warmup, steps, rss_start);
    let (peak, above) = (first.peak_rss_bytes, first.peak_rss_above_start_bytes);
    let mut all = vec![first.cpu_seconds];
    let mut best = first;
    for _ in 1..repeats {
        let p = measure(cfg, warmup, steps, rss_start);
        all.push(p.cpu_seconds);
        if p.cpu_seconds < best.cpu_seconds {
            best = p;
        }
    }
    best.cpu_seconds_repeats = all;
    best.peak_rss_bytes = peak;
    best.peak_rss_above_start_bytes = above;
    best
}

/// Measures one point: `warmup` untimed steps, then `steps` timed ones, on
/// the current rayon pool. `rss_start` is the resident set before the study.
pub fn measure(cfg: &RunConfig, warmup: usize, steps: usize, rss_start: u64) -> Point {
    /// One point as [`Monomorphic`] work.
    struct Measure<'a>(&'a RunConfig, usize, usize, u64);
    impl Monomorphic for Measure<'_> {
        type Output = Point;
        fn call<K: Kernel, G: GradientForm>(self) -> Point {
            measure_with::<K, G>(self.0, self.1, self.2, self.3)
        }
    }
    let (k, g) = (cfg.variant.kernel, cfg.variant.gradient);
    with_types(k, g, Measure(cfg, warmup, steps, rss_start))
}

fn measure_with<K: Kernel, Gr: GradientForm>(
    cfg: &RunConfig,
    warmup: usize,
    steps: usize,
    rss_start: u64,
) -> Point {
    /// The scene's solver, stepped and timed, as [`SceneVisitor`] work.
    struct Time<'a, K, Gr>(&'a RunConfig, usize, usize, u64, PhantomData<(K, Gr)>);
    impl<K: Kernel, Gr: GradientForm> SceneVisitor for Time<'_, K, Gr> {
        type Output = Point;
        fn visit<S: Scene>(self, c: &S) -> Point {
            let Time(cfg, warmup, steps, rss_start, _) = self;
            let s = c.solver::<K, Gr>(&cfg.variant);
            let h_over_l0 = c.water_height() / c.l0();
            time_steps(s, cfg, h_over_l0, warmup, steps, rss_start)
        }
    }
    cfg.scene
        .visit(Time::<K, Gr>(cfg, warmup, steps, rss_start, PhantomData))
}

fn time_steps<K: Kernel, Gr: GradientForm, D: Domain>(
    mut s: Solver<K, Gr, D>,
    cfg: &RunConfig,
    h_over_l0: f64,
    warmup: usize,
    steps: usize,
    rss_start: u64,
) -> Point {
    for _ in 0..warmup {
        s.step();
    }
    s.times = PhaseTimes::for_current_pool();
    let (mut it, mut dt, mut courant, mut done) = (0usize, 0.0, 0.0f64, 0usize);
    let wall0 = std::time::Instant::now();
    let clock = s.times.clock().clone();
    let cpu0 = clock.seconds();
    for _ in 0..steps {
        let verdict = s.step();
        done += 1;
        it += s.last.ppe_iterations;
        dt += s.last.dt;
        courant = courant.max(s.last.max_speed * s.last.dt / s.params.l0);
        if verdict.is_some() {
            break;
        }
    }
    let cpu = clock.seconds() - cpu0;
    let wall = wall0.elapsed().as_secs_f64();
    let peak = timing::peak_rss_bytes();
    let n = done.max(1) as f64;
    Point {
        scene: cfg.scene.name().into(),
        h_over_l0,
        particles: s.particles.len(),
        fluid_particles: s.particles.count(Kind::Fluid),
        threads: rayon::current_num_threads(),
        steps: done,
        cpu_seconds: cpu,
        cpu_seconds_repeats: vec![cpu],
        wall_seconds: wall,
        dt_mean: dt / n,
        ppe_iterations_mean: it as f64 / n,
        courant_max: courant,
        phase_cpu_seconds: Phase::ALL
            .iter()
            .map(|p| (p.name().to_string(), s.times.cpu(*p)))
            .collect(),
        peak_rss_bytes: peak,
        peak_rss_above_start_bytes: peak.saturating_sub(rss_start),
    }
}

/// Least-squares slope of log y against log x over the points with
/// `lo <= x <= hi` (None with fewer than two).
pub fn loglog_slope(pts: &[(f64, f64)], lo: f64, hi: f64) -> Option<f64> {
    let sel: Vec<(f64, f64)> = pts
        .iter()
        .filter(|(x, y)| *x >= lo && *x <= hi && *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if sel.len() < 2 {
        return None;
    }
    let n = sel.len() as f64;
    let (mx, my) = (
        sel.iter().map(|p| p.0).sum::<f64>() / n,
        sel.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = sel.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = sel.iter().map(|p| (p.0 - mx).powi(2)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_of_a_power_law() {
        let pts: Vec<(f64, f64)> = [1e3, 1e4, 1e5, 1e6]
            .iter()
            .map(|&x: &f64| (x, 3.0 * x.powf(1.2)))
            .collect();
        let s = loglog_slope(&pts, 1e4, 1e6).unwrap();
        assert!((s - 1.2).abs() < 1e-9);
        assert!(loglog_slope(&pts, 2e6, 3e6).is_none());
    }
}
