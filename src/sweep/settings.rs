//! How an experiment's settings change a run: the settings declared once (`crate::settings`:
//! `TrainConfig`'s fields and the task's), applied by `train::settings` as the CLI's flags are,
//! with each error blamed on the setting's line.
use super::error::SweepError;
use super::experiment::Setting;
use crate::algo::config::TrainConfig;
use crate::envs::{EnvError, EnvOptions};
use crate::settings::SettingError;
use crate::train::settings as run_settings;
use serde_json::{Map, Value as Json};

/// `TrainConfig` fields an experiment sets at its top level, with the key to use instead.
pub const RESERVED_KEYS: [(&str, &str); 4] = [("task", "tasks"), ("algorithm", "algos"), ("seed", "seeds"), ("total_steps", "steps")];

/// Checks that `key` is a setting an experiment may give (for error messages before planning).
pub fn check_key(setting_key: &str, at: &super::FilePos) -> Result<(), SweepError> {
    if let Some((_, instead)) = RESERVED_KEYS.iter().find(|(k, _)| *k == setting_key) {
        return Err(SweepError::Invalid {
            at: at.clone(),
            key: setting_key.to_string(),
            reason: format!("set by the experiment's top-level `{instead}`, not in a table"),
        });
    }
    if run_settings::is_setting(setting_key) {
        return Ok(());
    }
    let allowed = || run_settings::all_keys().filter(|k| !RESERVED_KEYS.iter().any(|(r, _)| r == k));
    let hint = crate::settings::closest(setting_key, allowed()).map_or_else(String::new, |k| format!("; did you mean {k}?"));
    Err(SweepError::Invalid {
        at: at.clone(),
        key: setting_key.to_string(),
        reason: format!(
            "unknown setting{hint} (the settings are {}; `mujoco-train hopper --help` describes each)",
            allowed().collect::<Vec<_>>().join(", ")
        ),
    })
}

fn bad(s: &Setting, reason: impl Into<String>) -> SweepError {
    SweepError::Invalid { at: s.at.clone(), key: s.key.clone(), reason: reason.into() }
}

/// The error `reason` blamed on the last of `settings` with this key, else on the last one of
/// the task's switch (the keys `TransferSwitch` reports under), else on the last setting.
fn blame(settings: &[&Setting], key: &str, reason: String) -> SweepError {
    let switch = ["switch_after_iterations", "obstacle_before", "obstacle_after"];
    let last_with = |keys: &[&str]| settings.iter().rev().find(|s| keys.contains(&s.key.as_str()));
    match last_with(&[key]).or_else(|| last_with(&switch)).or(settings.last()) {
        Some(s) => bad(s, reason),
        None => SweepError::Invalid { at: Default::default(), key: key.to_string(), reason },
    }
}

/// Applies `settings` (in order; later ones win) to `cfg` and returns the task options they ask
/// for. Every error names the setting's line.
pub fn apply(cfg: &mut TrainConfig, settings: &[&Setting]) -> Result<EnvOptions, SweepError> {
    for s in settings {
        check_key(&s.key, &s.at)?;
    }
    let values: Vec<(&str, &Json)> = settings.iter().map(|s| (s.key.as_str(), &s.value)).collect();
    let task = run_settings::apply(cfg, &values).map_err(|e| match &e {
        SettingError::BadValue { key, value, reason } => blame(settings, key, format!("bad value {value}: {reason}")),
        SettingError::Unknown { key } => blame(settings, key, e.to_string()),
    })?;
    task.env_options(&cfg.task, cfg.steps_per_iteration).map_err(|e| {
        let key = match &e {
            EnvError::BadOption { option, .. } | EnvError::BadOptionValue { option, .. } => option,
            _ => "",
        };
        blame(settings, key, e.to_string())
    })
}

/// A map of settings as JSON (for the run's `sweep` metadata).
pub fn to_json_map(settings: &[&Setting]) -> Map<String, Json> {
    settings.iter().map(|s| (s.key.clone(), s.value.clone())).collect()
}
