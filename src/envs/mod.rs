//! Tasks: the five locomotion tasks with Gymnasium v4 semantics (locomotion-tasks.md), behind
//! one [`Env`] interface.
mod ant;
mod core;
mod error;
mod halfcheetah;
mod hopper;
mod humanoid;
mod noise;
mod walker2d;

pub use self::core::{LocomotionEnv, TaskRules};
pub use error::EnvError;
pub use noise::Noise;

use std::path::PathBuf;

/// Names of the tasks `make` knows, as typed on the command line.
pub const TASK_NAMES: [&str; 5] = ["halfcheetah", "hopper", "walker2d", "ant", "humanoid"];

/// Sizes and bounds of a task.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvSpec {
    /// Task name (e.g. "hopper").
    pub name: String,
    /// Observation length.
    pub obs_dim: usize,
    /// Action length (= number of actuators, in actuator order).
    pub act_dim: usize,
    /// Lower action bounds (the actuators' ctrlrange).
    pub action_low: Vec<f64>,
    /// Upper action bounds.
    pub action_high: Vec<f64>,
    /// Episode length limit (truncation), 1000 for all five tasks.
    pub max_episode_steps: usize,
    /// Control interval: timestep × frame skip (s).
    pub dt: f64,
}

/// One named term of the reward (e.g. "forward", "ctrl_cost"); costs are positive numbers that
/// were subtracted.
pub type RewardTerm = (&'static str, f64);

/// What one `step` returns (the observation is read with [`Env::obs`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StepOutcome {
    /// The task reward.
    pub reward: f64,
    /// The episode ended by the task's rules (not healthy).
    pub terminated: bool,
    /// The episode hit the time limit (Gymnasium's TimeLimit: may be true together with
    /// `terminated`; learners bootstrap only when `truncated && !terminated`).
    pub truncated: bool,
    /// The reward's terms by name.
    pub terms: Vec<RewardTerm>,
}

/// Options that change a task.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EnvOptions {
    /// Ant only: contact forces in the observation (111 dims) and the contact cost (v4's
    /// `use_contact_forces=True`).
    pub contact_forces: bool,
    /// Load the model from this MJCF file instead of the built-in one.
    pub model_path: Option<PathBuf>,
}

/// A reinforcement-learning task.
pub trait Env: Send {
    /// Sizes and bounds.
    fn spec(&self) -> &EnvSpec;
    /// Resets with the task's reset noise; `Some(seed)` reseeds the task's RNG first (as
    /// Gymnasium's `reset(seed=...)`), `None` continues its stream. Returns the observation.
    fn reset(&mut self, seed: Option<u64>) -> Result<&[f64], EnvError>;
    /// Resets to the model's reference pose `qpos0` with zero velocity and no noise.
    fn reset_exact(&mut self) -> Result<&[f64], EnvError>;
    /// Applies `action` for one control interval.
    fn step(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError>;
    /// The current observation.
    fn obs(&self) -> &[f64];
    /// Generalised positions.
    fn qpos(&self) -> &[f64];
    /// Generalised velocities.
    fn qvel(&self) -> &[f64];
    /// The compiled MuJoCo model.
    fn model(&self) -> &std::sync::Arc<crate::mujoco::Model>;
}

/// Builds a task by name; an unknown name lists the valid ones.
pub fn make(name: &str, options: &EnvOptions) -> Result<Box<dyn Env>, EnvError> {
    if options.contact_forces && name != "ant" {
        return Err(EnvError::BadOption { task: name.to_string(), option: "contact_forces", reason: "only Ant has contact-force observations" });
    }
    let path = options.model_path.as_deref();
    Ok(match name {
        "halfcheetah" => Box::new(LocomotionEnv::new(halfcheetah::HalfCheetah, path)?),
        "hopper" => Box::new(LocomotionEnv::new(hopper::Hopper, path)?),
        "walker2d" => Box::new(LocomotionEnv::new(walker2d::Walker2d, path)?),
        "ant" => Box::new(LocomotionEnv::new(ant::Ant::new(options.contact_forces), path)?),
        "humanoid" => Box::new(LocomotionEnv::new(humanoid::Humanoid, path)?),
        _ => return Err(EnvError::UnknownTask { name: name.to_string(), valid: TASK_NAMES.join(", ") }),
    })
}
