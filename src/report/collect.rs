//! Reading a folder of runs (with progress) and grouping them: per task, per (algo, sweep
//! overrides), each run with the numbers the report derives from its log.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::stats::{final_score, final_window, mean};
use super::topics::{decode_topic, EvalEpisode, Trajectory, EVAL_TOPIC, FOURROOMS_TOPIC, TRAJECTORY_TOPIC};
use crate::log::messages::event_kind;
use crate::plot::colours::ALGORITHM_COLOURS;
use crate::plot::inputs::collect_run_files;
use crate::plot::runs::{RunSeries, NO_OVERRIDES};
use crate::plot::summary::iteration_returns;
use crate::plot::{load_runs, PlotError, PlotReport};

/// Reads every run under `dir`, one folder at a time, telling `progress` about each folder.
/// Returns the runs and what was used, truncated and skipped.
pub fn read_runs(dir: &Path, progress: &mut dyn FnMut(&str)) -> Result<(Vec<RunSeries>, PlotReport, usize), PlotError> {
    let files = collect_run_files(&[dir.to_path_buf()])?;
    let mut by_folder: BTreeMap<PathBuf, Vec<PathBuf>> = BTreeMap::new();
    for f in &files {
        by_folder.entry(f.parent().map(Path::to_path_buf).unwrap_or_default()).or_default().push(f.clone());
    }
    let (mut runs, mut report) = (Vec::new(), PlotReport::default());
    let total = by_folder.len();
    for (i, (folder, parts)) in by_folder.iter().enumerate() {
        let bytes: u64 = parts.iter().filter_map(|p| std::fs::metadata(p).ok()).map(|m| m.len()).sum();
        progress(&format!("[{}/{total}] reading {} ({} file{}, {:.1} MB)", i + 1, folder.display(), parts.len(), if parts.len() == 1 { "" } else { "s" }, bytes as f64 / 1e6));
        // A folder without nested run logs is read as a folder (so a run's part files stay
        // together); otherwise its own files are passed one by one.
        let nested = files.iter().any(|f| f.starts_with(folder) && f.parent() != Some(folder.as_path()));
        let inputs = if nested { parts.clone() } else { vec![folder.clone()] };
        let (r, rep) = load_runs(&inputs)?;
        runs.extend(r);
        report.used.extend(rep.used);
        report.truncated.extend(rep.truncated);
        report.skipped.extend(rep.skipped);
    }
    Ok((runs, report, files.len()))
}

/// The task switch of a transfer run (first `task_switch` event).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwitchPoint {
    /// Iteration in which the switch happened.
    pub iteration: u64,
    /// Global step of the switch.
    pub global_step: u64,
}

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

/// Whether an episode of a goal task (the pixel tasks) reached its goal: their only reward is
/// MiniWorld's 1 − 0.2·t/T ≥ 0.8 on reaching it, so a return above 0 is a success.
pub fn goal_reached(episode_return: f64) -> bool {
    episode_return > 0.0
}

/// Whether a task's success rate is reported: the pixel tasks, whose return is 0 or a success.
pub fn is_goal_task(task: &str) -> bool {
    crate::envs::is_pixel_task(task)
}

/// A run with what the report derives from it.
#[derive(Debug, Clone)]
pub struct RunView<'a> {
    /// The run.
    pub run: &'a RunSeries,
    /// (mean return, episodes finished) per iteration.
    pub returns: Vec<(Option<f64>, u64)>,
    /// Final score ([`final_score`]).
    pub final_return: Option<f64>,
    /// Goal tasks: (success rate, episodes finished) of the training episodes per iteration.
    pub success: Option<Vec<(Option<f64>, u64)>>,
    /// Goal tasks: success rate of the training episodes in the final window ([`final_score`]).
    pub final_success: Option<f64>,
    /// Goal tasks: success rate of the evaluation episodes of the final window's rounds.
    pub final_eval_success: Option<f64>,
    /// Evaluation rounds in order.
    pub eval: Vec<EvalRound>,
    /// Mean evaluation return of the rounds in the final window (else of the last round).
    pub final_eval_return: Option<f64>,
    /// The task switch, for transfer runs.
    pub switch: Option<SwitchPoint>,
    /// Recorded trajectories (consistent ones only).
    pub trajectories: Vec<Trajectory>,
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
        .map(|(iteration, (global_step, v))| EvalRound { iteration, global_step, mean_return: mean(&v), episodes: v.len(), successes: v.iter().filter(|&&r| goal_reached(r)).count() })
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

impl<'a> RunView<'a> {
    /// Derives the report's numbers from `run`; unreadable messages go to `warnings`.
    pub fn new(run: &'a RunSeries, warnings: &mut Vec<String>) -> RunView<'a> {
        let returns = iteration_returns(run);
        let eval = eval_rounds(&decode_topic::<EvalEpisode>(run, EVAL_TOPIC, warnings));
        let all: Vec<Trajectory> = decode_topic(run, TRAJECTORY_TOPIC, warnings);
        let n_all = all.len();
        let trajectories: Vec<Trajectory> = all.into_iter().filter(Trajectory::is_consistent).collect();
        if trajectories.len() < n_all {
            warnings.push(format!("{}: {} {TRAJECTORY_TOPIC} messages have arrays of mismatched lengths and were skipped", run.path.display(), n_all - trajectories.len()));
        }
        let switch = run.events.iter().find(|e| e.kind == event_kind::TASK_SWITCH).map(|e| SwitchPoint { iteration: e.iteration, global_step: e.global_step });
        let goal = is_goal_task(&run.task);
        let success = goal.then(|| iteration_success(run));
        RunView {
            final_return: final_score(&returns),
            final_success: success.as_deref().and_then(final_score),
            final_eval_success: if goal { final_eval_success(&eval, returns.len()) } else { None },
            success,
            final_eval_return: final_eval_score(&eval, returns.len()),
            returns,
            eval,
            switch,
            trajectories,
            run,
        }
    }
}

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

/// Sort key of an algorithm: known ones in thesis order (PPO, OC, DEOC, TDEOC), then the rest.
fn algo_rank(algo: &str) -> (usize, String) {
    (ALGORITHM_COLOURS.iter().position(|(a, _)| *a == algo).unwrap_or(ALGORITHM_COLOURS.len()), algo.to_string())
}

/// Sort key of a seed: numeric seeds in numeric order, then the others.
fn seed_rank(seed: &str) -> (u64, String) {
    (seed.parse().unwrap_or(u64::MAX), seed.to_string())
}

/// Every group label over all tasks, in display order (algorithm order, then overrides).
pub fn label_order(tasks: &[TaskRuns]) -> Vec<String> {
    let mut keys: Vec<((usize, String), String, String)> = tasks.iter().flat_map(|t| t.groups.iter()).map(|g| (algo_rank(&g.algo), g.overrides.clone(), g.label.clone())).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter().map(|k| k.2).collect()
}

/// What [`group_runs`] set aside.
#[derive(Debug, Clone, Default)]
pub struct SetAside {
    /// Four-rooms experiment logs (linked, not analysed).
    pub fourrooms: Vec<PathBuf>,
    /// Runs without any training iteration.
    pub empty: Vec<PathBuf>,
}

/// Groups runs by task, then (algo, overrides); four-rooms logs and runs without iterations are
/// set aside.
pub fn group_runs<'a>(runs: &'a [RunSeries], warnings: &mut Vec<String>) -> (Vec<TaskRuns<'a>>, SetAside) {
    let mut aside = SetAside::default();
    let mut tasks: BTreeMap<&str, BTreeMap<((usize, String), &str), Vec<&RunSeries>>> = BTreeMap::new();
    for run in runs {
        if run.other_topics.contains_key(FOURROOMS_TOPIC) {
            aside.fourrooms.push(run.path.clone());
        } else if run.iterations.is_empty() {
            aside.empty.push(run.path.clone());
        } else {
            tasks.entry(&run.task).or_default().entry((algo_rank(&run.algo), &run.overrides)).or_default().push(run);
        }
    }
    let out = tasks
        .into_iter()
        .map(|(task, groups)| {
            let groups: Vec<Group> = groups
                .into_iter()
                .map(|(((_, algo), overrides), mut members)| {
                    members.sort_by_key(|r| seed_rank(&r.seed));
                    Group { label: group_label(&algo, overrides), overrides: overrides.to_string(), runs: members.into_iter().map(|r| RunView::new(r, warnings)).collect(), algo }
                })
                .collect();
            let transfer = groups.iter().any(|g| g.runs.iter().any(|r| r.switch.is_some()));
            TaskRuns { task: task.to_string(), transfer, groups }
        })
        .collect();
    (out, aside)
}
