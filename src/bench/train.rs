//! Training benchmark: in one run, pure-physics env steps/s of the task (random actions through
//! the task interface), training steps/s of PPO and TDEOC, their ratios to physics, update vs
//! rollout time, and peak RSS. Each measurement runs in its own child process
//! (`bench train-one`) so that peak RSS belongs to one configuration.
use crate::algo::config::{Algo, TrainConfig};
use crate::algo::learner::{Learner, TrainError};
use crate::envs::{make, EnvError, EnvOptions};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// One measurement (the child's JSON line).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrainMeasurement {
    /// "physics", or the algorithm's name.
    pub what: String,
    /// Env steps per second (physics) or training steps per second (whole iterations).
    pub steps_per_s: f64,
    /// Seconds in rollouts (training only).
    pub rollout_s: f64,
    /// Seconds in updates (training only).
    pub update_s: f64,
    /// Peak resident set size of the process (MiB), from /proc/self/status VmHWM.
    pub peak_rss_mib: f64,
}

/// Errors of the benchmark.
#[derive(Debug, thiserror::Error)]
pub enum TrainBenchError {
    /// Task error.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// Learner error.
    #[error(transparent)]
    Train(#[from] TrainError),
    /// Configuration error.
    #[error(transparent)]
    Config(#[from] crate::algo::error::ConfigError),
    /// Checkpoint error.
    #[error(transparent)]
    Checkpoint(#[from] crate::checkpoint::CheckpointError),
    /// A scratch folder could not be made.
    #[error("{0}: {1}")]
    Io(String, #[source] std::io::Error),
}

/// Peak RSS of this process in MiB (0 if /proc is unavailable).
pub fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok()))
        .map_or(0.0, |kb| kb / 1024.0)
}

/// Pure physics: `steps` env steps with uniform random actions, resetting at episode ends.
pub fn physics(task: &str, steps: usize, seed: u64) -> Result<TrainMeasurement, TrainBenchError> {
    let mut env = make(task, &EnvOptions::default())?;
    let spec = env.spec().clone();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut a = vec![0.0; spec.act_dim];
    env.reset(Some(seed))?;
    let t = Instant::now();
    for _ in 0..steps {
        for (x, (l, h)) in a.iter_mut().zip(spec.action_low.iter().zip(&spec.action_high)) {
            *x = rng.gen_range(*l..*h);
        }
        let o = env.step(&a)?;
        if o.terminated || o.truncated {
            env.reset(None)?;
        }
    }
    let s = t.elapsed().as_secs_f64();
    Ok(TrainMeasurement { what: "physics".into(), steps_per_s: steps as f64 / s, rollout_s: s, update_s: 0.0, peak_rss_mib: peak_rss_mib() })
}

/// Training: `iterations` full iterations of `algo` with the task's default configuration.
pub fn training(task: &str, algo: Algo, iterations: u64, seed: u64) -> Result<TrainMeasurement, TrainBenchError> {
    let mut cfg = TrainConfig::for_task(task, algo)?;
    cfg.seed = seed;
    cfg.total_steps = iterations * cfg.steps_per_iteration as u64;
    let env = make(task, &EnvOptions::default())?;
    let mut learner = Learner::new(cfg, env)?;
    let (mut rollout_s, mut update_s) = (0.0, 0.0);
    let t = Instant::now();
    while !learner.done() {
        let out = learner.iterate()?;
        rollout_s += out.metrics.rollout_s;
        update_s += out.metrics.update_s;
    }
    let s = t.elapsed().as_secs_f64();
    Ok(TrainMeasurement { what: algo.as_str().into(), steps_per_s: learner.global_step() as f64 / s, rollout_s, update_s, peak_rss_mib: peak_rss_mib() })
}

/// Formats the table: rows physics, ppo, tdeoc with ratios to physics.
pub fn table(task: &str, rows: &[TrainMeasurement]) -> String {
    let physics = rows.iter().find(|r| r.what == "physics").map_or(f64::NAN, |r| r.steps_per_s);
    let mut s = format!("task: {task} (one thread)\n\n| run | steps/s | ratio to physics | rollout s | update s | update share | peak RSS MiB |\n|---|---|---|---|---|---|---|\n");
    for r in rows {
        let share = if r.rollout_s + r.update_s > 0.0 { r.update_s / (r.rollout_s + r.update_s) } else { 0.0 };
        s += &format!(
            "| {} | {:.0} | {:.3} | {:.2} | {:.2} | {:.0}% | {:.1} |\n",
            r.what,
            r.steps_per_s,
            r.steps_per_s / physics,
            r.rollout_s,
            r.update_s,
            100.0 * share,
            r.peak_rss_mib
        );
    }
    s
}
