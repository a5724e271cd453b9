//! Runs one run of an experiment in its folder — what a local sweep's child process and a
//! Slurm array task both do (`mujoco-train sweep exec FILE --run NAME`): take the run's lock,
//! start or resume from the folder's checkpoint, record how it ended in `status.json`, and on
//! SIGUSR1 under Slurm requeue its own array task after the checkpoint. A run held by another
//! live process ends with [`super::EXIT_HELD_ELSEWHERE`], one stopped by a full disk with
//! [`super::EXIT_NO_SPACE`] (resumable), so that the sweep that started it can tell.
use super::error::{SweepError, EXIT_NO_SPACE};
use super::experiment::Experiment;
use super::folder::{EndStatus, RunFolder, END_FAILED, END_NO_SPACE};
use super::plan::RunPlan;
use crate::log::naming::utc_iso8601;
use crate::log::{StopReason, StopSource};
use crate::train::{run_request, ProgressMode, Resume, RunRequest, RunSummary, DEFAULT_CHECKPOINT_EVERY};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// The sweep folder of an experiment: `<out>/<name>`.
pub fn sweep_dir(out: &Path, e: &Experiment) -> PathBuf {
    out.join(&e.name)
}

/// The name of a sweep folder's copy of its experiment file.
pub const SNAPSHOT_FILE: &str = "experiment.toml";

/// Writes `<sweep folder>/experiment.toml`, the copy of the experiment file its runs were made
/// from (the file `sweep status DIR` and Slurm array tasks read). An older, different snapshot
/// is kept as `experiment.<UTC>.toml`.
pub fn snapshot(e: &Experiment, sweep_dir: &Path) -> Result<PathBuf, SweepError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepError::Io { path, source }
    };
    std::fs::create_dir_all(sweep_dir).map_err(io(sweep_dir))?;
    let path = sweep_dir.join(SNAPSHOT_FILE);
    match std::fs::read_to_string(&path) {
        Ok(old) if old == e.text => return Ok(path),
        Ok(old) => {
            let keep = sweep_dir.join(format!("experiment.{}.toml", crate::log::naming::utc_compact(SystemTime::now())));
            std::fs::write(&keep, old).map_err(io(&keep))?;
        }
        Err(_) => {}
    }
    std::fs::write(&path, &e.text).map_err(io(&path))?;
    Ok(path)
}

/// `(name, description)` of each experiment whose snapshot is in `dir` or in a folder right
/// under it (a sweep folder, or the `--out` folder of several sweeps), by name; snapshots that
/// do not parse and empty descriptions are left out. The text is as written: escape it.
pub fn descriptions(dir: &Path) -> Vec<(String, String)> {
    let below = std::fs::read_dir(dir).into_iter().flatten().filter_map(|e| e.ok()).map(|e| e.path().join(SNAPSHOT_FILE));
    let mut found: Vec<(String, String)> = std::iter::once(dir.join(SNAPSHOT_FILE))
        .chain(below)
        .filter_map(|f| Experiment::load(&f).ok())
        .filter(|e| !e.description.trim().is_empty())
        .map(|e| (e.name, e.description))
        .collect();
    found.sort();
    found.dedup();
    found
}

/// What a finished `exec` reports.
#[derive(Debug, Clone)]
pub struct ExecOutcome {
    /// The training run's summary.
    pub summary: RunSummary,
    /// The Slurm array task was requeued (SIGUSR1 under Slurm).
    pub requeued: Option<String>,
}

/// Runs (or continues) `plan` in its folder under `sweep_dir`.
pub fn exec_run(
    e: &Experiment,
    plan: &RunPlan,
    sweep_dir: &Path,
    display: ProgressMode,
    stop: &dyn StopSource,
) -> Result<ExecOutcome, SweepError> {
    let folder = RunFolder::new(sweep_dir, &plan.name);
    let _lock = folder.lock()?;
    let mut req = RunRequest::new(plan.cfg.clone(), plan.env_options.clone(), &folder.dir);
    req.resume = Resume::IfPresent;
    req.checkpoint_every = e.checkpoint_every.unwrap_or(DEFAULT_CHECKPOINT_EVERY);
    req.display = display;
    req.metadata = BTreeMap::from([("sweep".to_string(), plan.metadata(&e.name))]);
    req.progress_file = Some(folder.progress_path());
    req.eval = plan.eval;
    req.trajectory_every = plan.trajectory_every;
    let status = |state: &str, exit_code: i32, message: String, s: Option<&RunSummary>| EndStatus {
        state: state.to_string(),
        exit_code,
        message,
        iterations: s.map_or(0, |s| s.iterations),
        global_step: s.map_or(0, |s| s.global_step),
        last_return_mean: s.and_then(|s| s.last_return_mean),
        updated_utc: utc_iso8601(SystemTime::now()),
        slurm_job_id: std::env::var("SLURM_JOB_ID").ok(),
    };
    match run_request(&req, stop) {
        Ok(summary) => {
            let mut requeued = None;
            match summary.stop_reason {
                None => {
                    folder.write_status(&status(
                        "done",
                        0,
                        if summary.already_done { "already finished".into() } else { "budget reached".into() },
                        Some(&summary),
                    ))?;
                    if !summary.already_done || !super::record::record_path(&folder).exists() {
                        // The run is done whatever happens here; `results add` writes a missing record later.
                        // (Not eprintln!: stderr is the run's stderr.log, perhaps on a full disk.)
                        let _ = match super::record::write_record(&folder, &plan.cfg.task) {
                            Ok(r) => writeln!(std::io::stderr(), "compact record: {} ({} bytes)", r.path.display(), r.bytes),
                            Err(e) => writeln!(std::io::stderr(), "warning: {e}; `mujoco-train results add` writes it later"),
                        };
                    }
                }
                Some(reason) => {
                    let code = i32::from(crate::log::EXIT_INTERRUPTED);
                    folder.write_status(&status("interrupted", code, format!("stopped by {}", reason.signal_name()), Some(&summary)))?;
                    // Requeue last: Slurm sends SIGTERM to the job right after `scontrol requeue`
                    // (≈20 ms), and the second signal ends this process at once.
                    if reason == StopReason::Preempt {
                        requeued = super::slurm::requeue_self()?;
                        if let Some(id) = &requeued {
                            folder.write_status(&status(
                                "interrupted",
                                code,
                                format!("stopped by {}; requeued Slurm task {id}", reason.signal_name()),
                                Some(&summary),
                            ))?;
                        }
                    }
                }
            }
            Ok(ExecOutcome { summary, requeued })
        }
        Err(source) => {
            let no_space = source.is_out_of_space();
            let (state, code) = if no_space { (END_NO_SPACE, i32::from(EXIT_NO_SPACE)) } else { (END_FAILED, 1) };
            // On a full disk this write may fail too; the run's own error is the one to report.
            if let Err(e) = folder.write_status(&status(state, code, source.to_string(), None)) {
                let _ = writeln!(std::io::stderr(), "(could not record how the run ended: {e})");
            }
            let (run, source) = (plan.name.clone(), Box::new(source));
            Err(if no_space { SweepError::NoSpace { run, source } } else { SweepError::Run { run, source } })
        }
    }
}
