//! How an experiment's settings change a run: `TrainConfig` fields by name (the JSON form its
//! serde derive reads), plus the task options `contact_forces`, `model`,
//! `switch_after_iterations`, `obstacle_before`, `obstacle_after`. Setting `lr` without
//! `termination_lr` keeps the 2/3 ratio (as `--lr` does).
use super::error::SweepError;
use super::experiment::Setting;
use crate::algo::config::TrainConfig;
use crate::envs::{EnvOptions, TransferSwitch};
use serde_json::{Map, Value as Json};
use std::path::PathBuf;

/// Task options an experiment may set (they are not `TrainConfig` fields).
pub const TASK_OPTION_KEYS: [&str; 5] = ["contact_forces", "model", "switch_after_iterations", "obstacle_before", "obstacle_after"];

/// `TrainConfig` fields an experiment sets at its top level, with the key to use instead.
pub const RESERVED_KEYS: [(&str, &str); 4] = [("task", "tasks"), ("algorithm", "algos"), ("seed", "seeds"), ("total_steps", "steps")];

/// The names of every `TrainConfig` field.
pub fn config_keys() -> Vec<String> {
    let cfg = TrainConfig::for_task("hopper", crate::algo::config::Algo::Tdeoc).expect("hopper is a task");
    match serde_json::to_value(cfg) {
        Ok(Json::Object(m)) => m.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

/// Levenshtein distance (for "did you mean").
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// Checks that `key` is a setting an experiment may give (for error messages before planning).
pub fn check_key(setting_key: &str, at: &super::FilePos) -> Result<(), SweepError> {
    if let Some((_, instead)) = RESERVED_KEYS.iter().find(|(k, _)| *k == setting_key) {
        return Err(SweepError::Invalid {
            at: at.clone(),
            key: setting_key.to_string(),
            reason: format!("set by the experiment's top-level `{instead}`, not in a table"),
        });
    }
    let keys = config_keys();
    if keys.iter().any(|k| k == setting_key) || TASK_OPTION_KEYS.contains(&setting_key) {
        return Ok(());
    }
    let mut all: Vec<&str> = keys.iter().map(String::as_str).chain(TASK_OPTION_KEYS).collect();
    all.sort_by_key(|k| distance(k, setting_key));
    let close = |k: &&&str| {
        let d = distance(k, setting_key);
        d <= 2 || d <= setting_key.len() / 3 || k.starts_with(setting_key) || setting_key.starts_with(**k)
    };
    let hint = all.first().filter(close).map_or_else(String::new, |k| format!("; did you mean {k}?"));
    Err(SweepError::Invalid {
        at: at.clone(),
        key: setting_key.to_string(),
        reason: format!("unknown setting{hint} (settings are TrainConfig field names — see `mujoco-train hopper --help` or src/algo/config.rs — or the task options {})", TASK_OPTION_KEYS.join(", ")),
    })
}

fn bad(s: &Setting, reason: impl Into<String>) -> SweepError {
    SweepError::Invalid { at: s.at.clone(), key: s.key.clone(), reason: reason.into() }
}

fn number(s: &Setting) -> Result<f64, SweepError> {
    s.value.as_f64().ok_or_else(|| bad(s, format!("expected a number, found {}", s.value)))
}

/// Applies `settings` (in order; later ones win) to `cfg` and returns the task options they ask
/// for. Every error names the setting's line.
pub fn apply(cfg: &mut TrainConfig, settings: &[&Setting]) -> Result<EnvOptions, SweepError> {
    let Ok(Json::Object(mut fields)) = serde_json::to_value(&*cfg) else { unreachable!("TrainConfig serialises to an object") };
    let mut env = EnvOptions::default();
    let (mut after_iterations, mut before, mut after) = (None, None, None);
    let mut lr_set = false;
    let mut termination_lr_set = false;
    for s in settings {
        check_key(&s.key, &s.at)?;
        match s.key.as_str() {
            "contact_forces" => env.contact_forces = s.value.as_bool().ok_or_else(|| bad(s, "expected true or false"))?,
            "model" => {
                env.model_path = Some(PathBuf::from(s.value.as_str().ok_or_else(|| bad(s, "expected a path (string) to an MJCF file"))?))
            }
            "switch_after_iterations" => {
                after_iterations = Some(s.value.as_u64().ok_or_else(|| bad(s, "expected a whole number of iterations"))?)
            }
            "obstacle_before" => before = Some(number(s)?),
            "obstacle_after" => after = Some(number(s)?),
            key => {
                lr_set |= key == "lr";
                termination_lr_set |= key == "termination_lr";
                fields.insert(key.to_string(), s.value.clone());
                // Decode now, so that a bad value is blamed on its own line.
                serde_json::from_value::<TrainConfig>(Json::Object(fields.clone()))
                    .map_err(|e| bad(s, format!("bad value {}: {e}", s.value)))?;
            }
        }
    }
    let mut decoded: TrainConfig = serde_json::from_value(Json::Object(fields)).expect("checked setting by setting");
    if lr_set && !termination_lr_set {
        decoded.termination_lr = crate::algo::presets::default_termination_lr(decoded.lr);
    }
    if before.is_some() != after.is_some() {
        let s = settings.iter().rev().find(|s| s.key.starts_with("obstacle_")).expect("one of them is set");
        return Err(bad(s, "obstacle_before and obstacle_after go together"));
    }
    let task = decoded.task.clone();
    env.transfer = TransferSwitch::requested(&task, decoded.steps_per_iteration, after_iterations, before.zip(after)).map_err(|e| {
        let s = settings
            .iter()
            .rev()
            .find(|s| ["switch_after_iterations", "obstacle_before", "obstacle_after"].contains(&s.key.as_str()))
            .expect("a switch setting is set");
        bad(s, e.to_string())
    })?;
    *cfg = decoded;
    Ok(env)
}

/// A map of settings as JSON (for the run's `sweep` metadata).
pub fn to_json_map(settings: &[&Setting]) -> Map<String, Json> {
    settings.iter().map(|s| (s.key.clone(), s.value.clone())).collect()
}
