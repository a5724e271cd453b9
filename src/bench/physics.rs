//! Physics benchmark: env steps/s through the task interface vs a bare `mj_step` loop over the
//! same model, same actions and same reset points, measured in alternating rounds of one run.
use crate::envs::{make, EnvError, EnvOptions, TASK_NAMES};
use crate::mujoco::{Data, MjError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// One row of the table.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PhysicsRow {
    /// Task name.
    pub task: String,
    /// Env steps per second through `Task::step` (best round).
    pub interface_steps_per_s: f64,
    /// Env steps per second of the bare loop (frame_skip × mj_step; best round).
    pub bare_steps_per_s: f64,
    /// interface / bare.
    pub ratio: f64,
}

/// Errors of the benchmark.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A task failed.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// MuJoCo failed.
    #[error(transparent)]
    Mujoco(#[from] MjError),
}

/// Measures every task (or the named ones) for `steps` env steps per round, `rounds` rounds.
pub fn run(tasks: &[String], steps: usize, rounds: usize, seed: u64) -> Result<Vec<PhysicsRow>, BenchError> {
    let names: Vec<String> = if tasks.is_empty() { TASK_NAMES.iter().map(|s| s.to_string()).collect() } else { tasks.to_vec() };
    names.iter().map(|t| bench_task(t, steps, rounds, seed)).collect()
}

fn bench_task(task: &str, steps: usize, rounds: usize, seed: u64) -> Result<PhysicsRow, BenchError> {
    let mut env = make(task, &EnvOptions::default())?;
    let spec = env.spec().clone();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let actions: Vec<Vec<f64>> =
        (0..steps).map(|_| spec.action_low.iter().zip(&spec.action_high).map(|(l, h)| rng.gen_range(*l..*h)).collect()).collect();
    // Reset points come from the interface run, so both loops simulate the same episodes.
    let mut resets = vec![false; steps];
    env.reset(Some(seed))?;
    for (i, a) in actions.iter().enumerate() {
        let o = env.step(a)?;
        if o.terminated || o.truncated {
            resets[i] = true;
            env.reset(None)?;
        }
    }
    let not_physics = || EnvError::UnknownTask { name: task.to_string(), valid: TASK_NAMES.join(", ") };
    let model = env.physics().ok_or_else(not_physics)?.model().clone();
    let frame_skip = (spec.dt.ok_or_else(not_physics)? / model.timestep()).round() as usize;
    let mut data = Data::new(model)?;
    let (mut best_env, mut best_bare) = (0.0f64, 0.0f64);
    for _ in 0..rounds {
        env.reset(Some(seed))?;
        let t = Instant::now();
        for a in &actions {
            let o = env.step(a)?;
            if o.terminated || o.truncated {
                env.reset(None)?;
            }
        }
        best_env = best_env.max(steps as f64 / t.elapsed().as_secs_f64());

        data.reset();
        data.forward()?;
        let t = Instant::now();
        for (a, &reset) in actions.iter().zip(&resets) {
            data.ctrl_mut().copy_from_slice(a);
            for _ in 0..frame_skip {
                data.step()?;
            }
            if reset {
                data.reset();
                data.forward()?;
            }
        }
        best_bare = best_bare.max(steps as f64 / t.elapsed().as_secs_f64());
    }
    Ok(PhysicsRow { task: task.to_string(), interface_steps_per_s: best_env, bare_steps_per_s: best_bare, ratio: best_env / best_bare })
}

/// Formats the rows as a Markdown table.
pub fn table(rows: &[PhysicsRow]) -> String {
    let mut s = String::from("| task | interface env steps/s | bare mj_step env steps/s | ratio |\n|---|---|---|---|\n");
    for r in rows {
        s += &format!("| {} | {:.0} | {:.0} | {:.3} |\n", r.task, r.interface_steps_per_s, r.bare_steps_per_s, r.ratio);
    }
    s
}
