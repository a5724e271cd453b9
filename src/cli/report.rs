//! `mujoco-train report DIR [--out DIR/report]`: the sweep's results as one HTML page, figures,
//! `scores.csv`, `summary.md`, and the thesis's claims judged on the runs (`claims.csv`, `claims.md`).
use super::CliResult;
use crate::claims::ClaimSet;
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
    /// Read every run only up to this global step (e.g. 2000000: Fig. 3.1 from 4M-step runs).
    #[arg(long)]
    pub at_step: Option<u64>,
    /// The claims to judge [default: experiments/claims.toml if present, else the built-in copy].
    #[arg(long, conflicts_with = "no_claims")]
    pub claims: Option<PathBuf>,
    /// No Claims section, no claims.csv / claims.md.
    #[arg(long)]
    pub no_claims: bool,
}

/// The claims to judge: `--claims FILE`, else `experiments/claims.toml` here, else the built-in copy.
fn claims(args: &ReportArgs) -> Result<Option<ClaimSet>, crate::claims::ClaimsError> {
    if args.no_claims {
        return Ok(None);
    }
    ClaimSet::load_or_default(args.claims.as_deref()).map(Some)
}

/// Runs `report`.
pub fn run(args: ReportArgs) -> CliResult {
    let mut options = ReportOptions::new(args.out.clone().unwrap_or_else(|| args.dir.join("report")));
    options.stats.bootstrap.resamples = args.resamples.max(1);
    options.stats.bootstrap.seed = args.seed;
    options.stats.adapt_window = args.adapt_window.max(1);
    options.stats.baseline = args.baseline.clone();
    options.curves.smooth = args.smooth;
    options.at_step = args.at_step;
    options.claims = claims(&args)?;
    let outcome = write_report(&args.dir, &options, &mut |line| eprintln!("report: {line}"))?;
    for w in &outcome.warnings {
        eprintln!("warning: {w}");
    }
    println!("{} runs", outcome.runs);
    println!("page: {}", outcome.html.display());
    println!("scores: {}", outcome.scores_csv.display());
    println!("summary: {}", outcome.summary_md.display());
    if let Some((csv, md)) = &outcome.claims {
        println!("claims: {} ({}), {}", csv.display(), crate::claims::output::verdict_counts(&outcome.verdicts), md.display());
    }
    println!("figures: {} files in {}", outcome.figures.len(), options.out.join("figures").display());
    Ok(())
}
