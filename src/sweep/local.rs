//! A sweep on this machine: every unfinished run of an experiment, `jobs` child processes at a
//! time, each `mujoco-train sweep exec FILE --run NAME` (the command a Slurm array task runs),
//! with its stderr appended to the run folder's `stderr.log`. One line per finished run and an
//! overall ETA on stderr. On SIGINT/SIGTERM the children are asked to stop (SIGTERM, once: each
//! checkpoints and exits 75), the sweep waits for them and exits 75; running it again resumes.
//! If the sweep dies without that chance (SIGKILL, the OOM killer), its children notice through
//! the pipe on their stdin and stop the same way ([`super::parent`]).
//!
//! Decisions: runs start seed by seed ([`seed_major`]: every task and algorithm of the first
//! seed, then the next); done runs are skipped; runs locked by a live process (another sweep, a
//! Slurm task on this host) are skipped and reported as running elsewhere — also a run whose
//! lock another sweep took between this sweep's look and its child's start (the child exits
//! with [`EXIT_HELD_ELSEWHERE`]): that is no failure. Failed runs are skipped unless
//! `retry_failed` (their error is deterministic more often than not). A run stopped by a full
//! disk ([`EXIT_NO_SPACE`]) is resumable, and no further run is started (each would stop the
//! same way). Children get their own process group so a Ctrl-C reaches them once, through the
//! sweep. The ETA divides the steps still to do by the rate of steps done since the sweep
//! started (finished and running runs, read from their progress files); before any step is done
//! there is no rate and no ETA.
use super::error::{SweepError, EXIT_HELD_ELSEWHERE, EXIT_NO_SPACE};
use super::folder::{last_line, RunFolder, RunState, END_FAILED, END_NO_SPACE};
use super::plan::RunPlan;
use crate::log::StopSource;
use std::fs::OpenOptions;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How a local sweep runs.
#[derive(Debug, Clone)]
pub struct LocalOptions {
    /// Runs at once.
    pub jobs: usize,
    /// Run failed runs again.
    pub retry_failed: bool,
    /// The `mujoco-train` binary the children run.
    pub program: PathBuf,
    /// The experiment file the children read (the sweep folder's snapshot).
    pub experiment_file: PathBuf,
    /// The `--out` folder.
    pub out: PathBuf,
}

/// What a local sweep did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LocalSummary {
    /// Runs that finished in this sweep.
    pub finished: Vec<String>,
    /// Runs already done before.
    pub skipped_done: Vec<String>,
    /// Runs held by another live process (at the start, or taken by it before this sweep's
    /// child could lock them).
    pub skipped_running: Vec<String>,
    /// Failed runs not retried.
    pub skipped_failed: Vec<String>,
    /// Runs that failed in this sweep, with their error line.
    pub failed: Vec<(String, String)>,
    /// Runs stopped by a signal in this sweep (resumable).
    pub interrupted: Vec<String>,
    /// Runs stopped by a full disk in this sweep (resumable once space is free), with the error.
    pub no_space: Vec<(String, String)>,
    /// Runs never started because the sweep was stopped.
    pub not_started: Vec<String>,
}

fn hms(s: f64) -> String {
    let s = s.max(0.0) as u64;
    format!("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}

/// The longest ETA shown as a time; beyond it the rate says little (e.g. one slow first step).
const ETA_MAX_S: f64 = 99.0 * 24.0 * 3600.0;

/// The progress line's estimate for `left` steps when `done` steps took `elapsed_s` seconds:
/// `ETA h:mm:ss`, `ETA —` while no step is done (no rate yet), `ETA > 99 days` beyond that.
pub fn eta_text(left: u64, done: u64, elapsed_s: f64) -> String {
    if left == 0 {
        return format!("ETA {}", hms(0.0));
    }
    if done == 0 || elapsed_s.is_nan() || elapsed_s <= 0.0 {
        return "ETA —".to_string();
    }
    let s = left as f64 * elapsed_s / done as f64;
    if s > ETA_MAX_S {
        "ETA > 99 days".to_string()
    } else {
        format!("ETA {}", hms(s))
    }
}

struct Running {
    plan: RunPlan,
    /// Its stdin is the write end of the pipe the run watches ([`super::parent`]): kept open
    /// while the sweep lives.
    child: Child,
    started: Instant,
    steps_at_start: u64,
}

/// Orders `runs` seed by seed in the experiment's seed order, read from `plans` (all its runs:
/// the seeds of the runs still to do would put a seed whose first run is done last), stable
/// within a seed (the file's task and algorithm order), so that a sweep stopped part-way has
/// every task and algorithm on its first seeds rather than all seeds of the first task.
pub fn seed_major(runs: &mut [RunPlan], plans: &[RunPlan]) {
    let mut seeds: Vec<u64> = Vec::new();
    for r in plans {
        if !seeds.contains(&r.seed) {
            seeds.push(r.seed);
        }
    }
    runs.sort_by_key(|r| seeds.iter().position(|&s| s == r.seed));
}

/// Steps done by a run, from its folder.
fn steps_done(folder: &RunFolder) -> u64 {
    folder.state().steps
}

/// Runs every unfinished run of `plans` under `sweep_dir` (see the module docs).
pub fn run_local(plans: &[RunPlan], sweep_dir: &Path, opts: &LocalOptions, stop: &dyn StopSource) -> Result<LocalSummary, SweepError> {
    let mut summary = LocalSummary::default();
    let (mut queue, remaining_steps) = runs_to_do(plans, sweep_dir, opts, &mut summary);
    let mut progress = SweepProgress { total: queue.len(), finished: 0, remaining_steps, done_steps: 0, started: Instant::now() };
    queue.reverse();
    let mut running: Vec<Running> = Vec::new();
    let mut signalled = false;
    let mut disk_full = false;
    loop {
        if stop.stop_reason().is_some() && !signalled {
            signalled = true;
            eprintln!("sweep: stopping {} running runs (each writes a checkpoint first)", running.len());
            for r in &running {
                let _ = nix::sys::signal::kill(nix::unistd::Pid::from_raw(r.child.id() as i32), nix::sys::signal::Signal::SIGTERM);
            }
        }
        while !signalled && !disk_full && running.len() < opts.jobs.max(1) {
            let Some(plan) = queue.pop() else { break };
            running.push(spawn_run(plan, sweep_dir, opts)?);
        }
        if running.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(200));
        let mut i = 0;
        while i < running.len() {
            let exit =
                running[i].child.try_wait().map_err(|source| SweepError::Spawn { program: opts.program.display().to_string(), source })?;
            let Some(status) = exit else {
                i += 1;
                continue;
            };
            let r = running.swap_remove(i);
            let folder = RunFolder::new(sweep_dir, &r.plan.name);
            let st = folder.state();
            progress.count_finished(&r, status.code(), st.steps);
            let outcome = record_outcome(&r, status.code(), &folder, &st, &mut summary, &mut disk_full);
            let eta = if signalled { "stopping".to_string() } else { progress.eta(&running, sweep_dir) };
            eprintln!(
                "[{:>w$}/{}] {} {outcome} | {eta}",
                progress.finished,
                progress.total,
                r.plan.name,
                w = progress.total.to_string().len()
            );
        }
    }
    summary.not_started = queue.into_iter().rev().map(|p| p.name).collect();
    Ok(summary)
}

/// The runs of `plans` this sweep runs, seed by seed (done, running and — unless retried —
/// failed runs are set aside in `summary`), and the steps left to run; the sweep's first lines.
fn runs_to_do(plans: &[RunPlan], sweep_dir: &Path, opts: &LocalOptions, summary: &mut LocalSummary) -> (Vec<RunPlan>, u64) {
    let mut queue = Vec::new();
    let mut remaining_steps: u64 = 0;
    for plan in plans {
        let st = RunFolder::new(sweep_dir, &plan.name).state();
        match st.state {
            RunState::Done => summary.skipped_done.push(plan.name.clone()),
            RunState::Running => summary.skipped_running.push(plan.name.clone()),
            RunState::Failed if !opts.retry_failed => summary.skipped_failed.push(plan.name.clone()),
            _ => {
                remaining_steps += plan.cfg.total_steps.saturating_sub(st.steps);
                queue.push(plan.clone());
            }
        }
    }
    eprintln!(
        "sweep {}: {} runs — {} done, {} running elsewhere, {} failed (skipped{}), {} to run with {} at a time",
        sweep_dir.display(),
        plans.len(),
        summary.skipped_done.len(),
        summary.skipped_running.len(),
        summary.skipped_failed.len(),
        if opts.retry_failed { "; --retry-failed retries them" } else { "; --retry-failed to retry" },
        queue.len(),
        opts.jobs
    );
    for name in &summary.skipped_running {
        if let Some(h) = RunFolder::new(sweep_dir, name).lock_holder() {
            eprintln!("  {name}: held by pid {} on {}", h.pid, h.host);
        }
    }
    seed_major(&mut queue, plans);
    (queue, remaining_steps)
}

/// Starts `sweep exec` of `plan` in its folder, its stderr appended to the folder's log, its
/// stdin a pipe it watches (see [`super::parent`]).
fn spawn_run(plan: RunPlan, sweep_dir: &Path, opts: &LocalOptions) -> Result<Running, SweepError> {
    let folder = RunFolder::new(sweep_dir, &plan.name);
    std::fs::create_dir_all(&folder.dir).map_err(|source| SweepError::Io { path: folder.dir.clone(), source })?;
    let log = OpenOptions::new()
        .create(true)
        .append(true)
        .open(folder.stderr_path())
        .map_err(|source| SweepError::Io { path: folder.stderr_path(), source })?;
    let steps_at_start = steps_done(&folder);
    let child = Command::new(&opts.program)
        .args(["sweep", "exec"])
        .arg(&opts.experiment_file)
        .args(["--run", &plan.name, "--progress", "lines", "--stop-when-stdin-closes", "--out"])
        .arg(&opts.out)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(log)
        .process_group(0)
        .spawn()
        .map_err(|source| SweepError::Spawn { program: opts.program.display().to_string(), source })?;
    Ok(Running { plan, child, started: Instant::now(), steps_at_start })
}

/// A finished run's exit in `summary` (a full disk also in `disk_full`: no more runs start),
/// and the words of its progress line.
fn record_outcome(
    r: &Running,
    code: Option<i32>,
    folder: &RunFolder,
    st: &super::folder::FolderState,
    summary: &mut LocalSummary,
    disk_full: &mut bool,
) -> String {
    let took = hms(r.started.elapsed().as_secs_f64());
    let error_line = |state: &str| {
        last_line(
            &folder.end_status().filter(|e| e.state == state).map(|e| e.message).unwrap_or_else(|| last_line_of(&folder.stderr_path())),
        )
    };
    match code {
        Some(0) => {
            summary.finished.push(r.plan.name.clone());
            format!("done in {took}, last return {}", st.last_return_mean.map_or("—".into(), |v| format!("{v:.1}")))
        }
        Some(75) => {
            summary.interrupted.push(r.plan.name.clone());
            format!("stopped after {took} at step {} (resumable)", st.steps)
        }
        Some(c) if c == i32::from(EXIT_HELD_ELSEWHERE) => {
            summary.skipped_running.push(r.plan.name.clone());
            let holder = folder.lock_holder().map_or_else(String::new, |h| format!(" (pid {} on {})", h.pid, h.host));
            format!("running elsewhere{holder}: another process took it first")
        }
        Some(c) if c == i32::from(EXIT_NO_SPACE) => {
            *disk_full = true;
            let line = error_line(END_NO_SPACE);
            summary.no_space.push((r.plan.name.clone(), line.clone()));
            format!("stopped at step {}: the disk is full (resumable once space is free): {line}", st.steps)
        }
        code => {
            let line = error_line(END_FAILED);
            summary.failed.push((r.plan.name.clone(), line.clone()));
            format!("FAILED (exit {}): {line} — see {}", code.map_or("by signal".into(), |c| c.to_string()), folder.stderr_path().display())
        }
    }
}

/// The sweep's count of finished runs and its steps, for the ETA of its progress lines.
struct SweepProgress {
    /// Runs this sweep runs, and those that have ended.
    total: usize,
    finished: usize,
    /// Steps this sweep has left to run (shrinks when a run stops early or runs elsewhere).
    remaining_steps: u64,
    /// Steps the ended runs made here.
    done_steps: u64,
    started: Instant,
}

impl SweepProgress {
    /// Counts run `r`, ended with `code` at `steps`.
    fn count_finished(&mut self, r: &Running, code: Option<i32>, steps: u64) {
        self.finished += 1;
        let budget = r.plan.cfg.total_steps;
        if code == Some(i32::from(EXIT_HELD_ELSEWHERE)) {
            // Another sweep runs it: its steps are neither done here nor left to do here.
            self.remaining_steps = self.remaining_steps.saturating_sub(budget.saturating_sub(r.steps_at_start));
        } else {
            self.done_steps += steps.saturating_sub(r.steps_at_start);
            // A run that stopped early leaves the rest of its budget to another sweep.
            self.remaining_steps = self.remaining_steps.saturating_sub(budget.saturating_sub(steps.max(r.steps_at_start)));
        }
    }

    /// The ETA from the steps made so far, the running runs' included.
    fn eta(&self, running: &[Running], sweep_dir: &Path) -> String {
        let running_steps: u64 =
            running.iter().map(|r| steps_done(&RunFolder::new(sweep_dir, &r.plan.name)).saturating_sub(r.steps_at_start)).sum();
        let done = self.done_steps + running_steps;
        eta_text(self.remaining_steps.saturating_sub(done), done, self.started.elapsed().as_secs_f64())
    }
}

/// The last non-empty line of a file (a child's stderr), or "".
fn last_line_of(path: &Path) -> String {
    std::fs::read_to_string(path).map(|t| last_line(&t)).unwrap_or_default()
}
