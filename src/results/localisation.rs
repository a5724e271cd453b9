//! Where options terminate (issue 18 §1; thesis Fig. 4.13): termination rates inside a region of
//! the state space against outside it, from the recorded episode paths (`/train/trajectory`).
//!
//! Decisions:
//! - A step t of a path is a termination decision at s_{t+1} = (x[t+1], y[t+1]), except the
//!   path's last step (the episode's end, where no decision is drawn); it counts as in the region
//!   when s_{t+1} is.
//! - Enrichment = (terminations per decision inside) / (terminations per decision outside): 1 is
//!   what terminations spread evenly over the visited states give, > 1 concentrated in the
//!   region. Undefined when either side has no decisions or the outside has no terminations.
//! - The base rate is the region's share of the decisions: a region visited on 1 % of the steps
//!   with an enrichment of 3 still holds few of the terminations.
//! - Phases: the paths of episodes that started before the task switch, and after it.
//! - In the air (thesis Fig. 4.15): the region is "no geom touches the floor", counted by the
//!   learner at every decision of every iteration (`airborne_counts`), not from paths; a run's
//!   counts are pooled over the last half of its iterations, once its options have formed.
use super::topics::Trajectory;
use crate::log::messages::IterationMetrics;

/// Decisions and terminations inside and outside a region.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RegionCounts {
    /// Termination decisions at states inside the region.
    pub decisions_in: u64,
    /// Terminations among them.
    pub terminations_in: u64,
    /// Termination decisions at states outside.
    pub decisions_out: u64,
    /// Terminations among them.
    pub terminations_out: u64,
}

impl RegionCounts {
    /// Counts the decisions of `paths` by whether their state lies in the region.
    pub fn of<'a>(paths: impl IntoIterator<Item = &'a Trajectory>, in_region: impl Fn(f64, f64) -> bool) -> RegionCounts {
        let mut c = RegionCounts::default();
        for p in paths {
            let n = p.terminated.len();
            for t in 0..n.saturating_sub(1) {
                let terminated = u64::from(p.terminated[t]);
                if in_region(p.x[t + 1], p.y[t + 1]) {
                    c.decisions_in += 1;
                    c.terminations_in += terminated;
                } else {
                    c.decisions_out += 1;
                    c.terminations_out += terminated;
                }
            }
        }
        c
    }

    /// The decisions in the air ("inside") and on the ground over the last half (⌈n/2⌉) of
    /// `iterations`; `None` when none of them logged `airborne_counts`.
    pub fn airborne(iterations: &[IterationMetrics]) -> Option<RegionCounts> {
        let last = &iterations[iterations.len() - iterations.len().div_ceil(2)..];
        let logged: Vec<&[u64]> = last.iter().map(|m| m.airborne_counts.as_slice()).filter(|c| c.len() == 4).collect();
        if logged.is_empty() {
            return None;
        }
        let sum = |j: usize| logged.iter().map(|c| c[j]).sum();
        Some(RegionCounts { decisions_in: sum(0), terminations_in: sum(1), decisions_out: sum(2), terminations_out: sum(3) })
    }

    /// Terminations per decision inside the region.
    pub fn rate_in(&self) -> Option<f64> {
        (self.decisions_in > 0).then(|| self.terminations_in as f64 / self.decisions_in as f64)
    }

    /// Terminations per decision outside.
    pub fn rate_out(&self) -> Option<f64> {
        (self.decisions_out > 0).then(|| self.terminations_out as f64 / self.decisions_out as f64)
    }

    /// `rate_in / rate_out` (see the module docs).
    pub fn enrichment(&self) -> Option<f64> {
        let (i, o) = (self.rate_in()?, self.rate_out()?);
        (o > 0.0).then(|| i / o)
    }

    /// The region's share of the decisions.
    pub fn base_rate(&self) -> Option<f64> {
        let all = self.decisions_in + self.decisions_out;
        (all > 0).then(|| self.decisions_in as f64 / all as f64)
    }
}

/// The paths of one phase: episodes that started before the switch (`after = false`) or after.
pub fn phase(paths: &[Trajectory], after: bool) -> impl Iterator<Item = &Trajectory> {
    paths.iter().filter(move |p| p.task_switched == after)
}
