//! Training benchmark: in one run, pure-physics env steps/s of the task (random actions through
//! the task interface), training steps/s of PPO and TDEOC, their ratios to physics, update vs
//! rollout time, the update's GFLOP/s (FLOPs of its matrix products over its time) and peak RSS;
//! and, when Stable-Baselines3 is importable by the given Python, SB3's PPO on the same
//! Gymnasium task (`scripts/sb3_ppo_bench.py`, its GFLOP/s counted with our PPO's FLOPs per
//! iteration). Each measurement runs in its own child process (`bench train-one`, or Python) so
//! that peak RSS belongs to one configuration.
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
    /// FLOPs of the update's matrix products (training only; SB3: none of its own).
    #[serde(default)]
    pub update_flops: f64,
    /// Iterations measured (training only).
    #[serde(default)]
    pub iterations: u64,
    /// Seconds of the rollouts spent inside the task's steps and resets (training only; for
    /// physics its whole time; SB3: unknown, 0).
    #[serde(default)]
    pub env_s: f64,
    /// CPU seconds of the process (every thread) over the measurement; 0 where not measured.
    #[serde(default)]
    pub cpu_s: f64,
}

/// CPU seconds this process has used so far (user + system, every thread: /proc/self/stat,
/// in clock ticks of 1/100 s); 0 where it cannot be read. On a shared machine, work per CPU
/// second is what one core to itself would give, whatever the others run.
pub fn process_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            // The fields after the command's closing parenthesis: utime and stime are the 12th and 13th.
            let rest = &s[s.rfind(')')? + 1..];
            let f: Vec<f64> = rest.split_whitespace().skip(11).take(2).filter_map(|v| v.parse().ok()).collect();
            (f.len() == 2).then(|| (f[0] + f[1]) / 100.0)
        })
        .unwrap_or(0.0)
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
    let mut a = vec![0.0; spec.act_dim()];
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
    Ok(TrainMeasurement {
        what: "physics".into(),
        steps_per_s: steps as f64 / s,
        rollout_s: s,
        update_s: 0.0,
        peak_rss_mib: peak_rss_mib(),
        update_flops: 0.0,
        iterations: 0,
        env_s: s,
        cpu_s: 0.0,
    })
}

/// Training: `iterations` full iterations of `algo` with the task's default configuration
/// (at `precision`, or the default), on any task (pixel tasks too).
pub fn training(
    task: &str,
    algo: Algo,
    iterations: u64,
    seed: u64,
    precision: Option<crate::nn::Precision>,
) -> Result<TrainMeasurement, TrainBenchError> {
    let mut cfg = TrainConfig::for_task(task, algo)?;
    cfg.seed = seed;
    if let Some(p) = precision {
        cfg.precision = p;
    }
    cfg.total_steps = iterations * cfg.steps_per_iteration as u64;
    let env = make(task, &EnvOptions::default())?;
    let mut learner = Learner::new(cfg, env)?;
    let (mut rollout_s, mut update_s, mut update_flops, mut env_s) = (0.0, 0.0, 0.0, 0.0);
    let (t, cpu0) = (Instant::now(), process_cpu_s());
    while !learner.done() {
        let out = learner.iterate()?;
        rollout_s += out.metrics.rollout_s;
        update_s += out.metrics.update_s;
        update_flops += out.update_flops;
        env_s += out.rollout_env_s;
    }
    let s = t.elapsed().as_secs_f64();
    Ok(TrainMeasurement {
        what: algo.as_str().into(),
        steps_per_s: learner.global_step() as f64 / s,
        rollout_s,
        update_s,
        peak_rss_mib: peak_rss_mib(),
        update_flops,
        iterations,
        env_s,
        cpu_s: process_cpu_s() - cpu0,
    })
}

/// The script of the SB3 row (also in `scripts/`, to run by hand).
pub const SB3_SCRIPT: &str = include_str!("../../scripts/sb3_ppo_bench.py");

/// SB3's PPO on the task with `python` (`iterations` × 2048 steps): `Ok(None)` with the reason
/// when Stable-Baselines3 (or Gymnasium, MuJoCo, PyTorch) is not importable there.
pub fn sb3(python: &str, task: &str, iterations: u64) -> Result<Result<TrainMeasurement, String>, std::io::Error> {
    let out = match std::process::Command::new(python).arg("-c").arg(SB3_SCRIPT).arg(task).arg(iterations.to_string()).output() {
        Ok(o) => o,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Err(format!("{python} not found"))),
        Err(e) => return Err(e),
    };
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        let why = stderr.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("no message").trim().to_string();
        return Ok(Err(format!("{python} could not run it ({why})")));
    }
    serde_json::from_slice::<TrainMeasurement>(&out.stdout)
        .map(Ok)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, format!("SB3 script output: {e}")))
}

/// Formats the table: rows physics, ppo, tdeoc (and sb3-ppo) with ratios to physics and the
/// rollout's seconds inside the task (its steps and resets: the rest of the rollout is the
/// learner's own); `note` (the GEMM backend and precision, why SB3 is missing) goes under it.
pub fn table(task: &str, rows: &[TrainMeasurement], note: &str) -> String {
    let physics = rows.iter().find(|r| r.what == "physics").map_or(f64::NAN, |r| r.steps_per_s);
    // SB3 has no FLOP count of its own: it does our PPO's products per iteration.
    let ppo_flops_per_iteration = rows.iter().find(|r| r.what == "ppo" && r.iterations > 0).map(|r| r.update_flops / r.iterations as f64);
    let mut s = format!("task: {task} (one thread)\n\n| run | steps/s | ratio to physics | rollout s | of it in the task | update s | update share | update GFLOP/s | peak RSS MiB |\n|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let share = if r.rollout_s + r.update_s > 0.0 { r.update_s / (r.rollout_s + r.update_s) } else { 0.0 };
        let flops = if r.what == "sb3-ppo" {
            ppo_flops_per_iteration.map(|f| f * (r.steps_per_s * (r.rollout_s + r.update_s) / 2048.0).round())
        } else {
            Some(r.update_flops)
        };
        let gflops = match flops {
            Some(f) if f > 0.0 && r.update_s > 0.0 => format!("{:.1}", f / r.update_s / 1e9),
            _ => "–".to_string(),
        };
        let env = if r.env_s > 0.0 { format!("{:.2}", r.env_s) } else { "–".to_string() };
        s += &format!(
            "| {} | {:.0} | {:.3} | {:.2} | {} | {:.2} | {:.0}% | {} | {:.1} |\n",
            r.what,
            r.steps_per_s,
            r.steps_per_s / physics,
            r.rollout_s,
            env,
            r.update_s,
            100.0 * share,
            gflops,
            r.peak_rss_mib
        );
    }
    if !note.is_empty() {
        s += &format!("\n{note}\n");
    }
    s
}
