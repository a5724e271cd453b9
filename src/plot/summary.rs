//! The learning-check table: per (task, algorithm, sweep overrides), the final mean return (mean ± std over
//! seeds) and option activity (share of steps of the dominant option), from MCAP runs.
use crate::results::group::group_label;
use crate::results::runs::RunSeries;
use crate::results::stats::mean_std_sample;
use crate::results::summary::{summarize_run, RunSummaryRow};
use std::collections::BTreeMap;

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
        let (fm, fs) = mean_std_sample(&finals);
        let (sm, ss) = mean_std_sample(&shares);
        let per_seed: Vec<String> =
            rows.iter().map(|(seed, r)| format!("s{seed}: {}", r.final_return.map_or("—".into(), |v| format!("{v:.0}")))).collect();
        let steps = rows.iter().map(|(_, r)| r.global_step).min().unwrap_or(0);
        s += &format!(
            "| {task} | {algo} | {} | {steps} | {fm:.1} ± {fs:.1} | {} | {:.3} ± {:.3} |\n",
            rows.len(),
            per_seed.join(", "),
            sm,
            ss
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::IterationMetrics;
    use crate::results::runs::NO_OVERRIDES;

    fn run(algo: &str, seed: u64, overrides: &str, ret: f64) -> RunSeries {
        let iterations = (0..10)
            .map(|i| IterationMetrics {
                iteration: i,
                global_step: 100 * (i + 1),
                episode_return_mean: Some(ret),
                episodes: 1,
                option_steps: vec![100],
                ..Default::default()
            })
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
        let runs = [
            run("ppo", 1, r#"{"precision":"f32"}"#, 100.0),
            run("ppo", 2, r#"{"precision":"f32"}"#, 200.0),
            run("ppo", 1, r#"{"precision":"f64"}"#, 1000.0),
            run("ppo", 1, NO_OVERRIDES, 7.0),
        ];
        let t = summary_table(&runs);
        let rows: Vec<&str> = t.lines().skip(2).collect();
        assert_eq!(rows.len(), 3, "{t}");
        assert!(
            rows.contains(&r#"| hopper | ppo {"precision":"f32"} | 2 | 1000 | 150.0 ± 70.7 | s1: 100, s2: 200 | 1.000 ± 0.000 |"#),
            "{t}"
        );
        assert!(rows.contains(&r#"| hopper | ppo {"precision":"f64"} | 1 | 1000 | 1000.0 ± 0.0 | s1: 1000 | 1.000 ± 0.000 |"#), "{t}");
        assert!(rows.contains(&"| hopper | ppo | 1 | 1000 | 7.0 ± 0.0 | s1: 7 | 1.000 ± 0.000 |"), "{t}");
    }
}
