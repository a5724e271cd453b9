//! Typed errors of the run-log writer and reader.

use std::path::PathBuf;

/// Everything that can go wrong while writing or reading a run log.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The log directory could not be created or is not writable.
    #[error("log directory {path} is not usable: {source}; pass a writable directory (e.g. --out runs/) or fix its permissions")]
    DirNotWritable {
        /// The directory that was asked for.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A run file with that name already exists; run logs are never overwritten.
    #[error("run log {path} already exists; refusing to overwrite it (choose another file stem or move the old file)")]
    AlreadyExists {
        /// The existing file.
        path: PathBuf,
    },
    /// An I/O error on a run file.
    #[error("I/O error on run log {path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The MCAP library reported an error while writing.
    #[error("MCAP write error on {path}: {source}")]
    Mcap {
        /// The file concerned.
        path: PathBuf,
        /// The MCAP library's error.
        source: mcap::McapError,
    },
    /// The file does not start with the MCAP magic bytes.
    #[error("{path} is not an MCAP file (bad magic bytes)")]
    NotMcap {
        /// The file concerned.
        path: PathBuf,
    },
    /// A record, chunk or field of the file claims a length above the reader's bound (or its
    /// record): the file is damaged.
    #[error("{path} is corrupt: {reason} (no record of a run log is larger than {} MiB; the reader refuses to allocate more)", super::scan::MAX_RECORD_BYTES >> 20)]
    RecordTooLarge {
        /// The file concerned.
        path: PathBuf,
        /// The length claimed and what holds it.
        reason: String,
    },
    /// A message could not be serialized to JSON.
    #[error("cannot serialize a message for topic {topic}: {source}")]
    Serialize {
        /// The topic name.
        topic: String,
        /// The serde error.
        source: serde_json::Error,
    },
    /// A message of a known topic did not decode into its struct.
    #[error("message on {topic} in {path} does not decode: {source}")]
    Decode {
        /// The file concerned.
        path: PathBuf,
        /// The topic name.
        topic: String,
        /// The serde error.
        source: serde_json::Error,
    },
    /// The config given to `write_config` did not serialize to a JSON object.
    #[error("the run config must serialize to a JSON object of settings, got {got}")]
    ConfigNotObject {
        /// A short description of what was given.
        got: String,
    },
    /// The same topic name was registered with two different schemas.
    #[error("topic {topic} was already registered with schema {existing}, not {requested}")]
    TopicConflict {
        /// The topic name.
        topic: String,
        /// The schema name used first.
        existing: String,
        /// The schema name asked for now.
        requested: String,
    },
    /// The writer was already finished.
    #[error("run log {path} is already finished")]
    Finished {
        /// The file concerned.
        path: PathBuf,
    },
}
