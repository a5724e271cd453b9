//! Library side of the `plot` command for locomotion runs: learning curves per task, option
//! activity per run, and a tidy `metrics.csv`, from MCAP run logs (see `crate::log`).
//!
//! Decisions: learning curves use `/train/iteration` `episode_return_mean` (iterations with no
//! finished episode are skipped); runs are grouped by (task, algo, sweep overrides) from the `config` and `sweep` metadata;
//! seeds are averaged on a grid of [`GRID_POINTS`] evenly spaced steps with linear
//! interpolation and no extrapolation (see [`curves::mean_curve`]).


pub mod activity;
pub mod band;
pub mod colours;
pub mod csv;
pub mod curves;
pub mod error;
pub mod font;
pub mod fourrooms;
pub mod inputs;
pub mod interval;
pub mod learning;
pub mod render;
pub mod report;
pub mod runs;
pub mod summary;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use error::PlotError;
pub use font::ensure_font;
pub use report::PlotReport;

use self::activity::ActivityFigure;
use self::curves::{mean_curve, option_activity, return_points};
use self::colours::ColourMap;
use self::learning::learning_figure;
use self::render::{render_png_svg, safe_name};
use self::runs::RunSeries;
use crate::report::collect::group_label;
use crate::log::read_run;

/// Number of steps on the common grid of a learning curve.
pub const GRID_POINTS: usize = 200;

/// Reads every run under `inputs` and writes figures (PNG + SVG) and `metrics.csv` to `out_dir`.
/// Unreadable files are reported in `skipped`; truncated files' prefixes are used and reported.
pub fn plot_runs(inputs: &[PathBuf], out_dir: &Path) -> Result<PlotReport, PlotError> {
    ensure_font()?;
    std::fs::create_dir_all(out_dir).map_err(|source| PlotError::Io {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let (runs, mut report) = load_runs(inputs)?;
    report.csv = out_dir.join("metrics.csv");
    csv::write_metrics_csv(&report.csv, &runs)?;
    report.figures.extend(learning_curves(&runs, out_dir)?);
    for run in &runs {
        if let Some(activity) = option_activity(&run.iterations) {
            let fig = ActivityFigure {
                run: run.name.clone(),
                activity,
            };
            let stem = format!("option_activity_{}", safe_name(&run.name));
            report.figures.extend(render_png_svg(&fig, out_dir, &stem)?);
        }
    }
    Ok(report)
}

/// Reads every run under `inputs`; unreadable files go to `skipped`, truncated ones are used
/// (their readable prefix) and listed in `truncated`.
pub fn load_runs(inputs: &[PathBuf]) -> Result<(Vec<RunSeries>, PlotReport), PlotError> {
    let mut report = PlotReport::default();
    let mut runs = Vec::new();
    for path in inputs::collect_run_files(inputs)? {
        match read_run(&path) {
            Ok(record) => {
                if record.truncated {
                    report.truncated.push(path.clone());
                }
                report.used.push(path.clone());
                runs.push(RunSeries::from_record(&path, record));
            }
            Err(e) => report.skipped.push((path, e.to_string())),
        }
    }
    Ok((runs, report))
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
            groups
                .entry(&run.task)
                .or_default()
                .entry(group_label(&run.algo, &run.overrides))
                .or_default()
                .push(points);
        }
    }
    let mut figures = Vec::new();
    let labels: Vec<String> = runs.iter().map(|r| group_label(&r.algo, &r.overrides)).collect();
    let colours = ColourMap::new(labels.iter().map(String::as_str));
    for (task, algos) in groups {
        let curves: Vec<(String, _)> = algos
            .into_iter()
            .map(|(label, seeds)| (label, mean_curve(&seeds, GRID_POINTS)))
            .collect();
        let fig = learning_figure(task, &curves, &colours, Vec::new(), "");
        figures.extend(render_png_svg(
            &fig,
            out_dir,
            &format!("learning_curve_{}", safe_name(task)),
        )?);
    }
    Ok(figures)
}
