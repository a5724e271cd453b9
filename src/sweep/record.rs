//! Results that last: the compact record of each finished run ([`crate::log::compact`]) and
//! the results folder a campaign commits (`results/<experiment>/`).
//!
//! - When a run of a sweep finishes, `sweep exec` writes its compact record into the run's folder
//!   as `<run>.record.mcap` (readers that walk a sweep folder skip it: the full log is beside it).
//! - `mujoco-train results add SWEEP_DIR RESULTS_DIR` copies the records of every finished run
//!   into `RESULTS_DIR/runs/<run>.mcap` (writing the ones a sweep made before records existed),
//!   and the sweep's `experiment.toml` into `RESULTS_DIR/experiment.toml`. Unfinished runs are
//!   left out; running it again adds what has finished since. The records are the same bytes
//!   every time they are written, so re-adding a run changes nothing.
use super::error::SweepError;
use super::folder::{RunFolder, RunState};
use super::plan::RunPlan;
use crate::log::compact::{write_compact, CompactOptions, CompactSummary, RECORD_SUFFIX};
use crate::log::read_run;
use std::path::{Path, PathBuf};

/// The compact record of a run in its sweep folder: `<run folder>/<run>.record.mcap`.
pub fn record_path(folder: &RunFolder) -> PathBuf {
    folder.dir.join(format!("{}{RECORD_SUFFIX}", folder.name))
}

/// What a compact record of a run of `task` keeps: episodes only for the goal tasks, whose
/// success rate is computed from them.
pub fn record_options(task: &str) -> CompactOptions {
    CompactOptions { keep_episodes: crate::envs::kind_of(task).is_some_and(crate::envs::TaskKind::reports_success) }
}

/// The first part of the run's log in its folder (`<stem>.mcap`, the stem its checkpoint names).
fn run_log(folder: &RunFolder) -> Result<PathBuf, SweepError> {
    let stem = crate::checkpoint::find_run_stem(&folder.dir)
        .map_err(|e| SweepError::Record { run: folder.name.clone(), reason: e.to_string() })?;
    Ok(folder.dir.join(format!("{stem}.mcap")))
}

/// Writes the compact record of the (finished) run in `folder`, replacing an older one.
pub fn write_record(folder: &RunFolder, task: &str) -> Result<CompactSummary, SweepError> {
    let log = run_log(folder)?;
    let run = read_run(&log).map_err(|e| SweepError::Record { run: folder.name.clone(), reason: e.to_string() })?;
    write_compact(&run, &record_path(folder), record_options(task))
        .map_err(|e| SweepError::Record { run: folder.name.clone(), reason: e.to_string() })
}

/// What `results add` did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AddSummary {
    /// Runs whose record was copied in (new or changed), with its size in bytes.
    pub added: Vec<(String, u64)>,
    /// Runs whose record was already there, unchanged.
    pub unchanged: Vec<String>,
    /// Runs not finished yet (left out), with their state.
    pub unfinished: Vec<(String, &'static str)>,
}

/// The folder of the compact records in a results folder.
pub fn records_dir(results_dir: &Path) -> PathBuf {
    results_dir.join("runs")
}

/// Where a results folder keeps the record of the run `name`: `RESULTS_DIR/runs/<name>.mcap`.
pub fn recorded_path(results_dir: &Path, name: &str) -> PathBuf {
    records_dir(results_dir).join(format!("{name}.mcap"))
}

/// The runs of `plans` already recorded in `results_dir` (by an earlier sweep, perhaps on another
/// machine): `sweep run --skip-recorded` leaves them out. A record made with other settings than
/// the plan's (the experiment file changed since) is an error naming the differences.
pub fn recorded_runs(plans: &[RunPlan], results_dir: &Path) -> Result<Vec<String>, SweepError> {
    let mut out = Vec::new();
    for plan in plans {
        let path = recorded_path(results_dir, &plan.name);
        if !path.exists() {
            continue;
        }
        let run = read_run(&path).map_err(|e| SweepError::Record { run: plan.name.clone(), reason: e.to_string() })?;
        // The record's settings as this binary reads them (a setting added since takes its
        // default, the behaviour of the binary that made the record).
        let recorded = serde_json::from_value::<crate::algo::config::TrainConfig>(serde_json::Value::Object(run.config.clone()))
            .and_then(serde_json::to_value)
            .map_err(|e| SweepError::Record {
                run: plan.name.clone(),
                reason: format!("its config does not read as this binary's settings: {e}"),
            })?;
        let as_map = |v: serde_json::Value| match v {
            serde_json::Value::Object(m) => m,
            _ => serde_json::Map::new(),
        };
        let recorded = as_map(recorded);
        let planned = as_map(serde_json::to_value(&plan.cfg).unwrap_or_default());
        let differences: Vec<String> = planned
            .iter()
            .filter(|(k, v)| recorded.get(*k) != Some(*v))
            .map(|(k, v)| format!("{k}: {} here, {} in the record", v, recorded.get(k).map_or("absent".to_string(), |r| r.to_string())))
            .collect();
        if !differences.is_empty() {
            return Err(SweepError::RecordDiffers { run: plan.name.clone(), path, differences: differences.join("; ") });
        }
        out.push(plan.name.clone());
    }
    Ok(out)
}

/// Copies the compact record of every finished run of `plans` in `sweep_dir` into
/// `results_dir` (see the module docs), and the sweep's experiment file; with `recompact`, each
/// record is first written again from the run's full log.
pub fn add_results(plans: &[RunPlan], sweep_dir: &Path, results_dir: &Path, recompact: bool) -> Result<AddSummary, SweepError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepError::Io { path, source }
    };
    let runs_dir = records_dir(results_dir);
    std::fs::create_dir_all(&runs_dir).map_err(io(&runs_dir))?;
    let experiment = sweep_dir.join("experiment.toml");
    let text = std::fs::read(&experiment).map_err(io(&experiment))?;
    let dest = results_dir.join("experiment.toml");
    std::fs::write(&dest, text).map_err(io(&dest))?;
    let mut summary = AddSummary::default();
    for plan in plans {
        let folder = RunFolder::new(sweep_dir, &plan.name);
        let state = folder.state().state;
        if state != RunState::Done && recorded_path(results_dir, &plan.name).exists() {
            // Skipped by `sweep run --skip-recorded`: recorded by an earlier sweep.
            summary.unchanged.push(plan.name.clone());
            continue;
        }
        if state != RunState::Done {
            summary.unfinished.push((plan.name.clone(), state.as_str()));
            continue;
        }
        let record = record_path(&folder);
        if recompact || !record.exists() {
            write_record(&folder, &plan.cfg.task)?;
        }
        let bytes = std::fs::read(&record).map_err(io(&record))?;
        match copy_if_changed(&bytes, &recorded_path(results_dir, &plan.name))? {
            true => summary.added.push((plan.name.clone(), bytes.len() as u64)),
            false => summary.unchanged.push(plan.name.clone()),
        }
    }
    Ok(summary)
}

/// Writes `bytes` to `dest` (through a temporary file renamed into place) unless `dest` holds
/// them already; whether it wrote.
fn copy_if_changed(bytes: &[u8], dest: &Path) -> Result<bool, SweepError> {
    if std::fs::read(dest).is_ok_and(|old| old == bytes) {
        return Ok(false);
    }
    let tmp = dest.with_extension("mcap.tmp");
    std::fs::write(&tmp, bytes)
        .and_then(|_| std::fs::rename(&tmp, dest))
        .map_err(|source| SweepError::Io { path: dest.to_path_buf(), source })?;
    Ok(true)
}

/// Copies every four-rooms record of `out_dir` (a `fourrooms --out` folder,
/// [`crate::fourrooms::record::records_in`]) into `results_dir/runs/` as `<stem>.mcap`, the
/// layout of every results folder; returns each record's name, size and whether it was new or
/// changed (false: already there, byte for byte).
pub fn add_fourrooms_records(out_dir: &Path, results_dir: &Path) -> Result<Vec<(String, u64, bool)>, SweepError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepError::Io { path, source }
    };
    let records = crate::fourrooms::record::records_in(out_dir).map_err(io(out_dir))?;
    if records.is_empty() {
        return Err(SweepError::NotASweep { path: out_dir.to_path_buf() });
    }
    let runs_dir = records_dir(results_dir);
    std::fs::create_dir_all(&runs_dir).map_err(io(&runs_dir))?;
    let mut out = Vec::new();
    for record in records {
        let name = record.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let name = name.trim_end_matches(RECORD_SUFFIX).to_string();
        let bytes = std::fs::read(&record).map_err(io(&record))?;
        let changed = copy_if_changed(&bytes, &recorded_path(results_dir, &name))?;
        out.push((name, bytes.len() as u64, changed));
    }
    Ok(out)
}
