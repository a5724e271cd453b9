//! A training run end to end: configuration → task → learner → MCAP log, with progress
//! output, clean stop on Ctrl-C/SIGTERM, and a flush after every iteration so that a killed
//! run keeps its log up to the last iteration.
mod progress;

pub use progress::Display;

use crate::algo::config::TrainConfig;
use crate::algo::learner::{Learner, TrainError};
use crate::algo::seeding::RngStream;
use crate::envs::{make, EnvError, EnvOptions};
use crate::log::messages::{event_kind, Event};
use crate::log::naming::{run_file_stem, unix_time_ns};
use crate::log::provenance::Provenance;
use crate::log::{LogError, RunLog};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::SystemTime;

/// Errors of a training run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The task could not be built.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The log could not be written.
    #[error(transparent)]
    Log(#[from] LogError),
    /// Training failed; the log holds everything up to the last finished iteration.
    #[error("{source} (the log {log} holds every iteration up to the failure)")]
    Train {
        /// The learner's error.
        #[source]
        source: TrainError,
        /// The log file.
        log: PathBuf,
    },
    /// The configuration is invalid or does not fit the task.
    #[error(transparent)]
    Setup(TrainError),
}

/// What a finished (or interrupted) run reports.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// The MCAP log.
    pub log: PathBuf,
    /// Iterations done.
    pub iterations: u64,
    /// Environment steps done.
    pub global_step: u64,
    /// Stopped early by a signal.
    pub interrupted: bool,
    /// Mean return of the last iteration that finished an episode.
    pub last_return_mean: Option<f64>,
}

fn now_ns() -> u64 {
    unix_time_ns(SystemTime::now())
}

/// Trains `cfg` on its task, logging to `<out_dir>/<task>-<algo>-s<seed>-<UTC>.mcap`.
/// The output directory is checked (and created) before anything else happens.
pub fn run(cfg: TrainConfig, env_options: &EnvOptions, out_dir: &Path, display: Display, stop: &AtomicBool) -> Result<RunSummary, RunError> {
    let started = SystemTime::now();
    cfg.validate().map_err(|e| RunError::Setup(e.into()))?;
    crate::log::writer::ensure_writable_dir(out_dir)?;
    let env = make(&cfg.task, env_options)?;
    let env_spec = env.spec().clone();
    let mut learner = Learner::new(cfg.clone(), env).map_err(RunError::Setup)?;

    let stem = run_file_stem(&cfg.task, cfg.algorithm.as_str(), cfg.seed, started);
    let mut log = RunLog::create(out_dir, &stem)?;
    log.write_config(&cfg)?;
    log.write_provenance(&Provenance::collect(cfg.seed, &crate::mujoco::version_string()))?;
    log.write_metadata("rng", rng_metadata(cfg.seed))?;
    log.write_metadata("task", task_metadata(&env_spec, env_options))?;
    let mut start = Event::new(event_kind::RUN_START, 0, 0, &format!("{} on {}, seed {}", cfg.algorithm, cfg.task, cfg.seed));
    start.details = serde_json::json!({ "total_steps": cfg.total_steps, "num_options": cfg.num_options });
    log.log_message(now_ns(), &start)?;
    log.flush()?;

    let mut progress = display.start(cfg.total_steps);
    let mut summary = RunSummary { log: log.path().to_path_buf(), iterations: 0, global_step: 0, interrupted: false, last_return_mean: None };
    while !learner.done() {
        if stop.load(Ordering::SeqCst) {
            summary.interrupted = true;
            break;
        }
        let out = match learner.iterate() {
            Ok(o) => o,
            Err(source) => {
                let e = Event::new("error", learner.global_step(), learner.iteration(), &source.to_string());
                log.log_message(now_ns(), &e)?;
                log.finish()?;
                progress.finish();
                return Err(RunError::Train { source, log: summary.log });
            }
        };
        let t = now_ns();
        for (step, message) in &out.physics_warnings {
            log.log_message(t, &Event::new("physics_warning", *step, out.metrics.iteration, message))?;
        }
        for (step, switch) in &out.task_switches {
            let mut e = Event::new(event_kind::TASK_SWITCH, *step, out.metrics.iteration, &switch.description);
            e.details = switch.details.clone();
            log.log_message(t, &e)?;
        }
        for e in &out.episodes {
            log.log_message(t, e)?;
        }
        log.log_message(t, &out.metrics)?;
        log.flush()?;
        summary.iterations = learner.iteration();
        summary.global_step = learner.global_step();
        if out.metrics.episode_return_mean.is_some() {
            summary.last_return_mean = out.metrics.episode_return_mean;
        }
        progress.update(&out.metrics);
    }
    progress.finish();
    let (kind, message) = if summary.interrupted { (event_kind::INTERRUPTED, "stopped by a signal") } else { (event_kind::RUN_END, "budget reached") };
    log.log_message(now_ns(), &Event::new(kind, summary.global_step, summary.iterations, message))?;
    log.finish()?;
    Ok(summary)
}

fn rng_metadata(seed: u64) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("root_seed".into(), seed.to_string());
    m.insert("generator".into(), "ChaCha8 (rand_chacha 0.3), key = seed_from_u64(root_seed), one stream per purpose".into());
    for (stream, name) in RngStream::ALL {
        m.insert(format!("stream.{name}"), (stream as u64).to_string());
    }
    m.insert("env_reset_seed".into(), crate::algo::seeding::env_seed(seed).to_string());
    m
}

fn task_metadata(spec: &crate::envs::EnvSpec, options: &EnvOptions) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("name".into(), spec.name.clone());
    m.insert("obs_dim".into(), spec.obs_dim.to_string());
    m.insert("act_dim".into(), spec.act_dim.to_string());
    m.insert("dt".into(), spec.dt.to_string());
    m.insert("max_episode_steps".into(), spec.max_episode_steps.to_string());
    m.insert("contact_forces".into(), options.contact_forces.to_string());
    m.insert("model".into(), options.model_path.as_ref().map_or_else(|| "built-in".to_string(), |p| p.display().to_string()));
    m
}
