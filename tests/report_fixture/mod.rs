//! A sweep folder for the report tests: real short Hopper runs (PPO and TDEOC × 2 seeds, trained
//! by `deoc::train::run`) plus hand-written TMaze transfer runs (`RunLog`) carrying the channels
//! training does not write yet (`/eval/episode`, `/train/trajectory`) and the `sweep` record,
//! one truncated copy, one file that is not MCAP, and a four-rooms figure to link.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::OnceLock;

use deoc::algo::config::{Algo, TrainConfig};
use deoc::envs::EnvOptions;
use deoc::log::messages::{Event, EventKind};
use deoc::log::{IterationMetrics, RunLog, Topic};
use deoc::plot::fourrooms::{write_steps_figure, StepsCurve, StepsFigure};
use deoc::train::{run, ProgressMode};
use serde_json::json;
use std::collections::BTreeMap;

/// Iterations of a hand-written TMaze run; the switch happens in iteration [`SWITCH_AT`].
pub const TMAZE_ITERATIONS: u64 = 40;
/// Iteration of the task switch in the TMaze runs.
pub const SWITCH_AT: u64 = 20;
/// Steps per iteration of the hand-written runs.
pub const STEPS: u64 = 1000;

/// A free-form topic with a permissive schema (the writer-side schemas are the lead's).
fn topic(name: &str) -> Topic {
    Topic::new(name, &format!("test{}", name.replace('/', ".")), r#"{"type":"object"}"#)
}

/// Mean return of a TMaze run in iteration i: rises to a plateau, drops at the switch, recovers.
pub fn tmaze_return(algo: &str, k: u64, seed: u64, i: u64) -> f64 {
    let skill = match (algo, k) {
        ("ppo", _) => 0.5,
        (_, 3) => 0.7,
        _ => 0.8,
    };
    let s = 0.02 * seed as f64;
    if i < SWITCH_AT {
        skill * (i as f64 + 1.0) / SWITCH_AT as f64 + s
    } else {
        let since = (i - SWITCH_AT) as f64;
        (skill * (0.2 + since / 8.0)).min(skill) + s
    }
}

/// Writes one hand-made TMaze run into `dir`; if `kill_after` is given, copies the file as it was
/// after that many flushed iterations into `dir` instead (a killed run).
pub fn write_tmaze_run(dir: &Path, algo: &str, k: u64, seed: u64, kill_after: Option<u64>) -> PathBuf {
    let stem = format!("tmaze-{algo}-s{seed}-20270101T000000Z");
    let scratch = dir.join("scratch");
    let mut log = RunLog::create(if kill_after.is_some() { &scratch } else { dir }, &stem).unwrap();
    log.write_config(&json!({"task": "tmaze", "algorithm": algo, "seed": seed, "num_options": k, "total_steps": TMAZE_ITERATIONS * STEPS}))
        .unwrap();
    let overrides = if k == 3 { r#"{"num_options":3}"# } else { "{}" };
    log.write_metadata(
        "sweep",
        BTreeMap::from([
            ("experiment".to_string(), "transfer".to_string()),
            ("run".to_string(), stem.clone()),
            ("overrides".to_string(), overrides.to_string()),
        ]),
    )
    .unwrap();
    let (eval, traj) = (topic("/eval/episode"), topic("/train/trajectory"));
    for i in 0..TMAZE_ITERATIONS {
        let t = i * 1_000_000;
        if i == SWITCH_AT {
            let mut e = Event::new(EventKind::TaskSwitch, i * STEPS + 17, i, "goal_right removed");
            e.details = json!({"removed": "goal_right"});
            log.log_message(t, &e).unwrap();
        }
        let opts =
            if algo == "ppo" { vec![STEPS] } else { (0..k).map(|o| if o == 0 { 700 - 5 * i } else { (300 + 5 * i) / (k - 1) }).collect() };
        let m = IterationMetrics {
            iteration: i,
            global_step: (i + 1) * STEPS,
            episode_return_mean: Some(tmaze_return(algo, k, seed, i)),
            episodes: 2,
            option_steps: opts,
            termination_rate: (algo != "ppo").then_some(0.05 + 0.002 * i as f64 + 0.01 * seed as f64 + 0.02 * (k as f64 - 2.0)),
            mean_option_duration: (algo != "ppo").then_some(20.0 - 0.2 * i as f64 + seed as f64),
            ..Default::default()
        };
        log.log_message(t, &m).unwrap();
        if (i + 1) % 5 == 0 {
            for e in 0..3 {
                let r = tmaze_return(algo, k, seed, i) + 0.05 * e as f64;
                log.log(
                    &eval,
                    t,
                    &json!({"iteration": i + 1, "global_step": (i + 1) * STEPS, "episode": e, "return": r, "length": 120 + e}),
                )
                .unwrap();
            }
        }
        if algo != "ppo" && i % 6 == 0 {
            // Up the vertical hallway with option 0, terminate at the junction, then option 1
            // towards the left (before the switch: right) goal.
            let side = if i >= SWITCH_AT { -1.0 } else { 1.0 };
            let (mut x, mut y, mut option, mut terminated) = (vec![0.0], vec![-0.4], Vec::new(), Vec::new());
            for s in 0..16 {
                if s < 8 {
                    x.push(0.005 * (s as f64 * 1.3 + seed as f64).sin());
                    y.push(-0.4 + 0.09 * (s + 1) as f64);
                    option.push(0);
                    terminated.push(s == 7);
                } else {
                    x.push(side * 0.04 * (s - 7) as f64);
                    y.push(0.32 + 0.002 * s as f64);
                    option.push(1);
                    terminated.push(false);
                }
            }
            log.log(&traj, t, &json!({"iteration": i, "global_step": (i + 1) * STEPS, "x": x, "y": y, "option": option, "terminated": terminated, "task_switched": i >= SWITCH_AT})).unwrap();
        }
        log.flush().unwrap();
        if kill_after == Some(i + 1) {
            let dst = dir.join(format!("{stem}.mcap"));
            std::fs::copy(log.path(), &dst).unwrap();
            log.finish().unwrap();
            std::fs::remove_dir_all(&scratch).unwrap();
            return dst;
        }
    }
    log.log_message(
        TMAZE_ITERATIONS * 1_000_000,
        &Event::new(EventKind::RunEnd, TMAZE_ITERATIONS * STEPS, TMAZE_ITERATIONS, "budget reached"),
    )
    .unwrap();
    log.finish().unwrap();
    log.path().to_path_buf()
}

/// A real Hopper run of 6 iterations of 512 steps.
fn train_hopper(dir: &Path, algo: Algo, seed: u64) -> PathBuf {
    let mut c = TrainConfig::for_task("hopper", algo).unwrap();
    c.seed = seed;
    c.total_steps = 6 * 512;
    c.steps_per_iteration = 512;
    c.epochs = 1;
    run(c, &EnvOptions::default(), dir, ProgressMode::Quiet, &AtomicBool::new(false)).unwrap().log
}

/// The sweep folder (built once per test binary).
pub fn sweep() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let base = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report_fixture");
        let _ = std::fs::remove_dir_all(&base);
        let root = base.join("sweep");
        for algo in [Algo::Ppo, Algo::Tdeoc] {
            for seed in [1, 2] {
                train_hopper(&root.join("quick").join(format!("hopper-{algo}-s{seed}")), algo, seed);
            }
        }
        for (algo, k) in [("ppo", 1), ("tdeoc", 2), ("tdeoc", 3)] {
            for seed in [1, 2] {
                write_tmaze_run(&root.join("transfer").join(format!("tmaze-{algo}-k{k}-s{seed}")), algo, k, seed, None);
            }
        }
        write_tmaze_run(&root.join("transfer").join("tmaze-oc-k2-s1"), "oc", 2, 1, Some(25));
        std::fs::write(root.join("transfer").join("tmaze-oc-k2-s1").join("broken.mcap"), b"this is not an MCAP file").unwrap();
        let fr = root.join("fourrooms");
        let curve = |label: &str, m: f64| StepsCurve {
            label: label.into(),
            mean: (0..50).map(|e| m * 500.0 / (1.0 + e as f64)).collect(),
            std: vec![5.0; 50],
        };
        let fig = StepsFigure {
            title: "four-rooms".into(),
            curves: vec![curve("OC", 1.0), curve("TDEOC", 0.8)],
            goal_move_episode: Some(25),
            y_max: 500.0,
            band_std: 0.5,
            x_caption: "episode".into(),
        };
        write_steps_figure(&fig, &fr.join("fig4_2_steps.png"), &fr.join("fig4_2_steps.svg")).unwrap();
        root
    })
}
