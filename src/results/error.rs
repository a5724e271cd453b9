//! Typed errors of reading results back.

use std::path::PathBuf;

/// Everything that can stop runs from being found or read.
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    /// Listing a folder of runs failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// An input path given on the command line does not exist.
    #[error("input {path} does not exist; pass MCAP run files or directories containing them")]
    InputMissing {
        /// The missing path.
        path: PathBuf,
    },
}
