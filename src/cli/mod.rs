//! The `mujoco-train` command line: one subcommand per task (training), plus `replay`,
//! `fourrooms`, `plot`, `summarize`, `report`, `results`, `sweep`, `video` and `bench`.
mod bench;
pub mod fourrooms;
mod plot;
pub mod render;
mod replay;
mod report;
mod results;
mod sweep;
pub mod train;
pub mod video;

use clap::{Parser, Subcommand};
use std::io::Write;
use std::process::ExitCode;

/// Train PPO, option-critic (PPOC), DEOC and TDEOC on MuJoCo 2.2 tasks, and inspect the runs.
#[derive(Debug, Parser)]
#[command(name = "mujoco-train", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Training: one subcommand per task.
    #[command(flatten)]
    Train(TrainCommand),
    /// Run a pixel task (oneroom, miniworld-tmaze, sidewalk) and write what the agent sees as PNG.
    Render(render::RenderArgs),
    /// Render episodes of a trained policy to .gif or .mp4 (ffmpeg) with the active option as a colour bar, and a filmstrip PNG.
    Video(video::VideoArgs),
    /// Replay an action sequence through a task and print JSON Lines (one line per step).
    Replay(replay::ReplayArgs),
    /// The tabular four-rooms OC vs TDEOC transfer experiment (thesis Fig. 4.1, 4.2).
    Fourrooms(fourrooms::FourRoomsArgs),
    /// Learning curves, option activity and a tidy CSV from MCAP run logs.
    Plot(plot::PlotArgs),
    /// One HTML page (plus figures, scores.csv, summary.md) of a sweep's results, rliable statistics.
    Report(report::ReportArgs),
    /// Table of final returns (mean ± std over seeds) and option activity from MCAP run logs.
    Summarize(plot::SummarizeArgs),
    /// Benchmarks that print tables of ratios measured in one run.
    Bench(bench::BenchArgs),
    /// Experiments of many runs from one file: run here, resume, status, Slurm job arrays.
    Sweep(sweep::SweepArgs),
    /// Results kept in the repository: compact records of a sweep's finished runs.
    Results(results::ResultsArgs),
}

/// A training subcommand: one per task of the registry (`envs::registry::TASKS`), named and
/// described there, each with the same [`train::TrainArgs`].
#[derive(Debug, Clone)]
pub struct TrainCommand {
    /// The task (the subcommand's name).
    pub task: &'static str,
    /// Its arguments.
    pub args: train::TrainArgs,
}

impl TrainCommand {
    /// The task's name and the training arguments.
    pub fn task(&self) -> (&'static str, &train::TrainArgs) {
        (self.task, &self.args)
    }
}

/// The registry's tasks that have a training subcommand.
fn training_tasks() -> impl Iterator<Item = &'static crate::envs::TaskEntry> {
    crate::envs::TASKS.iter().filter(|t| t.subcommand)
}

impl clap::FromArgMatches for TrainCommand {
    fn from_arg_matches(matches: &clap::ArgMatches) -> Result<Self, clap::Error> {
        let Some((name, sub)) = matches.subcommand() else {
            return Err(clap::Error::new(clap::error::ErrorKind::MissingSubcommand));
        };
        let Some(task) = training_tasks().find(|t| t.name == name) else {
            return Err(clap::Error::raw(clap::error::ErrorKind::InvalidSubcommand, format!("{name} is not a task\n")));
        };
        Ok(TrainCommand { task: task.name, args: <train::TrainArgs as clap::FromArgMatches>::from_arg_matches(sub)? })
    }

    fn update_from_arg_matches(&mut self, matches: &clap::ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(matches)?;
        Ok(())
    }
}

impl clap::Subcommand for TrainCommand {
    fn augment_subcommands(cmd: clap::Command) -> clap::Command {
        training_tasks().fold(cmd, |cmd, t| {
            let sub = <train::TrainArgs as clap::Args>::augment_args(clap::Command::new(t.name));
            cmd.subcommand(sub.about(t.about).long_about(None))
        })
    }

    fn augment_subcommands_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_subcommands(cmd)
    }

    fn has_subcommand(name: &str) -> bool {
        training_tasks().any(|t| t.name == name)
    }
}

impl Command {
    /// The task and arguments of a training subcommand (`None` for the others).
    pub fn training(&self) -> Option<(&'static str, &train::TrainArgs)> {
        match self {
            Command::Train(t) => Some(t.task()),
            _ => None,
        }
    }
}

/// Longest flag name (a word's part before any `=`, after `--`) handed to clap. clap's "did you
/// mean" compares an unknown flag with every flag of every subcommand in time quadratic in its
/// length (`strsim::jaro`: a 48 KB flag took 3 s, a 128 KB one, the most Linux passes, 20 s); the
/// longest real flag has 40 bytes.
pub const MAX_FLAG_NAME: usize = 256;

/// Parses a command line (the program's name first) as `main` does: an over-long flag name is
/// refused, then clap parses.
pub fn parse_from<I, T>(args: I) -> Result<Cli, clap::Error>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let args: Vec<std::ffi::OsString> = args.into_iter().map(Into::into).collect();
    for word in args.iter().skip(1).map(|a| a.as_encoded_bytes()).take_while(|w| *w != b"--") {
        let name = word.split(|&b| b == b'=').next().unwrap_or_default();
        if name.starts_with(b"--") && name.len() > MAX_FLAG_NAME {
            let start = String::from_utf8_lossy(&name[..32]);
            let message = format!("unexpected argument '{start}…' ({} bytes; a flag name has at most {MAX_FLAG_NAME})", name.len());
            return Err(<Cli as clap::CommandFactory>::command().error(clap::error::ErrorKind::UnknownArgument, message));
        }
    }
    Cli::try_parse_from(args)
}

/// Runs the command line; errors are printed as one clear message.
pub fn main() -> ExitCode {
    let cli = parse_from(std::env::args_os()).unwrap_or_else(|e| e.exit());
    let result = match cli.command {
        Command::Train(t) => {
            let (task, args) = t.task();
            train::run_task(task, args.clone())
        }
        Command::Render(args) => render::run(args),
        Command::Video(args) => video::run(args),
        Command::Replay(args) => replay::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Fourrooms(args) => fourrooms::run(args),
        Command::Plot(args) => plot::run(args),
        Command::Summarize(args) => plot::summarize(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Report(args) => report::run(args),
        Command::Results(args) => results::run(args),
    };
    finish(result)
}

/// The exit code of a command's result, with its error printed as one clear message.
fn finish(result: CliResult) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A run stopped by a signal has written its checkpoint: resumable, not a failure.
        // (Not eprintln!, which panics when stderr is a file on a full disk.)
        Err(e) if e.is::<train::Interrupted>() => {
            let _ = writeln!(std::io::stderr(), "{e}");
            ExitCode::from(crate::log::EXIT_INTERRUPTED)
        }
        // Our error messages already include their causes. A sweep's run held elsewhere or
        // stopped by a full disk has its own exit code.
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "error: {e}");
            e.downcast_ref::<crate::sweep::SweepError>()
                .and_then(crate::sweep::SweepError::exit_code)
                .map_or(ExitCode::FAILURE, ExitCode::from)
        }
    }
}

/// Boxed error for the command layer (every library error is a typed enum).
pub type CliResult = Result<(), Box<dyn std::error::Error>>;

/// Parses `WIDTHxHEIGHT` with each side from `min` to 4096 pixels (`example` shows the form).
fn parse_size(s: &str, min: usize, example: &str) -> Result<(usize, usize), String> {
    let (w, h) = s.split_once('x').ok_or_else(|| format!("{s:?} is not WIDTHxHEIGHT (e.g. {example})"))?;
    let parse = |v: &str| {
        v.parse::<usize>()
            .ok()
            .filter(|&n| (min..=4096).contains(&n))
            .ok_or_else(|| format!("{v:?} in {s:?} is not a size from {min} to 4096"))
    };
    Ok((parse(w)?, parse(h)?))
}
