//! The thesis's four-rooms statistic after the goal move (algorithms.md §9, note under the table;
//! thesis Fig. 4.2: "TDEOC recovers faster than OC by almost 70 steps"): per algorithm and for the
//! gap OC − TDEOC,
//! - the peak of the per-episode mean steps (mean over runs, unsmoothed) in the `PEAK_EPISODES`
//!   (30) episodes after the move, i.e. episodes [m, m + 30) for the move at the start of episode
//!   m; for the gap, the peak of the per-episode difference of the two mean curves;
//! - the mean steps over episodes [m, m + 10), [m, m + 30) and [m, m + 100) (`WINDOW_LENGTHS`);
//!
//! each with a 95 % percentile-bootstrap confidence interval over runs.
//!
//! Decisions the spec leaves open:
//! - Bootstrap: `ExperimentConfig::bootstrap_resamples` (10 000) resamples; in each, every
//!   algorithm's runs are drawn with replacement, independently per algorithm (its runs are
//!   independent of the other's), and every statistic is recomputed from that one resample. The
//!   interval is the 2.5 % and 97.5 % quantiles of the resampled values (linear interpolation
//!   between order statistics). The resampling RNG is ChaCha8 keyed by the root seed on stream
//!   [`BOOTSTRAP_STREAM`], which no run uses, so the intervals are reproducible.
//! - The peak's episode is the arg-max of the full-data curve; the resampled peaks may sit at
//!   other episodes (the statistic is the peak value, as the thesis read it off the plot).
//! - Windows that run past the last episode are cut there; with no goal move there is nothing
//!   to report (`None`).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::config::Algorithm;
use super::experiment::{ExperimentResult, RunResult};
use super::summary::per_run_window_means;
use crate::results::stats::{quantile_sorted, Estimate};

/// Episodes after the move searched for the peak (spec: 30).
pub const PEAK_EPISODES: usize = 30;
/// Lengths of the windows that start at the move (spec: 1000–1010, 1000–1030, 1000–1100).
pub const WINDOW_LENGTHS: [usize; 3] = [10, 30, 100];
/// Coverage of the confidence intervals.
pub const CONFIDENCE: f64 = 0.95;
/// ChaCha8 stream of the bootstrap (runs use `(algorithm id << 32) | run`, ids 1 and 2).
pub const BOOTSTRAP_STREAM: u64 = 3 << 32;

/// The peak of a per-episode curve in the episodes after the move.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// Episode (0-based) where the full-data curve peaks.
    pub episode: usize,
    /// The peak value (steps, or steps of OC minus steps of TDEOC for the gap).
    pub steps: Estimate,
}

/// The mean over the episodes [start, end).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Window {
    /// First episode (inclusive).
    pub start: usize,
    /// Last episode (exclusive).
    pub end: usize,
    /// Mean steps (or the OC − TDEOC difference of the means).
    pub mean: Estimate,
}

/// Peak and windows of one curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recovery {
    /// The peak in the `PEAK_EPISODES` episodes after the move.
    pub peak: Peak,
    /// The windows of `WINDOW_LENGTHS`.
    pub windows: Vec<Window>,
}

/// One algorithm's recovery.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlgorithmRecovery {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Number of runs.
    pub runs: usize,
    /// Its statistics.
    pub recovery: Recovery,
}

/// Everything the summary and the log report about the recovery after the move.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecoveryStats {
    /// Episode at whose start the goal moved.
    pub move_episode: usize,
    /// Episodes searched for the peak (30, fewer if the run is shorter).
    pub peak_episodes: usize,
    /// Bootstrap resamples.
    pub resamples: usize,
    /// Coverage of the intervals (0.95).
    pub confidence: f64,
    /// Per algorithm, in the experiment's order.
    pub algorithms: Vec<AlgorithmRecovery>,
    /// OC − TDEOC (positive = TDEOC faster), when both were run.
    pub gap: Option<Recovery>,
}

/// Per-run numbers the statistics are computed from.
struct RunTable {
    /// steps[r][e]: run r's steps in the e-th episode after the move (e < peak_episodes).
    steps: Vec<Vec<f64>>,
    /// windows[w][r]: run r's mean steps in window w.
    windows: Vec<Vec<f64>>,
}

/// The statistics of one resample: the mean curve after the move and the window means.
struct Sample {
    curve: Vec<f64>,
    windows: Vec<f64>,
}

impl RunTable {
    fn new(runs: &[RunResult], windows: &[(usize, usize)], m: usize, p: usize) -> Option<RunTable> {
        let steps: Vec<Vec<f64>> = runs
            .iter()
            .map(|r| r.steps_per_episode.get(m..m + p).map(|s| s.iter().map(|&x| f64::from(x)).collect()))
            .collect::<Option<_>>()?;
        let windows: Vec<Vec<f64>> = windows.iter().map(|&(s, e)| per_run_window_means(runs, s, e)).collect();
        (!steps.is_empty() && windows.iter().all(|w| w.len() == steps.len())).then_some(RunTable { steps, windows })
    }

    fn sample(&self, idx: &[usize]) -> Sample {
        let n = idx.len() as f64;
        let curve = mean_curve(idx.iter().map(|&r| self.steps[r].as_slice()));
        let windows = self.windows.iter().map(|w| idx.iter().map(|&r| w[r]).sum::<f64>() / n).collect();
        Sample { curve, windows }
    }
}

/// The per-episode mean of equally long curves (one per run).
pub fn mean_curve<'a>(runs: impl IntoIterator<Item = &'a [f64]>) -> Vec<f64> {
    let (mut curve, mut n) = (Vec::new(), 0usize);
    for steps in runs {
        curve.resize(steps.len(), 0.0);
        for (c, s) in curve.iter_mut().zip(steps) {
            *c += s;
        }
        n += 1;
    }
    curve.iter_mut().for_each(|c| *c /= n as f64);
    curve
}

/// The peak of the per-episode gap between two groups' mean curves, mean(x) − mean(y): (the
/// episode's index in the curves, the gap there) — the thesis's "TDEOC recovers faster by almost
/// 70 steps" with x = OC and y = TDEOC.
pub fn peak_gap<'a>(x: impl IntoIterator<Item = &'a [f64]>, y: impl IntoIterator<Item = &'a [f64]>) -> (usize, f64) {
    peak(&difference(&mean_curve(x), &mean_curve(y)))
}

/// The first maximum of `curve`: (index, value).
fn peak(curve: &[f64]) -> (usize, f64) {
    curve.iter().copied().enumerate().fold((0, f64::NEG_INFINITY), |best, (i, v)| if v > best.1 { (i, v) } else { best })
}

fn estimate(value: f64, mut resampled: Vec<f64>) -> Estimate {
    resampled.sort_by(f64::total_cmp);
    let tail = (1.0 - CONFIDENCE) / 2.0;
    Estimate { point: value, lo: quantile_sorted(&resampled, tail), hi: quantile_sorted(&resampled, 1.0 - tail) }
}

/// Accumulates one curve's statistic over the resamples.
struct Collected {
    peak: Vec<f64>,
    windows: Vec<Vec<f64>>,
}

impl Collected {
    fn new(windows: usize, resamples: usize) -> Self {
        Collected { peak: Vec::with_capacity(resamples), windows: vec![Vec::with_capacity(resamples); windows] }
    }
    fn push(&mut self, curve: &[f64], windows: &[f64]) {
        self.peak.push(peak(curve).1);
        for (acc, w) in self.windows.iter_mut().zip(windows) {
            acc.push(*w);
        }
    }
    fn finish(self, full_curve: &[f64], full_windows: &[f64], m: usize, bounds: &[(usize, usize)]) -> Recovery {
        let (at, value) = peak(full_curve);
        Recovery {
            peak: Peak { episode: m + at, steps: estimate(value, self.peak) },
            windows: self
                .windows
                .into_iter()
                .zip(full_windows)
                .zip(bounds)
                .map(|((acc, &v), &(start, end))| Window { start, end, mean: estimate(v, acc) })
                .collect(),
        }
    }
}

fn difference(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// The recovery statistics of an experiment (`None` without a goal move or without an episode
/// after it).
pub fn recovery_stats(result: &ExperimentResult) -> Option<RecoveryStats> {
    let cfg = &result.config;
    let m = cfg.goal_move_episode?;
    let episodes = result.algorithms.iter().flat_map(|a| a.runs.iter().map(|r| r.steps_per_episode.len())).min()?;
    let p = PEAK_EPISODES.min(episodes.checked_sub(m)?);
    if p == 0 {
        return None;
    }
    let bounds: Vec<(usize, usize)> = WINDOW_LENGTHS.iter().map(|&l| (m, (m + l).min(episodes))).collect();
    let tables: Vec<(Algorithm, RunTable)> =
        result.algorithms.iter().map(|a| Some((a.algorithm, RunTable::new(&a.runs, &bounds, m, p)?))).collect::<Option<_>>()?;
    let pair = |alg| tables.iter().position(|(a, _)| *a == alg);
    let gap_pair = pair(Algorithm::Oc).zip(pair(Algorithm::Tdeoc));

    let full: Vec<Sample> = tables.iter().map(|(_, t)| t.sample(&(0..t.steps.len()).collect::<Vec<_>>())).collect();
    let b = cfg.bootstrap_resamples;
    let mut per_alg: Vec<Collected> = tables.iter().map(|_| Collected::new(bounds.len(), b)).collect();
    let mut gap = Collected::new(bounds.len(), b);
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.root_seed);
    rng.set_stream(BOOTSTRAP_STREAM);
    let mut idx = Vec::new();
    for _ in 0..b {
        let samples: Vec<Sample> = tables
            .iter()
            .map(|(_, t)| {
                let n = t.steps.len();
                idx.clear();
                idx.extend((0..n).map(|_| rng.gen_range(0..n)));
                t.sample(&idx)
            })
            .collect();
        for (acc, s) in per_alg.iter_mut().zip(&samples) {
            acc.push(&s.curve, &s.windows);
        }
        if let Some((oc, td)) = gap_pair {
            gap.push(&difference(&samples[oc].curve, &samples[td].curve), &difference(&samples[oc].windows, &samples[td].windows));
        }
    }
    let gap = gap_pair.map(|(oc, td)| {
        gap.finish(&difference(&full[oc].curve, &full[td].curve), &difference(&full[oc].windows, &full[td].windows), m, &bounds)
    });
    let algorithms = tables
        .iter()
        .zip(per_alg)
        .zip(&full)
        .map(|(((algorithm, t), acc), f)| AlgorithmRecovery {
            algorithm: *algorithm,
            runs: t.steps.len(),
            recovery: acc.finish(&f.curve, &f.windows, m, &bounds),
        })
        .collect();
    Some(RecoveryStats { move_episode: m, peak_episodes: p, resamples: b, confidence: CONFIDENCE, algorithms, gap })
}

fn cell(e: &Estimate) -> String {
    format!("{:.1} [{:.1}, {:.1}]", e.point, e.lo, e.hi)
}

/// The recovery table (Markdown): one row per statistic, one column per algorithm and the gap.
pub fn recovery_table(stats: &RecoveryStats) -> String {
    let names: Vec<String> = stats.algorithms.iter().map(|a| a.algorithm.name().to_uppercase()).collect();
    let gap_col = stats.gap.is_some();
    let mut s = format!(
        "Recovery after the goal move at episode {} (mean steps over runs; [95 % bootstrap CI over runs, {} resamples]; episodes [a, b)):\n\n| statistic | {}{} |\n|---|{}{}\n",
        stats.move_episode,
        stats.resamples,
        names.join(" | "),
        if gap_col { " | OC − TDEOC" } else { "" },
        "---|".repeat(names.len()),
        if gap_col { "---|" } else { "" },
    );
    let m = stats.move_episode;
    let mut row = |label: String, cells: Vec<String>| s += &format!("| {label} | {} |\n", cells.join(" | "));
    let peak_cell = |r: &Recovery| format!("{} at {}", cell(&r.peak.steps), r.peak.episode);
    let all: Vec<&Recovery> = stats.algorithms.iter().map(|a| &a.recovery).chain(stats.gap.as_ref()).collect();
    row(format!("peak per-episode mean, {m}–{}", m + stats.peak_episodes), all.iter().map(|r| peak_cell(r)).collect());
    for w in 0..all[0].windows.len() {
        let (a, b) = (all[0].windows[w].start, all[0].windows[w].end);
        row(format!("mean, {a}–{b}"), all.iter().map(|r| cell(&r.windows[w].mean)).collect());
    }
    s
}
