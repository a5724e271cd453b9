//! `mujoco-train plot <mcap files or directories> --out DIR`: learning curves, option activity
//! and a tidy CSV from locomotion runs.
use super::CliResult;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// MCAP run logs, or directories searched recursively for *.mcap.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Output directory for the figures and metrics.csv.
    #[arg(long, default_value = "plots")]
    pub out: PathBuf,
}

/// Runs `plot`.
pub fn run(args: PlotArgs) -> CliResult {
    let report = crate::plot::plot_runs(&args.inputs, &args.out)?;
    for (path, why) in &report.read.skipped {
        eprintln!("skipped {}: {why}", path.display());
    }
    for path in &report.read.truncated {
        eprintln!("truncated (its readable prefix was used): {}", path.display());
    }
    println!("{} runs used", report.read.used.len());
    for f in &report.figures {
        println!("figure: {}", f.display());
    }
    println!("csv: {}", report.csv.display());
    Ok(())
}

/// Arguments of `summarize`.
#[derive(Debug, Args)]
pub struct SummarizeArgs {
    /// MCAP run logs, or directories searched recursively for *.mcap.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
}

/// Runs `summarize`: prints the learning-check table.
pub fn summarize(args: SummarizeArgs) -> CliResult {
    let (runs, report) = crate::results::read::load_runs(&args.inputs)?;
    for (path, why) in &report.skipped {
        eprintln!("skipped {}: {why}", path.display());
    }
    print!("{}", crate::plot::summary::summary_table(&runs));
    Ok(())
}
