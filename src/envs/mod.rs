//! Tasks: the five locomotion tasks with Gymnasium v4 semantics (locomotion-tasks.md), the two
//! obstacle transfer tasks and the TMaze (transfer-tasks.md), the MiniWorld pixel tasks
//! ([`miniworld`]), all behind one trait, [`Task`] (`task.rs`), and one list, [`registry`].
//! Per kind, the building blocks stay private to it: [`TaskRules`] (one file per locomotion
//! task) under [`LocomotionEnv`], `miniworld::task::MiniWorldTask` (one file per world) under
//! [`miniworld::MiniWorldEnv`].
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
pub mod shot;
pub mod task;
pub mod tmaze;
pub mod transfer;
mod walker2d;

pub use self::core::{LocomotionEnv, LocomotionState, TaskRules};
pub use error::EnvError;
pub use noise::Noise;
pub use settings::{TaskSettings, TASK_SETTINGS};
pub use task::{make, ObsRef, ObsShape, Snapshot, Task, TaskSpec};
pub use tmaze::TMazeState;
pub use tmaze::{goal_reached, goal_to_remove, TMaze, GOALS, GOAL_HALF_WIDTH, GOAL_NAMES, GOAL_REWARD, TMAZE_MAX_EPISODE_STEPS};
pub use transfer::{
    proximity, BoxObstacle, ObstacleChange, ObstacleEnv, ObstacleSchedule, ObstacleTask, TransferSwitch, SENSOR_RANGE, STEPS_PER_ITERATION,
};

use std::path::PathBuf;

pub use registry::{kind_of, make_pixel_env, pixel_task_config, TaskEntry, TaskKind, ALL_TASK_NAMES, PIXEL_TASK_NAMES, TASKS, TASK_NAMES};

/// One named term of the reward (e.g. "forward", "ctrl_cost"); costs are positive numbers that
/// were subtracted.
pub type RewardTerm = (&'static str, f64);

/// What one `step` returns (the observation is read with [`Task::observation`]).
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

/// A task change applied at a reset (transfer tasks), reported once by [`Task::take_task_switch`].
#[derive(Debug, Clone, PartialEq)]
pub struct TaskSwitch {
    /// The env's own total step count at the reset that applied the change.
    pub at_env_step: u64,
    /// Human-readable summary (e.g. "hurdle top 0.18 m -> 0.3 m").
    pub description: String,
    /// Task-specific details (a JSON object) for the run log's `task_switch` event.
    pub details: serde_json::Value,
}

/// A task's saved state (see [`Task::save_state`]); one variant per kind of task.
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
