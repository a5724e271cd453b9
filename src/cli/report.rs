//! `mujoco-train report DIR [--out DIR/report]`: the sweep's results as one HTML page, figures,
//! `scores.csv` and `summary.md`.
use super::CliResult;
use crate::report::{write_report, ReportOptions};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Sweep folder or any folder of run logs (searched recursively for *.mcap).
    pub dir: PathBuf,
    /// Output folder [default: DIR/report].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Bootstrap resamples per interval (at least 2000 recommended).
    #[arg(long, default_value_t = 2000)]
    pub resamples: usize,
    /// Seed of the bootstrap's ChaCha8 streams.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Centred moving average over 2k+1 logged iterations on the curves (0: none).
    #[arg(long, default_value_t = 0)]
    pub smooth: usize,
    /// Window N (iterations) of the transfer tasks' adaptation table.
    #[arg(long, default_value_t = 20)]
    pub adapt_window: usize,
    /// Algorithm whose IQM normalises the scores of each task.
    #[arg(long, default_value = "ppo")]
    pub baseline: String,
}

/// Runs `report`.
pub fn run(args: ReportArgs) -> CliResult {
    let mut options = ReportOptions::new(args.out.unwrap_or_else(|| args.dir.join("report")));
    options.stats.bootstrap.resamples = args.resamples.max(1);
    options.stats.bootstrap.seed = args.seed;
    options.stats.adapt_window = args.adapt_window.max(1);
    options.stats.baseline = args.baseline;
    options.curves.smooth = args.smooth;
    let outcome = write_report(&args.dir, &options, &mut |line| eprintln!("report: {line}"))?;
    for w in &outcome.warnings {
        eprintln!("warning: {w}");
    }
    println!("{} runs", outcome.runs);
    println!("page: {}", outcome.html.display());
    println!("scores: {}", outcome.scores_csv.display());
    println!("summary: {}", outcome.summary_md.display());
    println!("figures: {} files in {}", outcome.figures.len(), options.out.join("figures").display());
    Ok(())
}
