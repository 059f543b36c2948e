//! The time loop every scene runs: steps, samples, frames, progress,
//! checkpoints, and the run-level metrics every scene shares.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::{json, Map, Value};
use std::time::Instant;

use super::{Observer, Progress, RunContext, RunError, RunOutput, TimeSeries};
use crate::boundary::Domain;
use crate::config::{enum_name, PressureKind};
use crate::kernel::Kernel;
use crate::operators::GradientForm;
use crate::particles::Kind;
use crate::solver::Solver;
use crate::timing::Phase;
use crate::vtu::Frame;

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
