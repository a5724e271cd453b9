//! Typed errors of the report.

use std::path::PathBuf;

use crate::plot::PlotError;
use crate::results::ResultsError;

/// Everything that can stop a report from being written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The folder holds no MCAP run logs at all.
    #[error("no run logs (*.mcap) under {dir}; pass a sweep folder or a folder of run logs written by `mujoco-train <task>`")]
    NoRunFiles {
        /// The folder searched.
        dir: PathBuf,
    },
    /// Run logs were found but none held a training iteration.
    #[error("none of the {files} run logs under {dir} holds a training iteration ({detail}); nothing to report")]
    NoRuns {
        /// The folder searched.
        dir: PathBuf,
        /// How many *.mcap files were found.
        files: usize,
        /// What was wrong with them (first few files).
        detail: String,
    },
    /// Finding or reading the runs failed.
    #[error(transparent)]
    Results(#[from] ResultsError),
    /// Loading the font, drawing or writing a figure failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// Writing an output file failed.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
}
