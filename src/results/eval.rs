//! Evaluation rounds (the `/eval/episode` messages of the deterministic policy) and the final
//! evaluation scores.
//!
//! Decisions: an evaluation round is the episodes logged after one iteration, non-finite returns
//! left out; the final evaluation score is the episode-weighted mean over the rounds in the final
//! window ([`super::stats::final_window`]), else the last round's mean.

use std::collections::BTreeMap;

use super::stats::{final_window, mean};
use super::success::goal_reached;
use super::topics::EvalEpisode;

/// One evaluation round: the mean over its episodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalRound {
    /// Iterations done when evaluated.
    pub iteration: u64,
    /// Training steps done when evaluated.
    pub global_step: u64,
    /// Mean return of the round's episodes.
    pub mean_return: f64,
    /// Episodes in the round.
    pub episodes: usize,
    /// Episodes of the round that reached the goal ([`goal_reached`]).
    pub successes: usize,
}

/// The evaluation rounds of a run (episodes grouped by `iteration`, non-finite returns left out).
pub fn eval_rounds(episodes: &[EvalEpisode]) -> Vec<EvalRound> {
    let mut rounds: BTreeMap<u64, (u64, Vec<f64>)> = BTreeMap::new();
    for e in episodes {
        let r = rounds.entry(e.iteration).or_insert((e.global_step, Vec::new()));
        r.1.extend(Some(e.r#return).filter(|v| v.is_finite()));
    }
    rounds
        .into_iter()
        .filter(|(_, (_, v))| !v.is_empty())
        .map(|(iteration, (global_step, v))| EvalRound {
            iteration,
            global_step,
            mean_return: mean(&v),
            episodes: v.len(),
            successes: v.iter().filter(|&&r| goal_reached(r)).count(),
        })
        .collect()
}

/// Final evaluation score: the mean over the rounds run after the start of the final window
/// (after iteration index ≥ n − ⌈0.1·n⌉, i.e. in the window's iterations), each round weighted
/// by its episodes; if no round falls there, the last round's mean.
pub fn final_eval_score(rounds: &[EvalRound], iterations_done: usize) -> Option<f64> {
    final_eval_mean(rounds, iterations_done, |r| r.mean_return)
}

/// Final evaluation success rate: as [`final_eval_score`], of each round's success rate.
pub fn final_eval_success(rounds: &[EvalRound], iterations_done: usize) -> Option<f64> {
    final_eval_mean(rounds, iterations_done, |r| r.successes as f64 / r.episodes as f64)
}

/// The episode-weighted mean of `value` over the final window's rounds (else the last round's).
fn final_eval_mean(rounds: &[EvalRound], iterations_done: usize, value: impl Fn(&EvalRound) -> f64) -> Option<f64> {
    let cutoff = (iterations_done - final_window(iterations_done)) as u64;
    let late: Vec<&EvalRound> = rounds.iter().filter(|r| r.iteration >= cutoff).collect();
    if late.is_empty() {
        return rounds.last().map(&value);
    }
    let n: usize = late.iter().map(|r| r.episodes).sum();
    Some(late.iter().map(|r| value(r) * r.episodes as f64).sum::<f64>() / n as f64)
}
