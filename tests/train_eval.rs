//! Evaluation episodes (`/eval/episode`) and episode paths (`/train/trajectory`): training is
//! bit-identical with and without them, they are deterministic and survive a resume exactly, and
//! their numbers agree with the training episodes they describe.
use deoc::algo::config::{Algo, TrainConfig};
use deoc::envs::{EnvOptions, TransferSwitch};
use deoc::log::{read_run, EvalEpisodeRecord, IterationMetrics, RunRecord, StopReason, StopSource, TrajectoryRecord};
use deoc::train::{run_request, EvalSettings, Resume, RunRequest};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("train_eval_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn cfg(task: &str, algo: Algo, iterations: u64) -> TrainConfig {
    let mut c = TrainConfig::for_task(task, algo).unwrap();
    c.seed = 8;
    c.steps_per_iteration = 512;
    c.total_steps = iterations * 512;
    c.epochs = 2;
    c
}

struct StopAfter(u64, AtomicU64);
impl StopSource for StopAfter {
    fn stop_reason(&self) -> Option<StopReason> {
        (self.1.fetch_add(1, Ordering::SeqCst) >= self.0).then_some(StopReason::Terminate)
    }
}

fn request(c: &TrainConfig, options: &EnvOptions, dir: &Path, eval: Option<EvalSettings>, trajectory_every: Option<u64>) -> RunRequest {
    let mut r = RunRequest::new(c.clone(), options.clone(), dir);
    r.eval = eval;
    r.trajectory_every = trajectory_every;
    r.checkpoint_every = 2;
    r
}

fn deterministic(r: &RunRecord) -> Vec<IterationMetrics> {
    r.iterations
        .iter()
        .map(|m| IterationMetrics { wall_time_s: 0.0, env_steps_per_s: 0.0, update_s: 0.0, rollout_s: 0.0, ..m.clone() })
        .collect()
}

fn topic<T: serde::de::DeserializeOwned>(r: &RunRecord, name: &str) -> Vec<T> {
    r.other_topics.get(name).map(|m| m.iter().map(|m| serde_json::from_value(m.json.clone()).unwrap()).collect()).unwrap_or_default()
}

#[test]
fn evaluation_and_trajectories_leave_training_unchanged_and_resume_exactly() {
    let c = cfg("hopper", Algo::Tdeoc, 6);
    let options = EnvOptions::default();
    let eval = Some(EvalSettings { every: 4, episodes: 3 });
    let plain = read_run(&run_request(&request(&c, &options, &tmp("plain"), None, None), &AtomicBool::new(false)).unwrap().log).unwrap();
    let with = read_run(&run_request(&request(&c, &options, &tmp("with"), eval, Some(2)), &AtomicBool::new(false)).unwrap().log).unwrap();
    assert_eq!(deterministic(&plain), deterministic(&with), "evaluation must not change training");
    assert_eq!(plain.episodes, with.episodes);
    let evals: Vec<EvalEpisodeRecord> = topic(&with, "/eval/episode");
    // After iteration index 3 (4 done) and after the last (index 5), 3 episodes each.
    assert_eq!(evals.iter().map(|e| (e.iteration, e.episode)).collect::<Vec<_>>(), [(3, 0), (3, 1), (3, 2), (5, 0), (5, 1), (5, 2)]);
    assert_eq!(evals[0].global_step, 4 * 512);
    for e in &evals {
        assert!(e.length > 0 && e.length <= 1000 && e.option_steps.iter().sum::<u64>() == e.length, "{e:?}");
    }
    assert_ne!(evals[0].r#return, evals[1].r#return, "episodes of a round start from different resets");
    // The same again: deterministic.
    let again = read_run(&run_request(&request(&c, &options, &tmp("again"), eval, Some(2)), &AtomicBool::new(false)).unwrap().log).unwrap();
    assert_eq!(topic::<EvalEpisodeRecord>(&again, "/eval/episode"), evals);
    // Stopped after 3 iterations and resumed: identical training, evaluations and paths.
    let dir = tmp("resumed");
    run_request(&request(&c, &options, &dir, eval, Some(2)), &StopAfter(3, AtomicU64::new(0))).unwrap();
    let mut r = request(&c, &options, &dir, eval, Some(2));
    r.resume = Resume::Required;
    let resumed = read_run(&run_request(&r, &AtomicBool::new(false)).unwrap().log).unwrap();
    assert_eq!(resumed.parts.len(), 2);
    assert_eq!(deterministic(&resumed), deterministic(&with));
    assert_eq!(topic::<EvalEpisodeRecord>(&resumed, "/eval/episode"), evals);
    assert_eq!(topic::<TrajectoryRecord>(&resumed, "/train/trajectory"), topic::<TrajectoryRecord>(&with, "/train/trajectory"));
}

#[test]
fn trajectories_follow_the_training_episodes_and_mark_the_switch() {
    let c = cfg("tmaze", Algo::Tdeoc, 8);
    let options = EnvOptions { transfer: Some(TransferSwitch { switch_after_steps: 4 * 512, obstacle: None }), ..Default::default() };
    let run = read_run(&run_request(&request(&c, &options, &tmp("tmaze"), None, Some(3)), &AtomicBool::new(false)).unwrap().log).unwrap();
    let paths: Vec<TrajectoryRecord> = topic(&run, "/train/trajectory");
    assert!(!paths.is_empty());
    let switch_step = run.events.iter().find(|e| e.kind == "task_switch").expect("the goal was removed").global_step;
    for p in &paths {
        assert_eq!(p.iteration % 3, 0, "only sampled iterations");
        assert_eq!(p.iteration, (p.global_step - 1) / 512, "logged in the iteration the episode ended in");
        let n = p.option.len();
        assert!(n > 0 && p.x.len() == n + 1 && p.y.len() == n + 1 && p.terminated.len() == n);
        let episode = run.episodes.iter().find(|e| e.global_step == p.global_step).expect("a training episode ended there");
        assert_eq!(episode.length as usize, n, "one entry per step of that episode");
        assert!((p.x[0]).abs() <= 0.011 && (p.y[0] + 0.1).abs() <= 0.011, "starts at (0, -0.1) ± noise: {}, {}", p.x[0], p.y[0]);
        assert!(p.x.iter().all(|x| x.abs() < 0.45) && p.y.iter().all(|y| *y > -0.25 && *y < 0.5), "stays in the maze");
        assert!(!p.terminated[n - 1], "no termination decision at the episode's end");
        let started = p.global_step - n as u64;
        assert_eq!(p.task_switched, started >= switch_step, "switched iff the episode began after the switch");
    }
    assert!(paths.iter().any(|p| p.task_switched) && paths.iter().any(|p| !p.task_switched));
    assert!(paths.iter().any(|p| p.terminated.iter().any(|&t| t)), "TDEOC terminates options");
}
