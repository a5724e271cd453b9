//! The statistics of the results, after rliable (Agarwal et al., "Deep RL at the Edge of the
//! Statistical Precipice", NeurIPS 2021): pure functions on score arrays, no I/O, so tests can
//! call them with hand-made numbers and the figures only read their results.
//!
//! Conventions (the choices the spec leaves open):
//! - Final score of a run ([`final_score`]): the mean return of the episodes that finished in the
//!   last 10 % of its iterations (⌈0.1·n⌉, at least one), each episode weighted equally (so an
//!   iteration's `episode_return_mean` counts `episodes` times). `None` if none finished there.
//! - IQM ([`iqm`]) is scipy's `trim_mean(x, 0.25)`, as rliable uses: sort, drop ⌊0.25·n⌋ values
//!   at each end, average the rest. Fractional counts are rounded down, never weighted: n = 5
//!   drops one value per end (mean of 3), n = 6 also one (mean of 4), n ≤ 3 drops none.
//! - Bootstrap ([`Bootstrap`]): stratified — each task's runs are resampled with replacement
//!   within that task, independently per task (and, for P(X > Y), independently per algorithm);
//!   percentile intervals with numpy's default linear interpolation between order statistics.
//!   Every estimate draws from ChaCha8 keyed by the stated root seed, on a stream named by the
//!   estimate ([`stream_id`], FNV-1a of a text key), so adding an estimate never shifts another.
//! - P(X > Y) ([`probability_of_improvement`]) is the Mann–Whitney U statistic over all run pairs
//!   (ties ½) divided by n·m; across tasks, the mean over tasks (rliable's average P(X > Y)).
//! - Performance profile ([`performance_profile`]): rliable's score distribution, the fraction of
//!   all runs (pooled over tasks) whose score is strictly above τ.
//! - Normalisation ([`normalise`]): score / the baseline's IQM on the same task; undefined (None)
//!   when that IQM is not positive, since dividing by it would flip or blow up the order.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Fraction of a run's last iterations whose episodes make its final score.
pub const FINAL_FRACTION: f64 = 0.1;

/// Proportion cut from each end for the interquartile mean.
pub const IQM_TRIM: f64 = 0.25;

/// Number of last iterations that make the final score of a run with `n` iterations:
/// ⌈[`FINAL_FRACTION`]·n⌉, at least 1, at most n.
pub fn final_window(n: usize) -> usize {
    ((n as f64 * FINAL_FRACTION).ceil() as usize).max(1).min(n)
}

/// Episode-weighted mean of per-iteration mean returns: each pair is (mean return of the episodes
/// that finished in an iteration, how many finished). Iterations without a finished episode, or
/// with a non-finite mean, are skipped; `None` if nothing is left.
pub fn episode_weighted_mean(iterations: &[(Option<f64>, u64)]) -> Option<f64> {
    let (mut sum, mut count) = (0.0, 0u64);
    for &(mean, episodes) in iterations {
        if let Some(m) = mean.filter(|m| m.is_finite()) {
            let w = episodes.max(1); // an iteration that logged a mean finished at least one episode
            sum += m * w as f64;
            count += w;
        }
    }
    (count > 0).then(|| sum / count as f64)
}

/// Final score of one run: [`episode_weighted_mean`] over its last [`final_window`] iterations.
pub fn final_score(iterations: &[(Option<f64>, u64)]) -> Option<f64> {
    let n = iterations.len();
    episode_weighted_mean(&iterations[n - final_window(n)..])
}

/// Arithmetic mean; NaN for an empty slice.
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    x.iter().sum::<f64>() / x.len() as f64
}

/// Population standard deviation (ddof 0); NaN for an empty slice.
pub fn std_population(x: &[f64]) -> f64 {
    let m = mean(x);
    mean(&x.iter().map(|v| (v - m).powi(2)).collect::<Vec<_>>()).sqrt()
}

/// Sample standard deviation (n − 1); NaN for fewer than two values.
pub fn std_sample(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return f64::NAN;
    }
    let m = mean(x);
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// Interquartile range: 75th minus 25th percentile, numpy's linear interpolation; NaN if empty.
pub fn iqr(x: &[f64]) -> f64 {
    let v = sorted(x);
    quantile_sorted(&v, 0.75) - quantile_sorted(&v, 0.25)
}

/// Mean and sample standard deviation ([`std_sample`], but 0 for fewer than two values) of the
/// runs of one group, as the `summarize` table gives them; the mean is NaN for an empty slice.
pub fn mean_std_sample(x: &[f64]) -> (f64, f64) {
    (mean(x), if x.len() > 1 { std_sample(x) } else { 0.0 })
}

/// A sorted copy (total order; NaN sorts last).
fn sorted(x: &[f64]) -> Vec<f64> {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

/// Median (mean of the two middle values for an even count); NaN for an empty slice.
pub fn median(x: &[f64]) -> f64 {
    let v = sorted(x);
    let n = v.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// scipy's `trim_mean(x, proportion)`: drops ⌊proportion·n⌋ values at each end of the sorted
/// data (rounded down, no fractional weights) and averages the rest; NaN for an empty slice.
pub fn trimmed_mean(x: &[f64], proportion: f64) -> f64 {
    let v = sorted(x);
    let cut = (proportion * v.len() as f64).floor() as usize;
    if v.is_empty() || 2 * cut >= v.len() {
        return if v.is_empty() { f64::NAN } else { median(&v) };
    }
    mean(&v[cut..v.len() - cut])
}

/// Interquartile mean: [`trimmed_mean`] with proportion 0.25 (the middle 50 %).
pub fn iqm(x: &[f64]) -> f64 {
    trimmed_mean(x, IQM_TRIM)
}

/// IQM of all runs of all tasks pooled (rliable's `aggregate_iqm`).
pub fn aggregate_iqm(tasks: &[Vec<f64>]) -> f64 {
    iqm(&tasks.concat())
}

/// Mann–Whitney U of X against Y: the number of pairs (x, y) with x > y, ties counting ½.
pub fn mann_whitney_u(x: &[f64], y: &[f64]) -> f64 {
    let mut u = 0.0;
    for a in x {
        for b in y {
            u += if a > b {
                1.0
            } else if a == b {
                0.5
            } else {
                0.0
            };
        }
    }
    u
}

/// P(X > Y) on one task: U / (n·m); NaN if either side has no runs.
pub fn probability_of_improvement(x: &[f64], y: &[f64]) -> f64 {
    if x.is_empty() || y.is_empty() {
        return f64::NAN;
    }
    mann_whitney_u(x, y) / (x.len() * y.len()) as f64
}

/// Average P(X > Y) over tasks (`xs[t]`, `ys[t]`: the runs of task t); tasks where either side
/// has no runs are left out.
pub fn average_probability_of_improvement(xs: &[Vec<f64>], ys: &[Vec<f64>]) -> f64 {
    let per_task: Vec<f64> = xs.iter().zip(ys).map(|(x, y)| probability_of_improvement(x, y)).filter(|p| p.is_finite()).collect();
    mean(&per_task)
}

/// Performance profile (score distribution): for each τ, the fraction of all runs, pooled over
/// tasks, whose score is strictly above τ.
pub fn performance_profile(tasks: &[Vec<f64>], taus: &[f64]) -> Vec<f64> {
    let all = tasks.concat();
    taus.iter().map(|&t| all.iter().filter(|&&s| s > t).count() as f64 / all.len().max(1) as f64).collect()
}

/// Scores divided by the baseline's IQM on the same task; `None` if that IQM is not positive
/// (or not finite).
pub fn normalise(scores: &[f64], baseline: &[f64]) -> Option<Vec<f64>> {
    let b = iqm(baseline);
    (b.is_finite() && b > 0.0).then(|| scores.iter().map(|s| s / b).collect())
}

/// Quantile `q` ∈ [0, 1] of sorted data, linearly interpolated between order statistics (numpy's
/// default); NaN for empty data.
pub fn quantile_sorted(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    v[lo] + (pos - lo as f64) * (v[hi] - v[lo])
}

/// Pearson's correlation of paired samples; `None` for fewer than two pairs, unequal lengths, or
/// a constant sample.
pub fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    (sxx > 0.0 && syy > 0.0).then(|| (sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0))
}

/// A point estimate with its confidence interval (the report's stratified bootstraps and the
/// four-rooms recovery's percentile bootstrap). Serialised as `value`, `ci_low`, `ci_high`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// The statistic on the data itself.
    #[serde(rename = "value")]
    pub point: f64,
    /// Lower end of the interval.
    #[serde(rename = "ci_low")]
    pub lo: f64,
    /// Upper end of the interval.
    #[serde(rename = "ci_high")]
    pub hi: f64,
}

/// 64-bit FNV-1a of `key`: the ChaCha8 stream of the estimate named `key`.
pub fn stream_id(key: &str) -> u64 {
    key.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// Settings of the percentile bootstrap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bootstrap {
    /// Number of resamples (rliable: 2,000 for profiles, 50,000 for point estimates).
    pub resamples: usize,
    /// Coverage of the interval, e.g. 0.95.
    pub confidence: f64,
    /// Root seed of every resampling stream.
    pub seed: u64,
}

impl Default for Bootstrap {
    /// 2,000 resamples, 95 % intervals, seed 0.
    fn default() -> Self {
        Bootstrap { resamples: 2000, confidence: 0.95, seed: 0 }
    }
}

/// Draws a stratified resample of `src` into `dst`: each stratum's values with replacement,
/// as many as it has.
fn resample_into(rng: &mut ChaCha8Rng, src: &[Vec<f64>], dst: &mut [Vec<f64>]) {
    for (s, d) in src.iter().zip(dst.iter_mut()) {
        d.clear();
        d.extend((0..s.len()).map(|_| s[rng.gen_range(0..s.len())]));
    }
}

impl Bootstrap {
    /// The RNG of the estimate named `key`: ChaCha8 keyed by [`Bootstrap::seed`], stream
    /// [`stream_id`]`(key)`.
    pub fn rng(&self, key: &str) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(stream_id(key));
        rng
    }

    /// Percentile interval of each component of a vector-valued statistic, from `resamples`
    /// draws of `draw` (NaN components of a draw are left out of that component's quantiles).
    fn intervals(&self, key: &str, point: Vec<f64>, mut draw: impl FnMut(&mut ChaCha8Rng) -> Vec<f64>) -> Vec<Estimate> {
        let mut rng = self.rng(key);
        let mut samples: Vec<Vec<f64>> = vec![Vec::with_capacity(self.resamples); point.len()];
        for _ in 0..self.resamples {
            for (c, v) in samples.iter_mut().zip(draw(&mut rng)) {
                if v.is_finite() {
                    c.push(v);
                }
            }
        }
        let alpha = (1.0 - self.confidence) / 2.0;
        point
            .into_iter()
            .zip(samples)
            .map(|(p, mut s)| {
                s.sort_by(f64::total_cmp);
                Estimate { point: p, lo: quantile_sorted(&s, alpha), hi: quantile_sorted(&s, 1.0 - alpha) }
            })
            .collect()
    }

    /// Stratified bootstrap interval of a vector-valued statistic of per-task run scores.
    pub fn stratified_vec(&self, key: &str, tasks: &[Vec<f64>], stat: impl Fn(&[Vec<f64>]) -> Vec<f64>) -> Vec<Estimate> {
        let mut buf = vec![Vec::new(); tasks.len()];
        self.intervals(key, stat(tasks), |rng| {
            resample_into(rng, tasks, &mut buf);
            stat(&buf)
        })
    }

    /// Stratified bootstrap interval of a scalar statistic of per-task run scores.
    pub fn stratified(&self, key: &str, tasks: &[Vec<f64>], stat: impl Fn(&[Vec<f64>]) -> f64) -> Estimate {
        self.stratified_vec(key, tasks, |t| vec![stat(t)])[0]
    }

    /// IQM of one set of runs with its bootstrap interval.
    pub fn iqm(&self, key: &str, runs: &[f64]) -> Estimate {
        self.stratified(key, &[runs.to_vec()], aggregate_iqm)
    }

    /// Average P(X > Y) over tasks with its interval; X's and Y's runs are resampled
    /// independently within each task (rliable's `StratifiedIndependentBootstrap`).
    pub fn probability_of_improvement(&self, key: &str, xs: &[Vec<f64>], ys: &[Vec<f64>]) -> Estimate {
        self.two_sample(key, xs, ys, average_probability_of_improvement)
    }

    /// Interval of a statistic of two groups' per-task runs, X's and Y's runs resampled
    /// independently within each task (as [`Bootstrap::probability_of_improvement`]).
    pub fn two_sample(&self, key: &str, xs: &[Vec<f64>], ys: &[Vec<f64>], stat: impl Fn(&[Vec<f64>], &[Vec<f64>]) -> f64) -> Estimate {
        let (mut bx, mut by) = (vec![Vec::new(); xs.len()], vec![Vec::new(); ys.len()]);
        self.intervals(key, vec![stat(xs, ys)], |rng| {
            resample_into(rng, xs, &mut bx);
            resample_into(rng, ys, &mut by);
            vec![stat(&bx, &by)]
        })[0]
    }

    /// Interval around `point` of a statistic of two groups of `nx` and `ny` runs, given as run
    /// indices (X's are `0..nx`, Y's `nx..nx + ny`), each group resampled with replacement
    /// independently: [`Bootstrap::two_sample`] for statistics of whole runs (curves) rather than
    /// of one number per run, with the same draws.
    pub fn two_sample_indices(&self, key: &str, point: f64, nx: usize, ny: usize, stat: impl Fn(&[usize], &[usize]) -> f64) -> Estimate {
        let (mut bx, mut by) = (Vec::with_capacity(nx), Vec::with_capacity(ny));
        self.intervals(key, vec![point], |rng| {
            bx.clear();
            bx.extend((0..nx).map(|_| rng.gen_range(0..nx)));
            by.clear();
            by.extend((0..ny).map(|_| nx + rng.gen_range(0..ny)));
            vec![stat(&bx, &by)]
        })[0]
    }

    /// Performance profile at every τ with pointwise intervals (runs resampled within tasks).
    pub fn performance_profile(&self, key: &str, tasks: &[Vec<f64>], taus: &[f64]) -> Vec<Estimate> {
        self.stratified_vec(key, tasks, |t| performance_profile(t, taus))
    }
}
