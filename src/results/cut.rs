//! A run read only up to a global step (`report --at-step N`, a claim's `at_step`), and whether a
//! run has data up to a cut at all.
//!
//! Decisions: the cut keeps the iterations whose `global_step` (the step at the iteration's end)
//! is at most N, and every episode, event and other message logged at a step of at most N, so the
//! final score of a 4M-step run cut at 2M is the final score it had when its 2M-th step was done.
//! A run covers a cut when it ran past it (an iteration at or beyond N) or finished (its log has
//! `run_end`) — a 2M-step run covers a 2M cut although its last iteration ends at 1,998,848.
//! Without a cut, a run is complete when it finished.
use super::runs::RunSeries;
use crate::log::messages::EventKind;

/// Whether the run's log has its `run_end` event (it finished its budget).
pub fn finished(run: &RunSeries) -> bool {
    run.events.iter().any(|e| e.is(EventKind::RunEnd))
}

/// Whether `run` has data up to the cut `at_step` (see the module docs).
pub fn covers(run: &RunSeries, at_step: Option<u64>) -> bool {
    match at_step {
        None => finished(run),
        Some(n) => finished(run) || run.iterations.last().is_some_and(|m| m.global_step >= n),
    }
}

/// `run` read only up to global step `n` (see the module docs).
pub fn cut_run(run: &RunSeries, n: u64) -> RunSeries {
    let mut out = run.clone();
    out.iterations.retain(|m| m.global_step <= n);
    out.episodes.retain(|e| e.global_step <= n);
    out.events.retain(|e| e.global_step <= n);
    for messages in out.other_topics.values_mut() {
        messages.retain(|m| m.json.get("global_step").and_then(|v| v.as_u64()).is_none_or(|s| s <= n));
    }
    out
}
