//! Writing a run's results: `resolved.toml`, `metrics.json`,
//! `timeseries.csv`, the ParaView frames and the SVG figures.
//!
//! A [`RunWriter`] works in a folder beside the target,
//! `.NAME.running-PID/`: the time series and the frames are streamed there
//! as the run makes them (a running job can be looked at, a killed one
//! leaves what it had), and when the run ends the folder is renamed into
//! place, so the target itself never holds a half-written result.
//!
//! A folder is replaced only when this program wrote it: the marker file
//! [`MARKER`] lists the program, its version, the run's config hash and
//! every file written. A folder without the marker, or holding a file the
//! marker does not list, is refused unless the caller forces it.

use serde::{Deserialize, Serialize};
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::checkpoint::{self, Checkpoint};
use crate::config::RunConfig;
use crate::run::{Observer, Progress, RunOptions, RunOutput};
use crate::vtu::Frame;

/// The marker file of a result folder.
pub const MARKER: &str = ".mpsbench-run.json";

/// Error while writing results.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The reason is the message's last part (not a `source`, so that a
    /// printed error chain does not repeat it).
    #[error("{path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{path}: {reason}; refusing to replace it (choose another --out, or pass --force to replace the folder and everything in it)")]
    NotOurs { path: PathBuf, reason: String },
    #[error("{path}: {message}")]
    Format { path: PathBuf, message: String },
    /// The run ended but its folder could not be finished or moved into
    /// place; what it wrote is kept, renamed, rather than thrown away.
    #[error("{error}; the run's results so far are kept in {kept}")]
    Kept {
        error: Box<OutputError>,
        kept: PathBuf,
    },
}

/// Maps an I/O error to [`OutputError::Io`] naming `path`.
pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |error| OutputError::Io {
        path: path.to_path_buf(),
        error,
    }
}

/// What [`MARKER`] holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// Always "mpsbench".
    pub program: String,
    pub version: String,
    /// The hash of the resolved configuration (the sweep's run id).
    pub config_hash: String,
    /// Every file written, relative to the folder, `/`-separated.
    pub files: Vec<String>,
}

impl Marker {
    /// Reads the marker of `dir`, if it has a valid one.
    pub fn read(dir: &Path) -> Option<Marker> {
        let text = fs::read_to_string(dir.join(MARKER)).ok()?;
        serde_json::from_str::<Marker>(&text)
            .ok()
            .filter(|m| m.program == "mpsbench")
    }
}

/// Every file under `dir`, relative and `/`-separated, sorted.
fn files_under(dir: &Path) -> Result<Vec<String>, OutputError> {
    let mut out = Vec::new();
    let mut stack = vec![PathBuf::new()];
    while let Some(rel) = stack.pop() {
        let here = dir.join(&rel);
        for e in fs::read_dir(&here).map_err(io(&here))? {
            let e = e.map_err(io(&here))?;
            let r = rel.join(e.file_name());
            if e.file_type().map_err(io(&here))?.is_dir() {
                stack.push(r);
            } else {
                let parts: Vec<String> = r
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                out.push(parts.join("/"));
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Whether `dir` may be written: absent, empty, or a result folder this
/// program wrote (its marker lists every file in it). `force` skips the
/// check. Nothing is touched either way.
pub fn check_target(dir: &Path, force: bool) -> Result<(), OutputError> {
    if force || !dir.exists() {
        return Ok(());
    }
    if !dir.is_dir() {
        return Err(OutputError::NotOurs {
            path: dir.into(),
            reason: "exists and is not a folder".into(),
        });
    }
    let files = files_under(dir)?;
    if files.is_empty() {
        return Ok(());
    }
    let not_ours = |reason: String| OutputError::NotOurs {
        path: dir.into(),
        reason,
    };
    let Some(marker) = Marker::read(dir) else {
        return Err(not_ours(format!(
            "holds files but no {MARKER}, so mpsbench did not write it"
        )));
    };
    match files
        .iter()
        .find(|f| *f != MARKER && !marker.files.contains(f))
    {
        Some(f) => Err(not_ours(format!("holds {f}, which mpsbench did not write"))),
        None => Ok(()),
    }
}

/// Writes one run's results: opened before the run (the target is checked
/// then, so a refused folder costs no simulation), fed rows and frames as
/// they come ([`Observer`]), finished with [`RunWriter::finish`]. Dropped
/// unfinished (an error), it removes its working folder.
pub struct RunWriter {
    dir: PathBuf,
    work: PathBuf,
    files: Vec<String>,
    timeseries: Option<fs::File>,
    frames: Vec<(f64, String)>,
    /// Bytes of the streamed `timeseries.csv` so far.
    timeseries_bytes: u64,
    /// The first error of a streamed write, reported by `finish`.
    error: Option<OutputError>,
    force: bool,
    finished: bool,
    checkpoints: Option<Checkpointing>,
}

/// When the writer keeps a checkpoint, and the checkpoint's fields that do
/// not change during the run.
struct Checkpointing {
    every: std::time::Duration,
    last: std::time::Instant,
    meta: Checkpoint,
}

impl RunWriter {
    /// Checks `dir` ([`check_target`]) and makes the working folder beside it.
    pub fn create(dir: &Path, force: bool) -> Result<Self, OutputError> {
        // A target without a last name (".", "..", "x/..") would put the
        // working folder inside itself.
        let name = match dir.components().next_back() {
            Some(std::path::Component::Normal(n)) => n.to_string_lossy().into_owned(),
            _ => {
                return Err(OutputError::NotOurs {
                    path: dir.into(),
                    reason: "does not end in a folder name (use e.g. --out results/run1)".into(),
                })
            }
        };
        check_target(dir, force)?;
        let parent = dir
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        fs::create_dir_all(parent).map_err(io(parent))?;
        let work = parent.join(format!(".{name}.running-{}", std::process::id()));
        if work.exists() {
            fs::remove_dir_all(&work).map_err(io(&work))?;
        }
        // Errors name the folder asked for, not the working folder.
        fs::create_dir_all(&work).map_err(|error| OutputError::Io {
            path: dir.into(),
            error,
        })?;
        Ok(RunWriter {
            dir: dir.into(),
            work,
            files: Vec::new(),
            timeseries: None,
            frames: Vec::new(),
            timeseries_bytes: 0,
            error: None,
            force,
            finished: false,
            checkpoints: None,
        })
    }

    /// Keeps a checkpoint ([`checkpoint::FILE`] in the working folder,
    /// replaced atomically) every `seconds` of wall time, from which
    /// [`RunWriter::resume`] goes on after a kill. `cfg` and `opts` are the
    /// run's; `seconds` > 0.
    pub fn checkpoint_every(&mut self, seconds: f64, cfg: &RunConfig, opts: &RunOptions) {
        let meta = Checkpoint {
            format: checkpoint::FORMAT,
            version: env!("CARGO_PKG_VERSION").into(),
            commit: checkpoint::build_commit(),
            run_id: crate::harness::sweep::run_id(cfg),
            config_json: serde_json::to_string(cfg).expect("a configuration serialises"),
            frames: opts.frames,
            reference: opts.reference.map(<[_]>::to_vec),
            threads: opts.threads,
            every_seconds: seconds,
            t: 0.0,
            step: 0,
            timeseries_bytes: 0,
            frames_written: Vec::new(),
            state: Vec::new(),
        };
        self.checkpoints = Some(Checkpointing {
            every: std::time::Duration::from_secs_f64(seconds),
            last: std::time::Instant::now(),
            meta,
        });
    }

    /// Takes over the working folder `work` of a killed run of `dir`
    /// (see [`find_checkpoint`]) whose checkpoint is `ckpt`: renames it to
    /// this process's, cuts the streamed series back to the rows the
    /// checkpoint accounts for, and goes on writing there. `dir` is checked
    /// as [`RunWriter::create`] checks it.
    pub fn resume(
        dir: &Path,
        force: bool,
        work: &Path,
        ckpt: &Checkpoint,
    ) -> Result<Self, OutputError> {
        let mut w = RunWriter::create(dir, force)?;
        fs::remove_dir_all(&w.work).map_err(io(&w.work))?;
        fs::rename(work, &w.work).map_err(io(work))?;
        let ts = w.work.join("timeseries.csv");
        if ckpt.timeseries_bytes > 0 {
            // Rows after the checkpoint go; new ones are appended.
            let f = fs::OpenOptions::new()
                .append(true)
                .open(&ts)
                .map_err(io(&ts))?;
            f.set_len(ckpt.timeseries_bytes).map_err(io(&ts))?;
            w.timeseries = Some(f);
        } else if ts.exists() {
            fs::remove_file(&ts).map_err(io(&ts))?;
        }
        w.timeseries_bytes = ckpt.timeseries_bytes;
        w.frames = ckpt.frames_written.clone();
        Ok(w)
    }

    /// The folder the results go to while the run goes.
    pub fn working_dir(&self) -> &Path {
        &self.work
    }

    fn keep_error(&mut self, r: Result<(), OutputError>) {
        if let (Err(e), None) = (r, &self.error) {
            self.error = Some(e);
        }
    }

    fn append_row(&mut self, header: &[String], row: &[f64]) -> Result<(), OutputError> {
        let p = self.work.join("timeseries.csv");
        if self.timeseries.is_none() {
            let mut f = fs::File::create(&p).map_err(io(&p))?;
            let head = csv_line(header);
            f.write_all(head.as_bytes()).map_err(io(&p))?;
            self.timeseries_bytes = head.len() as u64;
            self.timeseries = Some(f);
        }
        let line = csv_line(row.iter().map(|v| format!("{v:.9e}")));
        let f = self.timeseries.as_mut().expect("opened above");
        f.write_all(line.as_bytes()).map_err(io(&p))?;
        self.timeseries_bytes += line.len() as u64;
        Ok(())
    }

    fn write_checkpoint(&mut self, at: Progress, state: &[u8]) -> Result<(), OutputError> {
        let Some(c) = &mut self.checkpoints else {
            return Ok(());
        };
        c.last = std::time::Instant::now();
        let ckpt = Checkpoint {
            t: at.t,
            step: at.step,
            timeseries_bytes: self.timeseries_bytes,
            frames_written: self.frames.clone(),
            state: state.to_vec(),
            ..c.meta.clone()
        };
        checkpoint::write_atomic(&self.work, &ckpt.encode()).map_err(io(&self.work))
    }

    fn write_frame(&mut self, frame: &Frame) -> Result<(), OutputError> {
        let fdir = self.work.join("frames");
        fs::create_dir_all(&fdir).map_err(io(&fdir))?;
        let name = format!("frames/frame_{:04}.vtu", self.frames.len());
        let p = self.work.join(&name);
        fs::write(&p, crate::vtu::vtu(frame)).map_err(io(&p))?;
        self.frames.push((frame.t, name));
        Ok(())
    }

    /// Writes the rest (`resolved.toml`, `metrics.json`, the whole time
    /// series again, frames not streamed, figures, the marker) and moves the
    /// folder into place, replacing an earlier result there.
    pub fn finish(mut self, cfg: &RunConfig, out: &RunOutput) -> Result<(), OutputError> {
        match self.complete(cfg, out) {
            Ok(()) => Ok(()),
            Err(error) => {
                // Keep what the run wrote (hours of work, perhaps) under a
                // name of its own, next to the target, instead of deleting it.
                let kept = PathBuf::from(
                    self.work
                        .display()
                        .to_string()
                        .replace(".running-", ".failed-"),
                );
                if self.work.exists() && fs::rename(&self.work, &kept).is_ok() {
                    self.finished = true;
                    return Err(OutputError::Kept {
                        error: Box::new(error),
                        kept,
                    });
                }
                Err(error)
            }
        }
    }

    fn complete(&mut self, cfg: &RunConfig, out: &RunOutput) -> Result<(), OutputError> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.timeseries = None;
        // A finished run needs no checkpoint; its folder holds results only.
        for name in [
            checkpoint::FILE.to_string(),
            format!("{}.tmp", checkpoint::FILE),
        ] {
            let p = self.work.join(name);
            if p.exists() {
                fs::remove_file(&p).map_err(io(&p))?;
            }
        }
        for f in &out.frames {
            self.write_frame(f)?;
        }
        let work = self.work.clone();
        write_files(&work, cfg, out, &self.frames, &mut self.files)?;
        let marker = Marker {
            program: "mpsbench".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            config_hash: crate::harness::sweep::run_id(cfg),
            files: self.files.clone(),
        };
        let p = work.join(MARKER);
        let text = serde_json::to_string_pretty(&marker).map_err(|e| OutputError::Format {
            path: p.clone(),
            message: e.to_string(),
        })?;
        fs::write(&p, text + "\n").map_err(io(&p))?;
        // Checked again: somebody may have put a file there during the run.
        check_target(&self.dir, self.force)?;
        if self.dir.exists() {
            // Set the old folder aside first (a name of this process's own,
            // so no leftover can block it), move the new one in, and put the
            // old one back if that fails.
            let old = PathBuf::from(format!("{}.old", work.display()));
            fs::rename(&self.dir, &old).map_err(io(&self.dir))?;
            if let Err(e) = fs::rename(&work, &self.dir) {
                let _ = fs::rename(&old, &self.dir);
                return Err(io(&self.dir)(e));
            }
            fs::remove_dir_all(&old).map_err(io(&old))?;
        } else {
            fs::rename(&work, &self.dir).map_err(io(&self.dir))?;
        }
        self.finished = true;
        Ok(())
    }
}

impl Drop for RunWriter {
    fn drop(&mut self) {
        if !self.finished {
            let _ = fs::remove_dir_all(&self.work);
        }
    }
}

impl Observer for RunWriter {
    fn sample(&mut self, header: &[String], row: &[f64]) {
        let r = self.append_row(header, row);
        self.keep_error(r);
    }

    fn frame(&mut self, frame: &Frame) -> bool {
        let r = self.write_frame(frame);
        let ok = r.is_ok();
        self.keep_error(r);
        ok
    }

    fn checkpoint_due(&mut self) -> bool {
        self.checkpoints
            .as_ref()
            .is_some_and(|c| c.last.elapsed() >= c.every)
    }

    fn checkpoint(&mut self, at: Progress, state: &[u8]) {
        let r = self.write_checkpoint(at, state);
        self.keep_error(r);
    }
}

/// Whether process `pid` is running: it has a /proc entry and is not a
/// zombie (killed, not yet reaped by its parent).
pub fn process_alive(pid: u32) -> bool {
    match fs::read_to_string(format!("/proc/{pid}/stat")) {
        // The state follows the command name in parentheses.
        Ok(stat) => stat
            .rsplit_once(')')
            .and_then(|(_, rest)| rest.split_whitespace().next())
            .is_some_and(|state| !matches!(state, "Z" | "X")),
        Err(_) => false,
    }
}

/// The working folder of a stopped run of `dir` that left a checkpoint:
/// `.NAME.running-PID/` beside `dir` whose process is gone (no /proc/PID),
/// the newest when there are several. Refuses when a live process holds
/// the only ones (the run is still going).
pub fn find_checkpoint(dir: &Path) -> Result<PathBuf, OutputError> {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let prefix = format!(".{name}.running-");
    let mut dead = Vec::new();
    let mut live = Vec::new();
    if let Ok(entries) = fs::read_dir(parent) {
        for e in entries.flatten() {
            let file = e.file_name().to_string_lossy().into_owned();
            let Some(pid) = file
                .strip_prefix(&prefix)
                .and_then(|p| p.parse::<u32>().ok())
            else {
                continue;
            };
            let ck = e.path().join(checkpoint::FILE);
            let Ok(modified) = fs::metadata(&ck).and_then(|m| m.modified()) else {
                continue;
            };
            let alive = pid != std::process::id() && process_alive(pid);
            if alive {
                live.push(pid);
            } else {
                dead.push((modified, e.path()));
            }
        }
    }
    dead.sort();
    match dead.pop() {
        Some((_, p)) => Ok(p),
        None if !live.is_empty() => Err(OutputError::Format {
            path: dir.into(),
            message: format!(
                "its run is still going (process {}); resume it once it has stopped",
                live[0]
            ),
        }),
        None => Err(OutputError::Format {
            path: dir.into(),
            message: format!(
                "no checkpoint to resume from: no {prefix}PID/{} beside it (a run keeps one with --checkpoint-every SECONDS)",
                checkpoint::FILE
            ),
        }),
    }
}

/// A [`RunWriter`] plus a progress callback: the observer a caller hands
/// to [`crate::run::run_observed`].
pub struct Streaming<'a, F: FnMut(Progress) + Send> {
    pub writer: &'a mut RunWriter,
    pub progress: F,
}

impl<F: FnMut(Progress) + Send> Observer for Streaming<'_, F> {
    fn progress(&mut self, p: Progress) {
        (self.progress)(p)
    }
    fn sample(&mut self, header: &[String], row: &[f64]) {
        self.writer.sample(header, row)
    }
    fn frame(&mut self, frame: &Frame) -> bool {
        self.writer.frame(frame)
    }
    fn checkpoint_due(&mut self) -> bool {
        self.writer.checkpoint_due()
    }
    fn checkpoint(&mut self, at: Progress, state: &[u8]) {
        self.writer.checkpoint(at, state)
    }
}

/// Writes the files of a finished run into `dir`, naming each in `files`.
fn write_files(
    dir: &Path,
    cfg: &RunConfig,
    out: &RunOutput,
    frames: &[(f64, String)],
    files: &mut Vec<String>,
) -> Result<(), OutputError> {
    let mut put = |name: &str, text: &str| -> Result<(), OutputError> {
        let p = dir.join(name);
        fs::write(&p, text).map_err(io(&p))?;
        files.push(name.to_string());
        Ok(())
    };
    let mut resolved = cfg.to_toml();
    let mut sources = toml::Table::new();
    sources.insert(
        "scene_file".into(),
        cfg.scene_file.display().to_string().into(),
    );
    if let Some(v) = &cfg.variant_file {
        sources.insert("variant_file".into(), v.display().to_string().into());
    }
    resolved.insert("source".into(), toml::Value::Table(sources));
    // Where each variant value came from: default < scene [variant] <
    // variant file < --set.
    let origins: toml::Table = cfg
        .variant_sources
        .iter()
        .map(|(k, v)| (k.clone(), toml::Value::String(v.clone())))
        .collect();
    resolved.insert("variant_source".into(), toml::Value::Table(origins));
    let text = toml::to_string_pretty(&resolved).map_err(|e| OutputError::Format {
        path: dir.join("resolved.toml"),
        message: e.to_string(),
    })?;
    put("resolved.toml", &text)?;

    let json = serde_json::to_string_pretty(&out.metrics()).map_err(|e| OutputError::Format {
        path: dir.join("metrics.json"),
        message: e.to_string(),
    })?;
    put("metrics.json", &(json + "\n"))?;

    // The whole series again (the streamed copy may lack nothing, but this
    // one is the run's own record, written in one go).
    let mut csv = csv_line(&out.timeseries.header);
    for row in &out.timeseries.rows {
        csv += &csv_line(row.iter().map(|v| format!("{v:.9e}")));
    }
    put("timeseries.csv", &csv)?;

    if !frames.is_empty() {
        files.extend(frames.iter().map(|(_, name)| name.clone()));
        let pvd = crate::vtu::pvd(frames);
        let p = dir.join("frames.pvd");
        fs::write(&p, pvd).map_err(io(&p))?;
        files.push("frames.pvd".into());
    }
    for (name, text) in out.figures.iter().chain(&out.files) {
        let p = dir.join(name);
        fs::write(&p, text).map_err(io(&p))?;
        files.push(name.clone());
    }
    Ok(())
}

/// Reads `metrics.json` of each result folder.
pub fn read_metrics(dir: &Path) -> Result<serde_json::Map<String, serde_json::Value>, OutputError> {
    let p = dir.join("metrics.json");
    let text = fs::read_to_string(&p).map_err(io(&p))?;
    serde_json::from_str(&text).map_err(|e| OutputError::Format {
        path: p.clone(),
        message: e.to_string(),
    })
}

/// Whether two keys differ by at most one inserted, deleted or changed
/// character (the typos worth a suggestion).
fn close(a: &str, b: &str) -> bool {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let (s, l) = if a.len() <= b.len() { (a, b) } else { (b, a) };
    if l.len() - s.len() > 1 {
        return false;
    }
    let i = s.iter().zip(&l).take_while(|(x, y)| x == y).count();
    if s.len() == l.len() {
        // One changed character at i.
        s[i..].iter().skip(1).eq(l[i..].iter().skip(1))
    } else {
        // One inserted character at i.
        s[i..].iter().eq(l[i + 1..].iter())
    }
}

/// The value of `key` in a run's metrics: the key itself, or for
/// `FAMILY.NAME` the entry NAME of the per-probe map FAMILY
/// (`probe_peak_star.S1`).
fn lookup<'a>(
    m: &'a serde_json::Map<String, serde_json::Value>,
    key: &str,
) -> Option<&'a serde_json::Value> {
    m.get(key).or_else(|| {
        let (family, name) = key.split_once('.')?;
        m.get(family)?.as_object()?.get(name)
    })
}

/// A run's metrics, with the sweep point's axis values (`point.json` of a
/// sweep's run folder) added where the metrics lack the key.
fn read_table_row(dir: &Path) -> Result<serde_json::Map<String, serde_json::Value>, OutputError> {
    let mut m = read_metrics(dir)?;
    let p = dir.join("point.json");
    if let Ok(text) = fs::read_to_string(&p) {
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| OutputError::Format {
                path: p.clone(),
                message: e.to_string(),
            })?;
        if let Some(point) = v.get("point").and_then(|x| x.as_object()) {
            for (k, x) in point {
                m.entry(k.clone()).or_insert_with(|| x.clone());
            }
        }
    }
    Ok(m)
}

/// A markdown table with one row per result folder and one column per key
/// (numbers to 4 significant digits; missing values as "-"). A key is a
/// metric, `FAMILY.NAME` for one probe of a per-probe metric, or an axis
/// of the folder's sweep point.
pub fn markdown_table(dirs: &[PathBuf], keys: &[String]) -> Result<String, OutputError> {
    let mut s = format!(
        "| run | {} |\n|---|{}\n",
        keys.join(" | "),
        "---|".repeat(keys.len())
    );
    let all: Vec<_> = dirs
        .iter()
        .map(|d| read_table_row(d))
        .collect::<Result<_, _>>()?;
    // A key no folder has is a typo, not a missing value.
    if let Some(k) = keys
        .iter()
        .find(|k| all.iter().all(|m| lookup(m, k).is_none()))
    {
        let mut known: Vec<&String> = all.iter().flat_map(|m| m.keys()).collect();
        known.sort();
        known.dedup();
        let like: Vec<&&String> = known
            .iter()
            .filter(|c| c.contains(k.as_str()) || k.contains(c.as_str()) || close(c, k))
            .collect();
        return Err(OutputError::Format {
            path: dirs
                .first()
                .map(|d| d.join("metrics.json"))
                .unwrap_or_default(),
            message: format!(
                "--keys: `{k}` is in no metrics.json given{}",
                if like.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; did you mean {}?",
                        like.iter()
                            .map(|c| format!("`{c}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                }
            ),
        });
    }
    for (d, m) in dirs.iter().zip(&all) {
        let name = d
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let cells: Vec<String> = keys
            .iter()
            .map(|k| match lookup(m, k) {
                Some(serde_json::Value::Number(n)) => match n.as_f64() {
                    Some(v) if n.is_f64() => format!("{v:.4}"),
                    _ => n.to_string(),
                },
                Some(serde_json::Value::Null) | None => "-".into(),
                Some(serde_json::Value::String(v)) => v.clone(),
                Some(v) => v.to_string(),
            })
            .collect();
        s.push_str(&format!("| {name} | {} |\n", cells.join(" | ")));
    }
    Ok(s)
}

/// One line of `timeseries.csv`, its newline included, written by the csv
/// crate (a field with a comma or a quote would be quoted).
fn csv_line<S: AsRef<[u8]>>(fields: impl IntoIterator<Item = S>) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(fields).expect("a CSV row writes to memory");
    String::from_utf8_lossy(&w.into_inner().expect("a CSV flushes to memory")).into_owned()
}
