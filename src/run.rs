//! One run: the configuration turned into a concrete, monomorphised solver
//! (the one `match` over kernel x gradient), the time loop with sampling and
//! progress, and the run-level metrics every scene shares.

use serde::Serialize;
use serde_json::{json, Map, Value};

use crate::config::{enum_name, GradientKind, KernelKind, RunConfig, Variant};
use crate::diagnostics::Divergence;
use crate::kernel::{CubicSpline, Kernel, Poly3, Standard, Wendland};
use crate::operators::{Cmps, GradientForm, MinPressure, Toyoda};
use crate::scenes::{Scene, SceneVisitor};
use crate::vtu::Frame;

mod time_loop;
pub use time_loop::{drive, drive_until};

/// Progress of a running simulation, reported to the caller's callback.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub t: f64,
    pub t_end: f64,
    pub step: usize,
    /// Particles of the run (all kinds).
    pub particles: usize,
}

/// What a caller sees of a run while it goes: progress, each time-series
/// row as it is sampled, each ParaView frame as it is captured. The library
/// prints nothing; a caller streams these to disk or a terminal.
pub trait Observer: Send {
    /// About every 100 ms of wall time, and at the end.
    fn progress(&mut self, _p: Progress) {}
    /// A time-series row, with the series' header.
    fn sample(&mut self, _header: &[String], _row: &[f64]) {}
    /// A frame; `true` when the observer took it (wrote it out), so the run
    /// keeps no copy in memory.
    fn frame(&mut self, _frame: &Frame) -> bool {
        false
    }
    /// Asked once per step, between steps: whether to take a checkpoint
    /// now (an observer that keeps checkpoints decides when, e.g. every N
    /// seconds of wall time).
    fn checkpoint_due(&mut self) -> bool {
        false
    }
    /// The run's whole state when `checkpoint_due` said so, at `at`:
    /// opaque bytes that [`RunOptions::resume`] takes back
    /// (`crate::checkpoint` wraps them with the configuration into a file).
    fn checkpoint(&mut self, _at: Progress, _state: &[u8]) {}
}

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("cannot build the run's thread pool: {0}")]
    Pool(#[from] rayon::ThreadPoolBuildError),
    /// The state handed to [`RunOptions::resume`] is not one of this
    /// configuration's runs, or not of this build.
    #[error("cannot resume: {0}")]
    Resume(String),
}

/// An observer that only hears progress.
struct ProgressOnly<'a>(&'a mut (dyn FnMut(Progress) + Send));

impl Observer for ProgressOnly<'_> {
    fn progress(&mut self, p: Progress) {
        (self.0)(p)
    }
}

/// How to run, beyond the configuration: these do not change the physics.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions<'a> {
    /// Threads of the run's own pool (default: all cores).
    pub threads: Option<usize>,
    /// Number of evenly spaced ParaView frames to keep (at k t_end / N, k = 1..N).
    pub frames: usize,
    /// A measured or computed free-surface profile (x/Hd, y/Hd) to compare
    /// the ogee's profile with (`--reference`); other scenes ignore it.
    pub reference: Option<&'a [(f64, f64)]>,
    /// The state of a run of the same configuration, as handed to
    /// [`Observer::checkpoint`]: the run goes on from there, and its time
    /// series and metrics come out as if it had never stopped (the timing
    /// keys aside).
    pub resume: Option<&'a [u8]>,
}

/// What a scene's run function gets besides its own configuration.
pub struct RunContext<'a> {
    pub variant: &'a Variant,
    pub frames: usize,
    pub reference: Option<&'a [(f64, f64)]>,
    pub observer: &'a mut dyn Observer,
    pub resume: Option<&'a [u8]>,
}

/// A time series: a header and rows of numbers.
#[derive(Clone, Debug, Default)]
pub struct TimeSeries {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

/// Everything a run produces; `output` writes it to disk.
#[derive(Clone, Debug, Default)]
pub struct RunOutput {
    /// Metrics every run has (steps, timing, PPE, divergence).
    pub run_metrics: Map<String, Value>,
    /// The scene's own metrics (errors against the analytic or reference data).
    pub scene_metrics: Map<String, Value>,
    pub timeseries: TimeSeries,
    /// (file name, SVG text).
    pub figures: Vec<(String, String)>,
    /// Other result files, (file name, text), e.g. the ogee's CSV profiles.
    pub files: Vec<(String, String)>,
    /// ParaView frames requested with [`RunOptions::frames`].
    pub frames: Vec<Frame>,
    pub divergence: Option<Divergence>,
}

impl RunOutput {
    /// `metrics.json`: run metrics, then the scene's.
    pub fn metrics(&self) -> Map<String, Value> {
        let mut m = self.run_metrics.clone();
        m.extend(self.scene_metrics.clone());
        m
    }

    /// A one-line summary for the terminal.
    pub fn summary(&self, headline: &str) -> String {
        let m = self.metrics();
        let get = |k: &str| m.get(k).cloned().unwrap_or(Value::Null);
        let status = match &self.divergence {
            Some(d) => format!(
                "DIVERGED at step {} (t = {:.4} s): {}",
                d.step, d.time, d.reason
            ),
            None => {
                // Steps that raised each warning of docs/method.md §6.5.
                let raised: Vec<String> = m
                    .get("warnings")
                    .and_then(Value::as_object)
                    .map(|w| {
                        w.iter()
                            .filter(|(_, v)| v.as_u64().is_some_and(|n| n > 0))
                            .map(|(k, v)| format!("{k} {v}"))
                            .collect()
                    })
                    .unwrap_or_default();
                if raised.is_empty() {
                    "ok".into()
                } else {
                    format!(
                        "ok with warnings (steps: {}; metrics.json `warnings`)",
                        raised.join(", ")
                    )
                }
            }
        };
        format!(
            "{} / {}: {} particles, {} steps in {:.1} s ({:.3e} particle-steps/s), PPE {:.1} it/step, {} = {}, {}",
            get("scene").as_str().unwrap_or("?"),
            get("variant").as_str().unwrap_or("?"),
            get("particles"),
            get("steps"),
            get("wall_seconds").as_f64().unwrap_or(0.0),
            get("particle_steps_per_second").as_f64().unwrap_or(0.0),
            get("ppe_iterations_mean").as_f64().unwrap_or(0.0),
            headline,
            headline_value(&get(headline)),
            status
        )
    }
}

/// A scene's typed metrics as the map `metrics.json` holds: the struct's
/// fields by name, `None` as null (non-finite numbers too, as JSON has
/// none).
pub fn metric_map(metrics: &impl Serialize) -> Map<String, Value> {
    match serde_json::to_value(metrics) {
        Ok(Value::Object(m)) => m,
        _ => Map::new(),
    }
}

/// A number to four decimals, a map of numbers (one per probe) as
/// `NAME v, NAME v`, anything else as n/a.
fn headline_value(v: &Value) -> String {
    let num = |v: &Value| v.as_f64().map_or("n/a".into(), |v| format!("{v:.4}"));
    match v {
        Value::Object(m) => m
            .iter()
            .map(|(k, v)| format!("{k} {}", num(v)))
            .collect::<Vec<_>>()
            .join(", "),
        v => num(v),
    }
}

/// Runs a validated configuration on `threads` threads (default: all cores).
///
/// The run executes inside its own rayon pool, so the calling thread is not
/// a bystander that hands every parallel loop to another thread (measured:
/// that hand-off cost 45 % of a small tank's run time).
pub fn run(
    cfg: &RunConfig,
    opts: RunOptions<'_>,
    progress: &mut (dyn FnMut(Progress) + Send),
) -> Result<RunOutput, RunError> {
    run_observed(cfg, opts, &mut ProgressOnly(progress))
}

/// [`run`] with an [`Observer`] that also gets the rows and frames as they
/// come (the CLI streams them to the result folder).
pub fn run_observed(
    cfg: &RunConfig,
    opts: RunOptions<'_>,
    observer: &mut dyn Observer,
) -> Result<RunOutput, RunError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = opts.threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build()?;
    pool.install(|| dispatch(cfg, opts, observer))
}

/// Work that runs with a variant's kernel and gradient form as types:
/// [`with_types`] makes the one `match` over them and calls
/// [`Monomorphic::call`], so that every loop below is monomorphised.
pub trait Monomorphic {
    type Output;
    fn call<K: Kernel, G: GradientForm>(self) -> Self::Output;
}

/// The one `match` that turns variant choices into types (a new kernel or
/// gradient form is one arm here, and the compiler finds a missing one).
pub fn with_types<M: Monomorphic>(kernel: KernelKind, gradient: GradientKind, m: M) -> M::Output {
    match (kernel, gradient) {
        (KernelKind::Standard, GradientKind::MinPressure) => m.call::<Standard, MinPressure>(),
        (KernelKind::Standard, GradientKind::Toyoda) => m.call::<Standard, Toyoda>(),
        (KernelKind::Wendland, GradientKind::MinPressure) => m.call::<Wendland, MinPressure>(),
        (KernelKind::Wendland, GradientKind::Toyoda) => m.call::<Wendland, Toyoda>(),
        (KernelKind::Bspline, GradientKind::MinPressure) => m.call::<CubicSpline, MinPressure>(),
        (KernelKind::Bspline, GradientKind::Toyoda) => m.call::<CubicSpline, Toyoda>(),
        (KernelKind::Standard, GradientKind::Cmps) => m.call::<Standard, Cmps>(),
        (KernelKind::Wendland, GradientKind::Cmps) => m.call::<Wendland, Cmps>(),
        (KernelKind::Bspline, GradientKind::Cmps) => m.call::<CubicSpline, Cmps>(),
        (KernelKind::Poly3, GradientKind::MinPressure) => m.call::<Poly3, MinPressure>(),
        (KernelKind::Poly3, GradientKind::Toyoda) => m.call::<Poly3, Toyoda>(),
        (KernelKind::Poly3, GradientKind::Cmps) => m.call::<Poly3, Cmps>(),
    }
}

/// A run as [`Monomorphic`] work.
struct RunWith<'a, 'b> {
    cfg: &'a RunConfig,
    opts: RunOptions<'a>,
    observer: &'b mut dyn Observer,
}

impl Monomorphic for RunWith<'_, '_> {
    type Output = Result<RunOutput, RunError>;
    fn call<K: Kernel, G: GradientForm>(self) -> Self::Output {
        run_with::<K, G>(self.cfg, self.opts, self.observer)
    }
}

fn dispatch(
    cfg: &RunConfig,
    opts: RunOptions,
    observer: &mut dyn Observer,
) -> Result<RunOutput, RunError> {
    let (k, g) = (cfg.variant.kernel, cfg.variant.gradient);
    with_types(
        k,
        g,
        RunWith {
            cfg,
            opts,
            observer,
        },
    )
}

fn run_with<K: Kernel, G: GradientForm>(
    cfg: &RunConfig,
    opts: RunOptions,
    observer: &mut dyn Observer,
) -> Result<RunOutput, RunError> {
    let ctx = RunContext {
        variant: &cfg.variant,
        frames: opts.frames,
        reference: opts.reference,
        observer,
        resume: opts.resume,
    };
    /// The scene's run as [`SceneVisitor`] work.
    struct Run<'a, K, G>(RunContext<'a>, std::marker::PhantomData<(K, G)>);
    impl<K: Kernel, G: GradientForm> SceneVisitor for Run<'_, K, G> {
        type Output = Result<RunOutput, RunError>;
        fn visit<S: Scene>(self, scene: &S) -> Self::Output {
            scene.run::<K, G>(self.0)
        }
    }
    let mut out = cfg
        .scene
        .visit(Run::<K, G>(ctx, std::marker::PhantomData))?;
    let v = &cfg.variant;
    let m = &mut out.run_metrics;
    m.insert("scene".into(), json!(cfg.scene.name()));
    m.insert("variant".into(), json!(v.name));
    m.insert("kernel".into(), json!(enum_name(&v.kernel)));
    m.insert("gradient".into(), json!(enum_name(&v.gradient)));
    m.insert("solver".into(), json!(enum_name(&v.solver)));
    m.insert("wall".into(), json!(enum_name(&v.wall)));
    m.insert("beta".into(), json!(v.beta));
    m.insert("surface".into(), json!(enum_name(&v.surface)));
    m.insert("surface_count".into(), json!(v.surface_count));
    m.insert("source".into(), json!(enum_name(&v.source)));
    m.insert(
        "negative_pressure".into(),
        json!(enum_name(&v.negative_pressure)),
    );
    m.insert("source_relaxation".into(), json!(v.source_relaxation));
    m.insert("p_hat".into(), json!(enum_name(&v.p_hat)));
    m.insert("tolerance".into(), json!(v.tolerance));
    m.insert("t_end".into(), json!(cfg.scene.t_end()));
    m.insert("mpsbench_version".into(), json!(env!("CARGO_PKG_VERSION")));
    m.insert("threads".into(), json!(rayon::current_num_threads()));
    m.insert(
        "provenance".into(),
        crate::harness::provenance(
            &crate::harness::sweep::run_id(cfg),
            rayon::current_num_threads(),
        ),
    );
    // Whether this process went on from a checkpoint (its results are the
    // uninterrupted run's; its phase times are its own part only).
    if let Some(Value::Object(p)) = m.get_mut("provenance") {
        p.insert("resumed".into(), json!(opts.resume.is_some()));
    }
    // CPU-ms per particle per unit of t sqrt(g/H), H the initial water height.
    let t_star = m.get("t_final").and_then(Value::as_f64).unwrap_or(0.0)
        * (crate::math::G / cfg.scene.water_height()).sqrt();
    let cpu = m.get("cpu_seconds").and_then(Value::as_f64).unwrap_or(0.0);
    let np = m.get("particles").and_then(Value::as_f64).unwrap_or(1.0);
    let nf = m
        .get("fluid_particles")
        .and_then(Value::as_f64)
        .unwrap_or(1.0);
    let per = |n: f64| 1e3 * cpu / n.max(1.0) / t_star.max(1e-12);
    m.insert("water_height".into(), json!(cfg.scene.water_height()));
    m.insert("cpu_ms_per_particle_per_unit_time".into(), json!(per(np)));
    m.insert(
        "cpu_ms_per_fluid_particle_per_unit_time".into(),
        json!(per(nf)),
    );
    Ok(out)
}
