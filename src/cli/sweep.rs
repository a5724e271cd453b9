//! `mujoco-train sweep run|exec|status|slurm`: experiments of many runs from one TOML file,
//! on this machine or as Slurm job arrays (see `crate::sweep`).
use super::CliResult;
use crate::sweep::exec::{exec_run, snapshot, sweep_dir};
use crate::sweep::local::{run_local, LocalOptions};
use crate::sweep::slurm::{array_script, submit, ArrayOptions};
use crate::sweep::status::{status_rows, to_json, to_table};
use crate::sweep::{plan, Experiment, RunPlan, SweepError};
use crate::train::ProgressMode;
use clap::{Args, Subcommand};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Arguments of `sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: SweepCommand,
}

/// `sweep` subcommands.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Run every unfinished run of an experiment here, N at a time; again to resume.
    Run(RunArgs),
    /// Run (or resume) one run of an experiment in its folder: what each local child and
    /// each Slurm array task does.
    Exec(ExecArgs),
    /// A table of every run's state (done / running / resumable / failed / pending).
    Status(StatusArgs),
    /// Write (and submit) a Slurm job array with one task per unfinished run.
    Slurm(SlurmArgs),
}

/// `sweep run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The experiment file (experiments/*.toml).
    pub file: PathBuf,
    /// Runs at once (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Folder of the sweep folders (the runs go to OUT/<experiment name>/<run>/).
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// Also run the runs whose last attempt failed.
    #[arg(long)]
    pub retry_failed: bool,
    /// Runs whose compact record is in this results folder (RESULTS_DIR/runs/<run>.mcap,
    /// e.g. results/<experiment>) count as done: a campaign continued on another machine.
    #[arg(long, value_name = "RESULTS_DIR")]
    pub skip_recorded: Option<PathBuf>,
}

/// `sweep exec`.
#[derive(Debug, Args)]
pub struct ExecArgs {
    /// The experiment file.
    pub file: PathBuf,
    /// The run's name (as `sweep status` lists it).
    #[arg(long)]
    pub run: String,
    /// Folder of the sweep folders.
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// Progress output: auto (a bar on a terminal), lines, or quiet.
    #[arg(long, value_enum, default_value_t = ProgressMode::Auto)]
    pub progress: ProgressMode,
    /// Stop (checkpoint, exit 75) when standard input closes: a local sweep gives each run a pipe
    /// it holds open, so that its runs stop with it even when it is killed with SIGKILL.
    #[arg(long)]
    pub stop_when_stdin_closes: bool,
}

/// `sweep status`.
#[derive(Debug, Args)]
pub struct StatusArgs {
    /// The experiment file, or a sweep folder (one holding experiment.toml).
    pub target: PathBuf,
    /// Folder of the sweep folders (with an experiment file).
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// Print a JSON array (one object per run) instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// `sweep slurm`.
#[derive(Debug, Args)]
pub struct SlurmArgs {
    /// The experiment file.
    pub file: PathBuf,
    /// Folder of the sweep folders (must be on a file system the compute nodes share).
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per array task (HH:MM:SS, D-HH:MM:SS or minutes); a task that reaches it
    /// checkpoints on Slurm's SIGUSR1 and requeues itself.
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs per task (one run uses one core).
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: u32,
    /// Memory per task (e.g. 2G).
    #[arg(long)]
    pub mem: Option<String>,
    /// At most this many tasks at once (`--array=…%N`).
    #[arg(long)]
    pub max_parallel: Option<u32>,
    /// Seconds before the time limit at which Slurm sends SIGUSR1.
    #[arg(long, default_value_t = 120)]
    pub signal_margin: u32,
    /// Also submit the runs whose last attempt failed.
    #[arg(long)]
    pub retry_failed: bool,
    /// Write and print the script without submitting it.
    #[arg(long)]
    pub dry_run: bool,
    /// Runs whose compact record is in this results folder (RESULTS_DIR/runs/<run>.mcap,
    /// e.g. results/<experiment>) count as done: a campaign continued on another machine.
    #[arg(long, value_name = "RESULTS_DIR")]
    pub skip_recorded: Option<PathBuf>,
}

fn load(file: &Path) -> Result<(Experiment, Vec<RunPlan>), SweepError> {
    let e = Experiment::load(file)?;
    let runs = plan(&e)?;
    Ok((e, runs))
}

/// The plans without those already recorded in `results` (`--skip-recorded`), saying how many.
fn unrecorded(runs: Vec<RunPlan>, results: Option<&Path>) -> Result<Vec<RunPlan>, SweepError> {
    let Some(results) = results else { return Ok(runs) };
    let done = crate::sweep::record::recorded_runs(&runs, results)?;
    eprintln!("{} of {} runs already recorded in {} (skipped)", done.len(), runs.len(), results.display());
    Ok(runs.into_iter().filter(|r| !done.contains(&r.name)).collect())
}

/// An absolute path (the children and Slurm tasks run elsewhere).
fn absolute(p: &Path) -> Result<PathBuf, SweepError> {
    std::path::absolute(p).map_err(|source| SweepError::Io { path: p.to_path_buf(), source })
}

/// Runs `sweep`.
pub fn run(args: SweepArgs) -> CliResult {
    match args.command {
        SweepCommand::Run(a) => run_sweep(a),
        SweepCommand::Exec(a) => exec(a),
        SweepCommand::Status(a) => status(a),
        SweepCommand::Slurm(a) => slurm(a),
    }
}

fn run_sweep(a: RunArgs) -> CliResult {
    let stop = crate::log::install_stop_handler()?;
    let (e, runs) = load(&a.file)?;
    let runs = unrecorded(runs, a.skip_recorded.as_deref())?;
    let out = absolute(&a.out)?;
    let dir = sweep_dir(&out, &e);
    let file = snapshot(&e, &dir)?;
    let jobs = a.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let opts = LocalOptions { jobs, retry_failed: a.retry_failed, program: std::env::current_exe()?, experiment_file: file, out };
    let s = run_local(&runs, &dir, &opts, &stop)?;
    eprintln!(
        "sweep {}: {} finished now, {} done before, {} running elsewhere, {} failed, {} stopped (resumable), {} stopped by a full disk, {} not started; `mujoco-train sweep status {}` for the table",
        e.name,
        s.finished.len(),
        s.skipped_done.len(),
        s.skipped_running.len(),
        s.failed.len() + s.skipped_failed.len(),
        s.interrupted.len(),
        s.no_space.len(),
        s.not_started.len(),
        dir.display()
    );
    sweep_outcome(&s, crate::log::StopSource::stop_reason(&stop), &a.file)
}

/// How a local sweep ends: exit 1 only for runs that really failed; 75 (resumable) when runs
/// were stopped — by a signal or a full disk — or not started; otherwise 0, runs held by
/// another live sweep included.
fn sweep_outcome(s: &crate::sweep::local::LocalSummary, stopped_by: Option<crate::log::StopReason>, file: &Path) -> CliResult {
    let resumable = s.interrupted.len() + s.no_space.len() + s.not_started.len();
    if !s.failed.is_empty() || !s.skipped_failed.is_empty() {
        let runs = s.failed.iter().map(|f| f.0.clone()).chain(s.skipped_failed.iter().cloned()).collect();
        return Err(SweepError::RunsFailed { runs, resumable }.into());
    }
    if !s.skipped_running.is_empty() {
        eprintln!(
            "{} runs are running in another process (not failed); `mujoco-train sweep status` shows when they finish",
            s.skipped_running.len()
        );
    }
    if resumable == 0 {
        return Ok(());
    }
    let again = format!("run the same command again to resume (mujoco-train sweep run {})", file.display());
    let message = match (&s.no_space.first(), stopped_by) {
        (Some((_, error)), None) => format!(
            "{} runs stopped because the disk is full ({error}), {} not started: they are resumable: nothing is lost beyond their last checkpoints, and the partial files of the writes that failed are already removed. Free space, then {again}",
            s.no_space.len(),
            s.not_started.len()
        ),
        (_, stopped_by) => {
            // The sweep itself was stopped, or only some runs were (a signal sent to their process).
            let what = stopped_by.map_or_else(|| "runs stopped by a signal sent to them".to_string(), |r| format!("sweep stopped by {}", r.signal_name()));
            format!("{what}: {} runs checkpointed, {} not started; {again}", s.interrupted.len() + s.no_space.len(), s.not_started.len())
        }
    };
    Err(Box::new(super::train::Interrupted { message }))
}

fn exec(a: ExecArgs) -> CliResult {
    // First: a SIGUSR1 without a handler would kill the task (Slurm then marks it FAILED).
    let stop = crate::log::install_stop_handler()?;
    if a.stop_when_stdin_closes {
        crate::sweep::parent::stop_when_stdin_closes(stop.clone())?;
    }
    let (e, runs) = load(&a.file)?;
    let plan =
        runs.iter().find(|r| r.name == a.run).ok_or_else(|| SweepError::UnknownRun { experiment: e.name.clone(), run: a.run.clone() })?;
    let dir = sweep_dir(&a.out, &e);
    // Not eprintln!: stderr is the run's stderr.log, and a full disk must not make this panic.
    let _ = writeln!(std::io::stderr(), "run {} of {} in {}", plan.name, e.name, dir.join(&plan.name).display());
    let outcome = exec_run(&e, plan, &dir, a.progress, &stop)?;
    if let Some(id) = &outcome.requeued {
        let _ = writeln!(std::io::stderr(), "requeued Slurm task {id}");
    }
    super::train::report_summary(&outcome.summary, &format!("mujoco-train sweep exec {} --run {}", a.file.display(), a.run))
}

fn status(a: StatusArgs) -> CliResult {
    let (file, out) = if a.target.is_dir() {
        let snap = a.target.join(crate::sweep::exec::SNAPSHOT_FILE);
        if !snap.exists() {
            return Err(SweepError::NotASweep { path: a.target.clone() }.into());
        }
        (snap, a.target.parent().map(Path::to_path_buf).unwrap_or_default())
    } else {
        (a.target.clone(), a.out.clone())
    };
    let (e, runs) = load(&file)?;
    let rows = status_rows(&runs, &sweep_dir(&out, &e));
    if a.json {
        println!("{}", serde_json::to_string_pretty(&to_json(&rows))?);
    } else {
        print!("{}", to_table(&rows));
    }
    Ok(())
}

fn slurm(a: SlurmArgs) -> CliResult {
    let (e, runs) = load(&a.file)?;
    let runs = unrecorded(runs, a.skip_recorded.as_deref())?;
    let out = absolute(&a.out)?;
    let dir = sweep_dir(&out, &e);
    let file = snapshot(&e, &dir)?;
    let rows = status_rows(&runs, &dir);
    let todo: Vec<String> = rows
        .iter()
        .filter(|r| match r.state {
            crate::sweep::folder::RunState::Done | crate::sweep::folder::RunState::Running => false,
            crate::sweep::folder::RunState::Failed => a.retry_failed,
            _ => r
                .slurm
                .as_ref()
                .is_none_or(|t| !["PENDING", "RUNNING", "REQUEUED", "COMPLETING", "CONFIGURING"].contains(&t.state.as_str())),
        })
        .map(|r| r.run.clone())
        .collect();
    let o = ArrayOptions {
        partition: a.partition,
        time: a.time,
        cpus_per_task: a.cpus_per_task,
        mem: a.mem,
        max_parallel: a.max_parallel,
        signal_margin_s: a.signal_margin,
    };
    let script = array_script(&e.name, &todo, &std::env::current_exe()?, &file, &out, &dir, &o)?;
    let (path, job) = submit(&dir, &script, &todo, a.dry_run)?;
    match job {
        None => {
            print!("{script}");
            eprintln!("dry run: wrote {} ({} tasks); not submitted", path.display(), todo.len());
        }
        Some(job) => {
            println!("{job}");
            eprintln!(
                "submitted array job {job}: {} tasks ({}); map in {}",
                todo.len(),
                path.display(),
                dir.join("slurm").join(format!("{job}.map.tsv")).display()
            );
        }
    }
    Ok(())
}
