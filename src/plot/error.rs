//! Typed errors of the plotting code.

use std::path::PathBuf;

use crate::results::ResultsError;

/// Everything that can stop a figure or table from being written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The plot font could not be loaded.
    #[error("cannot load font {path}: {source}; install the Debian package fonts-dejavu-core (apt-get install fonts-dejavu-core)")]
    Font {
        /// The font file.
        path: PathBuf,
        /// Why it could not be read or parsed.
        source: std::io::Error,
    },
    /// plotters failed while drawing.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// Reading or writing a file failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// Finding or reading the runs to draw failed.
    #[error(transparent)]
    Results(#[from] ResultsError),
}
