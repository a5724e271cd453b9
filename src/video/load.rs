//! A trained policy from a checkpoint file or a run folder (its latest checkpoint, found as
//! `--resume` finds it, falling back to the previous one if the latest is unreadable), and the
//! task instance its episodes are filmed on.
use super::error::VideoError;
use crate::algo::learner::Learner;
use crate::checkpoint::{decode, find_run_stem, load_latest, CheckpointError, Loaded};
use crate::envs::{make, Task};
use std::path::Path;

/// Reads the checkpoint at `path`: a `.ckpt` file, or a run folder holding one run.
pub fn load_checkpoint(path: &Path) -> Result<Loaded, VideoError> {
    if path.is_dir() {
        let stem = find_run_stem(path)?;
        return Ok(load_latest(path, &stem)?);
    }
    if !path.exists() {
        return Err(VideoError::NoCheckpoint { path: path.to_path_buf() });
    }
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io { path: path.to_path_buf(), source })?;
    Ok(Loaded { checkpoint: decode(path, &bytes)?, path: path.to_path_buf(), fell_back: None })
}

/// The checkpoint's learner, and a separate instance of its task put in the state the training
/// env was in (a transfer task's obstacle or goals, a pixel task's RNG stream), as the
/// evaluation does.
pub fn policy_and_env(loaded: &Loaded) -> Result<(Learner, Box<dyn Task>), VideoError> {
    let c = &loaded.checkpoint;
    let (task, options) = (&c.spec.config.task, &c.spec.env_options);
    let learner = Learner::from_state(c.spec.config.clone(), make(task, options)?, &c.learner)?;
    let mut env = make(task, options)?;
    env.restore_state(&c.learner.collector.env)?;
    Ok((learner, env))
}
