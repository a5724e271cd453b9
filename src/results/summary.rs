//! The learning-check numbers of one run: its final score and the share of steps of its
//! dominant option (the `summarize` table is drawn from these in `crate::plot::summary`).

use super::runs::{iteration_returns, RunSeries};
use super::stats::final_score;

/// One run's summary numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummaryRow {
    /// Final return: the report's final score ([`final_score`]: mean return of the episodes
    /// that finished in the last 10 % of iterations).
    pub final_return: Option<f64>,
    /// Steps of the dominant option / all steps, over the whole run.
    pub dominant_share: f64,
    /// Steps done.
    pub global_step: u64,
}

/// Summarises one run.
pub fn summarize_run(run: &RunSeries) -> RunSummaryRow {
    let final_return = final_score(&iteration_returns(run));
    let mut totals: Vec<u64> = Vec::new();
    for m in &run.iterations {
        if totals.len() < m.option_steps.len() {
            totals.resize(m.option_steps.len(), 0);
        }
        for (t, s) in totals.iter_mut().zip(&m.option_steps) {
            *t += s;
        }
    }
    let all: u64 = totals.iter().sum();
    let dominant_share = if all == 0 { 1.0 } else { *totals.iter().max().unwrap_or(&0) as f64 / all as f64 };
    RunSummaryRow { final_return, dominant_share, global_step: run.iterations.last().map_or(0, |m| m.global_step) }
}
