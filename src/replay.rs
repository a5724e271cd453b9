//! Replaying an action sequence through a task and printing JSON Lines — how a researcher checks
//! the tasks against another implementation (`mujoco-train replay`).
use crate::envs::{EnvError, Task};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Errors of reading an actions file or writing the replay.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The actions file cannot be read.
    #[error("cannot read actions file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A value in the actions file is not a number.
    #[error("{path}:{line}: column {column}: {text:?} is not a number")]
    NotANumber {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The text found.
        text: String,
    },
    /// A row has the wrong number of values.
    #[error("{path}:{line}: {got} values, but the task takes {expected} per action (one per actuator)")]
    Ragged {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// Expected values per row.
        expected: usize,
        /// Values found.
        got: usize,
    },
    /// The file holds no actions.
    #[error("{path} holds no actions")]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// The task refused an action or failed.
    #[error("step {step}: {source}")]
    Env {
        /// 1-based step.
        step: usize,
        /// The task's error.
        #[source]
        source: EnvError,
    },
    /// Writing the output failed.
    #[error("cannot write the replay output: {0}")]
    Write(#[from] std::io::Error),
}

/// Reads a CSV of actions (one row per step, comma-separated, no header). Values are parsed as
/// float32 and widened, because reference files hold float32 actions written with 9 significant
/// digits (which round-trip float32 exactly, but not as float64).
pub fn read_actions_csv(path: &Path, act_dim: usize) -> Result<Vec<Vec<f64>>, ReplayError> {
    let text = std::fs::read_to_string(path).map_err(|source| ReplayError::Read { path: path.to_path_buf(), source })?;
    let mut actions = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let row: Vec<f64> = line
            .split(',')
            .enumerate()
            .map(|(c, v)| {
                v.trim().parse::<f32>().map(f64::from).map_err(|_| ReplayError::NotANumber {
                    path: path.to_path_buf(),
                    line: i + 1,
                    column: c + 1,
                    text: v.trim().to_string(),
                })
            })
            .collect::<Result<_, _>>()?;
        if row.len() != act_dim {
            return Err(ReplayError::Ragged { path: path.to_path_buf(), line: i + 1, expected: act_dim, got: row.len() });
        }
        actions.push(row);
    }
    if actions.is_empty() {
        return Err(ReplayError::Empty { path: path.to_path_buf() });
    }
    Ok(actions)
}

/// The first JSON line: the start state.
#[derive(Debug, Serialize)]
pub struct StartRecord<'a> {
    /// Always 0.
    pub step: usize,
    /// Observation.
    pub obs: &'a [f64],
    /// Generalised positions.
    pub qpos: &'a [f64],
    /// Generalised velocities.
    pub qvel: &'a [f64],
}

/// One JSON line per action.
#[derive(Debug, Serialize)]
pub struct StepRecord<'a> {
    /// 1-based step.
    pub step: usize,
    /// Observation after the step.
    pub obs: &'a [f64],
    /// Task reward.
    pub reward: f64,
    /// Terminated by the task's rules.
    pub terminated: bool,
    /// Truncated by the time limit.
    pub truncated: bool,
    /// Generalised positions after the step.
    pub qpos: &'a [f64],
    /// Generalised velocities after the step.
    pub qvel: &'a [f64],
    /// Reward terms by name.
    pub reward_terms: serde_json::Map<String, serde_json::Value>,
}

/// How a replay starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// qpos0, zero velocity, no noise.
    Exact,
    /// The task's reset noise, seeded.
    Seeded(u64),
}

/// The observation, qpos and qvel of a physics task (empty for a task without them).
fn physical_state(env: &dyn Task) -> (&[f64], &[f64], &[f64]) {
    let obs = env.observation().vector().unwrap_or(&[]);
    env.physics().map_or((obs, &[], &[]), |d| (obs, d.qpos(), d.qvel()))
}

/// Replays `actions` and writes JSON Lines to `out`; stops at termination, truncation or the
/// end of the actions. Returns the number of steps taken.
pub fn replay(env: &mut dyn Task, actions: &[Vec<f64>], start: Start, out: &mut impl Write) -> Result<usize, ReplayError> {
    let env_err = |step| move |source| ReplayError::Env { step, source };
    match start {
        Start::Exact => env.reset_exact().map_err(env_err(0))?,
        Start::Seeded(s) => env.reset(Some(s)).map_err(env_err(0))?,
    };
    let (obs, qpos, qvel) = physical_state(env);
    let first = StartRecord { step: 0, obs, qpos, qvel };
    writeln!(out, "{}", serde_json::to_string(&first).expect("plain data serialises"))?;
    let mut steps = 0;
    for (i, a) in actions.iter().enumerate() {
        let o = env.step(a).map_err(env_err(i + 1))?;
        steps = i + 1;
        let reward_terms = o.terms.iter().map(|(k, v)| (k.to_string(), serde_json::json!(v))).collect();
        let (obs, qpos, qvel) = physical_state(env);
        let rec =
            StepRecord { step: steps, obs, reward: o.reward, terminated: o.terminated, truncated: o.truncated, qpos, qvel, reward_terms };
        writeln!(out, "{}", serde_json::to_string(&rec).expect("plain data serialises"))?;
        if o.terminated || o.truncated {
            break;
        }
    }
    out.flush()?;
    Ok(steps)
}
