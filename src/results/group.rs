//! Grouping runs: per task, per (algorithm, sweep overrides), each run as a [`RunView`], in the
//! display order every table, figure and pair follows.
//!
//! Decisions:
//! - Groups: (task, algorithm, sweep overrides); a run without the `sweep` record has `{}`
//!   ([`NO_OVERRIDES`]); runs of a grid are never pooled.
//! - Display order: the known algorithms in [`ALGORITHM_ORDER`] (the thesis's PPO, OC, DEOC,
//!   TDEOC), then the others by name; within an algorithm, by overrides; runs by seed (numeric
//!   seeds in numeric order).
//! - P(X > Y) pairs ([`ordered_pairs`]): X later than Y in that order (so "tdeoc vs oc").
//! - Transfer tasks: the tasks where a run logged a `task_switch` event.
//! - Four-rooms logs and runs without a training iteration are set aside ([`SetAside`]).

use std::collections::BTreeMap;
use std::path::PathBuf;

use super::runs::{RunSeries, NO_OVERRIDES};
use super::topics::FOURROOMS_TOPIC;
use super::view::RunView;

/// The known algorithms in display order (the thesis's): PPO, OC, DEOC, TDEOC; any other
/// algorithm comes after them.
pub const ALGORITHM_ORDER: [&str; 4] = ["ppo", "oc", "deoc", "tdeoc"];

/// Runs of one task with the same algorithm and sweep overrides.
#[derive(Debug, Clone)]
pub struct Group<'a> {
    /// Algorithm.
    pub algo: String,
    /// Sweep overrides (compact JSON object text, `{}` for none).
    pub overrides: String,
    /// Display label: the algorithm, followed by the overrides if there are any.
    pub label: String,
    /// The runs, by seed.
    pub runs: Vec<RunView<'a>>,
}

impl Group<'_> {
    /// Final scores of the runs that have one.
    pub fn final_scores(&self) -> Vec<f64> {
        self.runs.iter().filter_map(|r| r.final_return).collect()
    }
    /// Whether the runs use options (more than one option logged).
    pub fn uses_options(&self) -> bool {
        self.runs.iter().any(|r| r.run.iterations.iter().any(|m| m.option_steps.len() > 1))
    }
}

/// One task's groups.
#[derive(Debug, Clone)]
pub struct TaskRuns<'a> {
    /// Task name.
    pub task: String,
    /// Some run of the task logged a task switch.
    pub transfer: bool,
    /// Groups in display order (known algorithms first, in thesis order).
    pub groups: Vec<Group<'a>>,
}

/// Display label of (algo, overrides).
pub fn group_label(algo: &str, overrides: &str) -> String {
    if overrides == NO_OVERRIDES {
        algo.to_string()
    } else {
        format!("{algo} {overrides}")
    }
}

/// The overrides with the run's experiment added as the key `experiment`: a folder holding runs of
/// several experiments (all of `results/`) groups them apart, since their fixed settings and
/// budgets may differ although their grid values do not.
fn with_experiment(overrides: &str, experiment: Option<&str>) -> String {
    let mut m: serde_json::Map<String, serde_json::Value> = serde_json::from_str(overrides).unwrap_or_default();
    m.insert("experiment".into(), experiment.map_or(serde_json::Value::Null, |e| e.into()));
    serde_json::Value::Object(m).to_string()
}

/// Sort key of an algorithm: known ones in [`ALGORITHM_ORDER`], then the rest by name.
pub fn algo_rank(algo: &str) -> (usize, String) {
    (ALGORITHM_ORDER.iter().position(|a| *a == algo).unwrap_or(ALGORITHM_ORDER.len()), algo.to_string())
}

/// Sort key of a seed: numeric seeds in numeric order, then the others.
fn seed_rank(seed: &str) -> (u64, String) {
    (seed.parse().unwrap_or(u64::MAX), seed.to_string())
}

/// Every group label over all tasks, in display order (algorithm order, then overrides).
pub fn label_order(tasks: &[TaskRuns]) -> Vec<String> {
    let mut keys: Vec<((usize, String), String, String)> =
        tasks.iter().flat_map(|t| t.groups.iter()).map(|g| (algo_rank(&g.algo), g.overrides.clone(), g.label.clone())).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter().map(|k| k.2).collect()
}

/// Pairs (X, Y) of groups, X later in display order than Y (e.g. TDEOC vs OC, TDEOC vs PPO).
pub fn ordered_pairs(n: usize) -> Vec<(usize, usize)> {
    (0..n).flat_map(|x| (0..x).rev().map(move |y| (x, y))).collect()
}

/// What [`group_runs`] set aside.
#[derive(Debug, Clone, Default)]
pub struct SetAside {
    /// Four-rooms experiment logs (linked, not analysed).
    pub fourrooms: Vec<PathBuf>,
    /// Runs without any training iteration.
    pub empty: Vec<PathBuf>,
}

/// A group's key within a task: ((the algorithm's order, its name), the overrides' JSON).
type GroupKey = ((usize, String), String);

/// Groups runs by task, then (algo, overrides); four-rooms logs and runs without iterations are
/// set aside.
pub fn group_runs<'a>(runs: &'a [RunSeries], warnings: &mut Vec<String>) -> (Vec<TaskRuns<'a>>, SetAside) {
    let mut aside = SetAside::default();
    let mut tasks: BTreeMap<&str, BTreeMap<GroupKey, Vec<&RunSeries>>> = BTreeMap::new();
    // Runs outside any sweep (no experiment) do not count: plain runs beside one sweep's stay as before.
    let experiments: std::collections::BTreeSet<&str> = runs.iter().filter_map(|r| r.experiment.as_deref()).collect();
    for run in runs {
        if run.other_topics.contains_key(FOURROOMS_TOPIC) {
            aside.fourrooms.push(run.path.clone());
        } else if run.iterations.is_empty() {
            aside.empty.push(run.path.clone());
        } else {
            let key =
                if experiments.len() > 1 { with_experiment(&run.overrides, run.experiment.as_deref()) } else { run.overrides.clone() };
            tasks.entry(&run.task).or_default().entry((algo_rank(&run.algo), key)).or_default().push(run);
        }
    }
    let out = tasks
        .into_iter()
        .map(|(task, groups)| {
            let groups: Vec<Group> = groups
                .into_iter()
                .map(|(((_, algo), overrides), mut members)| {
                    members.sort_by_key(|r| seed_rank(&r.seed));
                    Group {
                        label: group_label(&algo, &overrides),
                        overrides,
                        runs: members.into_iter().map(|r| RunView::new(r, warnings)).collect(),
                        algo,
                    }
                })
                .collect();
            let transfer = groups.iter().any(|g| g.runs.iter().any(|r| r.switch.is_some()));
            TaskRuns { task: task.to_string(), transfer, groups }
        })
        .collect();
    (out, aside)
}
