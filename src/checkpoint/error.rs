//! Typed errors of reading and writing checkpoints.
use std::path::PathBuf;

/// Everything that can go wrong with a checkpoint, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// Reading or writing failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The file does not start with the checkpoint magic.
    #[error("{path} is not a deoc-harness checkpoint (it does not start with DEOC-CKPT)")]
    NotCheckpoint {
        /// The file.
        path: PathBuf,
    },
    /// The file ends early (a write was cut off, or the file was copied incompletely).
    #[error("{path} is truncated: {what}")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// What is missing.
        what: String,
    },
    /// The checksum does not match: the file is corrupt.
    #[error("{path} is corrupt: its CRC-32 is {found:08x} but the file says {expected:08x}")]
    Checksum {
        /// The file.
        path: PathBuf,
        /// Stored checksum.
        expected: u32,
        /// Computed checksum.
        found: u32,
    },
    /// Written by another format version.
    #[error("{path} has checkpoint format version {found}; this build reads version {supported} only (resume it with the version of deoc-harness that wrote it, crate {crate_version})")]
    FormatVersion {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u32,
        /// The version this build reads.
        supported: u32,
        /// Crate version that wrote it.
        crate_version: String,
    },
    /// The header or payload does not decode.
    #[error("{path}: cannot decode the {part}: {reason}")]
    Decode {
        /// The file.
        path: PathBuf,
        /// "header" or "payload".
        part: &'static str,
        /// The decoder's message.
        reason: String,
    },
    /// The checkpoint belongs to a run with other settings.
    #[error("{path} was written by a run with other settings (config hash {found}, this run {expected}); refusing to resume. Differences (checkpoint -> this run):\n  {}\nResume with the checkpoint's settings, or start a new run in another --out folder.", differences.join("\n  "))]
    ConfigMismatch {
        /// The file.
        path: PathBuf,
        /// This run's hash.
        expected: String,
        /// The checkpoint's hash.
        found: String,
        /// Differing settings.
        differences: Vec<String>,
    },
    /// No checkpoint in the folder.
    #[error("no checkpoint (*.ckpt) in {dir}; nothing to resume (drop --resume to start a new run)")]
    NoCheckpoint {
        /// The folder.
        dir: PathBuf,
    },
    /// Several runs' checkpoints in one folder.
    #[error("{dir} holds checkpoints of {} runs ({}); resume needs a folder with one run: move the others, or give each run its own --out folder", candidates.len(), candidates.join(", "))]
    Ambiguous {
        /// The folder.
        dir: PathBuf,
        /// The run stems found.
        candidates: Vec<String>,
    },
    /// Both the latest and the previous checkpoint are unreadable.
    #[error("no readable checkpoint for {stem} in {dir}: latest: {latest}; previous: {previous}. The run cannot continue: to make it again from the start, move {dir} away (its log stays readable there) and run the same command")]
    NoneReadable {
        /// The folder.
        dir: PathBuf,
        /// The run stem.
        stem: String,
        /// Why the latest failed.
        latest: Box<CheckpointError>,
        /// Why the previous failed (or that there is none).
        previous: String,
    },
}
