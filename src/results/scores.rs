//! Per-run scores — the rows of `scores.csv` — and the baseline-normalised final scores the
//! aggregate across tasks is built from.
//!
//! Decisions: normalisation is by the IQM of the baseline algorithm (`ppo`, without overrides if
//! there is such a group) on the same task; tasks where it is missing or not positive are left
//! out of the aggregate, with the reason. A score is only a row when it is defined and finite.

use super::group::{label_order, Group, TaskRuns};
use super::runs::NO_OVERRIDES;
use super::stats::{iqm, normalise, Bootstrap};
use super::transfer::run_adaptation;

/// Metric name of the final score in `scores.csv`.
pub const FINAL_RETURN: &str = "final_return";
/// Metric name of the final evaluation score.
pub const FINAL_EVAL_RETURN: &str = "final_eval_return";
/// Metric name of a goal task's final success rate (training episodes of the final window).
pub const FINAL_SUCCESS: &str = "final_success_rate";
/// Metric name of a goal task's final evaluation success rate.
pub const FINAL_EVAL_SUCCESS: &str = "final_eval_success_rate";
/// Metric name of the final score divided by the baseline's IQM on the task.
pub const NORMALISED_FINAL_RETURN: &str = "normalised_final_return";
/// Metric names of the adaptation numbers.
pub const PRE_SWITCH: &str = "pre_switch_return";
/// Mean return over the N iterations from the switch on.
pub const POST_SWITCH: &str = "post_switch_return";
/// Iterations to recover 90 % of the pre-switch level.
pub const RECOVERY: &str = "recovery_iterations";

/// One row of `scores.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScoreRow {
    /// Task.
    pub task: String,
    /// Algorithm.
    pub algo: String,
    /// Seed.
    pub seed: String,
    /// Sweep overrides (JSON object text).
    pub settings: String,
    /// Metric name.
    pub metric: &'static str,
    /// Value.
    pub value: f64,
}

/// Report-wide settings of the statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct StatsOptions {
    /// Bootstrap settings.
    pub bootstrap: Bootstrap,
    /// Algorithm whose IQM normalises each task's scores.
    pub baseline: String,
    /// Window N (iterations) of the adaptation table.
    pub adapt_window: usize,
}

impl Default for StatsOptions {
    /// 2,000 resamples, 95 % intervals, seed 0, baseline `ppo`, N = 20.
    fn default() -> Self {
        StatsOptions { bootstrap: Bootstrap::default(), baseline: "ppo".into(), adapt_window: 20 }
    }
}

/// The baseline group of a task: the baseline algorithm without overrides, else its first group.
pub fn baseline_group<'t, 'a>(task: &'t TaskRuns<'a>, baseline: &str) -> Option<&'t Group<'a>> {
    let of_algo = || task.groups.iter().filter(|g| g.algo == baseline);
    of_algo().find(|g| g.overrides == NO_OVERRIDES).or_else(|| of_algo().next())
}

/// Per task, each group's normalised final scores (`None` where the task has no usable baseline,
/// with the reason).
pub fn normalised_scores(task: &TaskRuns, baseline: &str) -> Result<Vec<(String, Vec<f64>)>, String> {
    let base = baseline_group(task, baseline).ok_or_else(|| format!("{}: no {baseline} runs to normalise by", task.task))?;
    let b = base.final_scores();
    let mut out = Vec::new();
    for g in &task.groups {
        let n = normalise(&g.final_scores(), &b).ok_or_else(|| {
            format!("{}: {baseline}'s IQM final return is not positive ({:.3}), so scores cannot be normalised by it", task.task, iqm(&b))
        })?;
        out.push((g.label.clone(), n));
    }
    Ok(out)
}

/// Normalised final scores of every label across tasks: (label, per-task scores), plus the
/// tasks used and the ones left out (with why).
#[derive(Debug, Clone, Default)]
pub struct Normalised {
    /// Per label (display order), the normalised scores of each task used (empty where the label
    /// has no runs on that task).
    pub labels: Vec<(String, Vec<Vec<f64>>)>,
    /// Tasks used, in order.
    pub tasks: Vec<String>,
    /// Tasks left out, with the reason.
    pub excluded: Vec<String>,
}

/// Collects the normalised scores of all tasks.
pub fn normalised_all(tasks: &[TaskRuns], baseline: &str) -> Normalised {
    let mut out = Normalised::default();
    let mut per_task = Vec::new();
    for t in tasks {
        match normalised_scores(t, baseline) {
            Ok(s) => {
                out.tasks.push(t.task.clone());
                per_task.push(s);
            }
            Err(why) => out.excluded.push(why),
        }
    }
    let used: Vec<TaskRuns> = tasks.iter().filter(|t| out.tasks.contains(&t.task)).cloned().collect();
    out.labels = label_order(&used)
        .into_iter()
        .map(|l| {
            let s = per_task.iter().map(|pt| pt.iter().find(|(gl, _)| *gl == l).map(|(_, v)| v.clone()).unwrap_or_default()).collect();
            (l, s)
        })
        .collect();
    out
}

/// Every row of `scores.csv`: per run, its final score, final evaluation score, normalised score
/// and adaptation numbers (when defined).
pub fn score_rows(tasks: &[TaskRuns], opt: &StatsOptions) -> Vec<ScoreRow> {
    let mut rows = Vec::new();
    for task in tasks {
        let base = baseline_group(task, &opt.baseline).map(Group::final_scores).unwrap_or_default();
        for g in &task.groups {
            for r in &g.runs {
                let mut push = |metric, v: Option<f64>| {
                    if let Some(value) = v.filter(|v| v.is_finite()) {
                        rows.push(ScoreRow {
                            task: task.task.clone(),
                            algo: g.algo.clone(),
                            seed: r.run.seed.clone(),
                            settings: g.overrides.clone(),
                            metric,
                            value,
                        });
                    }
                };
                push(FINAL_RETURN, r.final_return);
                push(FINAL_EVAL_RETURN, r.final_eval_return);
                push(FINAL_SUCCESS, r.final_success);
                push(FINAL_EVAL_SUCCESS, r.final_eval_success);
                push(NORMALISED_FINAL_RETURN, r.final_return.and_then(|s| normalise(&[s], &base)).map(|v| v[0]));
                if let Some(a) = run_adaptation(r, opt.adapt_window) {
                    push(PRE_SWITCH, a.pre);
                    push(POST_SWITCH, a.post);
                    push(RECOVERY, a.recovery.map(|k| k as f64));
                }
            }
        }
    }
    rows
}
