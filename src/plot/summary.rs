//! The learning-check table: per (task, algorithm, sweep overrides), the final mean return (mean ± std over
//! seeds) and option activity (share of steps of the dominant option), from MCAP runs.
use super::runs::RunSeries;
use crate::report::collect::group_label;
use crate::report::stats::final_score;
use std::collections::BTreeMap;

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

/// (mean return, episodes finished) of each iteration of a run.
pub fn iteration_returns(run: &RunSeries) -> Vec<(Option<f64>, u64)> {
    run.iterations.iter().map(|m| (m.episode_return_mean, m.episodes)).collect()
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

fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = if x.len() > 1 { x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (m, var.sqrt())
}

/// The Markdown table over all runs, grouped by (task, algorithm, sweep overrides) — runs of a
/// grid (e.g. `precision = ["f32", "f64"]`) are never pooled; std is the sample std over seeds.
pub fn summary_table(runs: &[RunSeries]) -> String {
    let mut groups: BTreeMap<(&str, String), Vec<(String, RunSummaryRow)>> = BTreeMap::new();
    for r in runs {
        groups.entry((&r.task, group_label(&r.algo, &r.overrides))).or_default().push((r.seed.clone(), summarize_run(r)));
    }
    let mut s = String::from("| task | algo | seeds | steps | final return (mean ± std) | per seed | dominant option share (mean ± std) |\n|---|---|---|---|---|---|---|\n");
    for ((task, algo), rows) in groups {
        let finals: Vec<f64> = rows.iter().filter_map(|(_, r)| r.final_return).collect();
        let shares: Vec<f64> = rows.iter().map(|(_, r)| r.dominant_share).collect();
        let (fm, fs) = mean_std(&finals);
        let (sm, ss) = mean_std(&shares);
        let per_seed: Vec<String> = rows.iter().map(|(seed, r)| format!("s{seed}: {}", r.final_return.map_or("—".into(), |v| format!("{v:.0}")))).collect();
        let steps = rows.iter().map(|(_, r)| r.global_step).min().unwrap_or(0);
        s += &format!("| {task} | {algo} | {} | {steps} | {fm:.1} ± {fs:.1} | {} | {:.3} ± {:.3} |\n", rows.len(), per_seed.join(", "), sm, ss);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::IterationMetrics;
    use crate::plot::runs::NO_OVERRIDES;

    fn run(algo: &str, seed: u64, overrides: &str, ret: f64) -> RunSeries {
        let iterations = (0..10)
            .map(|i| IterationMetrics { iteration: i, global_step: 100 * (i + 1), episode_return_mean: Some(ret), episodes: 1, option_steps: vec![100], ..Default::default() })
            .collect();
        RunSeries {
            name: format!("hopper-{algo}-s{seed}"),
            path: Default::default(),
            task: "hopper".into(),
            algo: algo.into(),
            seed: seed.to_string(),
            iterations,
            experiment: None,
            overrides: overrides.into(),
            episodes: vec![],
            events: vec![],
            other_topics: Default::default(),
            config: Default::default(),
            provenance: None,
            metadata: Default::default(),
            truncated: false,
        }
    }

    #[test]
    fn runs_of_a_grid_are_never_pooled() {
        let runs = [run("ppo", 1, r#"{"precision":"f32"}"#, 100.0), run("ppo", 2, r#"{"precision":"f32"}"#, 200.0), run("ppo", 1, r#"{"precision":"f64"}"#, 1000.0), run("ppo", 1, NO_OVERRIDES, 7.0)];
        let t = summary_table(&runs);
        let rows: Vec<&str> = t.lines().skip(2).collect();
        assert_eq!(rows.len(), 3, "{t}");
        assert!(rows.contains(&r#"| hopper | ppo {"precision":"f32"} | 2 | 1000 | 150.0 ± 70.7 | s1: 100, s2: 200 | 1.000 ± 0.000 |"#), "{t}");
        assert!(rows.contains(&r#"| hopper | ppo {"precision":"f64"} | 1 | 1000 | 1000.0 ± 0.0 | s1: 1000 | 1.000 ± 0.000 |"#), "{t}");
        assert!(rows.contains(&"| hopper | ppo | 1 | 1000 | 7.0 ± 0.0 | s1: 7 | 1.000 ± 0.000 |"), "{t}");
    }
}
