//! Shared helpers of the sweep tests: the binary, experiment files of short Hopper runs, a run
//! folder's log read with all its parts, the metrics without their wall-clock fields (what two
//! runs that should be bit-identical must share), `sweep status --json`, stale locks and waiting
//! on a run's progress.
#![allow(dead_code)]

use deoc::log::{read_run, IterationMetrics, RunRecord};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// A fresh folder `<target tmp>/<name>`.
pub fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `mujoco-train`.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mujoco-train"))
}

/// `<dir>/<name>.toml`: Hopper, ppo and tdeoc, `seeds`, `steps` in iterations of 512 steps,
/// 2 epochs, a checkpoint every 4 iterations, then `extra` (more keys or tables).
pub fn experiment(dir: &Path, name: &str, seeds: &str, steps: u64, extra: &str) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    let text = format!(
        "name = \"{name}\"\ntasks = [\"hopper\"]\nalgos = [\"ppo\", \"tdeoc\"]\nseeds = [{seeds}]\nsteps = {steps}\ncheckpoint_every = 4\n[settings]\nsteps_per_iteration = 512\nepochs = 2\n{extra}"
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// `mujoco-train sweep <args[0]> FILE <args[1..]> --out OUT`.
pub fn sweep(args: &[&str], file: &Path, out: &Path) -> Output {
    bin().arg("sweep").args(&args[..1]).arg(file).args(&args[1..]).arg("--out").arg(out).output().unwrap()
}

/// A process's stdout and stderr.
pub fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// The rows of `sweep status FILE --json --out OUT`.
pub fn status_json(file: &Path, out: &Path) -> Vec<Value> {
    let o = sweep(&["status", "--json"], file, out);
    assert!(o.status.success(), "{}", text(&o));
    serde_json::from_slice::<Value>(&o.stdout).unwrap().as_array().unwrap().clone()
}

/// The one run log (first part) in a run folder, read with all its parts.
pub fn run_record(run_dir: &Path) -> RunRecord {
    let first =
        std::fs::read_dir(run_dir).unwrap().map(|e| e.unwrap().path()).find(|p| p.to_string_lossy().ends_with("Z.mcap")).expect("a log");
    read_run(&first).unwrap()
}

/// The metrics without the wall-clock fields.
pub fn deterministic(r: &RunRecord) -> Vec<IterationMetrics> {
    r.iterations
        .iter()
        .map(|m| IterationMetrics { wall_time_s: 0.0, env_steps_per_s: 0.0, update_s: 0.0, rollout_s: 0.0, ..m.clone() })
        .collect()
}

/// Asserts that the run in `b` is the run in `a` bit for bit (metrics and episodes).
pub fn assert_same_run(a: &Path, b: &Path) {
    let (ra, rb) = (run_record(a), run_record(b));
    assert_eq!(deterministic(&ra), deterministic(&rb), "{}: metrics differ from {}", b.display(), a.display());
    assert_eq!(ra.episodes, rb.episodes, "{}: episodes differ from {}", b.display(), a.display());
}

/// Iterations done by the run in `run_dir`, from its progress file (0 before the first).
pub fn progress_iteration(run_dir: &Path) -> u64 {
    std::fs::read(run_dir.join("progress.json"))
        .ok()
        .and_then(|b| serde_json::from_slice::<Value>(&b).ok())
        .and_then(|v| v["iteration"].as_u64())
        .unwrap_or(0)
}

/// The files under `dir` (recursively) whose names end with `suffix`.
pub fn files_ending(dir: &Path, suffix: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            found.extend(files_ending(&p, suffix));
        } else if p.to_string_lossy().ends_with(suffix) {
            found.push(p);
        }
    }
    found
}

/// Writes a stale `run.lock` into `run_dir`: this host's, of a pid that is not running.
pub fn write_stale_lock(run_dir: &Path) {
    std::fs::create_dir_all(run_dir).unwrap();
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    std::fs::write(
        run_dir.join("run.lock"),
        format!(r#"{{"pid": 4194000, "host": "{}", "started_utc": "x", "slurm_job_id": null}}"#, host.trim()),
    )
    .unwrap();
}

/// Polls `done` every 10 ms until it holds; fails with `what` after `limit`. Returns the wait.
pub fn wait_until(limit: Duration, what: &str, mut done: impl FnMut() -> bool) -> Duration {
    let start = Instant::now();
    while !done() {
        assert!(start.elapsed() < limit, "{what} (not within {limit:?})");
        std::thread::sleep(Duration::from_millis(10));
    }
    start.elapsed()
}
