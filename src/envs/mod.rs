//! Tasks: the five locomotion tasks with Gymnasium v4 semantics (locomotion-tasks.md), the two
//! obstacle transfer tasks and the TMaze (transfer-tasks.md), behind one [`Env`] interface.
mod ant;
mod core;
mod error;
mod halfcheetah;
mod hopper;
mod humanoid;
pub mod miniworld;
mod noise;
pub mod registry;
pub mod settings;
pub mod task;
pub mod tmaze;
pub mod transfer;
mod walker2d;

pub use self::core::{LocomotionEnv, LocomotionState, TaskRules};
pub use error::EnvError;
pub use noise::Noise;
pub use settings::{TaskSettings, TASK_SETTINGS};
pub use task::{is_pixel_task, make_task, pixel_task_config, ObsRef, ObsShape, Task};
pub use tmaze::TMazeState;
pub use tmaze::{goal_reached, goal_to_remove, TMaze, GOALS, GOAL_HALF_WIDTH, GOAL_NAMES, GOAL_REWARD, TMAZE_MAX_EPISODE_STEPS};
pub use transfer::{
    proximity, BoxObstacle, ObstacleChange, ObstacleEnv, ObstacleSchedule, ObstacleTask, TransferSwitch, SENSOR_RANGE, STEPS_PER_ITERATION,
};

use std::path::PathBuf;

pub use registry::{kind_of, make_pixel_env, TaskEntry, TaskKind, ALL_TASK_NAMES, PIXEL_TASK_NAMES, TASKS, TASK_NAMES};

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
    /// Episode length limit (truncation): 1000 for the locomotion and obstacle tasks, 500 for tmaze.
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
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvOptions {
    /// Ant only: contact forces in the observation (111 dims) and the contact cost (v4's
    /// `use_contact_forces=True`).
    pub contact_forces: bool,
    /// Load the model from this MJCF file instead of the built-in one (not for the obstacle tasks).
    pub model_path: Option<PathBuf>,
    /// Transfer tasks only: when (and to what) the task switches; `None` = the spec's switch.
    pub transfer: Option<TransferSwitch>,
    /// Pixel tasks only: the action set (the thesis's 4 actions by default, MiniWorld's 3).
    #[serde(default)]
    pub pixel_actions: miniworld::ActionSet,
}

/// A task change applied at a reset (transfer tasks), reported once by [`Env::take_task_switch`].
#[derive(Debug, Clone, PartialEq)]
pub struct TaskSwitch {
    /// The env's own total step count at the reset that applied the change.
    pub at_env_step: u64,
    /// Human-readable summary (e.g. "hurdle top 0.18 m -> 0.3 m").
    pub description: String,
    /// Task-specific details (a JSON object) for the run log's `task_switch` event.
    pub details: serde_json::Value,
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
    /// Whether no geom touches the floor after the last step (`None` for a task without a
    /// floor geom): the hopper "in the air" of thesis Fig. 4.15.
    fn airborne(&self) -> Option<bool> {
        None
    }
    /// The task change applied by the last reset, returned once (then `None`); tasks without a
    /// switch always return `None`.
    fn take_task_switch(&mut self) -> Option<TaskSwitch> {
        None
    }
    /// Everything needed to continue exactly from here (mid-episode included), for checkpoints
    /// (a task that cannot be saved says so; runs on it cannot checkpoint).
    fn save_state(&self) -> Result<EnvState, EnvError> {
        Err(EnvError::NoSavedState { task: self.spec().name.clone() })
    }
    /// Continues from a state saved by the same task on the same model; the next `step` gives
    /// bit for bit what it would have given without the save.
    fn restore_state(&mut self, _state: &EnvState) -> Result<(), EnvError> {
        Err(EnvError::NoSavedState { task: self.spec().name.clone() })
    }
}

/// A task's saved state (see [`Env::save_state`]); one variant per kind of task.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum EnvState {
    /// The five locomotion tasks.
    Locomotion(LocomotionState),
    /// The obstacle transfer tasks: the base task's state and whether the switch happened.
    Obstacle {
        /// The locomotion state (on the model before or after the switch).
        base: LocomotionState,
        /// The obstacle has changed.
        switched: bool,
    },
    /// The TMaze.
    TMaze(TMazeState),
    /// A MiniWorld pixel task.
    MiniWorld(miniworld::MiniWorldState),
}

impl EnvState {
    /// Name of the variant, for error messages.
    pub fn kind(&self) -> &'static str {
        match self {
            EnvState::Locomotion(_) => "locomotion",
            EnvState::Obstacle { .. } => "obstacle",
            EnvState::TMaze(_) => "tmaze",
            EnvState::MiniWorld(_) => "miniworld",
        }
    }
}

/// Builds a task by name; an unknown name lists the valid ones.
pub fn make(name: &str, options: &EnvOptions) -> Result<Box<dyn Env>, EnvError> {
    if options.contact_forces && name != "ant" {
        return Err(EnvError::BadOption {
            task: name.to_string(),
            option: "contact_forces",
            reason: "only Ant has contact-force observations",
        });
    }
    if options.transfer.is_some() && TransferSwitch::default_for(name).is_none() && TASK_NAMES.contains(&name) {
        return Err(EnvError::BadOption {
            task: name.to_string(),
            option: "transfer",
            reason: "only the transfer tasks (halfcheetah-hurdle, hopper-icewall, tmaze) switch mid-run",
        });
    }
    match registry::find(name).map(|t| t.build) {
        Some(registry::Build::Vector(build)) => build(options),
        _ => Err(EnvError::UnknownTask { name: name.to_string(), valid: TASK_NAMES.join(", ") }),
    }
}
