//! Adaptation to a task switch (thesis 4.3, Fig. 4.10–4.12), per run: the mean return over the
//! N iterations before the switch, over the N right after it, and how many iterations it takes
//! to get back to 90 % of the pre-switch level.
//!
//! Decisions: the switch iteration (the one whose rollout saw the switch) is the first "after"
//! iteration; means are episode-weighted ([`episode_weighted_mean`]); "90 % of the level" is
//! `pre − 0.1·|pre|` so it also means "10 % worse" when returns are negative; recovery is the
//! first k ≥ 0 at which the mean over the N iterations [s + k, s + k + N) reaches that level
//! (so a run that never dropped recovers in 0), and needs a full window inside the run. A run
//! whose before-level is exactly 0 (a sparse-reward task where nothing was learned before the
//! switch) has nothing to recover: its recovery is undefined, not 0.

use super::stats::episode_weighted_mean;
use super::view::RunView;

/// Adaptation numbers of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adaptation {
    /// Mean return over the (up to) N iterations before the switch.
    pub pre: Option<f64>,
    /// Mean return over the (up to) N iterations from the switch on.
    pub post: Option<f64>,
    /// Iterations after the switch until the N-iteration mean is back at 90 % of `pre`.
    pub recovery: Option<usize>,
    /// Iterations logged from the switch on (a recovery can only be seen within these).
    pub after: usize,
}

impl Adaptation {
    /// The before-level is 0: nothing was learned before the switch, so nothing can be recovered.
    pub fn nothing_to_recover(&self) -> bool {
        self.pre == Some(0.0)
    }
}

/// The level that counts as recovered: 90 % of `pre` (`pre − 0.1·|pre|`).
pub fn recovery_level(pre: f64) -> f64 {
    pre - 0.1 * pre.abs()
}

/// Adaptation of a run whose iterations have `returns` (mean, episodes) and whose switch
/// happened in iteration index `switch`, with window `n` iterations.
pub fn adaptation(returns: &[(Option<f64>, u64)], switch: usize, n: usize) -> Adaptation {
    let s = switch.min(returns.len());
    let n = n.max(1);
    let pre = episode_weighted_mean(&returns[s.saturating_sub(n)..s]);
    let post = episode_weighted_mean(&returns[s..(s + n).min(returns.len())]);
    let after = returns.len() - s;
    let recovery = pre.filter(|&p| p != 0.0).and_then(|p| {
        let level = recovery_level(p);
        (0..=after.saturating_sub(n))
            .take_while(|_| after >= n)
            .find(|&k| episode_weighted_mean(&returns[s + k..s + k + n]).is_some_and(|m| m >= level))
    });
    Adaptation { pre, post, recovery, after }
}

/// Adaptation of one run (index of the switch iteration found from the event).
pub fn run_adaptation(r: &RunView, window: usize) -> Option<Adaptation> {
    let s = r.switch?;
    let idx = r.run.iterations.iter().position(|m| m.iteration >= s.iteration).unwrap_or(r.run.iterations.len());
    Some(adaptation(&r.returns, idx, window))
}
