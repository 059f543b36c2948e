//! The `mpsbench` command line: a thin layer over the library.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use mpsbench::config::RunConfig;
use mpsbench::run::RunOptions;
use mpsbench::{output, resources, run};

/// A line to stderr that never stops the run: with stderr closed (a log
/// pipe gone) `eprintln!` would panic and abandon the results.
macro_rules! note {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// A line to stdout that a closed pipe (`| head`) does not turn into a
/// panic: the output is for the reader, and the reader has gone.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// A research harness for the Moving Particle Semi-implicit (MPS) method:
/// run a scene with a variant and get metrics against the analytic or
/// experimental reference, a time series and figures.
#[derive(Parser)]
#[command(name = "mpsbench", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one scene with one variant and write its results.
    ///
    /// Writes DIR/resolved.toml (everything that determined the run),
    /// DIR/metrics.json, DIR/timeseries.csv and the scene's SVG figures, then
    /// prints a one-line summary. While it runs, the time series and frames
    /// are streamed to .DIR.running-PID/ beside DIR, renamed to DIR at the
    /// end. A diverged run still writes its results (`diverged` and
    /// `diverged_reason` in metrics.json) and exits 0. With
    /// --checkpoint-every a killed run goes on with `run --resume DIR`.
    Run(RunArgs),
    /// Run a sweep: every run of SWEEP.toml into DIR/runs/<id>/, in parallel,
    /// skipping runs already complete (run it again to resume).
    ///
    /// Each run's id is a stable hash of its resolved configuration. Results
    /// are written atomically, so a killed sweep leaves no half-valid run,
    /// and a run killed half-way goes on from its last checkpoint.
    Sweep(SweepArgs),
    /// Write DIR/results.csv and DIR/report.md (with SVG figures) from the
    /// result folders of a sweep; never re-runs physics.
    Report {
        /// The --out folder of `mpsbench sweep`.
        dir: PathBuf,
    },
    /// Write an sbatch job-array script running a sweep in N shards into DIR.
    Slurm {
        sweep: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Number of shards (array tasks).
        #[arg(long)]
        shards: usize,
        /// CPUs per array task.
        #[arg(long, default_value_t = 4)]
        cpus: usize,
    },
    /// Scaling study: CPU cost per step against the particle count N for
    /// each scene at a ladder of resolutions (about 10^3 to 10^6 particles),
    /// the share of each phase, peak memory per particle and the log-log
    /// slope; writes DIR/report.md, scaling.csv, points.json and a figure.
    Scaling {
        /// Scene files (default: benchmarks/tank.toml benchmarks/dam_break.toml).
        scenes: Vec<PathBuf>,
        /// Output folder (created; files in it are replaced).
        #[arg(long)]
        out: PathBuf,
        /// Variant file (default: the built-in defaults).
        #[arg(long)]
        variant: Option<PathBuf>,
        /// Extra --set overrides applied to every point.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Resolutions H/l0 (water height over l0), comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "30,70,140,300,700,1000")]
        h_over_l0: Vec<f64>,
        /// Threads of the pool (default 1: single-thread cost).
        #[arg(long, default_value_t = 1)]
        threads: usize,
        /// Particle-steps to time per point (steps = this / N, at least 3,
        /// at most 200), after 2 warm-up steps.
        #[arg(long, default_value_t = 2e7)]
        budget: f64,
        /// Times each point is measured (from a fresh solver); the fastest
        /// is reported, every repeat's CPU seconds go to points.json.
        #[arg(long, default_value_t = 1)]
        repeats: usize,
        /// Free-text note put under the title (machine, date).
        #[arg(long, default_value = "")]
        note: String,
    },
    /// Print a markdown table of metrics from result folders written by `run`.
    Table {
        /// Result folders (each holding a metrics.json).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Comma-separated metric keys, the columns of the table.
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "kernel,gradient,diverged,pressure_l2_rel,pressure_l2_rel_surface_half_l0,pressure_linf_rel,pressure_noise_rel,max_speed,surface_drift_rel,steps,ppe_iterations_mean,wall_seconds"
        )]
        keys: Vec<String>,
    },
}

#[derive(clap::Args)]
struct SweepArgs {
    /// Sweep file, e.g. variants/sweeps/quick.toml.
    sweep: PathBuf,
    /// Results folder (shared by all shards).
    #[arg(long)]
    out: PathBuf,
    /// Runs at the same time (default 1); threads per run = cores / jobs.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Run only the K-th of N deterministic slices, e.g. --shard 2/4.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// List the runs (id, scene, axis values) and exit without running.
    #[arg(long)]
    dry_run: bool,
    /// Remove the runs under DIR/runs/ that are not runs of this sweep
    /// or came from a binary of another commit, then run what is
    /// missing (without it such a folder is refused).
    #[arg(long)]
    fresh: bool,
    /// Seconds of wall time between each run's checkpoints (0 = none):
    /// a sweep killed and run again resumes its half-done runs from
    /// them instead of starting them over.
    #[arg(long, value_name = "SECONDS", default_value_t = 600.0)]
    checkpoint_every: f64,
}

#[derive(clap::Args)]
struct RunArgs {
    /// Scene file, e.g. benchmarks/tank.toml.
    #[arg(required_unless_present = "resume")]
    scene: Option<PathBuf>,
    /// Variant file, e.g. variants/toyoda.toml (default: the built-in
    /// defaults, the same as variants/default.toml).
    #[arg(long, conflicts_with = "resume")]
    variant: Option<PathBuf>,
    /// Override any key of the scene or variant by the name it has there,
    /// dotted for nested tables: --set t_end=1.0 --set kernel=wendland
    /// --set collision.enabled=false. Prefix scene. or variant. when a
    /// name exists in both. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with = "resume")]
    sets: Vec<String>,
    /// Output folder: created, or replaced when it is a result folder this
    /// program wrote (its .mpsbench-run.json lists every file in it);
    /// any other non-empty folder is refused.
    #[arg(long, required_unless_present = "resume", conflicts_with = "resume")]
    out: Option<PathBuf>,
    /// Keep a checkpoint of the whole run state every SECONDS of wall time
    /// in the working folder .DIR.running-PID/ (replaced atomically; 0 =
    /// none). A killed run then goes on with --resume DIR.
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0)]
    checkpoint_every: f64,
    /// Go on with a killed run of --out DIR from its last checkpoint (the
    /// configuration, frames and reference are the checkpoint's); the
    /// results are those of a run that never stopped, timings aside.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["frames", "reference"])]
    resume: Option<PathBuf>,
    /// Replace --out even when mpsbench did not write it (deletes
    /// everything in it).
    #[arg(long)]
    force: bool,
    /// Number of threads (default: all cores; at most the core count).
    #[arg(long)]
    threads: Option<usize>,
    /// Write N evenly spaced frames (at k t_end / N, k = 1..N; files
    /// numbered from 0000) as ParaView VTU files under DIR/frames/, with
    /// DIR/frames.pvd to open them; at most one per step.
    #[arg(long, value_name = "N", default_value_t = 0)]
    frames: usize,
    /// Ogee only: a free-surface profile to compare with, a CSV of x/Hd,
    /// y/Hd (y up, crest at 0; an optional header line, # comments).
    /// Adds profile_rmse_hd and straight_face_max_err_hd to metrics.json.
    #[arg(long, value_name = "FILE.csv")]
    reference: Option<PathBuf>,
    /// Run even when the estimate (memory for the particles, disk for the
    /// frames) exceeds what this machine has.
    #[arg(long)]
    ignore_limits: bool,
    /// Seconds between progress lines when stderr is not a terminal
    /// (nohup, batch jobs); 0 = none.
    #[arg(long, value_name = "SECONDS", default_value_t = 30.0)]
    progress_every: f64,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run(args) => report_err(run_cmd(args)),
        Command::Sweep(args) => report_err(sweep_cmd(args)),
        Command::Report { dir } => report_err(
            mpsbench::harness::report::write_report(&dir)
                .map(|r| {
                    for w in &r.warnings {
                        note!("warning: {w}");
                    }
                    say!(
                        "wrote {} and {}",
                        dir.join("results.csv").display(),
                        dir.join("report.md").display()
                    )
                })
                .map_err(anyhow::Error::from),
        ),
        Command::Slurm {
            sweep,
            out,
            shards,
            cpus,
        } => report_err(slurm_cmd(sweep, out, shards, cpus)),
        Command::Scaling {
            scenes,
            out,
            variant,
            sets,
            h_over_l0,
            threads,
            budget,
            repeats,
            note,
        } => report_err(scaling_cmd(
            scenes, out, variant, sets, h_over_l0, threads, budget, repeats, note,
        )),
        Command::Table { dirs, keys } => match output::markdown_table(&dirs, &keys) {
            Ok(t) => {
                use std::io::Write as _;
                let _ = write!(std::io::stdout(), "{t}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                note!("error: {e}");
                ExitCode::from(2)
            }
        },
    }
}

fn cores() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// A killed run to go on with: its working folder and checkpoint.
struct Resume {
    work: PathBuf,
    ckpt: mpsbench::checkpoint::Checkpoint,
}

fn run_cmd(a: RunArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        a.checkpoint_every >= 0.0 && a.checkpoint_every.is_finite(),
        "--checkpoint-every {}: allowed: seconds >= 0 (0 = no checkpoints)",
        a.checkpoint_every
    );
    let (cfg, out_dir, resume) = match (&a.resume, &a.scene, &a.out) {
        (Some(dir), _, _) => {
            let work = output::find_checkpoint(dir)?;
            let path = work.join(mpsbench::checkpoint::FILE);
            let ckpt = mpsbench::checkpoint::Checkpoint::read(&path)?;
            ckpt.check_build(&path)?;
            let cfg = ckpt.config(&path)?;
            note!(
                "resuming {} from its checkpoint at t = {:.4} s (step {}) in {}",
                dir.display(),
                ckpt.t,
                ckpt.step,
                work.display()
            );
            (cfg, dir.clone(), Some(Resume { work, ckpt }))
        }
        (None, Some(scene), Some(out)) => (
            RunConfig::load(scene, a.variant.as_deref(), &a.sets)?,
            out.clone(),
            None,
        ),
        _ => anyhow::bail!("give a scene file and --out DIR, or --resume DIR"),
    };
    let (frames, reference) = match &resume {
        Some(r) => (r.ckpt.frames, r.ckpt.reference.clone()),
        None => (a.frames, read_reference(&a, &cfg)?),
    };
    run_cfg(&a, &cfg, &out_dir, frames, reference, resume)
}

/// `--reference`: the profile, checked against the scene.
fn read_reference(a: &RunArgs, cfg: &RunConfig) -> anyhow::Result<Option<Vec<(f64, f64)>>> {
    Ok(match &a.reference {
        Some(path) => {
            anyhow::ensure!(
                cfg.scene.info().takes_profile,
                "--reference {}: the {} scene has no free-surface profile to compare (only {})",
                path.display(),
                cfg.scene.name(),
                mpsbench::scenes::SCENES
                    .iter()
                    .filter(|s| s.takes_profile)
                    .map(|s| s.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            let text = std::fs::read_to_string(path)
                .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
            let profile = mpsbench::reference::profile_csv(&text)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            let (lo, hi) = mpsbench::scenes::ogee_run::PROFILE_RANGE_HD;
            let inside = profile.iter().filter(|p| (lo..=hi).contains(&p.0)).count();
            anyhow::ensure!(
                inside >= 2,
                "{}: {inside} of its {} points lie in the profile's range x/Hd in [{lo}, {hi}]; at least 2 must",
                path.display(),
                profile.len()
            );
            Some(profile)
        }
        None => None,
    })
}

fn run_cfg(
    a: &RunArgs,
    cfg: &RunConfig,
    out: &std::path::Path,
    frames: usize,
    reference: Option<Vec<(f64, f64)>>,
    resume: Option<Resume>,
) -> anyhow::Result<()> {
    let threads = a.threads.or(resume
        .as_ref()
        .and_then(|r| r.ckpt.threads.map(|n| n.min(cores()))));
    if let Some(n) = threads {
        anyhow::ensure!(
            (1..=cores()).contains(&n),
            "--threads {n}: allowed 1..={} (the cores of this machine; more threads only wait for each other)",
            cores()
        );
    }
    anyhow::ensure!(
        a.progress_every >= 0.0 && a.progress_every.is_finite(),
        "--progress-every {}: allowed: seconds >= 0",
        a.progress_every
    );
    let est = resources::estimate(cfg, frames);
    note!(
        "estimate: {:.3e} particles, about {} of memory{}, at least {:.3e} steps",
        est.particles,
        resources::human_bytes(est.memory_bytes),
        if frames > 0 {
            format!(
                ", up to {} of frames",
                resources::human_bytes(est.frame_bytes)
            )
        } else {
            String::new()
        },
        est.steps_at_least
    );
    if !a.ignore_limits {
        resources::check(
            &est,
            resources::available_memory_bytes(),
            resources::free_disk_bytes(out),
        )
        .map_err(|why| {
            anyhow::anyhow!(
                "this run does not fit this machine: {why}; pass --ignore-limits to run it anyway"
            )
        })?;
    }
    let opts = RunOptions {
        threads,
        frames,
        reference: reference.as_deref(),
        resume: resume.as_ref().map(|r| r.ckpt.state.as_slice()),
    };
    let mut writer = match &resume {
        Some(r) => output::RunWriter::resume(out, a.force, &r.work, &r.ckpt)?,
        None => output::RunWriter::create(out, a.force)?,
    };
    // A resumed run keeps checkpointing as often as the run it continues,
    // unless told otherwise.
    let every_ck = match &resume {
        Some(r) if a.checkpoint_every == 0.0 => r.ckpt.every_seconds,
        _ => a.checkpoint_every,
    };
    if every_ck > 0.0 {
        writer.checkpoint_every(every_ck, cfg, &opts);
    }
    note!(
        "writing to {} as the run goes (renamed to {} at the end)",
        writer.working_dir().display(),
        out.display()
    );
    let terminal = std::io::stderr().is_terminal();
    let bar = if terminal {
        let b = ProgressBar::new(1000);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {msg} (ETA {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    } else {
        ProgressBar::hidden()
    };
    let start = std::time::Instant::now();
    let mut last_line = 0.0;
    let every = a.progress_every;
    let from = resume
        .as_ref()
        .map_or((0.0, 0), |r| (r.ckpt.t, r.ckpt.step));
    let progress = |p: run::Progress| {
        bar.set_position((1000.0 * p.t / p.t_end).min(1000.0) as u64);
        bar.set_message(format!(
            "t = {:.3} / {:.3} s, step {}",
            p.t, p.t_end, p.step
        ));
        let wall = start.elapsed().as_secs_f64();
        if !terminal && every > 0.0 && wall - last_line >= every {
            last_line = wall;
            note!("{}", progress_line(&p, wall, from));
        }
    };
    let result = run::run_observed(
        cfg,
        opts,
        &mut output::Streaming {
            writer: &mut writer,
            progress,
        },
    )?;
    bar.finish_and_clear();
    writer.finish(cfg, &result)?;
    let m = result.metrics();
    let written = m
        .get("frames_written")
        .and_then(|v| v.as_u64())
        .unwrap_or(0);
    if (written as usize) < frames && result.divergence.is_none() {
        let get = |k: &str| m.get(k).and_then(|v| v.as_f64()).unwrap_or(0.0);
        let (t_final, steps) = (get("t_final"), get("steps"));
        if t_final < cfg.scene.t_end() - 1e-9 {
            note!(
                "warning: --frames {}: the run stopped at t = {t_final:.3} s, before t_end = {} s (steady state); wrote {written} frames",
                frames,
                cfg.scene.t_end()
            );
        } else {
            note!(
                "warning: --frames {}: the run had {steps} steps; wrote {written} frames, at most one per step",
                frames
            );
        }
    }
    say!("{}", result.summary(cfg.scene.headline()));
    say!("results in {}", out.display());
    Ok(())
}

/// One progress line for a log: simulated time, steps, speed, time left.
/// `from`: the simulated time and step this process started at (not 0
/// for a resumed run), so that the speed and the time left are its own.
fn progress_line(p: &run::Progress, wall: f64, from: (f64, usize)) -> String {
    let frac = (p.t / p.t_end).clamp(0.0, 1.0);
    let done = ((p.t - from.0) / (p.t_end - from.0).max(1e-12)).clamp(0.0, 1.0);
    let left = if done > 0.0 {
        wall * (1.0 - done) / done
    } else {
        f64::NAN
    };
    format!(
        "progress: t = {:.4} / {:.4} s ({:.1} %), step {}, {:.3e} particle-steps/s, about {} left",
        p.t,
        p.t_end,
        100.0 * frac,
        p.step,
        p.particles as f64 * p.step.saturating_sub(from.1) as f64 / wall.max(1e-9),
        if left.is_finite() {
            format!("{:.0} s", left)
        } else {
            "?".into()
        }
    )
}

fn report_err(r: anyhow::Result<()>) -> ExitCode {
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            note!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn parse_shard(s: &str) -> anyhow::Result<(usize, usize)> {
    let bad = || anyhow::anyhow!("--shard {s}: expected K/N with 1 <= K <= N, e.g. --shard 2/4");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    anyhow::ensure!(k >= 1 && k <= n, bad());
    Ok((k, n))
}

fn sweep_cmd(args: SweepArgs) -> anyhow::Result<()> {
    let SweepArgs {
        sweep,
        out,
        jobs,
        shard,
        dry_run,
        fresh,
        checkpoint_every,
    } = args;
    use mpsbench::harness::{runner, sweep::SweepFile};
    anyhow::ensure!(jobs >= 1, "--jobs must be at least 1");
    anyhow::ensure!(
        checkpoint_every >= 0.0 && checkpoint_every.is_finite(),
        "--checkpoint-every {checkpoint_every}: allowed: seconds >= 0 (0 = no checkpoints)"
    );
    let shard = shard.as_deref().map(parse_shard).transpose()?;
    let file = SweepFile::read(&sweep)?;
    let plan = file.expand(&sweep)?;
    if dry_run {
        for r in &plan.runs {
            let point: Vec<String> = r.point.iter().map(|(k, v)| format!("{k}={v}")).collect();
            say!("{} {} {}", r.id, r.config.scene.name(), point.join(" "));
        }
        say!("{} runs", plan.runs.len());
        return Ok(());
    }
    let stale = runner::stale_runs(&plan, &out, option_env!("MPSBENCH_GIT_COMMIT"));
    if !stale.is_empty() {
        let ids: Vec<String> = stale.iter().map(|(id, _)| id.clone()).collect();
        if !fresh {
            anyhow::bail!(
                "{}: {} complete runs would mix with this sweep's ({}: {}{}); pass --fresh to remove them and run again, or choose a new --out",
                out.join("runs").display(),
                stale.len(),
                stale[0].0,
                stale[0].1,
                if stale.len() > 1 { ", ..." } else { "" }
            );
        }
        runner::remove_runs(&out, &ids)?;
        note!("--fresh: removed {} stale runs", ids.len());
    }
    std::fs::create_dir_all(&out)?;
    let listing: Vec<serde_json::Value> = plan
        .runs
        .iter()
        .map(|r| serde_json::json!({"id": r.id, "scene": r.config.scene.name(), "point": r.point.iter().map(|(k, v)| (k.clone(), serde_json::to_value(v).unwrap_or_default())).collect::<serde_json::Map<_, _>>()}))
        .collect();
    let plan_json = serde_json::json!({"sweep": sweep.display().to_string(), "axes": plan.axes, "runs": listing});
    let tmp = out.join(".sweep.json.tmp");
    std::fs::write(&tmp, format!("{plan_json:#}\n"))?;
    std::fs::rename(&tmp, out.join("sweep.json"))?;
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(0)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "[{elapsed_precise}] {bar:40} {pos}/{len} runs {msg} (ETA {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    // running, diverged, failed, finished, to run
    let state = std::sync::Mutex::new((0usize, 0usize, 0usize, 0usize, 0usize));
    // On a terminal above the bar; in a log (bar hidden) as plain lines.
    let say = |line: String| {
        if bar.is_hidden() {
            note!("{line}");
        } else {
            bar.println(line);
        }
    };
    let events = |e: runner::SweepEvent| {
        let mut s = state.lock().unwrap_or_else(|p| p.into_inner());
        match e {
            runner::SweepEvent::Planned { to_run, skipped } => {
                bar.set_length(to_run as u64);
                s.4 = to_run;
                say(format!("{to_run} runs to do, {skipped} already complete"));
            }
            runner::SweepEvent::Started { .. } => s.0 += 1,
            runner::SweepEvent::CheckpointDiscarded { id, reason } => {
                say(format!(
                    "run {id}: its checkpoint cannot be used ({reason}); starting it again"
                ));
            }
            runner::SweepEvent::Resumed { id, t, step } => {
                say(format!(
                    "run {id}: resumed from its checkpoint at t = {t:.4} s (step {step})"
                ));
            }
            runner::SweepEvent::Finished {
                id,
                diverged,
                seconds,
            } => {
                s.0 -= 1;
                s.1 += usize::from(diverged);
                s.3 += 1;
                bar.inc(1);
                if bar.is_hidden() {
                    say(format!(
                        "[{}/{}] run {id} done in {seconds:.1} s{}",
                        s.3,
                        s.4,
                        if diverged { " (diverged)" } else { "" }
                    ));
                }
            }
            runner::SweepEvent::Failed { id, error } => {
                s.0 -= 1;
                s.2 += 1;
                s.3 += 1;
                bar.inc(1);
                say(format!("[{}/{}] run {id} failed: {error}", s.3, s.4));
            }
        }
        bar.set_message(format!(
            "(running {}, diverged {}, failed {})",
            s.0, s.1, s.2
        ));
    };
    let summary = runner::run_sweep(
        &plan,
        &out,
        runner::SweepOptions {
            jobs,
            cores,
            shard,
            checkpoint_every,
        },
        &events,
    )?;
    bar.finish_and_clear();
    say!(
        "sweep {}: {} runs done ({} diverged, {} failed), {} already complete; results in {}",
        sweep.display(),
        summary.ran,
        summary.diverged,
        summary.failed,
        summary.skipped,
        out.display()
    );
    anyhow::ensure!(summary.failed == 0, "{} runs failed", summary.failed);
    Ok(())
}

fn slurm_cmd(sweep: PathBuf, out: PathBuf, shards: usize, cpus: usize) -> anyhow::Result<()> {
    use mpsbench::harness::{runner, sweep::SweepFile};
    anyhow::ensure!(
        shards >= 1 && cpus >= 1,
        "--shards and --cpus must be at least 1"
    );
    // Refuse a bad sweep now rather than on the cluster.
    let plan = SweepFile::read(&sweep)?.expand(&sweep)?;
    std::fs::create_dir_all(&out)?;
    let script = out.join("sweep.sbatch");
    std::fs::write(&script, runner::slurm_script(&sweep, &out, shards, cpus))?;
    say!(
        "wrote {} ({} runs in {} shards). Submit with:\n  sbatch {}\nthen, when all tasks are done:\n  mpsbench report {}",
        script.display(), plan.runs.len(), shards, script.display(), out.display()
    );
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn scaling_cmd(
    mut scenes: Vec<PathBuf>,
    out: PathBuf,
    variant: Option<PathBuf>,
    sets: Vec<String>,
    h_over_l0: Vec<f64>,
    threads: usize,
    budget: f64,
    repeats: usize,
    note: String,
) -> anyhow::Result<()> {
    use mpsbench::harness::{scaling, scaling_report};
    anyhow::ensure!(threads >= 1, "--threads must be at least 1");
    anyhow::ensure!(repeats >= 1, "--repeats must be at least 1");
    if scenes.is_empty() {
        scenes = vec![
            "benchmarks/tank.toml".into(),
            "benchmarks/dam_break.toml".into(),
        ];
    }
    let mut hs = h_over_l0;
    hs.sort_by(f64::total_cmp);
    let base: Vec<RunConfig> = scenes
        .iter()
        .map(|s| RunConfig::load(s, variant.as_deref(), &sets))
        .collect::<Result<_, _>>()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let rss_start = scaling::current_rss_bytes();
    // Ascending N over all scenes, so each point's peak RSS is its own.
    let mut plan: Vec<(RunConfig, f64)> = Vec::new();
    for h in &hs {
        for c in &base {
            plan.push((scaling::at_resolution(c, *h), *h));
        }
    }
    let mut points = Vec::new();
    for (cfg, h) in plan {
        cfg.scene.validate("scaling")?;
        let est = (h * h) as usize; // rough N, for the step count
        let steps = ((budget / est.max(1) as f64) as usize).clamp(3, 200);
        let p = pool.install(|| scaling::measure_best(&cfg, 2, steps, repeats, rss_start));
        note!(
            "{} H/l0 = {h}: N = {}, {} steps, {:.3e} particle-steps/CPU-s, {:.1} PPE it",
            p.scene,
            p.particles,
            p.steps,
            p.particle_steps_per_cpu_second(),
            p.ppe_iterations_mean
        );
        points.push((p, cfg.scene.water_height()));
    }
    points.sort_by(|a, b| (&a.0.scene, a.0.particles).cmp(&(&b.0.scene, b.0.particles)));
    let header = format!(
        "Generated by `mpsbench scaling` ({} thread(s), variant {}, {} timed particle-steps per point after 2 warm-up steps, \
         the fastest of {repeats} repeat(s) from a fresh solver). \
         CPU time is the CPU time of the pool's threads; N counts all particles (fluid, wall, dummy). {note}",
        threads,
        variant
            .as_ref()
            .map(|v| v.display().to_string())
            .unwrap_or("default".into()),
        budget
    );
    scaling_report::write(&out, &points, &header)?;
    say!("wrote {}", out.join("report.md").display());
    Ok(())
}
