//! Summaries of an experiment: mean/std curves, episode-window means and the OC − TDEOC gap.

use super::config::Algorithm;
use super::experiment::{ExperimentResult, RunResult};

/// Mean and (population) standard deviation over runs of the steps of every episode.
pub fn steps_mean_std(runs: &[RunResult]) -> (Vec<f64>, Vec<f64>) {
    let episodes = runs.iter().map(|r| r.steps_per_episode.len()).min().unwrap_or(0);
    let n = runs.len() as f64;
    let mut mean = vec![0.0; episodes];
    let mut std = vec![0.0; episodes];
    for e in 0..episodes {
        let m = runs.iter().map(|r| f64::from(r.steps_per_episode[e])).sum::<f64>() / n;
        let v = runs.iter().map(|r| (f64::from(r.steps_per_episode[e]) - m).powi(2)).sum::<f64>() / n;
        mean[e] = m;
        std[e] = v.sqrt();
    }
    (mean, std)
}

/// Mean steps per episode over episodes `[start, end)` and runs, with its standard error over runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowMean {
    /// First episode (inclusive).
    pub start: usize,
    /// Last episode (exclusive).
    pub end: usize,
    /// Mean over runs of each run's mean steps in the window.
    pub mean: f64,
    /// Standard error of that mean over runs.
    pub std_error: f64,
}

/// Each run's mean steps over episodes `[start, end)` (runs whose window is empty are left out).
pub fn per_run_window_means(runs: &[RunResult], start: usize, end: usize) -> Vec<f64> {
    runs.iter()
        .filter_map(|r| {
            let w = r.steps_per_episode.get(start..end.min(r.steps_per_episode.len()))?;
            (!w.is_empty()).then(|| w.iter().map(|&s| f64::from(s)).sum::<f64>() / w.len() as f64)
        })
        .collect()
}

/// The [`WindowMean`] of a set of runs (`None` if there are no runs or the window is empty).
pub fn window_mean(runs: &[RunResult], start: usize, end: usize) -> Option<WindowMean> {
    let per_run = per_run_window_means(runs, start, end);
    if per_run.is_empty() {
        return None;
    }
    let n = per_run.len() as f64;
    let mean = per_run.iter().sum::<f64>() / n;
    let var = if per_run.len() > 1 { per_run.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    Some(WindowMean { start, end, mean, std_error: (var / n).sqrt() })
}

/// Window means of every algorithm for every window: `result[w] = [(algorithm, mean)]`.
pub fn window_table(result: &ExperimentResult, windows: &[(usize, usize)]) -> Vec<Vec<(Algorithm, WindowMean)>> {
    windows
        .iter()
        .map(|&(s, e)| result.algorithms.iter().filter_map(|a| window_mean(&a.runs, s, e).map(|w| (a.algorithm, w))).collect())
        .collect()
}

/// Mean steps of OC minus TDEOC over `[start, end)` (positive = TDEOC faster).
pub fn oc_minus_tdeoc(result: &ExperimentResult, start: usize, end: usize) -> Option<f64> {
    let oc = window_mean(result.runs(Algorithm::Oc)?, start, end)?;
    let tdeoc = window_mean(result.runs(Algorithm::Tdeoc)?, start, end)?;
    Some(oc.mean - tdeoc.mean)
}

/// Termination maps `[option][state]` averaged over runs (options are exchangeable across runs,
/// so this mostly shows where *any* option terminates).
pub fn mean_termination_map(runs: &[RunResult], at_snapshot: bool) -> Vec<Vec<f64>> {
    fn pick(r: &RunResult, at_snapshot: bool) -> &Vec<Vec<f64>> {
        if at_snapshot {
            &r.termination_at_snapshot
        } else {
            &r.termination_final
        }
    }
    let Some(first) = runs.first() else { return Vec::new() };
    let mut out: Vec<Vec<f64>> = pick(first, at_snapshot).iter().map(|o| vec![0.0; o.len()]).collect();
    for r in runs {
        for (acc, map) in out.iter_mut().zip(pick(r, at_snapshot)) {
            for (a, b) in acc.iter_mut().zip(map) {
                *a += b / runs.len() as f64;
            }
        }
    }
    out
}
