//! End to end: synthetic runs (2 algos x 2 seeds, one truncated) plus a non-MCAP file ->
//! PNG/SVG figures, a report naming the bad files, and a CSV holding the logged values.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use deoc::log::{IterationMetrics, RunLog};
use deoc::plot::plot_runs;
use serde_json::json;

/// Synthetic metrics: return grows with the step, faster for "deoc"; option 0 dominates.
fn metrics(algo: &str, seed: u64, i: u64) -> IterationMetrics {
    let slope = if algo == "deoc" { 2.0 } else { 1.0 };
    let x = (i + 1) as f64;
    IterationMetrics {
        iteration: i,
        global_step: 1000 * (i + 1),
        episode_return_mean: (i != 0).then_some(slope * 10.0 * x + 8.0 * seed as f64),
        episodes: u64::from(i != 0),
        option_steps: vec![700 + 10 * i, 300 - 10 * i],
        policy_loss: -0.001 * x,
        log_std_mean: vec![-0.5 - 0.01 * x, -0.25],
        update_s: 0.25,
        ..Default::default()
    }
}

/// Writes one run (finished unless `kill_after` is given, in which case the on-disk prefix after
/// that many flushed iterations is copied to the run's path as a killed run would leave it).
fn write_run(dir: &Path, algo: &str, seed: u64, kill_after: Option<u64>) {
    let stem = format!("hopper-{algo}-s{seed}-20261213T154300Z");
    let scratch = dir.join("scratch");
    let mut log = RunLog::create(if kill_after.is_some() { &scratch } else { dir }, &stem).unwrap();
    log.write_config(&json!({"task": "hopper", "algorithm": algo, "seed": seed})).unwrap();
    for i in 0..10 {
        log.log_message(i, &metrics(algo, seed, i)).unwrap();
        log.flush().unwrap();
        if kill_after == Some(i + 1) {
            std::fs::copy(log.path(), dir.join(format!("{stem}.mcap"))).unwrap();
        }
    }
    log.finish().unwrap();
}

/// A fresh directory tree of test inputs.
fn setup() -> (PathBuf, PathBuf) {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("plot_runs");
    let _ = std::fs::remove_dir_all(&root);
    let runs = root.join("runs");
    let nested = runs.join("nested");
    std::fs::create_dir_all(&nested).unwrap();
    write_run(&runs, "ppoc", 1, None);
    write_run(&runs, "ppoc", 2, None);
    write_run(&nested, "deoc", 1, None);
    write_run(&nested, "deoc", 2, Some(6));
    std::fs::remove_dir_all(runs.join("scratch")).ok();
    std::fs::remove_dir_all(nested.join("scratch")).unwrap();
    std::fs::write(nested.join("garbage.mcap"), b"definitely not MCAP").unwrap();
    (runs, root.join("out"))
}

#[test]
fn plots_csv_and_report() {
    let (runs, out) = setup();
    let report = plot_runs(std::slice::from_ref(&runs), &out).expect("plot");

    assert_eq!(report.read.used.len(), 4, "{report:?}");
    assert_eq!(report.read.skipped.len(), 1);
    assert!(report.read.skipped[0].0.ends_with("garbage.mcap"));
    assert!(report.read.skipped[0].1.contains("garbage.mcap"), "{}", report.read.skipped[0].1);
    assert_eq!(report.read.truncated.len(), 1);
    assert!(report.read.truncated[0].ends_with("hopper-deoc-s2-20261213T154300Z.mcap"));

    // One learning curve (one task) + four option-activity figures, each PNG + SVG.
    assert_eq!(report.figures.len(), 10, "{:?}", report.figures);
    for f in &report.figures {
        let bytes = std::fs::read(f).unwrap();
        match f.extension().unwrap().to_str().unwrap() {
            "png" => assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{f:?}"),
            "svg" => {
                let text = String::from_utf8(bytes).unwrap();
                assert!(text.contains("<svg") && text.trim_end().ends_with("</svg>"), "{f:?}");
            }
            other => panic!("unexpected figure type {other}"),
        }
    }
    let svg = std::fs::read_to_string(out.join("learning_curve_hopper.svg")).unwrap();
    assert!(svg.contains("deoc (1-2 seeds)") && svg.contains("ppoc (2 seeds)"), "legend names algos");
    assert!(out.join("option_activity_hopper-deoc-s1-20261213T154300Z.png").is_file());

    // The CSV holds exactly the logged values.
    let text = std::fs::read_to_string(&report.csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("run,task,algo,seed,global_step,metric,value"));
    let mut table: HashMap<(String, u64, String), f64> = HashMap::new();
    let mut rows_per_run: HashMap<String, usize> = HashMap::new();
    for line in lines {
        let cols: Vec<&str> = line.split(',').collect();
        assert_eq!(cols.len(), 7, "{line}");
        assert_eq!(cols[1], "hopper");
        assert_eq!(cols[0], format!("hopper-{}-s{}-20261213T154300Z", cols[2], cols[3]));
        *rows_per_run.entry(cols[0].to_string()).or_default() += 1;
        let key = (cols[0].to_string(), cols[4].parse().unwrap(), cols[5].to_string());
        assert!(table.insert(key, cols[6].parse().unwrap()).is_none(), "duplicate row {line}");
    }
    for (algo, seed, iters) in [("ppoc", 1, 10), ("ppoc", 2, 10), ("deoc", 1, 10), ("deoc", 2, 6)] {
        let run = format!("hopper-{algo}-s{seed}-20261213T154300Z");
        for i in 0..iters {
            let m = metrics(algo, seed, i);
            let v = |metric: &str| table[&(run.clone(), m.global_step, metric.to_string())];
            assert_eq!(v("iteration"), i as f64);
            assert_eq!(v("policy_loss"), m.policy_loss);
            assert_eq!(v("option_steps[1]"), m.option_steps[1] as f64);
            assert_eq!(v("log_std_mean[0]"), m.log_std_mean[0]);
            assert_eq!(v("update_s"), 0.25);
            let ret = table.get(&(run.clone(), m.global_step, "episode_return_mean".to_string()));
            assert_eq!(ret.copied(), m.episode_return_mean, "{run} iteration {i}");
        }
        // No rows from beyond the truncation point.
        assert!(!table.contains_key(&(run.clone(), 1000 * (iters + 1), "iteration".to_string())));
    }
    // Numeric fields per iteration with a return: iteration, wall_time_s, episode_return_mean,
    // episodes, option_steps[0..2], option_switches, policy_loss, value_loss, entropy, approx_kl,
    // clip_fraction, log_std_mean[0..2], env_steps_per_s, update_s, rollout_s = 17 (the other 9
    // are null); iteration 0 has no return: 16.
    assert_eq!(rows_per_run["hopper-ppoc-s1-20261213T154300Z"], 16 + 9 * 17);
    assert_eq!(rows_per_run["hopper-deoc-s2-20261213T154300Z"], 16 + 5 * 17);
}

#[test]
fn missing_input_is_an_error_naming_it() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("plot_missing_out");
    let err = plot_runs(&[PathBuf::from("/nonexistent/runs")], &out).expect_err("must fail");
    assert!(err.to_string().contains("/nonexistent/runs"), "{err}");
}
