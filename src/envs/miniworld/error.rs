//! Typed errors of the MiniWorld tasks.
use crate::mujoco::render::RenderError;
use crate::mujoco::MjError;
use std::path::PathBuf;

/// Everything a MiniWorld task can refuse or fail at.
#[derive(Debug, thiserror::Error)]
pub enum MiniWorldError {
    /// The task name is not known.
    #[error("unknown pixel task {name:?}; valid tasks: {valid}")]
    UnknownTask {
        /// The name given.
        name: String,
        /// The valid names, comma-separated.
        valid: String,
    },
    /// An asset file (texture or mesh) is missing or unreadable.
    #[error("MiniWorld asset {path} cannot be read ({reason}); the assets ship in the crate's mjcf/miniworld/ (restore them with `git checkout -- mjcf/miniworld`), or point DEOC_MINIWORLD_ASSETS at a directory holding MiniWorld's textures/ and meshes/")]
    Asset {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// The action index is outside the task's action set.
    #[error("action {action} is not valid for {task}: it has {n} actions (0 turn left, 1 turn right, 2 move forward{back})", back = if *n > 3 { ", 3 move back" } else { "" })]
    BadAction {
        /// The task.
        task: &'static str,
        /// The index given.
        action: usize,
        /// The number of actions.
        n: usize,
    },
    /// `step` after the episode ended (or before the first reset).
    #[error("{task}: the episode has ended (or never started); call reset before step")]
    NeedsReset {
        /// The task.
        task: &'static str,
    },
    /// A setting is out of range.
    #[error("setting {setting} = {value} is not valid: {expected}")]
    BadSetting {
        /// The setting.
        setting: &'static str,
        /// The value given.
        value: String,
        /// What is accepted.
        expected: &'static str,
    },
    /// Two rooms asked to be joined do not share an edge over the opening (a bug in a task's layout).
    #[error("connect_rooms: the rooms do not touch along the requested opening")]
    RoomsNotAdjacent,
    /// No collision-free position was found.
    #[error("placement found no free position in {tries} tries")]
    PlacementFailed {
        /// Samples drawn.
        tries: usize,
    },
    /// Rendering failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// MuJoCo rejected the generated world or failed.
    #[error(transparent)]
    Mujoco(#[from] MjError),
}
