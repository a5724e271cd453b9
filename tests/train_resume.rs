//! Checkpoint and resume, bit for bit: a run stopped at iteration k (in-process stop request,
//! a real SIGTERM to the CLI, and a real `kill -9` between checkpoints) and resumed gives exactly
//! the uninterrupted run's `/train/iteration` metrics (timing fields aside) and `/train/episode`
//! records, for ppo, oc and tdeoc and for a transfer task across its switch; refusals of a
//! checkpoint of another config, a corrupt one (with fallback to the previous), none, or two.
use deoc::algo::config::{Algo, TrainConfig};
use deoc::algo::learner::ModelState;
use deoc::checkpoint::{self, CheckpointError};
use deoc::envs::{EnvOptions, TransferSwitch};
use deoc::log::{read_run, Event, IterationMetrics, RunRecord, StopReason, StopSource};
use deoc::nn::Precision;
use deoc::train::{run_request, Resume, RunError, RunRequest, RunSummary};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

mod mcap_check;
use mcap_check::check_with_python;

fn tmp(name: &str) -> PathBuf {
    let dir = tmp_keep(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The folder of `tmp(name)` without clearing it.
fn tmp_keep(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("train_resume_{name}"))
}

fn small(task: &str, algo: Algo, seed: u64, iterations: u64) -> TrainConfig {
    let mut c = TrainConfig::for_task(task, algo).unwrap();
    c.seed = seed;
    c.steps_per_iteration = 512;
    c.total_steps = iterations * 512;
    c.epochs = 2;
    c
}

/// Stops after `n` iterations (the loop asks once per iteration, before it).
struct StopAfter {
    n: u64,
    asked: AtomicU64,
}

impl StopSource for StopAfter {
    fn stop_reason(&self) -> Option<StopReason> {
        (self.asked.fetch_add(1, Ordering::SeqCst) >= self.n).then_some(StopReason::Terminate)
    }
}

fn request(cfg: &TrainConfig, options: &EnvOptions, dir: &Path, resume: Resume, every: u64) -> RunRequest {
    let mut r = RunRequest::new(cfg.clone(), options.clone(), dir);
    r.resume = resume;
    r.checkpoint_every = every;
    r
}

fn no_stop() -> AtomicBool {
    AtomicBool::new(false)
}

/// The metrics without the wall-clock fields.
fn deterministic(r: &RunRecord) -> Vec<IterationMetrics> {
    r.iterations
        .iter()
        .map(|m| IterationMetrics { wall_time_s: 0.0, env_steps_per_s: 0.0, update_s: 0.0, rollout_s: 0.0, ..m.clone() })
        .collect()
}

/// Events other than the lifecycle ones (which differ by construction).
fn task_events(r: &RunRecord) -> Vec<Event> {
    r.events.iter().filter(|e| !["run_start", "run_end", "interrupted", "resumed"].contains(&e.kind.as_str())).cloned().collect()
}

fn assert_same_run(reference: &RunRecord, resumed: &RunRecord, what: &str) {
    assert_eq!(deterministic(reference).len(), deterministic(resumed).len(), "{what}: iteration count");
    for (a, b) in deterministic(reference).iter().zip(deterministic(resumed).iter()) {
        assert_eq!(a, b, "{what}: iteration {} differs", a.iteration);
    }
    assert_eq!(reference.episodes, resumed.episodes, "{what}: episodes");
    assert_eq!(task_events(reference), task_events(resumed), "{what}: events");
}

fn reference_run(cfg: &TrainConfig, options: &EnvOptions, name: &str) -> RunRecord {
    let s = run_request(&request(cfg, options, &tmp(name), Resume::Never, 1000), &no_stop()).unwrap();
    read_run(&s.log).unwrap()
}

/// Stops after `k` iterations (checkpoint every `every`), then resumes to the end.
fn stopped_and_resumed(cfg: &TrainConfig, options: &EnvOptions, name: &str, k: u64, every: u64) -> (RunSummary, RunSummary, RunRecord) {
    let dir = tmp(name);
    let first = run_request(&request(cfg, options, &dir, Resume::Never, every), &StopAfter { n: k, asked: AtomicU64::new(0) }).unwrap();
    assert!(first.interrupted && first.iterations == k, "{name}: stopped after {} iterations", first.iterations);
    let second = run_request(&request(cfg, options, &dir, Resume::Required, every), &no_stop()).unwrap();
    assert_eq!(second.resumed_from, Some(k));
    let record = read_run(&first.log).unwrap();
    (first, second, record)
}

#[test]
fn stop_and_resume_is_bit_identical_for_ppo_oc_and_tdeoc() {
    for (algo, precision) in [
        (Algo::Ppo, Precision::F32),
        (Algo::Oc, Precision::F32),
        (Algo::Tdeoc, Precision::F32),
        (Algo::Ppo, Precision::F64),
        (Algo::Tdeoc, Precision::F64),
    ] {
        let mut cfg = small("hopper", algo, 7, 7);
        cfg.precision = precision;
        let options = EnvOptions::default();
        let reference = reference_run(&cfg, &options, &format!("ref_{algo}_{precision}"));
        // Stop at 3 with checkpoints every 2: the stop itself writes the checkpoint of iteration 3.
        let (first, second, joined) = stopped_and_resumed(&cfg, &options, &format!("stop_{algo}_{precision}"), 3, 2);
        assert_eq!(joined.parts.len(), 2, "{algo}: two parts");
        assert!(second.log.file_name().unwrap().to_string_lossy().ends_with(".part2.mcap"), "{:?}", second.log);
        assert_eq!(first.log, joined.path);
        assert_same_run(&reference, &joined, &format!("{algo} {precision}"));
        // The checkpoint holds the parameters and Adam moments in the run's own float type.
        let saved =
            checkpoint::load_latest(&tmp_keep(&format!("stop_{algo}_{precision}")), &first.run_stem).unwrap().checkpoint.learner.model;
        assert_eq!(saved.precision(), precision);
        match saved {
            ModelState::F32 { params, adam } => assert!(params.len() == adam.len() && params.iter().any(|p| *p != 0.0)),
            ModelState::F64 { params, adam } => assert!(params.len() == adam.len() && params.iter().any(|p| *p != 0.0)),
        }
        let kinds: Vec<&str> = joined.events.iter().map(|e| e.kind.as_str()).collect();
        assert_eq!(kinds.first(), Some(&"run_start"));
        assert!(kinds.contains(&"interrupted") && kinds.contains(&"resumed"), "{kinds:?}");
        assert_eq!(kinds.last(), Some(&"run_end"));
    }
}

/// Ant and Humanoid read quantities `mj_step` computes at its start (torso `xpos`, `xipos`,
/// `cinert`, `cfrc_ext`) and have many contacts: the saved observation, forward position and the
/// solver's warm start matter here.
#[test]
fn stop_and_resume_is_bit_identical_on_ant_and_humanoid() {
    for task in ["ant", "humanoid"] {
        let mut cfg = small(task, Algo::Tdeoc, 3, 4);
        cfg.epochs = 1;
        let reference = reference_run(&cfg, &EnvOptions::default(), &format!("ref_{task}"));
        let (_, _, joined) = stopped_and_resumed(&cfg, &EnvOptions::default(), &format!("stop_{task}"), 2, 100);
        assert_same_run(&reference, &joined, task);
    }
}

#[test]
fn resume_across_a_transfer_switch_is_bit_identical() {
    // The ice wall moves at the first reset after 3 iterations' steps; stop before it (2) and
    // after it (5), each mid-episode.
    let cfg = small("hopper-icewall", Algo::Tdeoc, 4, 8);
    let options = EnvOptions { transfer: Some(TransferSwitch { switch_after_steps: 3 * 512, obstacle: None }), ..Default::default() };
    let reference = reference_run(&cfg, &options, "ref_icewall");
    assert_eq!(reference.events.iter().filter(|e| e.kind == "task_switch").count(), 1, "the switch happens in the reference");
    for k in [2, 5] {
        let (_, _, joined) = stopped_and_resumed(&cfg, &options, &format!("icewall_{k}"), k, 100);
        assert_same_run(&reference, &joined, &format!("icewall stopped at {k}"));
    }
    let tmaze = small("tmaze", Algo::Oc, 4, 6);
    let options = EnvOptions { transfer: Some(TransferSwitch { switch_after_steps: 2 * 512, obstacle: None }), ..Default::default() };
    let reference = reference_run(&tmaze, &options, "ref_tmaze");
    let (_, _, joined) = stopped_and_resumed(&tmaze, &options, "tmaze_4", 4, 100);
    assert_same_run(&reference, &joined, "tmaze");
}

#[test]
fn a_resume_with_other_settings_is_refused_naming_them() {
    let cfg = small("hopper", Algo::Oc, 2, 4);
    let dir = tmp("mismatch");
    run_request(&request(&cfg, &EnvOptions::default(), &dir, Resume::Never, 2), &StopAfter { n: 1, asked: AtomicU64::new(0) }).unwrap();
    let mut other = cfg.clone();
    other.lr = 1e-3;
    other.total_steps = 8 * 512;
    let err = run_request(&request(&other, &EnvOptions::default(), &dir, Resume::Required, 2), &no_stop()).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, RunError::Checkpoint(CheckpointError::ConfigMismatch { .. })), "{text}");
    assert!(text.contains("config.lr: 0.0003 -> 0.001") && text.contains("config.total_steps: 2048 -> 4096"), "{text}");
    // Another precision is another run: refused, and named.
    let mut f64_run = cfg.clone();
    f64_run.precision = Precision::F64;
    let err = run_request(&request(&f64_run, &EnvOptions::default(), &dir, Resume::Required, 2), &no_stop()).unwrap_err();
    assert!(err.to_string().contains(r#"config.precision: "f32" -> "f64""#), "{err}");
}

#[test]
fn resume_needs_exactly_one_run_in_the_folder() {
    let cfg = small("hopper", Algo::Ppo, 2, 2);
    let dir = tmp("candidates");
    let err = run_request(&request(&cfg, &EnvOptions::default(), &dir, Resume::Required, 1), &no_stop()).unwrap_err();
    assert!(err.to_string().contains("no checkpoint"), "{err}");
    let stop = StopAfter { n: 1, asked: AtomicU64::new(0) };
    run_request(&request(&cfg, &EnvOptions::default(), &dir, Resume::Never, 1), &stop).unwrap();
    let mut other = cfg.clone();
    other.seed = 3;
    run_request(&request(&other, &EnvOptions::default(), &dir, Resume::Never, 1), &StopAfter { n: 1, asked: AtomicU64::new(0) }).unwrap();
    let err = run_request(&request(&cfg, &EnvOptions::default(), &dir, Resume::Required, 1), &no_stop()).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, RunError::Checkpoint(CheckpointError::Ambiguous { .. })), "{text}");
    assert!(text.contains("hopper-ppo-s2-") && text.contains("hopper-ppo-s3-"), "{text}");
}

#[test]
fn a_corrupt_checkpoint_is_reported_and_the_previous_one_used() {
    let cfg = small("hopper", Algo::Tdeoc, 9, 6);
    let reference = reference_run(&cfg, &EnvOptions::default(), "ref_corrupt");
    let dir = tmp("corrupt");
    // Checkpoints at 2 and 4, then the stop at 5 writes one more: latest = 5, previous = 4.
    let first =
        run_request(&request(&cfg, &EnvOptions::default(), &dir, Resume::Never, 2), &StopAfter { n: 5, asked: AtomicU64::new(0) }).unwrap();
    let latest = checkpoint::checkpoint_path(&dir, &first.run_stem);
    let mut bytes = std::fs::read(&latest).unwrap();
    let n = bytes.len();
    bytes[n / 2] ^= 0x40;
    std::fs::write(&latest, &bytes).unwrap();
    let err = checkpoint::decode(&latest, &bytes).unwrap_err();
    assert!(matches!(err, CheckpointError::Checksum { .. }), "{err}");
    assert!(err.to_string().contains("corrupt"), "{err}");
    let truncated = &bytes[..n - 100];
    let err = checkpoint::decode(&latest, truncated).unwrap_err();
    assert!(matches!(err, CheckpointError::Truncated { .. }), "{err}");
    let loaded = checkpoint::load_latest(&dir, &first.run_stem).unwrap();
    assert!(loaded.fell_back.as_deref().unwrap_or("").contains("corrupt"), "{:?}", loaded.fell_back);
    assert_eq!(loaded.checkpoint.header.iteration, 4);
    let second = run_request(&request(&cfg, &EnvOptions::default(), &dir, Resume::Required, 2), &no_stop()).unwrap();
    assert_eq!(second.resumed_from, Some(4));
    let joined = read_run(&first.log).unwrap();
    let resumed = joined.events.iter().find(|e| e.kind == "resumed").unwrap();
    assert!(resumed.details["fell_back_to_previous"].as_str().unwrap().contains("corrupt"));
    assert_same_run(&reference, &joined, "fell back to the previous checkpoint");
    // A finished run's checkpoint says so: resuming it does nothing.
    let again = run_request(&request(&cfg, &EnvOptions::default(), &dir, Resume::Required, 2), &no_stop()).unwrap();
    assert!(again.already_done);
}

#[test]
fn after_a_fall_back_the_unreadable_checkpoint_is_set_aside_and_never_becomes_the_previous_one() {
    // Found by scripts/fault-campaign: a run that fell back to its previous checkpoint used to
    // rotate the unreadable latest into the previous one's place at its next save, so a second
    // damaged latest left nothing to resume from.
    let cfg = small("hopper", Algo::Tdeoc, 11, 8);
    let reference = reference_run(&cfg, &EnvOptions::default(), "ref_set_aside");
    let dir = tmp("set_aside");
    let opts = EnvOptions::default();
    let flip = |path: &Path| {
        let mut bytes = std::fs::read(path).unwrap();
        let n = bytes.len();
        bytes[n / 2] ^= 0x40;
        std::fs::write(path, &bytes).unwrap();
        bytes
    };
    // Checkpoints at 2 and 4, the stop at 5: latest = 5 (damaged), previous = 4.
    let first = run_request(&request(&cfg, &opts, &dir, Resume::Never, 2), &StopAfter { n: 5, asked: AtomicU64::new(0) }).unwrap();
    let latest = checkpoint::checkpoint_path(&dir, &first.run_stem);
    let damaged = flip(&latest);
    // Resumed from 4, it sets the damaged file aside, runs iteration 5 and saves it at its stop.
    let second = run_request(&request(&cfg, &opts, &dir, Resume::Required, 2), &StopAfter { n: 1, asked: AtomicU64::new(0) }).unwrap();
    assert_eq!(second.resumed_from, Some(4));
    let previous = checkpoint::previous_path(&dir, &first.run_stem);
    let prev = checkpoint::decode(&previous, &std::fs::read(&previous).unwrap()).expect("the previous checkpoint is a good one");
    assert_eq!(prev.header.iteration, 4);
    assert_eq!(std::fs::read(checkpoint::corrupt_path(&dir, &first.run_stem)).unwrap(), damaged, "kept for inspection");
    // The new latest damaged too: the run still resumes, and ends as the uninterrupted run.
    flip(&latest);
    let third = run_request(&request(&cfg, &opts, &dir, Resume::Required, 2), &no_stop()).unwrap();
    assert_eq!(third.resumed_from, Some(prev.header.iteration));
    assert_same_run(&reference, &read_run(&first.log).unwrap(), "two damaged latest checkpoints in a row");
}

fn cli(dir: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_mujoco-train"));
    c.args([
        "hopper",
        "--algo",
        "oc",
        "--seed",
        "12",
        "--steps",
        "6144",
        "--steps-per-iteration",
        "512",
        "--epochs",
        "2",
        "--checkpoint-every",
        "3",
        "--progress",
        "lines",
        "--out",
    ])
    .arg(dir)
    .args(extra)
    .stdout(Stdio::null())
    .stderr(Stdio::piped());
    c
}

/// Waits until the run's log holds at least `n` iterations.
fn wait_for_iterations(dir: &Path, n: usize) {
    let start = Instant::now();
    loop {
        let logged = std::fs::read_dir(dir)
            .ok()
            .and_then(|mut d| d.find_map(|e| e.ok().map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "mcap"))))
            .and_then(|p| read_run(&p).ok())
            .map_or(0, |r| r.iterations.len());
        if logged >= n {
            return;
        }
        assert!(start.elapsed() < Duration::from_secs(120), "the run never logged {n} iterations");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn only_first_part(dir: &Path) -> PathBuf {
    std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).find(|p| p.to_string_lossy().ends_with("Z.mcap")).unwrap()
}

#[test]
fn sigterm_and_kill_9_to_the_cli_then_resume_give_the_uninterrupted_run() {
    let reference_dir = tmp("cli_ref");
    let status = cli(&reference_dir, &[]).stderr(Stdio::null()).status().unwrap();
    assert!(status.success());
    let reference = read_run(&only_first_part(&reference_dir)).unwrap();
    assert_eq!(reference.iterations.len(), 12);

    // SIGTERM: the run finishes its iteration, writes a checkpoint, ends the log, exits 75.
    let dir = tmp("cli_term");
    let child = cli(&dir, &[]).spawn().unwrap();
    wait_for_iterations(&dir, 4);
    Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(75), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("stopped by SIGTERM"));
    let part1 = read_run(&only_first_part(&dir)).unwrap();
    assert!(!part1.truncated && part1.iterations.len() < 12, "stopped early and ended the file");
    let status = cli(&dir, &["--resume"]).stderr(Stdio::null()).status().unwrap();
    assert!(status.success());
    let joined = read_run(&only_first_part(&dir)).unwrap();
    assert_eq!(joined.parts.len(), 2);
    assert_same_run(&reference, &joined, "SIGTERM then --resume");

    // kill -9 between checkpoints (every 3): after iteration 8 is logged, the last checkpoint is
    // at 6 (or 9 if the kill comes late); nothing logged before the kill is lost.
    let dir = tmp("cli_kill");
    let mut child = cli(&dir, &[]).spawn().unwrap();
    wait_for_iterations(&dir, 8);
    child.kill().unwrap();
    child.wait().unwrap();
    let killed = read_run(&only_first_part(&dir)).unwrap();
    assert!(killed.truncated && killed.iterations.len() >= 8, "the killed part keeps every flushed iteration");
    assert_eq!(deterministic(&killed)[..8], deterministic(&reference)[..8]);
    let status = cli(&dir, &["--resume"]).stderr(Stdio::null()).status().unwrap();
    assert!(status.success());
    let joined = read_run(&only_first_part(&dir)).unwrap();
    let (i, _) = joined.parts[1].resumed_from.unwrap();
    assert!(i % 3 == 0 && i <= killed.iterations.len() as u64, "resumed from a checkpoint: {i}");
    assert_same_run(&reference, &joined, "kill -9 then --resume");

    // The independent reader (PyPI mcap) checks both parts and joins them the same way.
    let py = check_with_python(&only_first_part(&dir));
    assert_eq!(py["errors"], serde_json::json!([]), "{py}");
    assert_eq!(py["joined"]["parts"], 2);
    assert_eq!(py["parts"][0]["truncated"], true, "the killed part has no footer");
    assert_eq!(py["joined"]["truncated"], false);
    let rust: Vec<serde_json::Value> = joined.iterations.iter().map(|m| serde_json::json!([m.iteration, m.global_step])).collect();
    assert_eq!(py["joined"]["iterations"], serde_json::Value::Array(rust));
    assert_eq!(py["joined"]["episodes"], joined.episodes.len());
    assert_eq!(py["joined"]["resumed_from"], serde_json::json!([[i, joined.parts[1].resumed_from.unwrap().1]]));
}
