//! `mujoco-train report DIR`: one self-contained HTML page (plus `figures/*.png|svg`,
//! `scores.csv` and `summary.md`) that says what a sweep found, with rliable's statistics
//! (`crate::results::stats`): per task the learning curves, final scores, P(X > Y) for every pair
//! and the option figures; then the aggregate across tasks; then the transfer tasks (switch
//! marked, adaptation table, option trajectories); then every run's config and provenance.
//! The runs, their groups, scores and statistics come from `crate::results`; the figures are
//! drawn by `crate::plot`; this module composes them into tables and the page.
//!
//! Decisions the spec leaves open (those of the numbers are in `crate::results`: final score and
//! bootstrap in `results::stats`, evaluation in `results::eval`, groups, display order and pairs
//! in `results::group`, normalisation in `results::scores`, adaptation in `results::transfer`):
//! - Transfer tasks: the curve marker is at the median switch step; the adaptation table's window
//!   N is `adapt_window` iterations.
//! - Trajectories: the last 3 recorded episodes before and after the switch, per run.
//! - Four-rooms logs are not analysed here; their figures (`fig4_*.png`) are linked if found.
pub mod analysis;
pub mod claims;
pub mod error;
pub mod figures;
pub mod html;
pub mod page;
pub mod tables;
pub mod trajectory;

use std::path::{Path, PathBuf};

pub use error::ReportError;

use self::figures::CurveOptions;
use crate::claims::{judge_all, ClaimSet, ClaimVerdict};
use crate::results::group::group_runs;
use crate::results::read::read_runs;
use crate::results::scores::{ScoreRow, StatsOptions};

/// Settings of one report.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOptions {
    /// Output folder (report.html, scores.csv, summary.md, claims.csv, claims.md, figures/).
    pub out: PathBuf,
    /// Statistics settings.
    pub stats: StatsOptions,
    /// Curve drawing settings.
    pub curves: CurveOptions,
    /// Read every run only up to this global step.
    pub at_step: Option<u64>,
    /// The claims to judge (none: no Claims section, no claims.csv/md).
    pub claims: Option<ClaimSet>,
}

impl ReportOptions {
    /// Defaults: 2,000 resamples, 95 % intervals, seed 0, baseline `ppo`, N = 20, no smoothing,
    /// no cut, no claims.
    pub fn new(out: PathBuf) -> ReportOptions {
        ReportOptions { out, stats: StatsOptions::default(), curves: CurveOptions { smooth: 0 }, at_step: None, claims: None }
    }
}

/// What a report wrote and what it noticed.
#[derive(Debug, Clone, Default)]
pub struct ReportOutcome {
    /// The page.
    pub html: PathBuf,
    /// The tidy scores.
    pub scores_csv: PathBuf,
    /// The tables as Markdown.
    pub summary_md: PathBuf,
    /// The claims' verdicts (with claims): `claims.csv` and `claims.md`.
    pub claims: Option<(PathBuf, PathBuf)>,
    /// The verdicts.
    pub verdicts: Vec<ClaimVerdict>,
    /// Every figure file (PNG and SVG).
    pub figures: Vec<PathBuf>,
    /// Runs analysed.
    pub runs: usize,
    /// Problems found in the inputs (also shown on the page).
    pub warnings: Vec<String>,
}

/// Column header of `scores.csv`.
pub const SCORES_HEADER: &str = "task,algo,seed,settings,metric,value";

/// `scores.csv` text.
pub fn scores_csv(rows: &[ScoreRow]) -> String {
    use crate::plot::csv::field;
    let mut s = format!("{SCORES_HEADER}\n");
    for r in rows {
        s += &format!("{},{},{},{},{},{}\n", field(&r.task), field(&r.algo), field(&r.seed), field(&r.settings), r.metric, r.value);
    }
    s
}

/// Writes `text` to `path`.
fn write(path: &Path, text: &str) -> Result<(), ReportError> {
    std::fs::write(path, text).map_err(|source| ReportError::Write { path: path.to_path_buf(), source })
}

/// Reads every run under `dir` and writes the report to `options.out`; `progress` hears about
/// each folder read and each stage.
pub fn write_report(dir: &Path, options: &ReportOptions, progress: &mut dyn FnMut(&str)) -> Result<ReportOutcome, ReportError> {
    crate::plot::ensure_font()?;
    let (runs, read, files) = read_runs(dir, progress)?;
    if files == 0 {
        return Err(ReportError::NoRunFiles { dir: dir.to_path_buf() });
    }
    let runs: Vec<_> = match options.at_step {
        Some(n) => runs.iter().map(|r| crate::results::cut::cut_run(r, n)).collect(),
        None => runs,
    };
    let verdicts = options.claims.as_ref().map(|set| {
        progress(&format!("judging {} claims of {}", set.claims.len(), set.path.display()));
        judge_all(set, &runs, &options.stats)
    });
    let mut warnings: Vec<String> = Vec::new();
    for (path, why) in &read.skipped {
        warnings.push(format!("{} was skipped: {why}", path.display()));
    }
    for path in &read.truncated {
        let (n, step) = runs
            .iter()
            .find(|r| &r.path == path)
            .map_or((0, 0), |r| (r.iterations.len(), r.iterations.last().map_or(0, |m| m.global_step)));
        warnings.push(format!("{} is truncated (no MCAP footer: the run was killed or is still running); its readable part was used ({n} iterations, up to step {step}) and anything after its last complete chunk was skipped", path.display()));
    }
    let (tasks, aside) = group_runs(&runs, &mut warnings);
    for p in &aside.empty {
        warnings.push(format!("{} holds no training iteration and was left out", p.display()));
    }
    // Paths relative to DIR read better (the page names DIR once).
    let prefix = format!("{}/", dir.display());
    let warnings: Vec<String> = warnings.iter().map(|w| w.replace(&prefix, "")).collect();
    // A folder of four-rooms logs alone (e.g. results/fourrooms) still has claims to judge and
    // its four-rooms section.
    if tasks.is_empty() && aside.fourrooms.is_empty() {
        let mut detail: Vec<String> = read.skipped.iter().map(|(p, why)| format!("{}: {why}", p.display())).collect();
        detail.extend(aside.empty.iter().map(|p| format!("{}: no iterations", p.display())));
        detail.extend(aside.fourrooms.iter().map(|p| format!("{}: a four-rooms log", p.display())));
        detail.truncate(3);
        return Err(ReportError::NoRuns { dir: dir.to_path_buf(), files, detail: detail.join("; ") });
    }
    let analysed: usize = tasks.iter().flat_map(|t| t.groups.iter()).map(|g| g.runs.len()).sum();
    progress(&format!("{analysed} runs in {} tasks; computing statistics and drawing figures", tasks.len()));
    let fig_dir = options.out.join("figures");
    std::fs::create_dir_all(&fig_dir).map_err(|source| ReportError::Write { path: fig_dir.clone(), source })?;
    let built = page::build(dir, &tasks, &aside, &warnings, options, verdicts.as_deref(), &fig_dir, progress)?;
    let outcome = ReportOutcome {
        html: options.out.join("report.html"),
        scores_csv: options.out.join("scores.csv"),
        summary_md: options.out.join("summary.md"),
        claims: verdicts.as_ref().map(|_| (options.out.join("claims.csv"), options.out.join("claims.md"))),
        verdicts: verdicts.clone().unwrap_or_default(),
        figures: built.figure_files,
        runs: analysed,
        warnings,
    };
    write(&outcome.html, &built.html)?;
    write(&outcome.scores_csv, &scores_csv(&built.scores))?;
    write(&outcome.summary_md, &built.markdown)?;
    if let (Some((csv, md)), Some(v)) = (&outcome.claims, &verdicts) {
        write(csv, &crate::claims::output::claims_csv(v))?;
        write(md, &crate::claims::output::claims_md(v, &dir.display().to_string()))?;
    }
    Ok(outcome)
}
