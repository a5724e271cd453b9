//! A run's settings applied to its config: `TrainConfig`'s and the task's from one list of (key,
//! value) pairs, the CLI's flags or an experiment file's keys alike, with the one rule that ties
//! two of them together (setting `lr` without `termination_lr` keeps the 2/3 ratio).
use crate::algo::config::{TrainConfig, SETTINGS};
use crate::algo::presets::default_termination_lr;
use crate::envs::{TaskSettings, TASK_SETTINGS};
use crate::settings::{self, SettingError};
use serde_json::Value as Json;

/// True if `key` is a setting of either table.
pub fn is_setting(key: &str) -> bool {
    settings::find(SETTINGS, key).is_some() || settings::find(TASK_SETTINGS, key).is_some()
}

/// Every setting's key: `TrainConfig`'s, then the task's.
pub fn all_keys() -> impl Iterator<Item = &'static str> {
    SETTINGS.iter().chain(TASK_SETTINGS).map(|s| s.key)
}

/// Applies `values` (later ones win) to `cfg` and returns the task settings they ask for.
pub fn apply(cfg: &mut TrainConfig, values: &[(&str, &Json)]) -> Result<TaskSettings, SettingError> {
    let is_task = |key: &str| settings::find(TASK_SETTINGS, key).is_some();
    let task_values: Vec<(&str, &Json)> = values.iter().copied().filter(|(key, _)| is_task(key)).collect();
    let train_values: Vec<(&str, &Json)> = values.iter().copied().filter(|(key, _)| !is_task(key)).collect();
    let mut applied = settings::apply(SETTINGS, cfg, &train_values)?;
    let given = |key: &str| train_values.iter().any(|(k, _)| *k == key);
    if given("lr") && !given("termination_lr") {
        applied.termination_lr = default_termination_lr(applied.lr);
    }
    let task = settings::apply(TASK_SETTINGS, &TaskSettings::default(), &task_values)?;
    *cfg = applied;
    Ok(task)
}
