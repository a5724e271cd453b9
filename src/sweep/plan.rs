//! An experiment's runs: every task × algorithm × grid point × seed, each with its full
//! configuration, checked before anything runs. Names: `<task>-<algo>[-<key>=<value>…]-s<seed>`.
use super::error::SweepError;
use super::experiment::{Experiment, GridAxis, Setting};
use super::{naming, settings};
use crate::algo::config::{Algo, TrainConfig};
use crate::envs::EnvOptions;
use crate::train::EvalSettings;
use serde_json::{Map, Value as Json};
use std::collections::BTreeMap;

/// One run of an experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct RunPlan {
    /// Folder name (unique within the experiment).
    pub name: String,
    /// Task.
    pub task: String,
    /// Algorithm.
    pub algo: Algo,
    /// Root seed.
    pub seed: u64,
    /// The grid values that distinguish it besides task, algorithm and seed.
    pub grid_values: Map<String, Json>,
    /// Every setting applied (fixed and grid), by key.
    pub settings: Map<String, Json>,
    /// The full configuration.
    pub cfg: TrainConfig,
    /// The task options.
    pub env_options: EnvOptions,
    /// Evaluation episodes, if any.
    pub eval: Option<EvalSettings>,
    /// Episode paths every k iterations, if any.
    pub trajectory_every: Option<u64>,
}

impl RunPlan {
    /// The run's `sweep` MCAP metadata record (the report groups runs by `overrides`).
    pub fn metadata(&self, experiment: &str) -> BTreeMap<String, String> {
        BTreeMap::from([
            ("experiment".to_string(), experiment.to_string()),
            ("run".to_string(), self.name.clone()),
            ("overrides".to_string(), Json::Object(self.grid_values.clone()).to_string()),
            ("settings".to_string(), Json::Object(self.settings.clone()).to_string()),
        ])
    }
}

/// One value of one grid axis in a run: the setting, and its text in the run's name.
#[derive(Debug, Clone)]
struct GridPoint {
    setting: Setting,
    text: String,
}

/// Every combination of the axes' values (one empty combination without axes).
fn combinations(axes: &[&GridAxis]) -> Vec<Vec<GridPoint>> {
    let mut out = vec![Vec::new()];
    for axis in axes {
        let texts = naming::axis_texts(&axis.values);
        out = out
            .into_iter()
            .flat_map(|combo| {
                axis.values.iter().zip(&texts).map(move |(v, text)| {
                    let mut c = combo.clone();
                    c.push(GridPoint {
                        setting: Setting { key: axis.key.clone(), value: v.clone(), at: axis.at.clone() },
                        text: text.clone(),
                    });
                    c
                })
            })
            .collect();
    }
    out
}

/// Refuses a run name that cannot be a folder name (too long), blaming the longest grid value.
fn check_name_length(name: &str, combo: &[GridPoint]) -> Result<(), SweepError> {
    if name.len() <= naming::MAX_NAME_BYTES {
        return Ok(());
    }
    let Some(longest) = combo.iter().max_by_key(|p| p.text.len()) else {
        // Without grid values a name (task, algorithm, seed) is far shorter than that.
        return Ok(());
    };
    let shown: String = name.chars().take(60).collect();
    Err(SweepError::Invalid {
        at: longest.setting.at.clone(),
        key: longest.setting.key.clone(),
        reason: format!("the run name {shown}… would be {} bytes, but a folder name holds at most {}: use shorter grid values (this one is written as {} bytes)", name.len(), naming::MAX_NAME_BYTES, longest.text.len()),
    })
}

/// Expands and checks every run of `e`.
pub fn plan(e: &Experiment) -> Result<Vec<RunPlan>, SweepError> {
    // Keys are checked once, where they are written.
    let tables = std::iter::once(&e.global).chain(e.per_task.values()).chain(e.per_algo.values());
    for o in tables {
        for s in &o.settings {
            settings::check_key(&s.key, &s.at)?;
        }
        for g in &o.grid {
            settings::check_key(&g.key, &g.at)?;
        }
    }
    let none = super::experiment::Overrides::default();
    let mut runs = Vec::new();
    // Each distinct (task, options) is built once: that checks the options and the model.
    let mut tasks_built: Vec<(String, EnvOptions)> = Vec::new();
    for task in &e.tasks {
        let per_task = e.per_task.get(task).unwrap_or(&none);
        for &algo in &e.algos {
            let per_algo = e.per_algo.get(&algo).unwrap_or(&none);
            let logging = per_algo.logging.over(per_task.logging).over(e.logging);
            let fixed: Vec<&Setting> = e.global.settings.iter().chain(&per_task.settings).chain(&per_algo.settings).collect();
            let axes: Vec<&GridAxis> = e.global.grid.iter().chain(&per_task.grid).chain(&per_algo.grid).collect();
            for (i, a) in axes.iter().enumerate() {
                if let Some(first) = axes[..i].iter().find(|b| b.key == a.key) {
                    return Err(SweepError::Invalid {
                        at: a.at.clone(),
                        key: a.key.clone(),
                        reason: format!("already a grid axis at line {} for {task}/{algo}", first.at.line),
                    });
                }
                if let Some(s) = fixed.iter().find(|s| s.key == a.key) {
                    return Err(SweepError::Invalid {
                        at: a.at.clone(),
                        key: a.key.clone(),
                        reason: format!(
                            "also set to {} at line {} for {task}/{algo}: a setting is either fixed or a grid axis",
                            s.value, s.at.line
                        ),
                    });
                }
            }
            for combo in combinations(&axes) {
                let all: Vec<&Setting> = fixed.iter().copied().chain(combo.iter().map(|p| &p.setting)).collect();
                let texts: Vec<(&str, &str)> = combo.iter().map(|p| (p.setting.key.as_str(), p.text.as_str())).collect();
                for &seed in &e.seeds {
                    let name = naming::run_name(task, algo.as_str(), &texts, seed);
                    check_name_length(&name, &combo)?;
                    let mut cfg = TrainConfig::for_task(task, algo).map_err(|err| SweepError::BadRun {
                        file: e.file.clone(),
                        run: name.clone(),
                        reason: err.to_string(),
                        settings: Vec::new(),
                    })?;
                    cfg.seed = seed;
                    cfg.total_steps = per_algo.steps.or(per_task.steps).unwrap_or(e.steps);
                    let described = || all.iter().map(|s| format!("{} = {} (line {})", s.key, s.value, s.at.line)).collect::<Vec<_>>();
                    let env_options = settings::apply(&mut cfg, &all)?;
                    cfg.validate().map_err(|err| SweepError::BadRun {
                        file: e.file.clone(),
                        run: name.clone(),
                        reason: err.to_string(),
                        settings: described(),
                    })?;
                    if !tasks_built.iter().any(|(t, o)| t == task && *o == env_options) {
                        crate::envs::make(task, &env_options).map_err(|err| SweepError::BadRun {
                            file: e.file.clone(),
                            run: name.clone(),
                            reason: err.to_string(),
                            settings: described(),
                        })?;
                        tasks_built.push((task.clone(), env_options.clone()));
                    }
                    runs.push(RunPlan {
                        name,
                        task: task.clone(),
                        algo,
                        seed,
                        grid_values: combo.iter().map(|p| (p.setting.key.clone(), p.setting.value.clone())).collect(),
                        settings: settings::to_json_map(&all),
                        cfg,
                        env_options,
                        eval: logging
                            .eval_every
                            .map(|every| EvalSettings { every, episodes: logging.eval_episodes.unwrap_or(10) as usize }),
                        trajectory_every: logging.trajectory_every,
                    });
                }
            }
        }
    }
    // Unreachable with the encoding of `naming` and the grids' distinct values; a safety net, so
    // that two runs can never share one folder.
    let mut seen = std::collections::HashSet::new();
    if let Some(twice) = runs.iter().find(|r| !seen.insert(r.name.as_str())) {
        return Err(SweepError::BadRun {
            file: e.file.clone(),
            run: twice.name.clone(),
            reason: "two runs of the experiment have this name (and would share one folder)".into(),
            settings: Vec::new(),
        });
    }
    Ok(runs)
}
