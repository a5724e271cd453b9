//! R runs × episodes of each algorithm, in parallel, with per-run seeded RNGs (spec section 10).
//!
//! Seeding: run `i` of algorithm `alg` uses `ChaCha8Rng::seed_from_u64(root_seed)` switched to
//! stream `(alg.seed_id() << 32) | i` (`set_stream`); the stream alone separates runs and
//! algorithms, so results do not depend on the list order of algorithms, on the thread count or
//! on scheduling. One RNG per run drives everything in it (start states, slips, options,
//! actions, terminations, bonus pairs, the goal move cell).
//!
//! Each run starts with a fresh agent and the goal at `env.initial_goal`; at the start of episode
//! `goal_move_episode` (0-based, default 1000) the goal moves to a cell drawn uniformly from
//! `env.goal_move_cells` with the run's RNG (the original drew it unseeded and carried it into
//! the next run). Termination maps are snapshotted after `snapshot_after_episodes` (default
//! 1000) episodes are complete — i.e. before the goal move, the original's `episode == 999`
//! render — and again at the end of the run.
//!
//! `goal_carry_over` (spec §9 row 11) reproduces the original's carry-over: run i + 1 of an
//! algorithm starts with the goal where run i ended (its moved goal), run 0 at `initial_goal`.
//! The runs of one algorithm then form a chain run in index order on one thread (the
//! algorithms' chains in parallel); each run keeps its own seeded RNG, so only the start goal
//! differs from the default mode. Each algorithm runs with `config.agent_for(algorithm)`.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::agent::OptionCriticAgent;
use super::config::{Algorithm, ExperimentConfig};
use super::env::{FourRooms, NUM_STATES};
use super::episode::run_episode;
use super::error::FourRoomsError;

/// The result of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The goal at the start of the run (`env.initial_goal`, or the carried-over goal).
    pub initial_goal: usize,
    /// Environment steps of every episode.
    pub steps_per_episode: Vec<u32>,
    /// Where the goal moved to (`None` if it never moved).
    pub moved_goal: Option<usize>,
    /// β(s,o) as `[option][state]` after `snapshot_after_episodes` episodes.
    pub termination_at_snapshot: Vec<Vec<f64>>,
    /// β(s,o) as `[option][state]` at the end of the run.
    pub termination_final: Vec<Vec<f64>>,
}

/// All runs of one algorithm.
#[derive(Debug, Clone, PartialEq)]
pub struct AlgorithmResult {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Its runs, in run-index order.
    pub runs: Vec<RunResult>,
}

/// The whole experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentResult {
    /// The configuration that produced it.
    pub config: ExperimentConfig,
    /// One entry per algorithm, in `config.algorithms` order.
    pub algorithms: Vec<AlgorithmResult>,
}

impl ExperimentResult {
    /// The runs of one algorithm, if it was run.
    pub fn runs(&self, algorithm: Algorithm) -> Option<&[RunResult]> {
        self.algorithms.iter().find(|a| a.algorithm == algorithm).map(|a| a.runs.as_slice())
    }
}

/// The RNG of run `run_index` of `algorithm` (derivation in the module doc).
pub fn run_rng(root_seed: u64, algorithm: Algorithm, run_index: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(root_seed);
    rng.set_stream((algorithm.seed_id() << 32) | run_index as u64);
    rng
}

/// Checks the experiment-level fields (the agent validates its own).
pub fn validate(config: &ExperimentConfig) -> Result<(), FourRoomsError> {
    let bad = |field, value: String, reason| Err(FourRoomsError::InvalidConfig { field, value, reason });
    if config.episodes == 0 {
        return bad("episodes", "0".into(), "must be at least 1");
    }
    if config.snapshot_after_episodes > config.episodes {
        return bad("snapshot_after_episodes", config.snapshot_after_episodes.to_string(), "exceeds episodes");
    }
    if config.env.goal_move_cells.is_empty() && config.goal_move_episode.is_some() {
        return bad("goal_move_cells", "[]".into(), "empty while the goal is to move");
    }
    if config.runs > u32::MAX as usize {
        return bad("runs", config.runs.to_string(), "run index must fit in 32 bits for seeding");
    }
    if config.bootstrap_resamples == 0 {
        return bad("bootstrap_resamples", "0".into(), "must be at least 1");
    }
    for &cell in std::iter::once(&config.env.initial_goal).chain(&config.env.goal_move_cells) {
        if cell >= NUM_STATES {
            return bad("goal cell", cell.to_string(), "goals must be free cells 0..=103 (row-major over the free cells)");
        }
    }
    config.agent.validate()?;
    config.agent_overrides.iter().try_for_each(|o| o.agent.validate())
}

/// Runs one seeded run of one algorithm, starting with the goal at `env.initial_goal`.
pub fn run_single(config: &ExperimentConfig, algorithm: Algorithm, run_index: usize) -> Result<RunResult, FourRoomsError> {
    run_from_goal(config, algorithm, run_index, config.env.initial_goal)
}

/// Runs one seeded run of one algorithm, starting with the goal at `initial_goal`.
pub fn run_from_goal(
    config: &ExperimentConfig,
    algorithm: Algorithm,
    run_index: usize,
    initial_goal: usize,
) -> Result<RunResult, FourRoomsError> {
    let mut rng = run_rng(config.root_seed, algorithm, run_index);
    let mut env = FourRooms::new(config.env.slip_probability, config.env.max_steps)?;
    env.set_goal(initial_goal)?;
    let mut agent = OptionCriticAgent::new(algorithm, config.agent_for(algorithm), env.num_states())?;
    let mut steps_per_episode = Vec::with_capacity(config.episodes);
    let mut moved_goal = None;
    let mut termination_at_snapshot = if config.snapshot_after_episodes == 0 { agent.termination_map() } else { Vec::new() };
    for episode in 0..config.episodes {
        if config.goal_move_episode == Some(episode) {
            let cells = &config.env.goal_move_cells;
            let goal = cells[rng.gen_range(0..cells.len())];
            env.set_goal(goal)?;
            moved_goal = Some(goal);
        }
        steps_per_episode.push(run_episode(&mut agent, &mut env, &mut rng)?.steps);
        if episode + 1 == config.snapshot_after_episodes {
            termination_at_snapshot = agent.termination_map();
        }
    }
    Ok(RunResult { initial_goal, steps_per_episode, moved_goal, termination_at_snapshot, termination_final: agent.termination_map() })
}

/// Runs every (algorithm, run) job on `config.threads` threads (0 = all cores), calling
/// `progress(done, total)` after each finished run. Results are independent of the thread count.
pub fn run_experiment(config: &ExperimentConfig, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<ExperimentResult, FourRoomsError> {
    validate(config)?;
    let jobs: Vec<(usize, Algorithm, usize)> =
        config.algorithms.iter().enumerate().flat_map(|(ai, &alg)| (0..config.runs).map(move |r| (ai, alg, r))).collect();
    let total = jobs.len();
    // Work units: one run each, or (carry-over) one chain of all runs per algorithm.
    let chains: Vec<std::ops::Range<usize>> = if config.goal_carry_over {
        (0..config.algorithms.len()).map(|ai| ai * config.runs..(ai + 1) * config.runs).collect()
    } else {
        (0..total).map(|j| j..j + 1).collect()
    };
    let threads = match config.threads {
        0 => std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        n => n,
    }
    .min(chains.len().max(1));
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<Result<RunResult, FourRoomsError>>>> = Mutex::new(vec![None; total]);
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| loop {
                let c = next.fetch_add(1, Ordering::Relaxed);
                let Some(range) = chains.get(c) else { break };
                // Within a chain (carry-over), each run starts where the previous one ended.
                let mut goal = config.env.initial_goal;
                for j in range.clone() {
                    let (_, alg, run) = jobs[j];
                    let result = run_from_goal(config, alg, run, if config.goal_carry_over { goal } else { config.env.initial_goal });
                    if let Ok(r) = &result {
                        goal = r.moved_goal.unwrap_or(r.initial_goal);
                    }
                    if let Ok(mut s) = slots.lock() {
                        s[j] = Some(result);
                    }
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                }
            });
        }
    });
    let slots = slots.into_inner().map_err(|e| FourRoomsError::Worker(e.to_string()))?;
    let mut algorithms: Vec<AlgorithmResult> =
        config.algorithms.iter().map(|&algorithm| AlgorithmResult { algorithm, runs: Vec::with_capacity(config.runs) }).collect();
    for ((ai, _, _), slot) in jobs.iter().zip(slots) {
        let run = slot.ok_or_else(|| FourRoomsError::Worker("a run produced no result".into()))??;
        algorithms[*ai].runs.push(run);
    }
    Ok(ExperimentResult { config: config.clone(), algorithms })
}
