//! What each option did in a rollout (issue 18's option specialisation and durations): per
//! option, the statistics of its actions — mean and standard deviation of each action dimension
//! for continuous actions, the share of each action for discrete ones — and the distribution of
//! option durations; and where the options terminate on tasks with a floor (in the air or on
//! the ground, thesis Fig. 4.15). Logged per iteration (`/train/iteration`), read back by `results::options`.
use super::rollout::Rollout;
use crate::nn::ActionDist;

/// Quantiles of the option durations logged per iteration: 10, 50, 90 % and the longest.
pub const DURATION_QUANTILES: [f64; 4] = [0.1, 0.5, 0.9, 1.0];

/// Per option, what its steps' actions were (all option-major, K rows; an option that did not
/// act has rows of 0).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ActionStats {
    /// Continuous actions: K × act_dim means (empty for discrete actions).
    pub mean: Vec<f64>,
    /// Continuous actions: K × act_dim population standard deviations (empty for discrete).
    pub std: Vec<f64>,
    /// Discrete actions: K × n_actions shares of each action (empty for continuous).
    pub share: Vec<f64>,
}

/// Steps each of `k` options was active in rollout `r` (`/train/iteration`'s `option_steps`).
pub fn steps_by_option(r: &Rollout, k: usize) -> Vec<u64> {
    let mut steps = vec![0u64; k];
    for &o in &r.options {
        steps[o] += 1;
    }
    steps
}

/// The action statistics of each of `k` options over rollout `r`, whose actions are `dist`'s.
pub fn action_stats_by_option(r: &Rollout, k: usize, dist: ActionDist) -> ActionStats {
    let steps = steps_by_option(r, k);
    match dist {
        ActionDist::Gaussian { act_dim } => {
            let (mut sum, mut sum_sq) = (vec![0.0; k * act_dim], vec![0.0; k * act_dim]);
            for (i, &o) in r.options.iter().enumerate() {
                for (j, &a) in r.actions[i * act_dim..(i + 1) * act_dim].iter().enumerate() {
                    sum[o * act_dim + j] += a;
                }
            }
            let mean: Vec<f64> =
                sum.iter().enumerate().map(|(c, s)| if steps[c / act_dim] == 0 { 0.0 } else { s / steps[c / act_dim] as f64 }).collect();
            // Two passes: the squared deviations from the mean, not E[a²] − E[a]² (which cancels).
            for (i, &o) in r.options.iter().enumerate() {
                for (j, &a) in r.actions[i * act_dim..(i + 1) * act_dim].iter().enumerate() {
                    let d = a - mean[o * act_dim + j];
                    sum_sq[o * act_dim + j] += d * d;
                }
            }
            let std = sum_sq
                .iter()
                .enumerate()
                .map(|(c, s)| if steps[c / act_dim] == 0 { 0.0 } else { (s / steps[c / act_dim] as f64).sqrt() })
                .collect();
            ActionStats { mean, std, share: Vec::new() }
        }
        ActionDist::Categorical { n_actions } => {
            let mut count = vec![0usize; k * n_actions];
            for (&o, &a) in r.options.iter().zip(&r.actions) {
                // The stored action is its index (rollout.rs), a whole number below n_actions.
                count[o * n_actions + (a as usize).min(n_actions - 1)] += 1;
            }
            let share = count
                .iter()
                .enumerate()
                .map(|(c, &n)| if steps[c / n_actions] == 0 { 0.0 } else { n as f64 / steps[c / n_actions] as f64 })
                .collect();
            ActionStats { mean: Vec::new(), std: Vec::new(), share }
        }
    }
}

/// The lengths of the rollout's option segments, in order: runs of steps of one option that end
/// where its β fired or its episode ended (the first may have begun in the previous rollout and
/// the last may go on in the next).
pub fn option_segment_lengths(r: &Rollout) -> Vec<u64> {
    let mut lengths = Vec::new();
    let mut current = 0u64;
    for i in 0..r.len() {
        current += 1;
        if r.switched[i] || r.terminated[i] || r.truncated[i] || i + 1 == r.len() {
            lengths.push(current);
            current = 0;
        }
    }
    lengths
}

/// The [`DURATION_QUANTILES`] of the rollout's option segment lengths (empty for an empty rollout).
pub fn duration_quantiles(r: &Rollout) -> Vec<f64> {
    let mut lengths: Vec<f64> = option_segment_lengths(r).into_iter().map(|l| l as f64).collect();
    if lengths.is_empty() {
        return Vec::new();
    }
    lengths.sort_by(f64::total_cmp);
    DURATION_QUANTILES.iter().map(|&q| crate::results::stats::quantile_sorted(&lengths, q)).collect()
}

/// The termination decisions at airborne and at grounded states of the rollout, as
/// `[decisions in the air, of them terminations, decisions on the ground, of them terminations]`
/// (empty for a task without a floor, or with one option): every step but an episode's last is
/// a decision at the state it reaches.
pub fn airborne_counts(r: &Rollout, k: usize) -> Vec<u64> {
    if k < 2 || r.airborne.iter().all(Option::is_none) {
        return Vec::new();
    }
    let mut counts = [0u64; 4];
    for i in (0..r.len()).filter(|&i| r.takes_termination_decision(i)) {
        if let Some(in_air) = r.airborne[i] {
            let at = if in_air { 0 } else { 2 };
            counts[at] += 1;
            counts[at + 1] += u64::from(r.switched[i]);
        }
    }
    counts.to_vec()
}
