//! Running a sweep: runs in parallel with a thread budget each, one result
//! folder per run under `DIR/runs/<id>/` (written atomically by
//! [`crate::output::RunWriter`]), completed runs skipped (resume), and a
//! deterministic shard of the plan when asked.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use serde_json::json;

use super::sweep::{shard, Plan, PlannedRun};
use crate::checkpoint::{self, Checkpoint};
use crate::output::{self, OutputError};
use crate::run::{run_observed, RunOptions};

/// How to run a sweep.
#[derive(Clone, Copy, Debug)]
pub struct SweepOptions {
    /// Runs at the same time.
    pub jobs: usize,
    /// Cores to share among the jobs (threads per run = max(1, cores / jobs)).
    pub cores: usize,
    /// `Some((k, n))`: only the k-th of n slices (1-based).
    pub shard: Option<(usize, usize)>,
    /// Seconds of wall time between a run's checkpoints (0: none). A run
    /// killed with the sweep goes on from its checkpoint when the sweep is
    /// run again.
    pub checkpoint_every: f64,
}

/// What the runner reports while it works.
#[derive(Clone, Debug)]
pub enum SweepEvent {
    /// The work of this invocation: runs to do, and runs already complete.
    Planned {
        to_run: usize,
        skipped: usize,
    },
    Started {
        id: String,
    },
    /// A killed run's checkpoint that cannot be used (another build, a
    /// damaged file): the run starts again.
    CheckpointDiscarded {
        id: String,
        reason: String,
    },
    /// A run killed earlier goes on from its checkpoint at simulated time t.
    Resumed {
        id: String,
        t: f64,
        step: usize,
    },
    Finished {
        id: String,
        diverged: bool,
        seconds: f64,
    },
    Failed {
        id: String,
        error: String,
    },
}

/// Totals of one invocation.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SweepSummary {
    pub ran: usize,
    pub skipped: usize,
    pub diverged: usize,
    pub failed: usize,
}

/// The result folder of a run.
pub fn run_dir(out: &Path, id: &str) -> PathBuf {
    out.join("runs").join(id)
}

/// Whether a run's results are complete (its folder is renamed into place
/// only after every file was written).
pub fn is_complete(out: &Path, id: &str) -> bool {
    run_dir(out, id).join("metrics.json").is_file()
}

/// The complete runs under `out/runs/` that this plan would not reuse as
/// they are, each with why: not a run of the plan (another configuration),
/// or made by a binary of another commit (`commit`: this binary's, when
/// known). Both would mix into a report unnoticed.
pub fn stale_runs(plan: &Plan, out: &Path, commit: Option<&str>) -> Vec<(String, String)> {
    let Ok(entries) = std::fs::read_dir(out.join("runs")) else {
        return Vec::new();
    };
    let mut stale = Vec::new();
    for e in entries.flatten() {
        let id = e.file_name().to_string_lossy().into_owned();
        if id.starts_with('.') || !is_complete(out, &id) {
            continue;
        }
        if !plan.runs.iter().any(|r| r.id == id) {
            stale.push((id, "not a run of this sweep (another configuration)".into()));
            continue;
        }
        let made = output::read_metrics(&run_dir(out, &id)).ok().and_then(|m| {
            m.get("provenance")?
                .get("git_commit")?
                .as_str()
                .map(String::from)
        });
        match (made, commit) {
            (Some(m), Some(c)) if m != c => stale.push((
                id,
                format!("made at commit {}", m.chars().take(7).collect::<String>()),
            )),
            (None, Some(_)) => stale.push((id, "made by a binary of unknown commit".into())),
            _ => {}
        }
    }
    stale.sort();
    stale
}

/// Removes the stale runs (`--fresh`): only folders this program wrote,
/// its marker listing every file, or, for runs from before the marker, a
/// folder of nothing but the files a sweep run wrote then. Every folder is
/// checked before any is removed, so a refusal removes nothing.
pub fn remove_runs(out: &Path, ids: &[String]) -> Result<(), OutputError> {
    let dirs: Vec<PathBuf> = ids.iter().map(|id| run_dir(out, id)).collect();
    for d in &dirs {
        if output::check_target(d, false).is_err() && !legacy_run(d) {
            return Err(OutputError::NotOurs {
                path: d.clone(),
                reason: "holds files a sweep run does not write; remove it yourself".into(),
            });
        }
    }
    for d in &dirs {
        std::fs::remove_dir_all(d).map_err(output::io(d))?;
    }
    Ok(())
}

/// A run folder written before the marker existed: metrics.json and
/// point.json, and otherwise only the files such a run wrote.
fn legacy_run(d: &Path) -> bool {
    let Ok(entries) = std::fs::read_dir(d) else {
        return false;
    };
    let names: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    let known = |n: &String| {
        [
            "metrics.json",
            "point.json",
            "resolved.toml",
            "timeseries.csv",
        ]
        .contains(&n.as_str())
            || n.ends_with(".svg")
            || n.ends_with(".csv")
    };
    names.iter().any(|n| n == "metrics.json")
        && names.iter().any(|n| n == "point.json")
        && names.iter().all(known)
}

/// The checkpoint a killed run of `r` left under `out`, if it is one this
/// binary can go on from: (its working folder, the checkpoint).
/// `Err` says why a checkpoint that exists cannot be used (the run then
/// starts again and its folder is removed); `Ok(None)`: there is none.
fn resumable(out: &Path, r: &PlannedRun) -> Result<Option<(PathBuf, Checkpoint)>, String> {
    let Ok(work) = output::find_checkpoint(&run_dir(out, &r.id)) else {
        return Ok(None);
    };
    let path = work.join(checkpoint::FILE);
    let ckpt = Checkpoint::read(&path).map_err(|e| e.to_string())?;
    ckpt.check_build(&path).map_err(|e| e.to_string())?;
    if ckpt.run_id != r.id {
        return Err(format!(
            "{}: a checkpoint of run {}",
            path.display(),
            ckpt.run_id
        ));
    }
    Ok(Some((work, ckpt)))
}

/// Removes the working folders (`.ID.running-PID`, see
/// [`output::RunWriter`]) that killed runs left under `runs`: those whose
/// process is gone, except those in `keep` (checkpoints
/// about to be resumed). A live one belongs to a shard running beside this
/// one and is left alone.
fn remove_dead_work_dirs(runs: &Path, keep: &[PathBuf]) {
    let Ok(entries) = std::fs::read_dir(runs) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let pid = name
            .strip_prefix('.')
            .and_then(|n| n.rsplit_once(".running-"))
            .and_then(|(_, pid)| pid.parse::<u32>().ok());
        if let Some(pid) = pid {
            if !output::process_alive(pid) && !keep.contains(&e.path()) {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
}

/// Runs the plan (or its shard) into `out`, skipping completed runs.
pub fn run_sweep(
    plan: &Plan,
    out: &Path,
    opts: SweepOptions,
    events: &(dyn Fn(SweepEvent) + Sync),
) -> Result<SweepSummary, OutputError> {
    let jobs = opts.jobs.max(1);
    let threads = (opts.cores / jobs).max(1);
    let mine: Vec<&PlannedRun> = match opts.shard {
        Some((k, n)) => shard(&plan.runs, k, n),
        None => plan.runs.iter().collect(),
    };
    std::fs::create_dir_all(out.join("runs")).map_err(output::io(out))?;
    let todo: Vec<&PlannedRun> = mine
        .iter()
        .copied()
        .filter(|r| !is_complete(out, &r.id))
        .collect();
    let resumes: Vec<Option<(PathBuf, Checkpoint)>> = todo
        .iter()
        .map(|r| {
            resumable(out, r).unwrap_or_else(|reason| {
                events(SweepEvent::CheckpointDiscarded {
                    id: r.id.clone(),
                    reason,
                });
                None
            })
        })
        .collect();
    let keep: Vec<PathBuf> = resumes.iter().flatten().map(|(w, _)| w.clone()).collect();
    remove_dead_work_dirs(&out.join("runs"), &keep);
    let skipped = mine.len() - todo.len();
    events(SweepEvent::Planned {
        to_run: todo.len(),
        skipped,
    });
    let (diverged, failed) = (AtomicUsize::new(0), AtomicUsize::new(0));
    // Plain worker threads pulling the next run: a rayon pool here would let
    // a waiting worker start further runs while its run's own pool works,
    // breaking the `jobs` budget (observed: 18 runs at once with --jobs 2).
    let next = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..jobs.min(todo.len()) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(r) = todo.get(k) else { break };
                let resume = resumes[k].as_ref();
                events(SweepEvent::Started { id: r.id.clone() });
                if let Some((_, c)) = resume {
                    events(SweepEvent::Resumed {
                        id: r.id.clone(),
                        t: c.t,
                        step: c.step,
                    });
                }
                let start = Instant::now();
                let result = run_one(r, out, threads, opts.checkpoint_every, resume);
                match result {
                    Ok(d) => {
                        if d {
                            diverged.fetch_add(1, Ordering::Relaxed);
                        }
                        events(SweepEvent::Finished {
                            id: r.id.clone(),
                            diverged: d,
                            seconds: start.elapsed().as_secs_f64(),
                        });
                    }
                    Err(error) => {
                        failed.fetch_add(1, Ordering::Relaxed);
                        events(SweepEvent::Failed {
                            id: r.id.clone(),
                            error,
                        });
                    }
                }
            });
        }
    });
    Ok(SweepSummary {
        ran: todo.len(),
        skipped,
        diverged: diverged.into_inner(),
        failed: failed.into_inner(),
    })
}

/// One run of a sweep into `DIR/runs/<id>/`, its time series streamed
/// there as it goes, from a killed run's checkpoint when `resume` has one;
/// `Ok(diverged)`.
fn run_one(
    r: &PlannedRun,
    out: &Path,
    threads: usize,
    checkpoint_every: f64,
    resume: Option<&(PathBuf, Checkpoint)>,
) -> Result<bool, String> {
    let dir = run_dir(out, &r.id);
    let mut writer = match resume {
        Some((work, c)) => output::RunWriter::resume(&dir, false, work, c),
        None => output::RunWriter::create(&dir, false),
    }
    .map_err(|e| e.to_string())?;
    let opts = RunOptions {
        threads: Some(threads),
        frames: 0,
        reference: None,
        resume: resume.map(|(_, c)| c.state.as_slice()),
    };
    if checkpoint_every > 0.0 {
        writer.checkpoint_every(checkpoint_every, &r.config, &opts);
    }
    let mut o = run_observed(&r.config, opts, &mut writer).map_err(|e| e.to_string())?;
    let point: serde_json::Map<String, serde_json::Value> = r
        .point
        .iter()
        .map(|(k, v)| {
            (
                k.clone(),
                serde_json::to_value(v).unwrap_or(serde_json::Value::Null),
            )
        })
        .collect();
    let info = json!({
        "id": r.id,
        "scene_file": r.scene_file.display().to_string(),
        "point": point,
    });
    o.figures
        .push(("point.json".into(), format!("{:#}\n", info)));
    o.run_metrics.insert("run_id".into(), json!(r.id));
    writer.finish(&r.config, &o).map_err(|e| e.to_string())?;
    Ok(o.divergence.is_some())
}

/// An sbatch job-array script that runs shard `$SLURM_ARRAY_TASK_ID` of `n`
/// of the sweep into `out` (all shards share the folder; `report` merges).
pub fn slurm_script(sweep: &Path, out: &Path, n: usize, cores: usize) -> String {
    format!(
        "#!/bin/bash\n\
         # Generated by mpsbench {version}: one array task per shard of {sweep}.\n\
         # Submit with: sbatch {script}\n\
         # Then, when all tasks are done: mpsbench report {out}\n\
         #SBATCH --job-name=mpsbench-sweep\n\
         #SBATCH --array=1-{n}\n\
         #SBATCH --cpus-per-task={cores}\n\
         #SBATCH --output={out}/slurm-%A_%a.log\n\
         set -euo pipefail\n\
         mpsbench sweep {sweep} --out {out} --jobs 1 --shard ${{SLURM_ARRAY_TASK_ID}}/{n}\n",
        version = env!("CARGO_PKG_VERSION"),
        sweep = sweep.display(),
        out = out.display(),
        script = out.join("sweep.sbatch").display(),
    )
}
