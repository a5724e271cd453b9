//! Checkpoint cost: per task, the bytes and the time of writing one checkpoint (atomic: temp
//! file, fsync, rename, folder fsync) against the time of one training iteration, and the share
//! of a run that checkpoints take at a given interval — measured in one run.
use super::train::TrainBenchError;
use crate::algo::config::{Algo, TrainConfig};
use crate::algo::learner::Learner;
use crate::checkpoint::{self, Checkpoint, CheckpointHeader, RunSpec};
use crate::envs::{make, EnvOptions};
use std::time::Instant;

/// One task's numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckpointCost {
    /// Task.
    pub task: String,
    /// Algorithm.
    pub algo: Algo,
    /// Bytes of one checkpoint file.
    pub bytes: u64,
    /// Median seconds to write one.
    pub save_s: f64,
    /// Mean seconds of one training iteration.
    pub iteration_s: f64,
}

impl CheckpointCost {
    /// Share of the run spent writing checkpoints every `every` iterations.
    pub fn share(&self, every: u64) -> f64 {
        self.save_s / (self.save_s + every as f64 * self.iteration_s)
    }
}

/// Measures `task` with `algo`: `iterations` iterations (so the reuse stores hold samples),
/// then `saves` checkpoint writes into a temporary folder.
pub fn measure(task: &str, algo: Algo, iterations: u64, saves: usize) -> Result<CheckpointCost, TrainBenchError> {
    let mut cfg = TrainConfig::for_task(task, algo)?;
    cfg.total_steps = 100 * cfg.steps_per_iteration as u64;
    let spec = RunSpec { config: cfg.clone(), env_options: EnvOptions::default() };
    let mut learner = Learner::new(cfg, make(task, &EnvOptions::default())?)?;
    let t = Instant::now();
    for _ in 0..iterations {
        learner.iterate()?;
    }
    let iteration_s = t.elapsed().as_secs_f64() / iterations.max(1) as f64;
    let dir = std::env::temp_dir().join(format!("deoc-bench-checkpoint-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| TrainBenchError::Io(dir.display().to_string(), e))?;
    let header = CheckpointHeader {
        format_version: checkpoint::FORMAT_VERSION,
        crate_version: env!("CARGO_PKG_VERSION").into(),
        run_stem: "bench".into(),
        config_hash: spec.hash(),
        iteration: learner.iteration(),
        global_step: learner.global_step(),
        total_steps: learner.config().total_steps,
        done: false,
        last_return_mean: None,
        created_utc: String::new(),
    };
    let mut times = Vec::with_capacity(saves);
    let mut bytes = 0;
    for _ in 0..saves.max(1) {
        let t = Instant::now();
        // The learner's state is taken inside the timing, as the training loop does.
        let c = Checkpoint { header: header.clone(), spec: spec.clone(), learner: learner.save_state()? };
        let path = checkpoint::save(&dir, "bench", &c)?;
        times.push(t.elapsed().as_secs_f64());
        bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    }
    let _ = std::fs::remove_dir_all(&dir);
    times.sort_by(f64::total_cmp);
    Ok(CheckpointCost { task: task.to_string(), algo, bytes, save_s: times[times.len() / 2], iteration_s })
}

/// The table, with the share at `every` iterations between checkpoints.
pub fn table(rows: &[CheckpointCost], every: u64) -> String {
    let mut s = format!("| task | algo | checkpoint MiB | write ms (median) | iteration s | share of the run at every {every} iterations |\n|---|---|---|---|---|---|\n");
    for r in rows {
        s += &format!(
            "| {} | {} | {:.2} | {:.1} | {:.3} | {:.3}% |\n",
            r.task,
            r.algo,
            r.bytes as f64 / (1024.0 * 1024.0),
            1e3 * r.save_s,
            r.iteration_s,
            100.0 * r.share(every)
        );
    }
    s
}
