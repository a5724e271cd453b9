//! The report's success rates of the goal tasks (the pixel tasks): training episodes per
//! iteration and in the final window, evaluation rounds, hand-computed on hand-written logs;
//! a MuJoCo task gets none.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use deoc::log::messages::{EpisodeRecord, Event, EventKind};
use deoc::log::{IterationMetrics, RunLog, Topic};
use deoc::report::{write_report, ReportOptions};
use deoc::results::eval::{final_eval_success, EvalRound};
use serde_json::json;

/// Steps per iteration of the hand-written runs.
const STEPS: u64 = 1000;
/// Iterations of a hand-written run (final window: the last one).
const ITERATIONS: u64 = 10;

/// (end step, return) of the training episodes of the hand-written OneRoom run: iteration 0 has
/// one success in two (the episode ending at step 1000 belongs to it), iteration 9 two in four.
fn episodes() -> Vec<(u64, f64)> {
    let mut e = vec![(400, 0.0), (1000, 0.9)];
    for i in 1..9 {
        e.push((i * STEPS + 500, if i % 3 == 0 { 0.88 } else { 0.0 }));
    }
    e.extend([(9100, 0.95), (9500, 0.0), (9800, 0.85), (10_000, 0.0)]);
    e
}

/// Writes a hand-made run of `task` into `dir` with [`episodes`] and one evaluation round of
/// four episodes (three reach the goal) after the last iteration.
fn write_run(dir: &Path, task: &str) -> PathBuf {
    let mut log = RunLog::create(dir, &format!("{task}-ppo-s1-20270101T000000Z")).unwrap();
    log.write_config(&json!({"task": task, "algorithm": "ppo", "seed": 1, "num_options": 1, "total_steps": ITERATIONS * STEPS})).unwrap();
    let eval = Topic::new("/eval/episode", "test.eval.episode", r#"{"type":"object"}"#);
    let all = episodes();
    for i in 0..ITERATIONS {
        let t = i * 1_000_000;
        let mine: Vec<&(u64, f64)> = all.iter().filter(|(s, _)| *s > i * STEPS && *s <= (i + 1) * STEPS).collect();
        for &&(global_step, r) in &mine {
            log.log_message(t, &EpisodeRecord { global_step, r#return: r, length: 100, option_steps: None }).unwrap();
        }
        let mean = mine.iter().map(|e| e.1).sum::<f64>() / mine.len() as f64;
        let m = IterationMetrics {
            iteration: i,
            global_step: (i + 1) * STEPS,
            episode_return_mean: Some(mean),
            episodes: mine.len() as u64,
            option_steps: vec![STEPS],
            ..Default::default()
        };
        log.log_message(t, &m).unwrap();
    }
    for (e, r) in [0.9, 0.0, 0.8, 0.7].into_iter().enumerate() {
        log.log(
            &eval,
            ITERATIONS * 1_000_000,
            &json!({"iteration": ITERATIONS, "global_step": ITERATIONS * STEPS, "episode": e, "return": r, "length": 90}),
        )
        .unwrap();
    }
    log.log_message(ITERATIONS * 1_000_000, &Event::new(EventKind::RunEnd, ITERATIONS * STEPS, ITERATIONS, "budget reached")).unwrap();
    log.finish().unwrap();
    log.path().to_path_buf()
}

/// scores.csv's rows as metric → value, per task.
fn scores(out: &Path) -> BTreeMap<(String, String), f64> {
    let text = std::fs::read_to_string(out.join("scores.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            ((f[0].to_string(), f[f.len() - 2].to_string()), f[f.len() - 1].parse().unwrap())
        })
        .collect()
}

#[test]
fn final_eval_success_weights_the_final_windows_rounds_by_episodes() {
    let round =
        |iteration, episodes, successes| EvalRound { iteration, global_step: iteration * STEPS, mean_return: 0.5, episodes, successes };
    let rounds = [round(5, 3, 1), round(18, 2, 2), round(20, 4, 1)];
    // 20 iterations: window 2, rounds at iterations ≥ 18: (2 + 1) / (2 + 4).
    assert_eq!(final_eval_success(&rounds, 20), Some(0.5));
    // 10 iterations: window 1 (iterations ≥ 9); the only round, at 5, is before it.
    assert_eq!(final_eval_success(&rounds[..1], 10), Some(1.0 / 3.0), "no round in the window: the last round's rate");
    assert_eq!(final_eval_success(&[], 10), None);
}

#[test]
fn the_report_gives_goal_tasks_success_rates_and_mujoco_tasks_none() {
    let base = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report_success");
    let _ = std::fs::remove_dir_all(&base);
    write_run(&base.join("runs").join("oneroom-ppo-s1"), "oneroom");
    write_run(&base.join("runs").join("hopper-ppo-s1"), "hopper");
    let out = base.join("report");
    write_report(&base.join("runs"), &ReportOptions::new(out.clone()), &mut |_| {}).unwrap();
    let s = scores(&out);
    let get = |task: &str, metric: &str| s.get(&(task.to_string(), metric.to_string())).copied();
    // Final window = iteration 9: episodes ending at 9100 (0.95), 9500 (0), 9800 (0.85), 10000 (0).
    assert_eq!(get("oneroom", "final_success_rate"), Some(0.5));
    assert_eq!(get("oneroom", "final_eval_success_rate"), Some(0.75));
    assert!((get("oneroom", "final_eval_return").unwrap() - 0.6).abs() < 1e-12, "(0.9 + 0 + 0.8 + 0.7) / 4");
    assert_eq!(get("hopper", "final_success_rate"), None, "a MuJoCo task's return is not a success");
    assert_eq!(get("hopper", "final_eval_success_rate"), None);
    assert!(get("hopper", "final_return").is_some());
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("oneroom: final success rate"), "{md}");
    assert!(md.contains("oneroom: final evaluation success rate"), "{md}");
    assert!(!md.contains("hopper: final success rate"), "{md}");
    let figures: Vec<String> =
        std::fs::read_dir(out.join("figures")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(figures.iter().any(|f| f.starts_with("success_oneroom")), "{figures:?}");
    assert!(!figures.iter().any(|f| f.starts_with("success_hopper")), "{figures:?}");
}

#[test]
fn training_success_is_counted_per_iteration_of_the_episodes_end() {
    let base = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report_success_iterations");
    let _ = std::fs::remove_dir_all(&base);
    let path = write_run(&base, "oneroom");
    let (runs, _) = deoc::results::read::load_runs(&[path]).unwrap();
    let rates = deoc::results::success::iteration_success(&runs[0]);
    assert_eq!(rates.len(), ITERATIONS as usize);
    assert_eq!(rates[0], (Some(0.5), 2), "the episode ending at step 1000 belongs to iteration 0");
    assert_eq!(rates[3], (Some(1.0), 1));
    assert_eq!(rates[4], (Some(0.0), 1));
    assert_eq!(rates[9], (Some(0.5), 4));
}
