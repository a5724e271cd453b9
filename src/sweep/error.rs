//! Typed errors of experiment files, sweeps and Slurm submission.
use std::path::PathBuf;

/// Where in an experiment file something is.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FilePos {
    /// The file.
    pub file: PathBuf,
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub column: usize,
}

impl std::fmt::Display for FilePos {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.column)
    }
}

/// Exit code of `sweep exec` when another live process holds the run's lock (`EX_CANTCREAT` of
/// sysexits.h: the lock cannot be created): the run is running elsewhere, nothing failed.
pub const EXIT_HELD_ELSEWHERE: u8 = 73;

/// Exit code of `sweep exec` when the disk is full (`EX_IOERR`): the run stopped at its last
/// checkpoint and resumes once space is free.
pub const EXIT_NO_SPACE: u8 = 74;

/// Everything that can be wrong with an experiment or go wrong in a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The file cannot be read.
    #[error("cannot read experiment file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax or structure (unknown top-level key, wrong type).
    #[error("{path}: {message}")]
    Toml {
        /// The file.
        path: PathBuf,
        /// The TOML parser's message (with line and column).
        message: String,
    },
    /// A value or key is not valid; `at` says where.
    #[error("{at}: {key}: {reason}")]
    Invalid {
        /// Where.
        at: FilePos,
        /// The key.
        key: String,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// A run's configuration is refused (e.g. τ for PPO).
    #[error("{file}: run {run}: {reason}{}", if settings.is_empty() { String::new() } else { format!(" (its settings: {})", settings.join(", ")) })]
    BadRun {
        /// The experiment file.
        file: PathBuf,
        /// The run's name.
        run: String,
        /// Why.
        reason: String,
        /// The settings applied to the run, with their lines.
        settings: Vec<String>,
    },
    /// An I/O error in a sweep folder.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// No run of that name in the experiment.
    #[error("the experiment {experiment} has no run {run:?} (`mujoco-train sweep status` lists them)")]
    UnknownRun {
        /// The experiment.
        experiment: String,
        /// The name given.
        run: String,
    },
    /// Another process holds the run's lock.
    #[error("run {run} is already running (pid {pid} on {host}, lock {lock}); two sweeps never run the same run at once")]
    Locked {
        /// The run.
        run: String,
        /// The holder's pid.
        pid: u32,
        /// The holder's host.
        host: String,
        /// The lock file.
        lock: PathBuf,
    },
    /// A folder that is neither an experiment file nor a sweep folder.
    #[error("{path} is not an experiment file (.toml) nor a sweep folder (one with experiment.toml) nor a four-rooms output folder (one with fourrooms-*.record.mcap)")]
    NotASweep {
        /// The path given.
        path: PathBuf,
    },
    /// A Slurm command failed or is missing.
    #[error("{command}: {reason}")]
    Slurm {
        /// The command.
        command: String,
        /// What happened (and what to install or check).
        reason: String,
    },
    /// The run itself failed (its log and checkpoint keep what was done).
    #[error("run {run}: {source}")]
    Run {
        /// The run.
        run: String,
        /// The training error.
        #[source]
        source: Box<crate::train::RunError>,
    },
    /// A run's compact record could not be written (its full log stays as it is).
    #[error("run {run}: cannot write its compact record: {reason}")]
    Record {
        /// The run.
        run: String,
        /// The reader's or writer's error.
        reason: String,
    },
    /// A results folder holds a record of this run made with other settings.
    #[error("run {run}: its record {path} was made with other settings ({differences}); move it away, or run the experiment file it was made from (the results folder's experiment.toml)")]
    RecordDiffers {
        /// The run.
        run: String,
        /// The record.
        path: PathBuf,
        /// `key: ours here, theirs in the record` per differing setting.
        differences: String,
    },
    /// The disk (or the quota) is full: the run stopped at its last checkpoint and resumes once
    /// space is free.
    #[error("run {run} stopped because the disk is full: {source}. It is resumable: free space (its stray temporary files are already gone), then start it again (`mujoco-train sweep run` or `sweep slurm`), and it continues from its last checkpoint")]
    NoSpace {
        /// The run.
        run: String,
        /// The training error (naming the file that could not be written).
        #[source]
        source: Box<crate::train::RunError>,
    },
    /// Runs of a local sweep failed (each run's error is in its `stderr.log`).
    #[error("{} runs failed: {} (see their stderr.log; --retry-failed runs them again){}", runs.len(), runs.join(", "), if *resumable > 0 { format!("; {resumable} other runs were stopped and resume when the sweep runs again") } else { String::new() })]
    RunsFailed {
        /// The failed runs.
        runs: Vec<String>,
        /// Runs stopped or not started, which resume when the sweep runs again.
        resumable: usize,
    },
    /// A child process could not be started.
    #[error("cannot start {program}: {source}")]
    Spawn {
        /// The program.
        program: String,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
}

impl SweepError {
    /// The exit code of a process that ends with this error, where it is not the usual 1: the run
    /// is held elsewhere ([`EXIT_HELD_ELSEWHERE`]) or stopped by a full disk ([`EXIT_NO_SPACE`]).
    pub fn exit_code(&self) -> Option<u8> {
        match self {
            SweepError::Locked { .. } => Some(EXIT_HELD_ELSEWHERE),
            SweepError::NoSpace { .. } => Some(EXIT_NO_SPACE),
            _ => None,
        }
    }
}
