//! `mujoco-train <task> [--algo ppo|oc|deoc|tdeoc] [--options K] [--seed S] [--steps N]
//! [--out DIR]` plus a flag for every setting (`TrainConfig`'s fields and the task's, declared
//! once in `crate::settings`). Defaults come from the spec's tables for the task and algorithm
//! (`TrainConfig::for_task`).
use super::CliResult;
use crate::algo::config::{Algo, TrainConfig, SETTINGS};
use crate::envs::{EnvOptions, TASK_SETTINGS};
use crate::settings::SettingDecl;
use crate::train::{run_request, EvalSettings, ProgressMode, Resume, RunRequest, RunSummary};
use clap::Args;
use serde_json::Value as Json;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of training (the task is the subcommand): run control, then every setting.
#[derive(Debug, Clone, Args)]
pub struct TrainArgs {
    /// Directory for the MCAP log and the checkpoints (created if missing).
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// Continue the run whose checkpoint is in --out (same settings required); its log
    /// continues in a new part file `<run>.partN.mcap` beside the first.
    #[arg(long)]
    pub resume: bool,
    /// Iterations between checkpoints (a checkpoint is also written at the end and on SIGINT,
    /// SIGTERM and SIGUSR1, after which the run exits with code 75).
    #[arg(long, default_value_t = crate::train::DEFAULT_CHECKPOINT_EVERY)]
    pub checkpoint_every: u64,
    /// Evaluate the deterministic policy (mean action, greedy option, terminate when β > 0.5)
    /// after every N iterations and after the last, on a separate env; logged to /eval/episode.
    #[arg(long)]
    pub eval_every: Option<u64>,
    /// Episodes per evaluation.
    #[arg(long, default_value_t = 10, requires = "eval_every")]
    pub eval_episodes: usize,
    /// Log the paths (x, y, option, terminations) of the episodes that end in every K-th
    /// iteration to /train/trajectory.
    #[arg(long)]
    pub trajectory_every: Option<u64>,
    /// Progress output: auto (a bar on a terminal), lines, or quiet.
    #[arg(long, value_enum, default_value_t = ProgressMode::Auto)]
    pub progress: ProgressMode,
    /// The settings given (each defaults to the spec's table value for the task and algorithm).
    #[command(flatten)]
    pub settings: SettingArgs,
}

/// The settings given on the command line: one flag per `TrainConfig` field but the task (the
/// subcommand) and per task setting, named and checked by their declaration
/// (`crate::settings`), in declaration order.
#[derive(Debug, Clone, Default)]
pub struct SettingArgs {
    /// (key, value in the field's JSON form) of each flag given.
    pub given: Vec<(&'static str, Json)>,
}

/// The settings that are flags.
fn flag_settings() -> impl Iterator<Item = &'static SettingDecl> {
    SETTINGS.iter().filter(|s| s.key != "task").chain(TASK_SETTINGS)
}

impl clap::FromArgMatches for SettingArgs {
    fn from_arg_matches(matches: &clap::ArgMatches) -> Result<Self, clap::Error> {
        let mut args = SettingArgs::default();
        args.update_from_arg_matches(matches)?;
        Ok(args)
    }

    fn update_from_arg_matches(&mut self, matches: &clap::ArgMatches) -> Result<(), clap::Error> {
        for s in flag_settings() {
            if let Some(value) = matches.get_one::<Json>(s.key) {
                self.given.retain(|(k, _)| *k != s.key);
                self.given.push((s.key, value.clone()));
            }
        }
        Ok(())
    }
}

impl clap::Args for SettingArgs {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        flag_settings().fold(cmd, |cmd, s| {
            let read = s.read;
            let arg = clap::Arg::new(s.key)
                .long(s.flag())
                .visible_aliases(s.aliases)
                .help(s.help())
                .value_name(s.value_name())
                .value_parser(move |text: &str| read(text))
                .help_heading("Settings (experiment-file keys in snake_case)");
            cmd.arg(if s.is_bool() { arg.num_args(0..=1).default_missing_value("true") } else { arg.allow_negative_numbers(true) })
        })
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

/// The run's configuration and task options: the spec's table for the task and the algorithm
/// (`--algorithm`, default tdeoc), with the settings given applied and checked.
pub fn configure(task: &str, args: &TrainArgs) -> Result<(TrainConfig, EnvOptions), Box<dyn std::error::Error>> {
    let values: Vec<(&str, &Json)> = args.settings.given.iter().map(|(k, v)| (*k, v)).collect();
    let algo = match values.iter().find(|(k, _)| *k == "algorithm") {
        Some((_, v)) => serde_json::from_value::<Algo>((*v).clone())?,
        None => Algo::Tdeoc,
    };
    let mut cfg = TrainConfig::for_task(task, algo)?;
    let task_settings = crate::train::settings::apply(&mut cfg, &values)?;
    cfg.validate()?;
    let env_options = task_settings.env_options(task, cfg.steps_per_iteration)?;
    Ok((cfg, env_options))
}

/// The run's configuration alone (see [`configure`]).
pub fn build_config(task: &str, args: &TrainArgs) -> Result<TrainConfig, Box<dyn std::error::Error>> {
    Ok(configure(task, args)?.0)
}

/// Runs training for `task`.
pub fn run_task(task: &str, args: TrainArgs) -> CliResult {
    let (cfg, env_options) = configure(task, &args)?;
    let stop = crate::log::install_stop_handler()?;
    eprintln!(
        "training {} on {} with K = {}, seed {}, {} steps (lr {:e}, tau {}); log directory {}",
        cfg.algorithm,
        cfg.task,
        cfg.num_options,
        cfg.seed,
        cfg.total_steps,
        cfg.lr,
        cfg.tau,
        args.out.display()
    );
    let mut req = RunRequest::new(cfg, env_options, &args.out);
    req.display = args.progress;
    req.checkpoint_every = args.checkpoint_every;
    req.resume = if args.resume { Resume::Required } else { Resume::Never };
    req.eval = args.eval_every.map(|every| EvalSettings { every, episodes: args.eval_episodes });
    req.trajectory_every = args.trajectory_every;
    let summary = run_request(&req, &stop)?;
    report_summary(&summary, "--resume")
}

/// Prints where the run's files are; an interrupted run is reported as [`Interrupted`] (exit
/// code 75), saying how to continue it (`how` is the flag or command that resumes).
pub fn report_summary(summary: &RunSummary, how: &str) -> CliResult {
    // Not eprintln!/println!: under a sweep they are the run's files, perhaps on a full disk.
    if summary.already_done {
        let _ =
            writeln!(std::io::stderr(), "the run {} had already finished ({} steps); nothing to do", summary.run_stem, summary.global_step);
    }
    if let Some(i) = summary.resumed_from {
        let _ = writeln!(std::io::stderr(), "resumed {} at iteration {i}", summary.run_stem);
    }
    let _ = writeln!(std::io::stdout(), "log: {}\ncheckpoint: {}", summary.log.display(), summary.checkpoint.display());
    match summary.stop_reason {
        Some(reason) => Err(Box::new(Interrupted {
            message: format!(
                "stopped by {} after {} steps; the checkpoint and the log are complete up to there (continue with {how})",
                reason.signal_name(),
                summary.global_step
            ),
        })),
        None => Ok(()),
    }
}

/// A run (or sweep) stopped by a signal after writing its checkpoint(s): not a failure, it can
/// be resumed (exit code 75).
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct Interrupted {
    /// What stopped and how to continue.
    pub message: String,
}
