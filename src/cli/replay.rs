//! `mujoco-train replay <task> --actions FILE.csv [--exact-start | --seed N]`.
use super::CliResult;
use crate::envs::{kind_of, make, EnvError, EnvOptions, TaskKind, TASK_NAMES};
use crate::replay::{read_actions_csv, replay, ReplayError, Start};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// Task name: halfcheetah, hopper, walker2d, ant, humanoid.
    pub task: String,
    /// CSV file with one action per row (comma-separated, actuator order).
    #[arg(long)]
    pub actions: PathBuf,
    /// Start from the model's reference pose with zero velocity (no reset noise).
    #[arg(long, conflicts_with = "seed")]
    pub exact_start: bool,
    /// Seed of the task's reset noise (used when --exact-start is not given).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Ant only: contact forces in the observation and the contact cost (obs 111).
    #[arg(long)]
    pub contact_forces: bool,
    /// Load the model from this MJCF file instead of the built-in one.
    #[arg(long)]
    pub model: Option<PathBuf>,
}

/// Runs `replay`.
pub fn run(args: ReplayArgs) -> CliResult {
    if kind_of(&args.task).is_none_or(TaskKind::observes_pixels) {
        // Replays compare physics (qpos, qvel) with another implementation: physics tasks only.
        return Err(EnvError::UnknownTask { name: args.task, valid: TASK_NAMES.join(", ") }.into());
    }
    let mut env = make(&args.task, &EnvOptions { contact_forces: args.contact_forces, model_path: args.model, ..Default::default() })?;
    let actions = read_actions_csv(&args.actions, env.spec().act_dim())?;
    let start = if args.exact_start { Start::Exact } else { Start::Seeded(args.seed) };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    match replay(env.as_mut(), &actions, start, &mut out) {
        // A closed pipe (e.g. `| head`) is the reader's choice, not an error.
        Err(ReplayError::Write(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other.map(|_| ()).map_err(Into::into),
    }
}
