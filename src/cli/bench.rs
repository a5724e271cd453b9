//! `mujoco-train bench physics|train`: benchmark tables (ratios measured in one run).
use super::CliResult;
use clap::{Args, Subcommand};

/// Arguments of `bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Which benchmark.
    #[command(subcommand)]
    pub which: BenchKind,
}

/// Benchmarks.
#[derive(Debug, Subcommand)]
pub enum BenchKind {
    /// Env steps/s through the task interface vs a bare mj_step loop, per task.
    Physics {
        /// Tasks to measure (default: all five).
        tasks: Vec<String>,
        /// Env steps per round.
        #[arg(long, default_value_t = 20_000)]
        steps: usize,
        /// Alternating rounds (best of each is reported).
        #[arg(long, default_value_t = 5)]
        rounds: usize,
        /// Seed of the random actions and resets.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
}

/// Runs `bench`.
pub fn run(args: BenchArgs) -> CliResult {
    match args.which {
        BenchKind::Physics { tasks, steps, rounds, seed } => {
            let rows = crate::bench::physics::run(&tasks, steps, rounds, seed)?;
            print!("{}", crate::bench::physics::table(&rows));
        }
    }
    Ok(())
}
