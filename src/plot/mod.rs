//! Drawing: every figure (PNG + SVG, one colour per algorithm everywhere), the tidy
//! `metrics.csv` and the learning-check table, from results read by `crate::results`; and the
//! `plot` command for locomotion runs: learning curves per task, option activity per run and
//! `metrics.csv`.
//!
//! Decisions: the `plot` command draws one curve per (task, algo, sweep overrides), the groups
//! of `crate::results::group`, averaged as `crate::results::curves` says.

pub mod activity;
pub mod band;
pub mod colours;
pub mod csv;
pub mod error;
pub mod font;
pub mod fourrooms;
pub mod interval;
pub mod learning;
pub mod render;
pub mod summary;
pub mod trajectory;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use error::PlotError;
pub use font::ensure_font;

use self::activity::ActivityFigure;
use self::colours::ColourMap;
use self::learning::learning_figure;
use self::render::{render_png_svg, safe_name};
use crate::results::curves::{mean_curve, option_activity, return_points, GRID_POINTS};
use crate::results::group::group_label;
use crate::results::read::{load_runs, ReadReport};
use crate::results::runs::RunSeries;

/// What `plot_runs` did: figures and table written, and what was read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlotReport {
    /// Every figure written (PNG and SVG).
    pub figures: Vec<PathBuf>,
    /// The tidy metrics table.
    pub csv: PathBuf,
    /// Run files used, truncated or skipped.
    pub read: ReadReport,
}

/// Reads every run under `inputs` and writes figures (PNG + SVG) and `metrics.csv` to `out_dir`.
/// Unreadable files are reported in `read.skipped`; truncated files' prefixes are used and
/// reported.
pub fn plot_runs(inputs: &[PathBuf], out_dir: &Path) -> Result<PlotReport, PlotError> {
    ensure_font()?;
    std::fs::create_dir_all(out_dir).map_err(|source| PlotError::Io { path: out_dir.to_path_buf(), source })?;
    let (runs, read) = load_runs(inputs)?;
    let mut report = PlotReport { csv: out_dir.join("metrics.csv"), read, ..PlotReport::default() };
    csv::write_metrics_csv(&report.csv, &runs)?;
    report.figures.extend(learning_curves(&runs, out_dir)?);
    for run in &runs {
        if let Some(activity) = option_activity(&run.iterations) {
            let fig = ActivityFigure { run: run.name.clone(), activity };
            let stem = format!("option_activity_{}", safe_name(&run.name));
            report.figures.extend(render_png_svg(&fig, out_dir, &stem)?);
        }
    }
    Ok(report)
}

/// Per algorithm (with its sweep overrides, if any), each seed's (global_step, return) points.
type AlgoSeeds = BTreeMap<String, Vec<Vec<(f64, f64)>>>;

/// One learning-curve figure per task (`learning_curve_<task>.{png,svg}`), one curve per algo
/// and sweep overrides (runs of a grid are never pooled).
fn learning_curves(runs: &[RunSeries], out_dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut groups: BTreeMap<&str, AlgoSeeds> = BTreeMap::new();
    for run in runs {
        let points = return_points(&run.iterations);
        if !points.is_empty() {
            groups.entry(&run.task).or_default().entry(group_label(&run.algo, &run.overrides)).or_default().push(points);
        }
    }
    let mut figures = Vec::new();
    let labels: Vec<String> = runs.iter().map(|r| group_label(&r.algo, &r.overrides)).collect();
    let colours = ColourMap::new(labels.iter().map(String::as_str));
    for (task, algos) in groups {
        let curves: Vec<(String, _)> = algos.into_iter().map(|(label, seeds)| (label, mean_curve(&seeds, GRID_POINTS))).collect();
        let fig = learning_figure(task, &curves, &colours, Vec::new(), "");
        figures.extend(render_png_svg(&fig, out_dir, &format!("learning_curve_{}", safe_name(task)))?);
    }
    Ok(figures)
}
