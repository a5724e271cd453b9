//! `mujoco-train results add SWEEP_DIR RESULTS_DIR`: the compact records of a sweep's finished
//! runs into a results folder kept in the repository (see `crate::sweep::record`).
use super::CliResult;
use crate::sweep::record::add_results;
use crate::sweep::{plan, Experiment, SweepError};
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
    /// (RESULTS_DIR/runs/<run>.mcap, plus RESULTS_DIR/experiment.toml); again to add more.
    Add(AddArgs),
}

/// `results add`.
#[derive(Debug, Args)]
pub struct AddArgs {
    /// The sweep folder (OUT/<experiment>, holding experiment.toml).
    pub sweep_dir: PathBuf,
    /// The results folder (e.g. results/<experiment>).
    pub results_dir: PathBuf,
}

/// Runs `results`.
pub fn run(args: ResultsArgs) -> CliResult {
    match args.command {
        ResultsCommand::Add(a) => add(a),
    }
}

fn add(a: AddArgs) -> CliResult {
    let file = a.sweep_dir.join("experiment.toml");
    if !file.exists() {
        return Err(SweepError::NotASweep { path: a.sweep_dir.clone() }.into());
    }
    let e = Experiment::load(&file)?;
    let runs = plan(&e)?;
    let s = add_results(&runs, &a.sweep_dir, &a.results_dir)?;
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
