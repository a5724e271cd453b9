//! `mujoco-train results add SWEEP_DIR RESULTS_DIR`: the compact records of a sweep's finished
//! runs into a results folder kept in the repository (see `crate::sweep::record`);
//! `mujoco-train results status [DIR] [--readme README.md]`: every claim judged on every record
//! under `DIR` (the README's reproduction-status table).
use super::CliResult;
use crate::sweep::record::add_results;
use crate::sweep::{plan, Experiment};
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// Arguments of `results`.
#[derive(Debug, Args)]
pub struct ResultsArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: ResultsCommand,
}

/// `results` subcommands.
#[derive(Debug, Subcommand)]
pub enum ResultsCommand {
    /// Copy the compact record of every finished run of a sweep into a results folder
    /// (RESULTS_DIR/runs/<run>.mcap, plus RESULTS_DIR/experiment.toml); again to add more. A
    /// `fourrooms --out` folder gives its experiments' records.
    Add(AddArgs),
    /// Judge every claim on every compact record under DIR and print the status table
    /// (id, claim, verdict, seeds, budget); --readme FILE also rewrites the table in FILE.
    Status(StatusArgs),
}

/// `results status`.
#[derive(Debug, Args)]
pub struct StatusArgs {
    /// The folder of the results folders (searched recursively for records).
    #[arg(default_value = "results")]
    pub dir: PathBuf,
    /// Rewrite the block between the reproduction-status markers of this Markdown file.
    #[arg(long)]
    pub readme: Option<PathBuf>,
    /// The claims to judge [default: experiments/claims.toml if present, else the built-in copy].
    #[arg(long)]
    pub claims: Option<PathBuf>,
    /// Bootstrap resamples per interval.
    #[arg(long, default_value_t = 2000)]
    pub resamples: usize,
    /// Seed of the bootstrap's ChaCha8 streams.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// `results add`.
#[derive(Debug, Args)]
pub struct AddArgs {
    /// The sweep folder (OUT/<experiment>, holding experiment.toml).
    pub sweep_dir: PathBuf,
    /// The results folder (e.g. results/<experiment>).
    pub results_dir: PathBuf,
    /// Write every finished run's compact record again from its full log with this build (after
    /// an upgrade that changed what a record keeps), instead of copying the one written when the
    /// run finished.
    #[arg(long)]
    pub recompact: bool,
}

/// Runs `results`.
pub fn run(args: ResultsArgs) -> CliResult {
    match args.command {
        ResultsCommand::Add(a) => add(a),
        ResultsCommand::Status(a) => status(a),
    }
}

fn status(a: StatusArgs) -> CliResult {
    use crate::claims::output::{replace_status_block, status_block, STATUS_BEGIN, STATUS_END};
    use crate::claims::{judge_all, ClaimSet, ClaimsError};
    let set = ClaimSet::load_or_default(a.claims.as_deref())?;
    let (runs, read, _files) = crate::results::read::read_runs(&a.dir, &mut |line| eprintln!("status: {line}"))?;
    for (path, why) in &read.skipped {
        eprintln!("warning: {} was skipped: {why}", path.display());
    }
    let mut stats = crate::results::scores::StatsOptions::default();
    stats.bootstrap.resamples = a.resamples.max(1);
    stats.bootstrap.seed = a.seed;
    let verdicts = judge_all(&set, &runs, &stats);
    let block = status_block(&verdicts, &a.dir.display().to_string());
    print!("{block}");
    if let Some(path) = &a.readme {
        let text = std::fs::read_to_string(path).map_err(|source| ClaimsError::Read { path: path.clone(), source })?;
        let new = replace_status_block(&text, &block).ok_or_else(|| ClaimsError::NoStatusBlock {
            path: path.clone(),
            begin: STATUS_BEGIN,
            end: STATUS_END,
        })?;
        std::fs::write(path, new).map_err(|source| crate::sweep::SweepError::Io { path: path.clone(), source })?;
        eprintln!("rewrote the reproduction status in {}", path.display());
    }
    Ok(())
}

fn add(a: AddArgs) -> CliResult {
    let file = a.sweep_dir.join("experiment.toml");
    if !file.exists() {
        // A `fourrooms --out` folder: its experiment records, else not a sweep folder.
        let added = crate::sweep::record::add_fourrooms_records(&a.sweep_dir, &a.results_dir)?;
        for (name, bytes, changed) in &added {
            println!("{} {name} ({:.1} KB)", if *changed { "added" } else { "unchanged" }, *bytes as f64 / 1e3);
        }
        return Ok(());
    }
    let e = Experiment::load(&file)?;
    let runs = plan(&e)?;
    let s = add_results(&runs, &a.sweep_dir, &a.results_dir, a.recompact)?;
    for (name, bytes) in &s.added {
        println!("added {name} ({:.1} KB)", *bytes as f64 / 1e3);
    }
    let total: u64 = s.added.iter().map(|a| a.1).sum();
    eprintln!(
        "results {}: {} added ({:.1} KB), {} unchanged, {} not finished{}",
        a.results_dir.display(),
        s.added.len(),
        total as f64 / 1e3,
        s.unchanged.len(),
        s.unfinished.len(),
        if s.unfinished.is_empty() { String::new() } else { format!(" ({})", summarize_states(&s.unfinished)) }
    );
    Ok(())
}

/// "3 running, 10 pending" from (run, state) pairs.
fn summarize_states(runs: &[(String, &'static str)]) -> String {
    let mut counts: std::collections::BTreeMap<&str, usize> = std::collections::BTreeMap::new();
    for (_, s) in runs {
        *counts.entry(s).or_default() += 1;
    }
    counts.iter().map(|(s, n)| format!("{n} {s}")).collect::<Vec<_>>().join(", ")
}
