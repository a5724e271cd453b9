//! What each option does in a run (issue 18 §1: option specialisation and durations), from the
//! per-iteration statistics the learner logs (`algo::option_stats`), over the run's last
//! iterations and weighted by each option's steps. Runs logged before these statistics have
//! no profile. On windows of [`ACTION_STATS_STRIDE`] iterations or more, the action statistics
//! are read from every [`ACTION_STATS_STRIDE`]-th iteration only: those a compact record keeps,
//! so that a profile is the same from a record as from the full log.
use crate::log::compact::ACTION_STATS_STRIDE;
use crate::log::messages::IterationMetrics;

/// Share of a run's iterations its profile is read over: the last 10 % (at least one).
pub const LAST_SHARE: f64 = 0.1;

/// What each of a run's options did over its last iterations (option-major rows).
#[derive(Debug, Clone, PartialEq)]
pub struct OptionProfile {
    /// Per option, its share of the steps.
    pub step_share: Vec<f64>,
    /// Actions per row: the action dimensions (continuous) or the number of actions (discrete).
    pub width: usize,
    /// True for discrete actions (`action_share` is filled), false for continuous ones.
    pub discrete: bool,
    /// Continuous: per option, each dimension's mean over its steps (K × width).
    pub action_mean: Vec<f64>,
    /// Continuous: per option, each dimension's standard deviation over its steps, pooled over
    /// the iterations (within-iteration variance plus the spread of the iterations' means).
    pub action_std: Vec<f64>,
    /// Discrete: per option, the share of each action among its steps (K × width).
    pub action_share: Vec<f64>,
    /// The mean over the iterations of the median option duration (steps).
    pub duration_median: Option<f64>,
    /// The mean over the iterations of the 90 % quantile of the option durations (steps).
    pub duration_p90: Option<f64>,
}

/// The iterations a profile reads: the last [`LAST_SHARE`] of them, at least one.
pub fn last_iterations(iterations: &[IterationMetrics]) -> &[IterationMetrics] {
    let n = ((iterations.len() as f64 * LAST_SHARE).ceil() as usize).clamp(1.min(iterations.len()), iterations.len());
    &iterations[iterations.len() - n..]
}

impl OptionProfile {
    /// The profile of a run's `iterations` (`None` without per-option action statistics, e.g. a
    /// log written before they were logged).
    pub fn of(iterations: &[IterationMetrics]) -> Option<OptionProfile> {
        let last = last_iterations(iterations);
        let first = last.iter().find(|m| !m.action_mean_by_option.is_empty() || !m.action_share_by_option.is_empty())?;
        let k = first.option_steps.len();
        let discrete = !first.action_share_by_option.is_empty();
        let row = |m: &IterationMetrics| if discrete { &m.action_share_by_option } else { &m.action_mean_by_option }.len();
        let width = row(first) / k.max(1);
        // Iterations whose statistics fit the first's shape (the others are from another task),
        // every ACTION_STATS_STRIDE-th of a long window (a window shorter than that lies within
        // the first 10 × ACTION_STATS_STRIDE iterations, all of which a record keeps).
        let sampled = last.len() as u64 >= ACTION_STATS_STRIDE;
        let usable: Vec<&IterationMetrics> = last
            .iter()
            .filter(|m| !sampled || m.iteration.is_multiple_of(ACTION_STATS_STRIDE))
            .filter(|m| m.option_steps.len() == k && row(m) == k * width && (discrete || m.action_std_by_option.len() == k * width))
            .collect();
        let steps: Vec<f64> = (0..k).map(|o| usable.iter().map(|m| m.option_steps[o] as f64).sum()).collect();
        // The step shares over the whole window (option steps are in every iteration).
        let window_steps: Vec<f64> =
            (0..k).map(|o| last.iter().filter(|m| m.option_steps.len() == k).map(|m| m.option_steps[o] as f64).sum()).collect();
        let total: f64 = window_steps.iter().sum();
        let weighted = |values: fn(&IterationMetrics) -> &Vec<f64>| -> Vec<f64> {
            (0..k * width)
                .map(|c| {
                    let o = c / width;
                    if steps[o] == 0.0 {
                        0.0
                    } else {
                        usable.iter().map(|m| m.option_steps[o] as f64 * values(m)[c]).sum::<f64>() / steps[o]
                    }
                })
                .collect()
        };
        let (action_mean, action_std, action_share) = if discrete {
            (Vec::new(), Vec::new(), weighted(|m| &m.action_share_by_option))
        } else {
            let mean = weighted(|m| &m.action_mean_by_option);
            let std = (0..k * width)
                .map(|c| {
                    let o = c / width;
                    if steps[o] == 0.0 {
                        return 0.0;
                    }
                    let pooled: f64 = usable
                        .iter()
                        .map(|m| {
                            let d = m.action_mean_by_option[c] - mean[c];
                            m.option_steps[o] as f64 * (m.action_std_by_option[c].powi(2) + d * d)
                        })
                        .sum();
                    (pooled / steps[o]).sqrt()
                })
                .collect();
            (mean, std, Vec::new())
        };
        let quantile_mean = |j: usize| {
            let v: Vec<f64> = last.iter().filter_map(|m| m.option_duration_quantiles.get(j).copied()).collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        };
        Some(OptionProfile {
            step_share: window_steps.iter().map(|s| if total > 0.0 { s / total } else { 0.0 }).collect(),
            width,
            discrete,
            action_mean,
            action_std,
            action_share,
            duration_median: quantile_mean(1),
            duration_p90: quantile_mean(2),
        })
    }

    /// The two options with the most steps (most first), if two acted.
    fn top_two(&self) -> Option<(usize, usize)> {
        let mut order: Vec<usize> = (0..self.step_share.len()).collect();
        order.sort_by(|&a, &b| self.step_share[b].total_cmp(&self.step_share[a]).then(a.cmp(&b)));
        match order[..] {
            [a, b, ..] if self.step_share[b] > 0.0 => Some((a, b)),
            _ => None,
        }
    }

    /// How differently the two most-used options act (`None` unless two options acted).
    /// Discrete actions: the total variation distance of their action distributions (0: the
    /// same, 1: no action in common). Continuous: the largest standardised difference of their
    /// means over the action dimensions, |μ_a − μ_b| / √((σ_a² + σ_b²) / 2) (Cohen's d).
    pub fn specialisation(&self) -> Option<f64> {
        let (a, b) = self.top_two()?;
        let w = self.width;
        if self.discrete {
            Some(0.5 * (0..w).map(|j| (self.action_share[a * w + j] - self.action_share[b * w + j]).abs()).sum::<f64>())
        } else {
            (0..w)
                .map(|j| {
                    let (ma, mb) = (self.action_mean[a * w + j], self.action_mean[b * w + j]);
                    let (sa, sb) = (self.action_std[a * w + j], self.action_std[b * w + j]);
                    let pooled = ((sa * sa + sb * sb) / 2.0).sqrt();
                    if pooled > 0.0 {
                        (ma - mb).abs() / pooled
                    } else if ma == mb {
                        0.0
                    } else {
                        f64::INFINITY
                    }
                })
                .max_by(f64::total_cmp)
        }
    }

    /// Discrete actions: per option, the share of turns among its steps (the first two actions
    /// of either pixel action set are turn left and turn right); empty for continuous actions.
    pub fn turn_share(&self) -> Vec<f64> {
        if !self.discrete || self.width < 2 {
            return Vec::new();
        }
        (0..self.step_share.len()).map(|o| self.action_share[o * self.width] + self.action_share[o * self.width + 1]).collect()
    }

    /// The two most-used options' turn shares, the more-turning first (`None` unless two
    /// options acted on a discrete task): claim 4.14's "one scans, one approaches".
    pub fn turn_shares_of_top_two(&self) -> Option<(f64, f64)> {
        let (a, b) = self.top_two()?;
        let t = self.turn_share();
        let (x, y) = (*t.get(a)?, *t.get(b)?);
        Some(if x >= y { (x, y) } else { (y, x) })
    }
}
