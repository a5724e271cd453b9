//! A training run end to end: configuration → task → learner → MCAP log, with progress output,
//! checkpoints every `checkpoint_every` iterations and on a stop signal, resume from the last
//! checkpoint (the log continues in a new part file), and a flush after every iteration so that
//! a killed run keeps its log up to the last iteration.
//!
//! Order of a fresh run: the checkpoint of iteration 0 is written before the log is created, so
//! a run folder with a log always has a checkpoint to resume from (a run killed before its first
//! periodic checkpoint resumes from iteration 0 instead of leaving an orphaned log behind).
mod progress;
pub mod settings;

pub use progress::ProgressMode;

use crate::algo::config::TrainConfig;
use crate::algo::learner::{Learner, TrainError};
use crate::algo::seeding::RngStream;
use crate::checkpoint::{self, Checkpoint, CheckpointError, CheckpointHeader, RunSpec};
use crate::envs::{make, EnvError, EnvOptions, ObsShape, Task};
use crate::log::messages::{EvalEpisodeRecord, Event, EventKind, IterationMetrics, TrajectoryRecord};
use crate::log::naming::{part_file_stem, run_file_stem, split_part_file_name, unix_time_ns, utc_iso8601};
use crate::log::provenance::Provenance;
use crate::log::{LogError, RunLog, StopReason, StopSource};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Instant, SystemTime};

/// Default iterations between checkpoints: a checkpoint costs well under 1 % of a run at this
/// interval on every task (measured by `scripts/bench-train --checkpoint`; the run's `run_end`
/// event records its own checkpoint time).
pub const DEFAULT_CHECKPOINT_EVERY: u64 = 25;

/// Errors of a training run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The task could not be built.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The log could not be written.
    #[error(transparent)]
    Log(#[from] LogError),
    /// A checkpoint could not be written or read, or belongs to another run.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// Training failed; the log holds everything up to the failure.
    #[error("{source} (the log {log} holds every iteration up to the failure)")]
    Train {
        /// The learner's error.
        #[source]
        source: TrainError,
        /// The log file.
        log: PathBuf,
    },
    /// The configuration is invalid or does not fit the task (or the checkpoint).
    #[error(transparent)]
    Setup(TrainError),
    /// `checkpoint_every` is 0.
    #[error("--checkpoint-every must be at least 1 (iterations between checkpoints)")]
    CheckpointEveryZero,
}

impl RunError {
    /// Whether the run stopped because its disk (or quota) is full: then nothing is lost beyond
    /// the last checkpoint, and the run resumes from it once space is free.
    pub fn is_out_of_space(&self) -> bool {
        let mut next: Option<&(dyn std::error::Error + 'static)> = Some(self);
        while let Some(e) = next {
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| matches!(io.kind(), std::io::ErrorKind::StorageFull | std::io::ErrorKind::QuotaExceeded))
            {
                return true;
            }
            next = e.source();
        }
        false
    }
}

/// Whether a run continues from a checkpoint in its output folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resume {
    /// Always a new run (a new file stem).
    Never,
    /// Continue the one run whose checkpoint is in the folder; an error if there is none.
    Required,
    /// Continue if the folder has a checkpoint, else start (a sweep's run folder).
    IfPresent,
}

/// Everything a run needs besides the stop flag.
#[derive(Debug, Clone)]
pub struct RunRequest {
    /// The learner's settings.
    pub cfg: TrainConfig,
    /// The task's options.
    pub env_options: EnvOptions,
    /// Folder of the run's MCAP parts and checkpoints (created if missing).
    pub out_dir: PathBuf,
    /// Resume from a checkpoint in `out_dir`?
    pub resume: Resume,
    /// Iterations between checkpoints (≥ 1).
    pub checkpoint_every: u64,
    /// Progress output.
    pub display: ProgressMode,
    /// Extra MCAP metadata records (e.g. `sweep`), by record name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// If set, a small JSON file rewritten after every iteration (steps done, last return).
    pub progress_file: Option<PathBuf>,
    /// Evaluation episodes of the deterministic policy (`/eval/episode`), if any.
    pub eval: Option<EvalSettings>,
    /// Log the paths of the episodes that end in every k-th iteration (`/train/trajectory`).
    pub trajectory_every: Option<u64>,
}

/// When and how much to evaluate (SB3's `eval_freq` / `n_eval_episodes`, in iterations).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EvalSettings {
    /// Evaluate after every `every`-th iteration, and after the last.
    pub every: u64,
    /// Episodes per evaluation.
    pub episodes: usize,
}

impl RunRequest {
    /// A fresh run of `cfg` on its task into `out_dir` with the default checkpoint interval.
    pub fn new(cfg: TrainConfig, env_options: EnvOptions, out_dir: &Path) -> RunRequest {
        RunRequest {
            cfg,
            env_options,
            out_dir: out_dir.to_path_buf(),
            resume: Resume::Never,
            checkpoint_every: DEFAULT_CHECKPOINT_EVERY,
            display: ProgressMode::Quiet,
            metadata: BTreeMap::new(),
            progress_file: None,
            eval: None,
            trajectory_every: None,
        }
    }
}

/// What a finished (or interrupted) run reports.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// The MCAP file this process wrote (the run's first part for a fresh run).
    pub log: PathBuf,
    /// The run's file stem.
    pub run_stem: String,
    /// Iterations done.
    pub iterations: u64,
    /// Environment steps done.
    pub global_step: u64,
    /// Stopped early by a signal (a checkpoint was written first).
    pub interrupted: bool,
    /// Which signal stopped it.
    pub stop_reason: Option<StopReason>,
    /// Mean return of the last iteration that finished an episode.
    pub last_return_mean: Option<f64>,
    /// The latest checkpoint.
    pub checkpoint: PathBuf,
    /// Set for a resumed run: the iteration it continued from.
    pub resumed_from: Option<u64>,
    /// The checkpoint in the folder was of a finished run: nothing was done.
    pub already_done: bool,
}

fn now_ns() -> u64 {
    unix_time_ns(SystemTime::now())
}

/// Trains `cfg` on its task, logging to `<out_dir>/<task>-<algo>-s<seed>-<UTC>.mcap` (a fresh
/// run with the default checkpoint interval; see [`run_request`] for resuming and the rest).
pub fn run(
    cfg: TrainConfig,
    env_options: &EnvOptions,
    out_dir: &Path,
    display: ProgressMode,
    stop: &AtomicBool,
) -> Result<RunSummary, RunError> {
    let mut req = RunRequest::new(cfg, env_options.clone(), out_dir);
    req.display = display;
    run_request(&req, stop)
}

/// The checkpoint to resume from, if the request asks for one and the folder has it.
fn find_resume(req: &RunRequest) -> Result<Option<checkpoint::Loaded>, RunError> {
    let stem = match req.resume {
        Resume::Never => return Ok(None),
        Resume::Required => checkpoint::find_run_stem(&req.out_dir)?,
        Resume::IfPresent => match checkpoint::find_run_stem(&req.out_dir) {
            Ok(stem) => stem,
            Err(CheckpointError::NoCheckpoint { .. }) => return Ok(None),
            Err(e) => return Err(e.into()),
        },
    };
    let loaded = checkpoint::load_latest(&req.out_dir, &stem)?;
    if loaded.fell_back.is_some() {
        // Else the next save would rotate the unreadable file into the previous one's place.
        checkpoint::set_aside_latest(&req.out_dir, &stem)?;
    }
    Ok(Some(loaded))
}

/// The next free part number of `stem` in `dir` (1 if it has no log yet).
fn next_part(dir: &Path, stem: &str) -> u32 {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .filter_map(|e| split_part_file_name(&e.file_name().to_string_lossy()).filter(|(s, _)| s == stem).map(|(_, n)| n))
                .max()
                .map_or(1, |n| n + 1)
        })
        .unwrap_or(1)
}

/// Writes checkpoints of one run and keeps their count and cost.
struct Checkpointer<'a> {
    dir: &'a Path,
    stem: String,
    spec: RunSpec,
    hash: String,
    path: PathBuf,
    count: u64,
    seconds: f64,
}

impl Checkpointer<'_> {
    fn save(&mut self, learner: &Learner, last_return_mean: Option<f64>) -> Result<(), RunError> {
        let t = Instant::now();
        let header = CheckpointHeader {
            format_version: checkpoint::FORMAT_VERSION,
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            run_stem: self.stem.clone(),
            config_hash: self.hash.clone(),
            iteration: learner.iteration(),
            global_step: learner.global_step(),
            total_steps: learner.config().total_steps,
            done: learner.done(),
            last_return_mean,
            created_utc: utc_iso8601(SystemTime::now()),
        };
        let c = Checkpoint { header, spec: self.spec.clone(), learner: learner.save_state().map_err(RunError::Setup)? };
        self.path = checkpoint::save(self.dir, &self.stem, &c)?;
        self.count += 1;
        self.seconds += t.elapsed().as_secs_f64();
        Ok(())
    }
}

/// Runs (or resumes) the run `req` describes, polling `stop` between iterations.
pub fn run_request(req: &RunRequest, stop: &dyn StopSource) -> Result<RunSummary, RunError> {
    let started = SystemTime::now();
    let cfg = &req.cfg;
    cfg.validate().map_err(|e| RunError::Setup(e.into()))?;
    if req.checkpoint_every == 0 {
        return Err(RunError::CheckpointEveryZero);
    }
    crate::log::writer::ensure_writable_dir(&req.out_dir)?;
    let spec = RunSpec { config: cfg.clone(), env_options: req.env_options.clone() };
    let resume = match checkpoint_to_continue(req, &spec)? {
        Continue::AlreadyDone(summary) => return Ok(summary),
        Continue::From(loaded) => Some(*loaded),
        Continue::Fresh => None,
    };
    let env = make(&cfg.task, &req.env_options)?;
    let metadata = task_metadata(env.as_ref(), &req.env_options);
    let mut eval_env = match req.eval {
        Some(e) if e.every > 0 && e.episodes > 0 => Some((e, make(&cfg.task, &req.env_options)?)),
        _ => None,
    };
    let stem = resume
        .as_ref()
        .map_or_else(|| run_file_stem(&cfg.task, cfg.algorithm.as_str(), cfg.seed, started), |l| l.checkpoint.header.run_stem.clone());
    let hash = spec.hash();
    let mut ckpt = Checkpointer { dir: &req.out_dir, stem: stem.clone(), spec, hash, path: PathBuf::new(), count: 0, seconds: 0.0 };
    let (mut learner, mut last_return_mean) = start_learner(cfg, env, resume.as_ref(), &mut ckpt)?;
    learner.set_trajectory_every(req.trajectory_every);
    let mut log = open_log(req, &stem, metadata, resume.as_ref())?;
    let resumed_from = resume.as_ref().map(|l| l.checkpoint.header.iteration);

    let mut progress = req.display.start(cfg.total_steps, learner.global_step());
    let mut stop_reason = None;
    while !learner.done() {
        if let Some(reason) = stop.stop_reason() {
            stop_reason = Some(reason);
            break;
        }
        let out = match learner.iterate() {
            Ok(o) => o,
            Err(source) => {
                progress.finish();
                return Err(log_failure(log, &learner, learner.iteration(), source, ""));
            }
        };
        log_iteration(&mut log, &out)?;
        if let Some((settings, env)) = eval_env.as_mut() {
            if learner.iteration() % settings.every == 0 || learner.done() {
                match learner.evaluate(env.as_mut(), settings.episodes) {
                    Ok(episodes) => log_evaluation(&mut log, &learner, out.metrics.iteration, episodes)?,
                    Err(source) => return Err(log_failure(log, &learner, out.metrics.iteration, source, "evaluation: ")),
                }
            }
        }
        log.flush()?;
        if out.metrics.episode_return_mean.is_some() {
            last_return_mean = out.metrics.episode_return_mean;
        }
        if learner.iteration() % req.checkpoint_every == 0 && !learner.done() {
            ckpt.save(&learner, last_return_mean)?;
        }
        if let Some(p) = &req.progress_file {
            write_progress_file(p, &out.metrics, cfg.total_steps, last_return_mean);
        }
        progress.update(&out.metrics);
    }
    progress.finish();
    // The final (or the interrupted) state: a finished run's checkpoint says `done`.
    ckpt.save(&learner, last_return_mean)?;
    close_log(log, &learner, &ckpt, stop_reason).map(|log| RunSummary {
        log,
        run_stem: stem,
        iterations: learner.iteration(),
        global_step: learner.global_step(),
        interrupted: stop_reason.is_some(),
        stop_reason,
        last_return_mean,
        checkpoint: ckpt.path,
        resumed_from,
        already_done: false,
    })
}

/// Where a run starts: from nothing, from the checkpoint in its folder, or nowhere (that
/// checkpoint says the run is done).
enum Continue {
    Fresh,
    From(Box<checkpoint::Loaded>),
    AlreadyDone(RunSummary),
}

/// The checkpoint the run continues from, if `req` asks for one and the folder has one; a
/// checkpoint of other settings is an error naming them.
fn checkpoint_to_continue(req: &RunRequest, spec: &RunSpec) -> Result<Continue, RunError> {
    let Some(l) = find_resume(req)? else { return Ok(Continue::Fresh) };
    let c = &l.checkpoint;
    // The settings as this binary reads them: a setting added since the checkpoint was written
    // takes its default, which is the behaviour of the binary that wrote it (so the header's
    // hash, of the older settings' JSON, may differ while the settings do not).
    if c.spec != *spec {
        return Err(CheckpointError::ConfigMismatch {
            path: l.path.clone(),
            expected: spec.hash(),
            found: c.spec.hash(),
            differences: c.spec.differences(spec),
        }
        .into());
    }
    if !c.header.done {
        return Ok(Continue::From(Box::new(l)));
    }
    Ok(Continue::AlreadyDone(RunSummary {
        log: req.out_dir.join(format!("{}.mcap", c.header.run_stem)),
        run_stem: c.header.run_stem.clone(),
        iterations: c.header.iteration,
        global_step: c.header.global_step,
        interrupted: false,
        stop_reason: None,
        last_return_mean: c.header.last_return_mean,
        checkpoint: l.path.clone(),
        resumed_from: None,
        already_done: true,
    }))
}

/// The learner: a new one, whose iteration-0 checkpoint is written before any log exists (see
/// the module docs), or the one of the checkpoint `resume`; with the last mean return known.
fn start_learner(
    cfg: &TrainConfig,
    env: Box<dyn Task>,
    resume: Option<&checkpoint::Loaded>,
    ckpt: &mut Checkpointer<'_>,
) -> Result<(Learner, Option<f64>), RunError> {
    match resume {
        None => {
            let learner = Learner::new(cfg.clone(), env).map_err(RunError::Setup)?;
            ckpt.save(&learner, None)?;
            Ok((learner, None))
        }
        Some(l) => {
            ckpt.path = l.path.clone();
            let learner = Learner::from_state(cfg.clone(), env, &l.checkpoint.learner).map_err(RunError::Setup)?;
            Ok((learner, l.checkpoint.header.last_return_mean))
        }
    }
}

/// The run's log (its next part file when resuming): configuration, provenance, metadata, and
/// the `run_start` or `resumed` event, flushed.
fn open_log(req: &RunRequest, stem: &str, task: BTreeMap<String, String>, resume: Option<&checkpoint::Loaded>) -> Result<RunLog, RunError> {
    let cfg = &req.cfg;
    let part = next_part(&req.out_dir, stem);
    let mut log = RunLog::create(&req.out_dir, &part_file_stem(stem, part))?;
    log.write_config(cfg)?;
    log.write_provenance(&Provenance::collect(cfg.seed, &crate::mujoco::version_string()))?;
    log.write_metadata("rng", rng_metadata(cfg.seed))?;
    log.write_metadata("task", task)?;
    log.write_metadata("run", BTreeMap::from([("run_stem".to_string(), stem.to_string()), ("part".to_string(), part.to_string())]))?;
    for (name, record) in &req.metadata {
        log.write_metadata(name, record.clone())?;
    }
    if part == 1 {
        let mut start = Event::new(EventKind::RunStart, 0, 0, &format!("{} on {}, seed {}", cfg.algorithm, cfg.task, cfg.seed));
        start.details = serde_json::json!({ "total_steps": cfg.total_steps, "num_options": cfg.num_options });
        log.log_message(now_ns(), &start)?;
    }
    if let Some(l) = resume {
        let h = &l.checkpoint.header;
        let mut e = Event::new(
            EventKind::Resumed,
            h.global_step,
            h.iteration,
            &format!("resumed at iteration {} (step {}) from {}", h.iteration, h.global_step, l.path.display()),
        );
        e.details = serde_json::json!({ "checkpoint": l.path.display().to_string(), "part": part, "fell_back_to_previous": l.fell_back });
        log.log_message(now_ns(), &e)?;
    }
    log.flush()?;
    Ok(log)
}

/// One iteration's messages: physics warnings and task switches as events, the episodes that
/// ended, the sampled paths, then the iteration's metrics.
fn log_iteration(log: &mut RunLog, out: &crate::algo::learner::IterationOutput) -> Result<(), RunError> {
    let t = now_ns();
    for (step, message) in &out.physics_warnings {
        log.log_message(t, &Event::new(EventKind::PhysicsWarning, *step, out.metrics.iteration, message))?;
    }
    for (step, switch) in &out.task_switches {
        let mut e = Event::new(EventKind::TaskSwitch, *step, out.metrics.iteration, &switch.description);
        e.details = switch.details.clone();
        log.log_message(t, &e)?;
    }
    for e in &out.episodes {
        log.log_message(t, e)?;
    }
    for path in &out.trajectories {
        log.log_message(t, &TrajectoryRecord { iteration: out.metrics.iteration, ..path.clone() })?;
    }
    log.log_message(t, &out.metrics)?;
    Ok(())
}

/// The evaluation episodes after iteration `iteration`.
fn log_evaluation(
    log: &mut RunLog,
    learner: &Learner,
    iteration: u64,
    episodes: Vec<crate::algo::evaluate::EvalEpisode>,
) -> Result<(), RunError> {
    let t = now_ns();
    for (i, e) in episodes.into_iter().enumerate() {
        let record = EvalEpisodeRecord {
            iteration,
            global_step: learner.global_step(),
            episode: i as u64,
            r#return: e.r#return,
            length: e.length,
            option_steps: e.option_steps,
        };
        log.log_message(t, &record)?;
    }
    Ok(())
}

/// A training or evaluation failure: an `error` event (its message after `what`), the log
/// closed, and the error that says where the log is.
fn log_failure(mut log: RunLog, learner: &Learner, iteration: u64, source: TrainError, what: &str) -> RunError {
    let e = Event::new(EventKind::Error, learner.global_step(), iteration, &format!("{what}{source}"));
    if let Err(e) = log.log_message(now_ns(), &e).and_then(|()| log.finish()) {
        return e.into();
    }
    RunError::Train { source, log: log.path().to_path_buf() }
}

/// The `run_end` (or `interrupted`) event with the checkpoints' count and time, and the log
/// closed; returns its path.
fn close_log(mut log: RunLog, learner: &Learner, ckpt: &Checkpointer<'_>, stop_reason: Option<StopReason>) -> Result<PathBuf, RunError> {
    let (kind, message) = match stop_reason {
        Some(r) => {
            (EventKind::Interrupted, format!("stopped by {} after iteration {}; checkpoint written", r.signal_name(), learner.iteration()))
        }
        None => (EventKind::RunEnd, "budget reached".to_string()),
    };
    let mut end = Event::new(kind, learner.global_step(), learner.iteration(), &message);
    end.details = serde_json::json!({
        "checkpoint": ckpt.path.display().to_string(),
        "checkpoints_written": ckpt.count,
        "checkpoint_s": ckpt.seconds,
        "signal": stop_reason.map(|r| r.signal_name()),
    });
    log.log_message(now_ns(), &end)?;
    log.finish()?;
    Ok(log.path().to_path_buf())
}

/// Rewrites the progress file (temp file + rename; not synced: it is a hint for `sweep status`).
fn write_progress_file(path: &Path, m: &IterationMetrics, total_steps: u64, last_return_mean: Option<f64>) {
    let json = serde_json::json!({
        "iteration": m.iteration + 1,
        "global_step": m.global_step,
        "total_steps": total_steps,
        "last_return_mean": last_return_mean,
        "wall_time_s": m.wall_time_s,
        "updated_utc": utc_iso8601(SystemTime::now()),
        "pid": std::process::id(),
    });
    let tmp = path.with_extension("json.tmp");
    if std::fs::write(&tmp, json.to_string()).and_then(|_| std::fs::rename(&tmp, path)).is_err() {
        // A full disk: leave no stray temporary file behind.
        let _ = std::fs::remove_file(&tmp);
    }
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

fn task_metadata(env: &dyn Task, options: &EnvOptions) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("name".into(), env.spec().name.clone());
    match env.spec().obs {
        ObsShape::Vector(d) => {
            m.insert("obs_dim".into(), d.to_string());
        }
        ObsShape::Pixels(f) => {
            m.insert("obs_dim".into(), f.len().to_string());
            m.insert("frame".into(), format!("{}x{}x{} u8", f.width, f.height, f.channels));
        }
    }
    match env.spec().actions {
        crate::nn::ActionDist::Gaussian { act_dim } => {
            m.insert("act_dim".into(), act_dim.to_string());
        }
        crate::nn::ActionDist::Categorical { n_actions } => {
            m.insert("act_dim".into(), "1".into());
            m.insert("n_actions".into(), n_actions.to_string());
            m.insert("action_set".into(), options.pixel_actions.as_str().to_string());
        }
    }
    if let Some(dt) = env.spec().dt {
        m.insert("dt".into(), dt.to_string());
    }
    m.insert("max_episode_steps".into(), env.spec().max_episode_steps.to_string());
    m.insert("contact_forces".into(), options.contact_forces.to_string());
    m.insert("model".into(), options.model_path.as_ref().map_or_else(|| "built-in".to_string(), |p| p.display().to_string()));
    if let Some(t) = &options.transfer {
        m.insert("transfer".into(), serde_json::to_string(t).unwrap_or_default());
    }
    m
}
