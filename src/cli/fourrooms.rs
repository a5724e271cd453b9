//! `mujoco-train fourrooms [--algo oc,tdeoc] [--runs 300] [--episodes 2000] [--options 4]
//! [--seed S] [--out DIR]`: the tabular transfer experiment (thesis Fig. 4.1, 4.2).
use super::CliResult;
use crate::fourrooms::config::ExperimentConfig;
use crate::fourrooms::experiment::run_experiment;
use crate::fourrooms::outputs::{parse_algorithms, summary_table, write_figures, write_log};
use clap::Args;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `fourrooms`.
#[derive(Debug, Args)]
pub struct FourRoomsArgs {
    /// Algorithms, comma-separated: oc, tdeoc.
    #[arg(long, default_value = "oc,tdeoc", value_delimiter = ',')]
    pub algo: Vec<String>,
    /// Independent runs per algorithm.
    #[arg(long, default_value_t = 300)]
    pub runs: usize,
    /// Episodes per run.
    #[arg(long, default_value_t = 2000)]
    pub episodes: usize,
    /// Number of options K.
    #[arg(long, default_value_t = 4)]
    pub options: usize,
    /// Root seed (each run's RNG derives from it, the algorithm and the run index).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Episode at which the goal moves (the thesis: 1000).
    #[arg(long, default_value_t = 1000)]
    pub goal_move: usize,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Output directory for the MCAP log and the figures.
    #[arg(long, default_value = "runs/fourrooms")]
    pub out: PathBuf,
    /// Half-width of the centred moving average in Fig. 4.2 (0 = none).
    #[arg(long, default_value_t = 5)]
    pub smooth: usize,
}

/// Runs `fourrooms`.
pub fn run(args: FourRoomsArgs) -> CliResult {
    crate::log::writer::ensure_writable_dir(&args.out)?;
    let mut config = ExperimentConfig {
        algorithms: parse_algorithms(&args.algo)?,
        runs: args.runs,
        episodes: args.episodes,
        goal_move_episode: (args.goal_move < args.episodes).then_some(args.goal_move),
        root_seed: args.seed,
        threads: args.threads,
        ..Default::default()
    };
    config.snapshot_after_episodes = config.snapshot_after_episodes.min(args.episodes);
    config.agent.num_options = args.options;
    let total = config.runs * config.algorithms.len();
    let terminal = std::io::stderr().is_terminal();
    let started = Instant::now();
    let progress = |done: usize, total: usize| {
        let mut err = std::io::stderr().lock();
        if terminal {
            let w = 30;
            let f = done * w / total.max(1);
            let _ = write!(err, "\r[{}{}] {done}/{total} runs, {:.1} s", "#".repeat(f), "-".repeat(w - f), started.elapsed().as_secs_f64());
            let _ = err.flush();
        } else if done.is_multiple_of(50) || done == total {
            let _ = writeln!(err, "{done}/{total} runs, {:.1} s", started.elapsed().as_secs_f64());
        }
    };
    eprintln!("four-rooms: {} × {} runs × {} episodes, K = {}, seed {}", args.algo.join(","), config.runs, config.episodes, args.options, args.seed);
    let result = run_experiment(&config, &progress)?;
    let wall = started.elapsed().as_secs_f64();
    if terminal {
        eprintln!();
    }
    let log = write_log(&result, &args.out, wall)?;
    let figures = write_figures(&result, &args.out, args.smooth)?;
    println!("{} runs in {wall:.1} s ({total} runs over all algorithms)\n", config.runs);
    print!("{}", summary_table(&result));
    println!("\nlog: {}", log.display());
    for f in figures.iter().filter(|f| f.extension().is_some_and(|e| e == "png")) {
        println!("figure: {}", f.display());
    }
    Ok(())
}
