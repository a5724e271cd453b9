//! Slurm job arrays (experiments.md "Facts about the user's world"): the array script of an
//! experiment's unfinished runs, its submission, the saved array-index → run map, the Slurm
//! state of each run, and a task's self-requeue on pre-emption.
//!
//! Files under `<sweep folder>/slurm/`: `array.sbatch` (the latest script), `<job>.sbatch` and
//! `<job>.map.tsv` per submitted array (index, run), `submissions.json` (every submission), and
//! `logs/<job>_<index>.out|err` (each task's own output, appended across requeues; the run's
//! progress goes to its folder's `stderr.log`).
//!
//! Decisions: the run names are written into the script itself (a bash array indexed by
//! `SLURM_ARRAY_TASK_ID`), so a queued array never depends on a file a later submission
//! rewrites, and any task can be re-run by hand with the `exec` line the script shows. Slurm
//! states come from `squeue -r -t all` while Slurm remembers the job, then from `sacct -c`
//! (the job-completion file) through the raw job id the run recorded in `status.json`.
use super::error::SweepError;
use super::folder::RunFolder;
use crate::log::naming::utc_iso8601;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

/// Settings of the array script (`sweep slurm` flags).
#[derive(Debug, Clone, PartialEq)]
pub struct ArrayOptions {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` (Slurm's formats, e.g. `04:00:00`, `1-00:00:00`, minutes).
    pub time: Option<String>,
    /// `--cpus-per-task`.
    pub cpus_per_task: u32,
    /// `--mem` (e.g. `2G`).
    pub mem: Option<String>,
    /// `%N` of `--array`: at most this many tasks at once.
    pub max_parallel: Option<u32>,
    /// Seconds before the time limit at which Slurm sends SIGUSR1 (`--signal=B:USR1@N`).
    pub signal_margin_s: u32,
}

impl Default for ArrayOptions {
    fn default() -> Self {
        ArrayOptions { partition: None, time: None, cpus_per_task: 1, mem: None, max_parallel: None, signal_margin_s: 120 }
    }
}

/// One submitted array, as saved in `submissions.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Submission {
    /// The array's job id.
    pub job: String,
    /// When.
    pub submitted_utc: String,
    /// Run names by array index.
    pub runs: Vec<String>,
    /// The script submitted.
    pub script: PathBuf,
}

/// A run's Slurm array task and its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlurmTask {
    /// `<array job>_<index>`.
    pub job: String,
    /// Slurm's state (`PENDING`, `RUNNING`, `COMPLETED`, …; `unknown` if Slurm no longer knows).
    pub state: String,
    /// Times it was requeued.
    pub restarts: u32,
}

fn slurm_dir(sweep_dir: &Path) -> PathBuf {
    sweep_dir.join("slurm")
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| SweepError::Io { path: path.to_path_buf(), source }
}

/// Checks a value that goes into an `#SBATCH` line: no spaces, quotes or newlines.
fn check_value(flag: &str, v: &str) -> Result<(), SweepError> {
    if v.is_empty() || !v.chars().all(|c| c.is_ascii_alphanumeric() || "-_:.,+%".contains(c)) {
        return Err(SweepError::Slurm {
            command: format!("sweep slurm {flag}"),
            reason: format!("{v:?} is not a valid value (letters, digits and - _ : . , + only)"),
        });
    }
    Ok(())
}

/// A path as a bash word (single-quoted).
fn quoted(p: &Path) -> String {
    single_quoted(&p.display().to_string())
}

/// Text as one single-quoted bash word (nothing in it is expanded).
fn single_quoted(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// A run name as a bash word: bare when it has only the characters run names are made of
/// (`crate::sweep::naming`), single-quoted otherwise.
fn run_word(name: &str) -> String {
    if !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.+=%@".contains(c)) {
        name.to_string()
    } else {
        single_quoted(name)
    }
}

/// The array script for `runs` (absolute paths throughout).
pub fn array_script(
    name: &str,
    runs: &[String],
    program: &Path,
    experiment_file: &Path,
    out: &Path,
    sweep_dir: &Path,
    o: &ArrayOptions,
) -> Result<String, SweepError> {
    for (flag, v) in [("--partition", &o.partition), ("--time", &o.time), ("--mem", &o.mem)] {
        if let Some(v) = v {
            check_value(flag, v)?;
        }
    }
    if runs.is_empty() {
        return Err(SweepError::Slurm { command: "sweep slurm".into(), reason: "every run is done or running: nothing to submit".into() });
    }
    let logs = slurm_dir(sweep_dir).join("logs");
    // `#SBATCH` lines are not shell words: a space ends the value, `%` is a Slurm pattern, and a
    // newline would end the comment and make the rest a command.
    if logs.to_string_lossy().chars().any(|c| c.is_whitespace() || c.is_control() || "%\"'\\".contains(c)) {
        return Err(SweepError::Slurm {
            command: "sweep slurm --out".into(),
            reason: format!("the sweep folder {:?} goes into the script's #SBATCH --output and --error lines, which cannot hold spaces, quotes, backslashes, % or control characters: use another --out folder", sweep_dir.display().to_string()),
        });
    }
    let mut s = String::from("#!/bin/bash\n");
    s += &format!(
        "# deoc-harness sweep {name:?}: {} runs, written {} by mujoco-train {}.\n",
        runs.len(),
        utc_iso8601(SystemTime::now()),
        env!("CARGO_PKG_VERSION")
    );
    s += "# Each array task runs one run; re-run one by hand with the exec line at the end and --run NAME.\n";
    s += &format!("#SBATCH --job-name=deoc-{name}\n");
    s += &format!("#SBATCH --array=0-{}{}\n", runs.len() - 1, o.max_parallel.map_or(String::new(), |n| format!("%{n}")));
    s += &format!("#SBATCH --cpus-per-task={}\n", o.cpus_per_task);
    if let Some(p) = &o.partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    if let Some(t) = &o.time {
        s += &format!("#SBATCH --time={t}\n");
    }
    if let Some(m) = &o.mem {
        s += &format!("#SBATCH --mem={m}\n");
    }
    s += &format!("#SBATCH --signal=B:USR1@{}\n", o.signal_margin_s);
    s += "#SBATCH --requeue\n#SBATCH --open-mode=append\n";
    s += &format!("#SBATCH --output={}/%A_%a.out\n#SBATCH --error={}/%A_%a.err\n", logs.display(), logs.display());
    s += "set -euo pipefail\nRUNS=(\n";
    for r in runs {
        s += &format!("  {}\n", run_word(r));
    }
    s += ")\nRUN=${RUNS[$SLURM_ARRAY_TASK_ID]}\n";
    s += &format!("mkdir -p {}/\"$RUN\"\n", quoted(sweep_dir));
    s += "echo \"array task ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID} (restart ${SLURM_RESTART_COUNT:-0}) on $(hostname): run $RUN\"\n";
    s += "# exec: the binary becomes the batch shell and receives SIGUSR1 itself (--signal=B:...).\n";
    s += &format!(
        "exec {} sweep exec {} --run \"$RUN\" --out {} --progress lines 2>>{}/\"$RUN\"/stderr.log\n",
        quoted(program),
        quoted(experiment_file),
        quoted(out),
        quoted(sweep_dir)
    );
    Ok(s)
}

/// Writes `array.sbatch` for `runs`; unless `dry_run`, submits it with `sbatch --parsable` and
/// saves the job's script, map and submission record. Returns the script's path and the job id.
pub fn submit(sweep_dir: &Path, script: &str, runs: &[String], dry_run: bool) -> Result<(PathBuf, Option<String>), SweepError> {
    let dir = slurm_dir(sweep_dir);
    std::fs::create_dir_all(dir.join("logs")).map_err(io(&dir))?;
    let path = dir.join("array.sbatch");
    std::fs::write(&path, script).map_err(io(&path))?;
    if dry_run {
        return Ok((path, None));
    }
    let out = Command::new("sbatch").arg("--parsable").arg(&path).output().map_err(|e| SweepError::Slurm {
        command: "sbatch".into(),
        reason: format!("{e}: Slurm's client is not installed here (Debian: slurm-client); run the sweep locally with `mujoco-train sweep run`, or use --dry-run to write the script only"),
    })?;
    if !out.status.success() {
        return Err(SweepError::Slurm {
            command: format!("sbatch {}", path.display()),
            reason: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        });
    }
    let job = String::from_utf8_lossy(&out.stdout).trim().split(';').next().unwrap_or("").to_string();
    let kept = dir.join(format!("{job}.sbatch"));
    std::fs::write(&kept, script).map_err(io(&kept))?;
    let map: String = runs.iter().enumerate().map(|(i, r)| format!("{i}\t{r}\n")).collect();
    let map_path = dir.join(format!("{job}.map.tsv"));
    std::fs::write(&map_path, map).map_err(io(&map_path))?;
    let mut all = submissions(sweep_dir);
    all.push(Submission { job: job.clone(), submitted_utc: utc_iso8601(SystemTime::now()), runs: runs.to_vec(), script: kept });
    let record = dir.join("submissions.json");
    std::fs::write(&record, serde_json::to_string_pretty(&all).expect("plain structs")).map_err(io(&record))?;
    Ok((path, Some(job)))
}

/// Every submission recorded for the sweep, oldest first.
pub fn submissions(sweep_dir: &Path) -> Vec<Submission> {
    std::fs::read(slurm_dir(sweep_dir).join("submissions.json")).ok().and_then(|b| serde_json::from_slice(&b).ok()).unwrap_or_default()
}

/// The latest array task of each submitted run with its Slurm state (empty if never submitted).
pub fn task_states(sweep_dir: &Path) -> BTreeMap<String, SlurmTask> {
    let subs = submissions(sweep_dir);
    let mut latest: BTreeMap<String, (String, usize)> = BTreeMap::new();
    for s in &subs {
        for (i, r) in s.runs.iter().enumerate() {
            latest.insert(r.clone(), (s.job.clone(), i));
        }
    }
    if latest.is_empty() {
        return BTreeMap::new();
    }
    let jobs: Vec<&str> = subs.iter().map(|s| s.job.as_str()).collect();
    let queued = squeue(&jobs);
    let finished = sacct_completions();
    latest
        .into_iter()
        .map(|(run, (job, index))| {
            let id = format!("{job}_{index}");
            let task = queued
                .get(&(job.clone(), index))
                .map(|(state, restarts)| SlurmTask { job: id.clone(), state: state.clone(), restarts: *restarts })
                .unwrap_or_else(|| {
                    // Forgotten by squeue: the completion records of the raw id the run recorded.
                    let raw = RunFolder::new(sweep_dir, &run).end_status().and_then(|e| e.slurm_job_id);
                    match raw.and_then(|r| finished.get(&r).cloned()) {
                        Some((state, records)) => SlurmTask { job: id.clone(), state, restarts: records.saturating_sub(1) },
                        None => SlurmTask { job: id.clone(), state: "unknown".into(), restarts: 0 },
                    }
                });
            (run, task)
        })
        .collect()
}

/// `squeue -h -t all -r -j JOBS -O …`: (array job, index) → (state, restart count). Empty if
/// squeue is missing or fails.
fn squeue(jobs: &[&str]) -> BTreeMap<(String, usize), (String, u32)> {
    let out = Command::new("squeue")
        .args(["-h", "-t", "all", "-r", "-j", &jobs.join(","), "-O", "JobID:|,ArrayJobID:|,ArrayTaskID:|,State:|,RestartCnt:|"])
        .output();
    let Some(out) = out.ok().filter(|o| o.status.success()) else { return BTreeMap::new() };
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|line| {
            let f: Vec<&str> = line.split('|').collect();
            let index = f.get(2)?.parse().ok()?;
            Some(((f.get(1)?.to_string(), index), (f.get(3)?.to_string(), f.get(4)?.parse().unwrap_or(0))))
        })
        .collect()
}

/// `sacct -c -P -n -o JobIDRaw,State`: raw job id → (last state, number of records; a requeue
/// writes one record). Empty if sacct is missing or fails.
fn sacct_completions() -> BTreeMap<String, (String, u32)> {
    let out = Command::new("sacct").args(["-c", "-P", "-n", "-o", "JobIDRaw,State"]).output();
    let Some(out) = out.ok().filter(|o| o.status.success()) else { return BTreeMap::new() };
    let mut m: BTreeMap<String, (String, u32)> = BTreeMap::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        if let Some((id, state)) = line.split_once('|') {
            let e = m.entry(id.to_string()).or_insert((String::new(), 0));
            e.0 = state.split('|').next().unwrap_or(state).to_string();
            e.1 += 1;
        }
    }
    m
}

/// Under Slurm, requeues this process's own job with `scontrol requeue` — the array task
/// `${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}` (never `$SLURM_JOB_ID` alone: for the last
/// array task it is the array's id and would requeue the whole array), or the plain job.
/// Returns the id requeued; `None` outside Slurm.
pub fn requeue_self() -> Result<Option<String>, SweepError> {
    let var = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
    let id = match (var("SLURM_ARRAY_JOB_ID"), var("SLURM_ARRAY_TASK_ID"), var("SLURM_JOB_ID")) {
        (Some(array), Some(task), _) => format!("{array}_{task}"),
        (_, _, Some(job)) => job,
        _ => return Ok(None),
    };
    let out = Command::new("scontrol").args(["requeue", &id]).output().map_err(|e| SweepError::Slurm {
        command: format!("scontrol requeue {id}"),
        reason: format!("{e} (is slurm-client installed?)"),
    })?;
    // Slurm sends SIGTERM to every process of the job as soon as the requeue is applied, and it
    // can reach `scontrol` before `scontrol` has exited: that death is the requeue's own doing.
    let killed_by_its_requeue = ExitStatusExt::signal(&out.status) == Some(signal_hook::consts::SIGTERM);
    if !out.status.success() && !killed_by_its_requeue {
        return Err(SweepError::Slurm {
            command: format!("scontrol requeue {id}"),
            reason: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        });
    }
    Ok(Some(id))
}
