//! `TaskSettings`: the options that change a task, as settings (CLI flags and experiment-file
//! keys, declared once in `crate::settings`), and the [`EnvOptions`] they make.
use super::{miniworld::ActionSet, EnvError, EnvOptions, TransferSwitch};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

crate::settings::declare_settings! {
/// The task options a run may set (none of them is a `TrainConfig` field).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskSettings, table TASK_SETTINGS {
    /// Ant only: contact forces in the observation (obs 111) and the contact cost.
    pub contact_forces: bool,
    /// Load the task's model from this MJCF file instead of the built-in one.
    pub model: Option<PathBuf>,
    /// Transfer tasks: switch after this many iterations (spec: hurdle 1000, ice wall 500, TMaze 100).
    pub switch_after_iterations: Option<u64>,
    /// Transfer tasks: obstacle before the switch (hurdle top height, m; ice-wall centre x, m); with obstacle_after.
    pub obstacle_before: Option<f64>,
    /// Transfer tasks: obstacle after the switch (hurdle top height, m; ice-wall centre x, m); with obstacle_before.
    pub obstacle_after: Option<f64>,
    /// Pixel tasks: thesis4 (turn left, turn right, forward, back; thesis 4.1.3) or miniworld3
    /// (MiniWorld's own set, no move back).
    pub actions: ActionSet,
}
}

impl TaskSettings {
    /// The task options for `task`, whose iterations are `steps_per_iteration` long (the switch
    /// is given in iterations). Refuses a switch for a task without one, and one obstacle
    /// height without the other.
    pub fn env_options(&self, task: &str, steps_per_iteration: usize) -> Result<EnvOptions, EnvError> {
        let obstacle = match (self.obstacle_before, self.obstacle_after) {
            (Some(before), Some(after)) => Some((before, after)),
            (None, None) => None,
            (Some(_), None) => {
                return Err(EnvError::BadOption {
                    task: task.to_string(),
                    option: "obstacle_after",
                    reason: "obstacle_before needs obstacle_after too",
                })
            }
            (None, Some(_)) => {
                return Err(EnvError::BadOption {
                    task: task.to_string(),
                    option: "obstacle_before",
                    reason: "obstacle_after needs obstacle_before too",
                })
            }
        };
        Ok(EnvOptions {
            contact_forces: self.contact_forces,
            model_path: self.model.clone(),
            transfer: TransferSwitch::requested(task, steps_per_iteration, self.switch_after_iterations, obstacle)?,
            pixel_actions: self.actions,
        })
    }
}
