//! Checkpoint files: a killed run goes on from its last checkpoint and ends
//! as if it had never stopped (docs/architecture.md, "Checkpoints").
//!
//! A checkpoint is the run's state between two steps, as the time loop
//! hands it to [`crate::run::Observer::checkpoint`] (the solver's
//! [`crate::solver::SolverState`], the loop's sums and series, the scene's
//! accumulators), wrapped with what is needed to pick the run up again:
//! the resolved configuration, the run options that shape its output
//! (frames, reference profile), the build that wrote it, and how much of
//! the streamed `timeseries.csv` and which frames belong to it. The file
//! starts with [`MAGIC`], then the fields in `postcard`'s binary form,
//! which keeps every f64 exactly.
//!
//! A resumed run must be the same program on the same configuration:
//! [`Checkpoint::config`] checks the configuration's hash, and
//! [`Checkpoint::check_build`] the version and commit.

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::config::RunConfig;
use crate::harness::sweep::run_id;

/// The checkpoint's file name in a run's working folder.
pub const FILE: &str = "checkpoint.bin";

/// The first bytes of a checkpoint file.
pub const MAGIC: &[u8] = b"mpsbench checkpoint\n";

/// Layout of [`Checkpoint`]; bumped when it changes.
pub const FORMAT: u32 = 1;

/// Everything a checkpoint file holds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    pub format: u32,
    /// The program version and git commit (if known) that wrote it.
    pub version: String,
    pub commit: Option<String>,
    /// The resolved configuration's hash ([`run_id`]) and the configuration
    /// itself as JSON.
    pub run_id: String,
    pub config_json: String,
    /// Run options that shape the output.
    pub frames: usize,
    pub reference: Option<Vec<(f64, f64)>>,
    pub threads: Option<usize>,
    /// Seconds of wall time between checkpoints (the resumed run keeps it).
    pub every_seconds: f64,
    /// Simulated time and step of the state, for messages.
    pub t: f64,
    pub step: usize,
    /// Bytes of the streamed `timeseries.csv` that the state accounts for
    /// (a killed run may have appended rows after the checkpoint).
    pub timeseries_bytes: u64,
    /// Frames written so far: (t, file name relative to the run folder).
    pub frames_written: Vec<(f64, String)>,
    /// The time loop's state ([`crate::run::RunOptions::resume`]).
    pub state: Vec<u8>,
}

/// Why a checkpoint cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {reason}")]
pub struct CheckpointError {
    pub path: String,
    pub reason: String,
}

/// The commit this binary was built from, when it was built in a checkout.
pub fn build_commit() -> Option<String> {
    option_env!("MPSBENCH_GIT_COMMIT").map(String::from)
}

impl Checkpoint {
    /// The file's bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        out.extend(postcard::to_stdvec(self).expect("a checkpoint serialises to memory"));
        out
    }

    /// Reads a checkpoint from the bytes of [`Checkpoint::encode`]; `path`
    /// names the file in errors.
    pub fn decode(bytes: &[u8], path: &Path) -> Result<Checkpoint, CheckpointError> {
        let err = |reason: String| CheckpointError {
            path: path.display().to_string(),
            reason,
        };
        let body = bytes
            .strip_prefix(MAGIC)
            .ok_or_else(|| err("not an mpsbench checkpoint (no header)".into()))?;
        let c: Checkpoint = postcard::from_bytes(body)
            .map_err(|e| err(format!("damaged or of another format: {e}")))?;
        if c.format != FORMAT {
            return Err(err(format!(
                "checkpoint format {}, this build reads {FORMAT}",
                c.format
            )));
        }
        Ok(c)
    }

    /// Reads and decodes a checkpoint file.
    pub fn read(path: &Path) -> Result<Checkpoint, CheckpointError> {
        let bytes = std::fs::read(path).map_err(|e| CheckpointError {
            path: path.display().to_string(),
            reason: format!("cannot read: {e}"),
        })?;
        Checkpoint::decode(&bytes, path)
    }

    /// The run's configuration, checked against the hash it was saved with.
    pub fn config(&self, path: &Path) -> Result<RunConfig, CheckpointError> {
        let err = |reason: String| CheckpointError {
            path: path.display().to_string(),
            reason,
        };
        let cfg: RunConfig = serde_json::from_str(&self.config_json)
            .map_err(|e| err(format!("its configuration does not parse: {e}")))?;
        let id = run_id(&cfg);
        if id != self.run_id {
            return Err(err(format!(
                "its configuration hashes to {id}, not to the {} it was saved with",
                self.run_id
            )));
        }
        Ok(cfg)
    }

    /// Refuses a checkpoint of another build: the state of one solver does
    /// not continue another's run identically.
    pub fn check_build(&self, path: &Path) -> Result<(), CheckpointError> {
        let here = (env!("CARGO_PKG_VERSION").to_string(), build_commit());
        if (self.version.clone(), self.commit.clone()) != here {
            let show = |v: &str, c: &Option<String>| {
                format!(
                    "mpsbench {v} at commit {}",
                    c.as_deref().map_or("unknown", |c| &c[..c.len().min(7)])
                )
            };
            return Err(CheckpointError {
                path: path.display().to_string(),
                reason: format!(
                    "written by {}, this is {}: resume with the binary that wrote it, or start the run again",
                    show(&self.version, &self.commit),
                    show(&here.0, &here.1)
                ),
            });
        }
        Ok(())
    }
}

/// Writes `bytes` to `dir/FILE` atomically: a reader (or a resume after a
/// kill at any moment) sees the old checkpoint or the new one, never half
/// of one.
pub fn write_atomic(dir: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write as _;
    let tmp = dir.join(format!("{FILE}.tmp"));
    let mut f = std::fs::File::create(&tmp)?;
    f.write_all(bytes)?;
    f.sync_all()?;
    drop(f);
    std::fs::rename(&tmp, dir.join(FILE))
}
