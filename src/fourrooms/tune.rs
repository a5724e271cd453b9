//! `fourrooms --tune`: the thesis tuned each algorithm's hyper-parameters separately and plotted
//! the best. Here: a grid over the learning rates Table A.1 sets (critic, action-critic,
//! intra-option, and the algorithm's termination lr), each the configured value times every
//! factor of `TuneConfig::factors` (default ½, 1, 2: 3⁴ = 81 points per algorithm); every point
//! runs `TuneConfig::runs` runs on the tuning seed; each algorithm takes the point with the
//! fewest mean steps over episodes [m, m + 100) after the goal move at m (the 1000–1100 window);
//! the chosen settings are then evaluated on fresh seeds (the experiment's own root seed, which
//! must differ from the tuning seed).
//!
//! Decisions the spec leaves open: the grid (factors of the Table A.1 values, all four rates
//! crossed); the tuning runs per point (50); every point of an algorithm sees the same run
//! streams (the same tuning seed: common random numbers, so points differ only by their
//! settings); ties go to the earlier grid point (grid order: critic, action-critic, intra,
//! termination, factors in the given order).

use serde::Serialize;

use super::config::{Algorithm, AlgorithmAgent, ExperimentConfig, LearningRates};
use super::error::FourRoomsError;
use super::experiment::run_experiment;
use super::summary::window_mean;

/// Episodes after the move whose mean steps choose the settings (the thesis's 1000–1100).
pub const SCORE_EPISODES: usize = 100;

/// Most grid points per algorithm (`factors.len()⁴`; 10 factors): the grid is built whole before
/// its first run, so a longer `--tune-factors` list is refused instead of aborting on the
/// allocation (200 factors asked for 1.6·10⁹ points, 51 GB).
pub const MAX_GRID_POINTS: usize = 10_000;

/// What `--tune` searches and how.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TuneConfig {
    /// Multipliers of each Table A.1 learning rate (the grid is their 4-fold cross product).
    pub factors: Vec<f64>,
    /// Runs per grid point.
    pub runs: usize,
    /// Root seed of the tuning runs (the evaluation uses the experiment's root seed).
    pub seed: u64,
}

impl Default for TuneConfig {
    fn default() -> Self {
        TuneConfig { factors: vec![0.5, 1.0, 2.0], runs: 50, seed: 1 }
    }
}

/// One grid point and its score.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GridPoint {
    /// The learning rates.
    pub learning_rates: LearningRates,
    /// Mean steps over the score window (mean over runs).
    pub score: f64,
    /// Standard error of the score over runs.
    pub std_error: f64,
}

/// One algorithm's search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlgorithmTuning {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Every grid point, in grid order.
    pub points: Vec<GridPoint>,
    /// Index of the chosen point in `points`.
    pub chosen: usize,
    /// Index of the untuned point (all factors 1), if 1 is among the factors.
    pub untuned: Option<usize>,
}

impl AlgorithmTuning {
    /// The chosen point.
    pub fn best(&self) -> &GridPoint {
        &self.points[self.chosen]
    }
}

/// The whole search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TuneResult {
    /// The search's settings.
    pub config: TuneConfig,
    /// The score window [start, end).
    pub window: (usize, usize),
    /// Per algorithm, in the experiment's order.
    pub algorithms: Vec<AlgorithmTuning>,
}

/// The grid around `base`: every combination of `base × factor` for the four rates, in the
/// order critic, action-critic, intra, termination (the last varying fastest).
pub fn grid(base: LearningRates, factors: &[f64]) -> Vec<LearningRates> {
    let mut out = Vec::with_capacity(factors.len().pow(4));
    for &c in factors {
        for &a in factors {
            for &i in factors {
                for &t in factors {
                    out.push(LearningRates {
                        critic: base.critic * c,
                        action_critic: base.action_critic * a,
                        intra: base.intra * i,
                        termination: base.termination * t,
                    });
                }
            }
        }
    }
    out
}

/// Checks a search before anything runs; returns the scoring window (episodes [m, m + 100) after
/// the goal move at m, within the run).
pub fn check(config: &ExperimentConfig, tune: &TuneConfig) -> Result<(usize, usize), FourRoomsError> {
    let bad = |field, value: String, reason| Err(FourRoomsError::InvalidConfig { field, value, reason });
    if tune.seed == config.root_seed {
        return Err(FourRoomsError::TuneSeedReused { seed: tune.seed });
    }
    if tune.factors.is_empty() || tune.factors.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
        return bad("tune_factors", format!("{:?}", tune.factors), "need at least one factor, each finite and > 0");
    }
    if tune.factors.len().checked_pow(4).is_none_or(|points| points > MAX_GRID_POINTS) {
        return bad(
            "tune_factors",
            format!("{} factors", tune.factors.len()),
            "at most 10 factors (the grid crosses them over four rates: 10⁴ points)",
        );
    }
    if tune.runs == 0 {
        return bad("tune_runs", "0".into(), "must be at least 1");
    }
    match config.goal_move_episode {
        Some(m) if m < config.episodes => Ok((m, (m + SCORE_EPISODES).min(config.episodes))),
        _ => bad(
            "goal_move_episode",
            format!("{:?}", config.goal_move_episode),
            "tuning scores the episodes after the goal move, so the goal must move before the last episode",
        ),
    }
}

/// Runs the search for every algorithm of `config`; `progress(done, total)` after each point.
pub fn tune(config: &ExperimentConfig, tune: &TuneConfig, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<TuneResult, FourRoomsError> {
    let window = check(config, tune)?;
    let grids: Vec<(Algorithm, Vec<LearningRates>)> =
        config.algorithms.iter().map(|&a| (a, grid(config.agent_for(a).learning_rates(a), &tune.factors))).collect();
    let total: usize = grids.iter().map(|g| g.1.len()).sum();
    let untuned = tune
        .factors
        .iter()
        .position(|&f| f == 1.0)
        .map(|i| i * (1 + tune.factors.len() + tune.factors.len().pow(2) + tune.factors.len().pow(3)));
    let mut done = 0;
    let mut algorithms = Vec::new();
    for (algorithm, rates) in grids {
        let mut points = Vec::with_capacity(rates.len());
        for lr in rates {
            let point = ExperimentConfig {
                algorithms: vec![algorithm],
                runs: tune.runs,
                root_seed: tune.seed,
                agent_overrides: vec![AlgorithmAgent { algorithm, agent: config.agent_for(algorithm).with_learning_rates(algorithm, lr) }],
                ..config.clone()
            };
            let result = run_experiment(&point, &|_, _| {})?;
            let runs = result.runs(algorithm).unwrap_or_default();
            let w =
                window_mean(runs, window.0, window.1).ok_or_else(|| FourRoomsError::Worker("a tuning point produced no runs".into()))?;
            points.push(GridPoint { learning_rates: lr, score: w.mean, std_error: w.std_error });
            done += 1;
            progress(done, total);
        }
        let chosen = points.iter().enumerate().fold(0, |best, (i, p)| if p.score < points[best].score { i } else { best });
        algorithms.push(AlgorithmTuning { algorithm, points, chosen, untuned });
    }
    Ok(TuneResult { config: tune.clone(), window, algorithms })
}

/// `config` with each algorithm's chosen learning rates as its agent override.
pub fn apply(config: &ExperimentConfig, tuning: &TuneResult) -> ExperimentConfig {
    let mut out = config.clone();
    for t in &tuning.algorithms {
        let agent = config.agent_for(t.algorithm).with_learning_rates(t.algorithm, t.best().learning_rates);
        out.agent_overrides.retain(|o| o.algorithm != t.algorithm);
        out.agent_overrides.push(AlgorithmAgent { algorithm: t.algorithm, agent });
    }
    out
}

fn rates(lr: &LearningRates) -> String {
    format!("{} | {} | {} | {}", lr.critic, lr.action_critic, lr.intra, lr.termination)
}

/// The tuning table (Markdown): per algorithm the chosen point, the untuned Table A.1 point and
/// the `top` best points.
pub fn tuning_table(t: &TuneResult, top: usize) -> String {
    let mut s = format!(
        "Tuning: {} grid points per algorithm ({} runs each, seed {}), score = mean steps over episodes {}–{}:\n\n| algo | point | critic lr | action-critic lr | intra lr | termination lr | score ± s.e. |\n|---|---|---|---|---|---|---|\n",
        t.config.factors.len().pow(4),
        t.config.runs,
        t.config.seed,
        t.window.0,
        t.window.1
    );
    for a in &t.algorithms {
        let mut order: Vec<usize> = (0..a.points.len()).collect();
        order.sort_by(|&i, &j| a.points[i].score.total_cmp(&a.points[j].score).then(i.cmp(&j)));
        let mut shown: Vec<(usize, &str)> = order.iter().take(top).map(|&i| (i, if i == a.chosen { "chosen" } else { "top" })).collect();
        if let Some(u) = a.untuned.filter(|u| !shown.iter().any(|s| s.0 == *u)) {
            shown.push((u, "Table A.1"));
        } else if let Some(entry) = a.untuned.and_then(|u| shown.iter_mut().find(|s| s.0 == u)) {
            entry.1 = if entry.0 == a.chosen { "chosen = Table A.1" } else { "Table A.1" };
        }
        for (i, label) in shown {
            let p = &a.points[i];
            s += &format!(
                "| {} | {label} | {} | {:.1} ± {:.1} |\n",
                a.algorithm.name().to_uppercase(),
                rates(&p.learning_rates),
                p.score,
                p.std_error
            );
        }
    }
    s
}
