//! Success of the goal tasks (the pixel tasks): whether an episode reached its goal, and the
//! training success rate per iteration.

use super::runs::RunSeries;

/// Whether an episode of a goal task (the pixel tasks) reached its goal: their only reward is
/// MiniWorld's 1 − 0.2·t/T ≥ 0.8 on reaching it, so a return above 0 is a success.
pub fn goal_reached(episode_return: f64) -> bool {
    episode_return > 0.0
}

/// Whether a task's success rate is reported, as its registry entry says (the pixel tasks,
/// whose return is 0 or a success).
pub fn is_goal_task(task: &str) -> bool {
    crate::envs::kind_of(task).is_some_and(crate::envs::TaskKind::reports_success)
}

/// Per iteration, (success rate, episodes finished) of the training episodes that ended in it
/// (an episode belongs to the first iteration whose end step is at or after its end step).
pub fn iteration_success(run: &RunSeries) -> Vec<(Option<f64>, u64)> {
    let mut counts = vec![(0u64, 0u64); run.iterations.len()];
    for e in run.episodes.iter().filter(|e| e.r#return.is_finite()) {
        let i = run.iterations.partition_point(|m| m.global_step < e.global_step);
        if let Some(c) = counts.get_mut(i) {
            c.0 += goal_reached(e.r#return) as u64;
            c.1 += 1;
        }
    }
    counts.into_iter().map(|(s, n)| ((n > 0).then(|| s as f64 / n as f64), n)).collect()
}
