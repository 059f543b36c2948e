//! One run: the configuration turned into a concrete, monomorphised solver
//! (the one `match` over kernel x gradient), the time loop with sampling and
//! progress, and the run-level metrics every scene shares.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::{json, Map, Value};
use std::time::Instant;

use crate::boundary::Domain;
use crate::config::{enum_name, GradientKind, KernelKind, PressureKind, RunConfig, Variant};
use crate::diagnostics::Divergence;
use crate::kernel::{CubicSpline, Kernel, Poly3, Standard, Wendland};
use crate::operators::{Cmps, GradientForm, MinPressure, Toyoda};
use crate::particles::Kind;
use crate::scenes::{Scene, SceneVisitor};
use crate::solver::Solver;
use crate::timing::Phase;
use crate::vtu::Frame;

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

/// The time loop shared by every scene: steps until `t_end` (the last step
/// may overshoot by less than one dt: shortening it would inflate the
/// density source by 1/dt^2), samples every `interval` of simulated time
/// (after every step when it is 0) through `sample` (which returns the
/// scene's columns, `columns`, and keeps what the scene accumulates in
/// `scene`), reports progress, and stops at the first divergence. Returns
/// the output and the scene's state.
///
/// The scene's state is a value of its own (not captured by the closure)
/// so that a checkpoint can hold it: with [`RunContext::resume`] the loop
/// starts from the solver, loop and scene state of the checkpoint instead.
pub fn drive<K: Kernel, G: GradientForm, D: Domain, S: Serialize + DeserializeOwned>(
    s: &mut Solver<K, G, D>,
    t_end: f64,
    interval: f64,
    columns: &[&str],
    ctx: RunContext,
    scene: S,
    sample: impl FnMut(&Solver<K, G, D>, &mut S) -> Vec<f64>,
) -> Result<(RunOutput, S), RunError> {
    drive_until(s, t_end, interval, columns, ctx, scene, sample, |_, _| {
        false
    })
}

/// What the time loop carries from step to step besides the solver and the
/// scene: the series so far, the next sample and frame slots, the sums of
/// the run metrics. (The cost so far goes beside it into a checkpoint.)
#[derive(Serialize, Deserialize)]
struct LoopState {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
    next_sample: f64,
    courant_max: f64,
    it_total: usize,
    it_max: usize,
    it_since: usize,
    steps_since: usize,
    clamped_frac: f64,
    surface_frac: f64,
    collisions: usize,
    dt_sum: f64,
    unconverged: usize,
    /// Fluid particles at the start of the run (the surface fraction's
    /// denominator).
    fluid: f64,
    /// Frames the observer did not take, kept for the output.
    frames: Vec<Frame>,
    frames_taken: usize,
    next_slot: usize,
}

/// The bytes of a checkpoint's state: the loop's, the (wall, CPU) seconds
/// spent so far, the solver's, the scene's.
fn encode<K: Kernel, G: GradientForm, D: Domain, S: Serialize>(
    ls: &LoopState,
    spent: (f64, f64),
    s: &Solver<K, G, D>,
    scene: &S,
) -> Vec<u8> {
    postcard::to_stdvec(&(ls, spent, s.state(), scene)).expect("run state serialises to memory")
}

/// [`drive`] with an early stop: `stop` is asked after every sample (the
/// ogee scene stops at steady state plus its averaging window).
#[allow(clippy::too_many_arguments)]
pub fn drive_until<K: Kernel, G: GradientForm, D: Domain, S: Serialize + DeserializeOwned>(
    s: &mut Solver<K, G, D>,
    t_end: f64,
    interval: f64,
    columns: &[&str],
    ctx: RunContext,
    mut scene: S,
    mut sample: impl FnMut(&Solver<K, G, D>, &mut S) -> Vec<f64>,
    mut stop: impl FnMut(&Solver<K, G, D>, &S) -> bool,
) -> Result<(RunOutput, S), RunError> {
    let start = Instant::now();
    let clock = s.times.clock().clone();
    let cpu_start = clock.seconds();
    let header: Vec<String> = ["t", "dt", "ppe_iterations", "kinetic_energy", "max_speed"]
        .iter()
        .chain(columns)
        .map(|c| c.to_string())
        .collect();
    let mut ls = LoopState {
        header: header.clone(),
        rows: Vec::new(),
        next_sample: interval,
        courant_max: 0.0,
        it_total: 0,
        it_max: 0,
        it_since: 0,
        steps_since: 0,
        clamped_frac: 0.0,
        surface_frac: 0.0,
        collisions: 0,
        dt_sum: 0.0,
        unconverged: 0,
        fluid: s.particles.count(Kind::Fluid).max(1) as f64,
        frames: Vec::new(),
        frames_taken: 0,
        next_slot: 1,
    };
    // (wall, CPU) seconds the run spent before this process took it up.
    let mut before = (0.0, 0.0);
    if let Some(bytes) = ctx.resume {
        let (saved, spent, state, saved_scene): (LoopState, _, crate::solver::SolverState, S) =
            postcard::from_bytes(bytes)
                .map_err(|e| RunError::Resume(format!("the saved state does not decode: {e}")))?;
        if saved.header != header {
            return Err(RunError::Resume(format!(
                "the saved series has columns {:?}, this scene {:?}",
                saved.header, header
            )));
        }
        s.restore(state).map_err(RunError::Resume)?;
        ls = saved;
        before = spent;
        scene = saved_scene;
    }
    let mut divergence = None;
    let mut last_report = Instant::now();
    let nframes = ctx.frames;
    let observer = ctx.observer;
    let take = |observer: &mut dyn Observer, frame: Frame, ls: &mut LoopState| {
        ls.frames_taken += 1;
        if !observer.frame(&frame) {
            ls.frames.push(frame);
        }
    };
    let frame_time = |k: usize| t_end * k as f64 / nframes as f64;
    while s.t < t_end - 1e-12 {
        let verdict = s.step();
        let mut lap = s.times.lap_start();
        let st = s.last;
        ls.courant_max = ls.courant_max.max(st.max_speed * st.dt / s.params.l0);
        ls.it_total += st.ppe_iterations;
        ls.it_max = ls.it_max.max(st.ppe_iterations);
        ls.it_since += st.ppe_iterations;
        ls.steps_since += 1;
        ls.dt_sum += st.dt;
        ls.collisions += st.collisions;
        ls.clamped_frac += st.clamped as f64 / st.ppe_unknowns.max(1) as f64;
        ls.surface_frac += st.surface as f64 / ls.fluid;
        if !st.ppe_converged {
            ls.unconverged += 1;
        }
        let mut done = s.t >= t_end - 1e-12;
        if s.t >= ls.next_sample - 1e-12 || verdict.is_some() || done {
            let mut row = vec![
                s.t,
                st.dt,
                ls.it_since as f64 / ls.steps_since as f64,
                st.kinetic_energy,
                st.max_speed,
            ];
            row.extend(sample(s, &mut scene));
            observer.sample(&header, &row);
            ls.rows.push(row);
            ls.it_since = 0;
            ls.steps_since = 0;
            // interval = 0: a sample after every step.
            while interval > 0.0 && ls.next_sample <= s.t + 1e-12 {
                ls.next_sample += interval;
            }
            done |= stop(s, &scene);
        }
        // At most one frame per step: slots k t_end / N that fall within
        // one step share its frame (more frames than steps would only
        // repeat states).
        let next_slot = ls.next_slot;
        let slot_due = next_slot <= nframes && (s.t >= frame_time(next_slot) - 1e-12 || done);
        // A diverged run keeps its last state as a final frame, to look at.
        if slot_due || (verdict.is_some() && next_slot <= nframes) {
            take(&mut *observer, Frame::capture(s.t, &s.particles), &mut ls);
            // Past every slot this step covers (all of them at the end):
            // the first k with k t_end / N beyond t, found directly, not by
            // walking N slots.
            let covered = ((s.t + 1e-12) / t_end * nframes as f64).floor() as usize;
            ls.next_slot = if done {
                nframes + 1
            } else {
                next_slot.max(covered + 1) + usize::from(!slot_due)
            };
        }
        if last_report.elapsed().as_millis() >= 100 || done {
            observer.progress(Progress {
                t: s.t,
                t_end,
                step: s.step,
                particles: s.particles.len(),
            });
            last_report = Instant::now();
        }
        s.times.lap(Phase::Output, &mut lap);
        if verdict.is_some() {
            divergence = verdict;
            break;
        }
        if done {
            break;
        }
        if observer.checkpoint_due() {
            let spent = (
                before.0 + start.elapsed().as_secs_f64(),
                before.1 + clock.seconds() - cpu_start,
            );
            let at = Progress {
                t: s.t,
                t_end,
                step: s.step,
                particles: s.particles.len(),
            };
            observer.checkpoint(at, &encode(&ls, spent, s, &scene));
            s.times.lap(Phase::Output, &mut lap);
        }
    }
    let LoopState {
        rows,
        courant_max,
        it_total,
        it_max,
        clamped_frac,
        surface_frac,
        collisions,
        dt_sum,
        unconverged,
        frames,
        frames_taken,
        ..
    } = ls;
    let ts = TimeSeries { header, rows };
    // A resumed run's cost includes what the run before the checkpoint spent.
    let wall = before.0 + start.elapsed().as_secs_f64();
    let cpu = before.1 + clock.seconds() - cpu_start;
    let steps = s.step.max(1) as f64;
    let p = &s.particles;
    let mut m = Map::new();
    m.insert("particles".into(), json!(p.len()));
    m.insert("fluid_particles".into(), json!(p.count(Kind::Fluid)));
    m.insert("wall_particles".into(), json!(p.count(Kind::Wall)));
    m.insert("dummy_particles".into(), json!(p.count(Kind::Dummy)));
    m.insert("l0".into(), json!(s.params.l0));
    m.insert("n0".into(), json!(s.params.radii.n.n0));
    m.insert("lambda_lap".into(), json!(s.params.radii.lap.lambda));
    m.insert("steps".into(), json!(s.step));
    m.insert("t_final".into(), json!(s.t));
    m.insert("dt_mean".into(), json!(dt_sum / steps));
    m.insert("pressure".into(), json!(enum_name(&s.params.pressure)));
    if s.params.pressure == PressureKind::WeaklyCompressible {
        // WC-MPS (docs/method.md §5): c0 and the acoustic limit at rest.
        m.insert("sound_speed".into(), json!(s.params.sound_speed));
        m.insert("dt_acoustic".into(), json!(s.params.acoustic_dt(0.0)));
    }
    m.insert("wall_seconds".into(), json!(wall));
    m.insert("cpu_seconds".into(), json!(cpu));
    // The process's peak resident memory so far: the run's own under
    // `mpsbench run`, an upper bound shared by the runs of a sweep process.
    m.insert(
        "peak_rss_bytes".into(),
        json!(crate::timing::peak_rss_bytes()),
    );
    // Particle-steps (all particles times steps): the machine-independent
    // work, to redraw a cost curve for another machine.
    m.insert("particle_steps".into(), json!(p.len() as f64 * steps));
    m.insert(
        "particle_steps_per_second".into(),
        json!(p.len() as f64 * steps / wall.max(1e-9)),
    );
    m.insert(
        "particle_steps_per_cpu_second".into(),
        json!(p.len() as f64 * steps / cpu.max(1e-9)),
    );
    m.insert(
        "fluid_particle_steps_per_cpu_second".into(),
        json!(p.count(Kind::Fluid) as f64 * steps / cpu.max(1e-9)),
    );
    m.insert("courant_max".into(), json!(courant_max));
    m.insert("frames_requested".into(), json!(nframes));
    m.insert("frames_written".into(), json!(frames_taken));
    // Of this process's part of the run only, when it was resumed.
    m.insert("phase_seconds".into(), s.times.to_json(false));
    m.insert("phase_cpu_seconds".into(), s.times.to_json(true));
    m.insert("ppe_iterations_mean".into(), json!(it_total as f64 / steps));
    m.insert("ppe_iterations_max".into(), json!(it_max));
    m.insert("ppe_unconverged_steps".into(), json!(unconverged));
    m.insert("clamped_fraction_mean".into(), json!(clamped_frac / steps));
    m.insert("surface_fraction_mean".into(), json!(surface_frac / steps));
    m.insert("collisions".into(), json!(collisions));
    m.insert(
        "warnings".into(),
        serde_json::to_value(&s.guard.warnings).unwrap_or(Value::Null),
    );
    m.insert("diverged".into(), json!(divergence.is_some()));
    m.insert(
        "diverged_reason".into(),
        json!(divergence.as_ref().map(|d| d.reason.clone())),
    );
    m.insert(
        "diverged_step".into(),
        json!(divergence.as_ref().map(|d| d.step)),
    );
    m.insert(
        "diverged_time".into(),
        json!(divergence.as_ref().map(|d| d.time)),
    );
    let out = RunOutput {
        run_metrics: m,
        scene_metrics: Map::new(),
        timeseries: ts,
        figures: Vec::new(),
        files: Vec::new(),
        frames,
        divergence,
    };
    Ok((out, scene))
}
