//! Typed errors of the tasks.
use crate::mujoco::MjError;

/// Everything a task can refuse or fail at.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    /// The task name is not known.
    #[error("unknown task {name:?}; valid tasks: {valid}")]
    UnknownTask {
        /// The name given.
        name: String,
        /// The valid names, comma-separated.
        valid: String,
    },
    /// An option does not apply to the task.
    #[error("option {option} is not valid for task {task}: {reason}")]
    BadOption {
        /// The task.
        task: String,
        /// The option.
        option: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// An option's value is out of range.
    #[error("option {option} = {value} is not valid for task {task}: expected {expected}")]
    BadOptionValue {
        /// The task.
        task: String,
        /// The option.
        option: &'static str,
        /// The value given.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
    /// The model does not have what the task needs (a custom MJCF file given with `--model`).
    #[error("model {origin} does not fit task {task}: {reason}")]
    ModelMismatch {
        /// The task.
        task: &'static str,
        /// Where the model came from.
        origin: String,
        /// What is missing.
        reason: String,
    },
    /// The action has the wrong length.
    #[error("action has {got} values but {task} takes {expected} (one per actuator, in actuator order)")]
    ActionLength {
        /// The task.
        task: String,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// The action contains NaN or an infinity; it is refused, never sent to MuJoCo.
    #[error("action[{index}] = {value} is not finite; {task} refuses NaN and infinite actions (nothing was simulated)")]
    NonFiniteAction {
        /// The task.
        task: String,
        /// First offending index.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// `step` after the episode ended (or before the first reset).
    #[error("{task}: the episode has ended (or never started); call reset before step")]
    NeedsReset {
        /// The task.
        task: String,
    },
    /// The task does not implement saving its state (`Task::save_state`).
    #[error("task {task} cannot save its state, so runs on it cannot checkpoint or evaluate on a copy (implement Task::save_state and Task::restore_state)")]
    NoSavedState {
        /// The task.
        task: String,
    },
    /// `reset_exact` on a task without a reference pose (the pixel tasks).
    #[error("task {task} has no reference pose to reset to exactly (only the physics tasks do); use reset")]
    NoExactReset {
        /// The task.
        task: String,
    },
    /// A saved state (checkpoint) does not belong to this task or model.
    #[error("the saved task state does not fit {task}: {reason}")]
    StateMismatch {
        /// The task.
        task: String,
        /// What differs.
        reason: String,
    },
    /// MuJoCo failed or warned (the episode must be reset).
    #[error(transparent)]
    Mujoco(#[from] MjError),
    /// A pixel task failed (rendering, placement, an action outside its set).
    #[error(transparent)]
    MiniWorld(#[from] Box<crate::envs::miniworld::MiniWorldError>),
    /// A discrete task got an action value that is not one of its action indices.
    #[error("{task} takes a discrete action index below {n_actions}, got {value}")]
    BadDiscreteAction {
        /// The task.
        task: String,
        /// The value given.
        value: f64,
        /// Number of actions.
        n_actions: usize,
    },
}

impl From<crate::envs::miniworld::MiniWorldError> for EnvError {
    fn from(e: crate::envs::miniworld::MiniWorldError) -> Self {
        EnvError::MiniWorld(Box::new(e))
    }
}
