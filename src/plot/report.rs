//! What `plot_runs` did: figures and table written, files used, truncated or skipped.

use std::path::PathBuf;

/// Summary of one `plot_runs` call, for the `plot` command to print.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlotReport {
    /// Every figure written (PNG and SVG).
    pub figures: Vec<PathBuf>,
    /// The tidy metrics table.
    pub csv: PathBuf,
    /// Run files whose data was used (complete or truncated).
    pub used: Vec<PathBuf>,
    /// Run files that were truncated (killed runs): their readable prefix was used.
    pub truncated: Vec<PathBuf>,
    /// Files that could not be read at all, with the reason (e.g. not MCAP).
    pub skipped: Vec<(PathBuf, String)>,
}
