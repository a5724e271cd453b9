//! Pure curve computations: learning curves on a common step grid (mean and std over seeds), a
//! run's (smoothed) return and success curves, and option activity (thesis Fig. 4.7: dominant
//! option vs the others).
//!
//! Decisions: learning curves use `/train/iteration` `episode_return_mean` (iterations with no
//! finished episode are skipped); seeds are averaged on a grid of [`GRID_POINTS`] evenly spaced
//! steps with linear interpolation and no extrapolation (see [`mean_curve`]); smoothing is a
//! centred moving average over logged iterations that never averages across a task switch.

use super::smooth::moving_average_segments;
use super::view::RunView;
use crate::log::IterationMetrics;

/// Number of steps on the common grid of a learning curve.
pub const GRID_POINTS: usize = 200;

/// (global_step, episode_return_mean) of the iterations where at least one episode finished.
pub fn return_points(iterations: &[IterationMetrics]) -> Vec<(f64, f64)> {
    iterations.iter().filter_map(|m| m.episode_return_mean.filter(|r| r.is_finite()).map(|r| (m.global_step as f64, r))).collect()
}

/// (global_step, return) of a run's iterations with a finished episode, smoothed by a centred
/// moving average of half-width `smooth` (0: none) in segments split at the task switch.
pub fn return_curve(r: &RunView, smooth: usize) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64, u64)> = r
        .run
        .iterations
        .iter()
        .filter_map(|m| m.episode_return_mean.filter(|v| v.is_finite()).map(|v| (m.global_step as f64, v, m.iteration)))
        .collect();
    smoothed(r, &pts, smooth)
}

/// Goal tasks: per run, (global_step, success rate) of the iterations with a finished episode,
/// smoothed as [`return_curve`]; empty for other tasks.
pub fn success_curve(r: &RunView, smooth: usize) -> Vec<(f64, f64)> {
    let Some(success) = &r.success else { return Vec::new() };
    let pts: Vec<(f64, f64, u64)> =
        r.run.iterations.iter().zip(success).filter_map(|(m, &(rate, _))| rate.map(|v| (m.global_step as f64, v, m.iteration))).collect();
    smoothed(r, &pts, smooth)
}

/// (global_step, value) of a run's (global_step, value, iteration) points, smoothed with
/// half-width `smooth` in segments split at the run's task switch.
fn smoothed(r: &RunView, pts: &[(f64, f64, u64)], smooth: usize) -> Vec<(f64, f64)> {
    let values: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let breaks: Vec<usize> = r.switch.iter().map(|s| pts.partition_point(|p| p.2 < s.iteration)).collect();
    let smoothed = moving_average_segments(&values, smooth, &breaks);
    pts.iter().zip(smoothed).map(|(p, v)| (p.0, v)).collect()
}

/// Linear interpolation of a step-sorted curve at `x`; `None` outside its step range.
pub fn interpolate(points: &[(f64, f64)], x: f64) -> Option<f64> {
    let (first, last) = (points.first()?, points.last()?);
    if x < first.0 || x > last.0 {
        return None;
    }
    let i = points.partition_point(|p| p.0 < x);
    let hi = points.get(i)?;
    if hi.0 == x || i == 0 {
        return Some(hi.1);
    }
    let lo = points[i - 1];
    let w = (x - lo.0) / (hi.0 - lo.0);
    Some(lo.1 + w * (hi.1 - lo.1))
}

/// Mean and standard deviation over seeds at each grid step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeanCurve {
    /// Grid steps (only those covered by at least one run).
    pub steps: Vec<f64>,
    /// Mean return over the runs covering each step.
    pub mean: Vec<f64>,
    /// Population standard deviation (ddof 0) over the same runs.
    pub std: Vec<f64>,
    /// Number of runs covering each step.
    pub count: Vec<usize>,
}

/// The values of every run at `grid_points` evenly spaced x from the earliest to the latest
/// logged x. Each run is linearly interpolated and only counted inside its own x range (no
/// extrapolation), so a truncated run contributes up to where it stopped; grid points no run
/// covers are left out.
pub fn grid_samples(runs: &[Vec<(f64, f64)>], grid_points: usize) -> Vec<(f64, Vec<f64>)> {
    let firsts = runs.iter().filter_map(|r| r.first().map(|p| p.0));
    let lasts = runs.iter().filter_map(|r| r.last().map(|p| p.0));
    let (Some(lo), Some(hi)) = (firsts.reduce(f64::min), lasts.reduce(f64::max)) else {
        return Vec::new();
    };
    let n = if hi > lo { grid_points.max(2) } else { 1 };
    (0..n)
        .map(|g| if n > 1 { lo + (hi - lo) * g as f64 / (n - 1) as f64 } else { lo })
        .map(|x| (x, runs.iter().filter_map(|r| interpolate(r, x)).collect::<Vec<f64>>()))
        .filter(|(_, ys)| !ys.is_empty())
        .collect()
}

/// Averages runs on the grid of [`grid_samples`]: mean and population std at each grid step.
pub fn mean_curve(runs: &[Vec<(f64, f64)>], grid_points: usize) -> MeanCurve {
    let mut out = MeanCurve::default();
    for (x, ys) in grid_samples(runs, grid_points) {
        let mean = ys.iter().sum::<f64>() / ys.len() as f64;
        let var = ys.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / ys.len() as f64;
        out.steps.push(x);
        out.mean.push(mean);
        out.std.push(var.sqrt());
        out.count.push(ys.len());
    }
    out
}

/// The option with the most active steps over the whole run (ties: lowest index).
pub fn dominant_option(iterations: &[IterationMetrics]) -> Option<usize> {
    let k = iterations.iter().map(|m| m.option_steps.len()).max()?;
    let totals: Vec<u64> = (0..k).map(|o| iterations.iter().map(|m| m.option_steps.get(o).copied().unwrap_or(0)).sum()).collect();
    (0..k).rev().max_by_key(|&o| totals[o])
}

/// Steps per iteration of the dominant option and of all other options together.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OptionActivity {
    /// Index of the dominant option.
    pub dominant: usize,
    /// Iteration indices.
    pub iteration: Vec<f64>,
    /// Steps of the dominant option in each iteration.
    pub dominant_steps: Vec<f64>,
    /// Steps of all other options in each iteration.
    pub other_steps: Vec<f64>,
}

/// Option activity of a run; `None` for runs with fewer than two options (e.g. PPO).
pub fn option_activity(iterations: &[IterationMetrics]) -> Option<OptionActivity> {
    let dominant = dominant_option(iterations)?;
    if iterations.iter().map(|m| m.option_steps.len()).max()? < 2 {
        return None;
    }
    let mut act = OptionActivity { dominant, ..Default::default() };
    for m in iterations {
        let dom = m.option_steps.get(dominant).copied().unwrap_or(0);
        let all: u64 = m.option_steps.iter().sum();
        act.iteration.push(m.iteration as f64);
        act.dominant_steps.push(dom as f64);
        act.other_steps.push((all - dom) as f64);
    }
    Some(act)
}
