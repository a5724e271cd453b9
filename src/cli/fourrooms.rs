//! `mujoco-train fourrooms [--algo oc,tdeoc] [--runs 300] [--episodes 2000] [--options 4]
//! [--seed S] [--out DIR] [--tune ...]` plus a flag for every setting of `ExperimentConfig`,
//! `AgentConfig` and `EnvConfig` (each defaults to the spec's value): the tabular transfer
//! experiment (thesis Fig. 4.1, 4.2), optionally after a learning-rate search (`--tune`).
use super::CliResult;
use crate::fourrooms::config::{ExperimentConfig, PairSampling};
use crate::fourrooms::experiment::run_experiment;
use crate::fourrooms::outputs::{parse_algorithms, summary_table, write_figures, write_log};
use crate::fourrooms::recovery::{recovery_stats, recovery_table};
use crate::fourrooms::tune::{apply, tune, tuning_table, TuneConfig};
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
    /// Episode at which the goal moves (the thesis: 1000; ≥ --episodes: never).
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
    /// Experiment, agent and environment settings.
    #[command(flatten)]
    pub settings: FourRoomsSettings,
    /// The learning-rate search.
    #[command(flatten)]
    pub tuning: TuneArgs,
}

/// Overrides of the four-rooms settings (each defaults to the spec's value, see `fourrooms::config`).
#[derive(Debug, Clone, Default, Args)]
pub struct FourRoomsSettings {
    /// Softmax temperature of the intra-option policies [default: 1e-3].
    #[arg(long, allow_negative_numbers = true)]
    pub intra_option_temperature: Option<f64>,
    /// Softmax temperature of π_Ω over Q_Ω [default: 1e-3].
    #[arg(long, allow_negative_numbers = true)]
    pub pi_omega_temperature: Option<f64>,
    /// Learning rate of the critic Q_Ω [default: 0.5].
    #[arg(long, allow_negative_numbers = true)]
    pub lr_critic: Option<f64>,
    /// Learning rate of the action-critic Q_U [default: 0.5].
    #[arg(long, allow_negative_numbers = true)]
    pub lr_action_critic: Option<f64>,
    /// Learning rate of the intra-option policies [default: 1e-2].
    #[arg(long, allow_negative_numbers = true)]
    pub lr_intra: Option<f64>,
    /// Termination learning rate of OC [default: 1e-1].
    #[arg(long, allow_negative_numbers = true)]
    pub lr_term_oc: Option<f64>,
    /// Termination learning rate of TDEOC [default: 5e-2].
    #[arg(long, allow_negative_numbers = true)]
    pub lr_term_tdeoc: Option<f64>,
    /// Discount γ [default: 0.99].
    #[arg(long, allow_negative_numbers = true)]
    pub discount: Option<f64>,
    /// Initial termination weight (β = sigmoid(w)) [default: 0].
    #[arg(long, allow_negative_numbers = true)]
    pub termination_init: Option<f64>,
    /// Subtract Q_Ω(s,o) from Q_U in the intra-option policy gradient (the original's --baseline).
    #[arg(long)]
    pub intra_option_baseline: bool,
    /// Option pairs averaged in R_bonus when there are more [default: 6].
    #[arg(long)]
    pub bonus_pairs: Option<usize>,
    /// How those pairs are drawn: without-replacement or original-with-replacement [default: without-replacement].
    #[arg(long, value_parser = |s: &str| s.parse::<PairSampling>().map_err(|e| e.to_string()))]
    pub bonus_pair_sampling: Option<PairSampling>,
    /// Lower clip of the probabilities in R_bonus's cross-entropy [default: 1e-20].
    #[arg(long, allow_negative_numbers = true)]
    pub bonus_prob_clip: Option<f64>,
    /// The original's Q_Ω TD error against the value cached one step earlier.
    #[arg(long)]
    pub original_cached_critic_value: bool,
    /// Probability of the second, random move after a successful move [default: 1/3].
    #[arg(long, allow_negative_numbers = true)]
    pub slip_probability: Option<f64>,
    /// Episode step cap [default: 1000].
    #[arg(long)]
    pub max_steps: Option<usize>,
    /// Goal cell at the start of every run (free-cell index) [default: 62].
    #[arg(long)]
    pub initial_goal: Option<usize>,
    /// Cells the goal can move to, comma-separated [default: the 21 bottom-right cells].
    #[arg(long, value_delimiter = ',')]
    pub goal_move_cells: Option<Vec<usize>>,
    /// Episodes completed before the first termination map is taken [default: 1000, at most --episodes].
    #[arg(long)]
    pub snapshot_after: Option<usize>,
    /// The original's goal carry-over: each run starts with the previous run's moved goal (§9 row 11).
    #[arg(long)]
    pub goal_carry_over: bool,
    /// Bootstrap resamples for the confidence intervals [default: 10000].
    #[arg(long)]
    pub bootstrap_resamples: Option<usize>,
}

/// Flags of the learning-rate search.
#[derive(Debug, Clone, Args)]
pub struct TuneArgs {
    /// Tune each algorithm's Table A.1 learning rates on the tuning seed, then evaluate the best on --seed.
    #[arg(long)]
    pub tune: bool,
    /// Multipliers of each learning rate; the grid crosses them over the four rates.
    #[arg(long, value_delimiter = ',', default_value = "0.5,1,2", requires = "tune")]
    pub tune_factors: Vec<f64>,
    /// Runs per grid point.
    #[arg(long, default_value_t = 50, requires = "tune")]
    pub tune_runs: usize,
    /// Root seed of the tuning runs (must differ from --seed).
    #[arg(long, default_value_t = 1, requires = "tune")]
    pub tune_seed: u64,
}

/// The experiment configuration the arguments describe (validated when it runs).
pub fn build_config(args: &FourRoomsArgs) -> Result<ExperimentConfig, Box<dyn std::error::Error>> {
    let mut c = ExperimentConfig {
        algorithms: parse_algorithms(&args.algo)?,
        runs: args.runs,
        episodes: args.episodes,
        goal_move_episode: (args.goal_move < args.episodes).then_some(args.goal_move),
        root_seed: args.seed,
        threads: args.threads,
        ..Default::default()
    };
    c.snapshot_after_episodes = c.snapshot_after_episodes.min(args.episodes);
    c.agent.num_options = args.options;
    let s = &args.settings;
    macro_rules! set {
        ($($target:expr => $arg:ident),* $(,)?) => { $(if let Some(v) = s.$arg.clone() { $target = v; })* };
    }
    set!(c.agent.intra_option_temperature => intra_option_temperature, c.agent.pi_omega_temperature => pi_omega_temperature,
         c.agent.lr_critic => lr_critic, c.agent.lr_action_critic => lr_action_critic, c.agent.lr_intra => lr_intra,
         c.agent.lr_term_oc => lr_term_oc, c.agent.lr_term_tdeoc => lr_term_tdeoc, c.agent.discount => discount,
         c.agent.termination_init => termination_init, c.agent.bonus_pairs => bonus_pairs,
         c.agent.bonus_pair_sampling => bonus_pair_sampling, c.agent.bonus_prob_clip => bonus_prob_clip,
         c.env.slip_probability => slip_probability, c.env.max_steps => max_steps, c.env.initial_goal => initial_goal,
         c.env.goal_move_cells => goal_move_cells, c.snapshot_after_episodes => snapshot_after,
         c.bootstrap_resamples => bootstrap_resamples);
    c.agent.intra_option_baseline |= s.intra_option_baseline;
    c.agent.original_cached_critic_value |= s.original_cached_critic_value;
    c.goal_carry_over |= s.goal_carry_over;
    crate::fourrooms::experiment::validate(&c)?;
    Ok(c)
}

/// A progress reporter: a bar on a terminal, a line every `every` items otherwise.
fn progress_printer(what: &'static str, every: usize) -> impl Fn(usize, usize) + Sync {
    let terminal = std::io::stderr().is_terminal();
    let started = Instant::now();
    move |done: usize, total: usize| {
        let mut err = std::io::stderr().lock();
        if terminal {
            let w = 30;
            let f = done * w / total.max(1);
            let _ =
                write!(err, "\r[{}{}] {done}/{total} {what}, {:.1} s", "#".repeat(f), "-".repeat(w - f), started.elapsed().as_secs_f64());
            if done == total {
                let _ = writeln!(err);
            }
            let _ = err.flush();
        } else if done.is_multiple_of(every) || done == total {
            let _ = writeln!(err, "{done}/{total} {what}, {:.1} s", started.elapsed().as_secs_f64());
        }
    }
}

/// Runs `fourrooms`.
pub fn run(args: FourRoomsArgs) -> CliResult {
    crate::log::writer::ensure_writable_dir(&args.out)?;
    let mut config = build_config(&args)?;
    let started = Instant::now();
    let tuning = if args.tuning.tune {
        let t = TuneConfig { factors: args.tuning.tune_factors.clone(), runs: args.tuning.tune_runs, seed: args.tuning.tune_seed };
        crate::fourrooms::tune::check(&config, &t)?;
        eprintln!(
            "four-rooms tuning: {} × {} grid points × {} runs, tuning seed {}",
            args.algo.join(","),
            t.factors.len().pow(4),
            t.runs,
            t.seed
        );
        let result = tune(&config, &t, &progress_printer("grid points", 10))?;
        config = apply(&config, &result);
        Some(result)
    } else {
        None
    };
    let total = config.runs * config.algorithms.len();
    eprintln!(
        "four-rooms: {} × {} runs × {} episodes, K = {}, seed {}",
        args.algo.join(","),
        config.runs,
        config.episodes,
        args.options,
        args.seed
    );
    let result = run_experiment(&config, &progress_printer("runs", 50))?;
    let recovery = recovery_stats(&result);
    let wall = started.elapsed().as_secs_f64();
    let (log, record) = write_log(&result, &args.out, wall, recovery.as_ref(), tuning.as_ref())?;
    let figures = write_figures(&result, &args.out, args.smooth)?;
    println!("{} runs in {wall:.1} s ({total} runs over all algorithms)\n", config.runs);
    if let Some(t) = &tuning {
        println!("{}", tuning_table(t, 5));
    }
    print!("{}", summary_table(&result));
    if let Some(r) = &recovery {
        print!("\n{}", recovery_table(r));
    }
    let hallways = crate::fourrooms::hallways::hallway_rows(&result);
    if !hallways.is_empty() {
        print!("\n{}", crate::fourrooms::hallways::hallway_table(&hallways, config.snapshot_after_episodes));
    }
    println!("\nlog: {}", log.display());
    println!("record: {} (keep it: mujoco-train results add {} results/fourrooms)", record.display(), args.out.display());
    for f in figures.iter().filter(|f| f.extension().is_some_and(|e| e == "png")) {
        println!("figure: {}", f.display());
    }
    Ok(())
}
