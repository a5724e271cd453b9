//! One run's folder in a sweep, `<out>/<experiment>/<run>/`: its MCAP parts and checkpoints
//! (written by `train`), `stderr.log`, and three small files of its own:
//! - `run.lock`: held while a process runs the run (JSON with pid, host, start time, Slurm job,
//!   and the holder's boot id and start time in clock ticks after boot; written whole and
//!   hard-linked into place, so it never exists half-written; the file system must support hard
//!   links, as local disks, NFS, Lustre and GPFS do). A lock whose process is gone is stale and
//!   is taken over: same host, and no such pid, or a zombie, or a pid now held by another
//!   process (another boot, or another start time — any program, `mujoco-train` too: after a
//!   restart a run of another sweep may well get the pid); a lock of an older version without
//!   boot id and start time is live only while its pid runs `sweep exec … --run <this run>`.
//! - `progress.json`: rewritten after every iteration (steps done, last return).
//! - `status.json`: how the last process ended (`done`, `interrupted`, `failed` with its error,
//!   `no_space` with the error of a full disk).
//!
//! The run's state follows from these: running (live lock), done, failed, resumable (a
//! checkpoint to continue from; also after a full disk), pending (nothing yet).
use super::error::SweepError;
use crate::checkpoint;
use crate::log::naming::utc_iso8601;
use serde::{Deserialize, Serialize};
use std::fs::OpenOptions;
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// The five states of a run in `sweep status`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunState {
    /// Finished its budget.
    Done,
    /// A live process holds its lock.
    Running,
    /// Stopped or killed: continues from its checkpoint when run again.
    Resumable,
    /// Its last process failed (see the error); run again with `--retry-failed`.
    Failed,
    /// Not started.
    Pending,
}

impl RunState {
    /// The state's word.
    pub fn as_str(self) -> &'static str {
        match self {
            RunState::Done => "done",
            RunState::Running => "running",
            RunState::Resumable => "resumable",
            RunState::Failed => "failed",
            RunState::Pending => "pending",
        }
    }
}

/// `status.json`'s `state` of a run whose last process failed.
pub const END_FAILED: &str = "failed";

/// `status.json`'s `state` of a run stopped by a full disk (resumable).
pub const END_NO_SPACE: &str = "no_space";

/// The last non-empty line of `text`, trimmed ("" if none).
pub fn last_line(text: &str) -> String {
    text.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("").trim().to_string()
}

/// Contents of `run.lock`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LockInfo {
    /// The holder's pid.
    pub pid: u32,
    /// The holder's host.
    pub host: String,
    /// When it took the lock.
    pub started_utc: String,
    /// `SLURM_JOB_ID` of the holder, if any.
    pub slurm_job_id: Option<String>,
    /// The holder's boot (`/proc/sys/kernel/random/boot_id`); absent in locks of older versions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boot_id: Option<String>,
    /// The holder's start in clock ticks after boot (`/proc/<pid>/stat` field 22): with
    /// `boot_id`, the process itself rather than whichever process has its pid now.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_ticks: Option<u64>,
}

/// Contents of `status.json`: how the last process of the run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EndStatus {
    /// `done`, `interrupted`, `failed` ([`END_FAILED`]) or `no_space` ([`END_NO_SPACE`]).
    pub state: String,
    /// The process's exit code.
    pub exit_code: i32,
    /// The error (failed) or what stopped it (interrupted).
    pub message: String,
    /// Iterations done.
    pub iterations: u64,
    /// Steps done.
    pub global_step: u64,
    /// Mean return of the last iteration that finished an episode.
    pub last_return_mean: Option<f64>,
    /// When.
    pub updated_utc: String,
    /// `SLURM_JOB_ID` of the process (the raw id `sacct -c` knows), if under Slurm.
    #[serde(default)]
    pub slurm_job_id: Option<String>,
}

/// Contents of `progress.json` (written by `train` after every iteration).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ProgressInfo {
    /// Iterations done.
    pub iteration: u64,
    /// Steps done.
    pub global_step: u64,
    /// The budget.
    pub total_steps: u64,
    /// Mean return of the last iteration that finished an episode.
    pub last_return_mean: Option<f64>,
}

/// What `sweep status` shows of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct FolderState {
    /// The state.
    pub state: RunState,
    /// Steps done (from the progress file or the checkpoint).
    pub steps: u64,
    /// Mean return of the last iteration that finished an episode.
    pub last_return_mean: Option<f64>,
    /// For failed runs, and runs stopped by a full disk: the error's last line.
    pub error: Option<String>,
    /// For running runs: the lock holder.
    pub holder: Option<LockInfo>,
}

/// The host name (as in the provenance).
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname").map(|s| s.trim().to_string()).unwrap_or_else(|_| "unknown".into())
}

/// This boot's id, if the kernel tells it.
fn boot_id() -> Option<String> {
    std::fs::read_to_string("/proc/sys/kernel/random/boot_id").ok().map(|s| s.trim().to_string()).filter(|s| !s.is_empty())
}

/// The state letter and the start (clock ticks after boot) of process `pid`, if it exists.
fn process_stat(pid: u32) -> Option<(String, u64)> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The fields after the parenthesised command name: 3 (state) … 22 (start time).
    let rest: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    Some((rest.first()?.to_string(), rest.get(19)?.parse().ok()?))
}

/// Whether the process that wrote `info` (a lock of this host) still runs. With the lock's boot
/// id and start ticks: only that very process, not another that has its pid now. A lock of an
/// older version names only a pid: that pid must run `sweep exec … --run <run>`.
fn holder_alive(info: &LockInfo, run: &str) -> bool {
    let Some((state, start)) = process_stat(info.pid) else { return false };
    if state == "Z" || state == "X" {
        return false;
    }
    if let (Some(boot), Some(ticks)) = (&info.boot_id, info.start_ticks) {
        return boot_id().as_deref() == Some(boot.as_str()) && start == ticks;
    }
    if info.pid == std::process::id() {
        return true;
    }
    let Ok(cmdline) = std::fs::read(format!("/proc/{}/cmdline", info.pid)) else { return false };
    let args: Vec<&[u8]> = cmdline.split(|&b| b == 0).collect();
    let runs_it = args.windows(2).any(|w| w[0] == b"--run" && w[1] == run.as_bytes());
    args.windows(2).any(|w| w == [b"sweep".as_slice(), b"exec".as_slice()]) && runs_it
}

/// The holder named by a lock file's bytes if it is live; a lock of another host cannot be
/// checked from here and counts as live.
fn live_holder(lock: &[u8], run: &str) -> Option<LockInfo> {
    let info: LockInfo = serde_json::from_slice(lock).ok()?;
    (info.host != host_name() || holder_alive(&info, run)).then_some(info)
}

/// A held lock; released (the file removed) when dropped.
#[derive(Debug)]
pub struct RunLock {
    path: PathBuf,
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The folder of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFolder {
    /// The folder.
    pub dir: PathBuf,
    /// The run's name.
    pub name: String,
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Option<T> {
    std::fs::read(path).ok().and_then(|b| serde_json::from_slice(&b).ok())
}

impl RunFolder {
    /// The folder of run `name` in the sweep folder `sweep_dir`.
    pub fn new(sweep_dir: &Path, name: &str) -> RunFolder {
        RunFolder { dir: sweep_dir.join(name), name: name.to_string() }
    }
    /// `run.lock`.
    pub fn lock_path(&self) -> PathBuf {
        self.dir.join("run.lock")
    }
    /// `status.json`.
    pub fn status_path(&self) -> PathBuf {
        self.dir.join("status.json")
    }
    /// `progress.json`.
    pub fn progress_path(&self) -> PathBuf {
        self.dir.join("progress.json")
    }
    /// `stderr.log`.
    pub fn stderr_path(&self) -> PathBuf {
        self.dir.join("stderr.log")
    }

    /// The live holder of the lock, if any (stale locks count as none).
    pub fn lock_holder(&self) -> Option<LockInfo> {
        live_holder(&std::fs::read(self.lock_path()).ok()?, &self.name)
    }

    /// Takes the run's lock, taking over a stale one; `Locked` if a live process holds it.
    ///
    /// The lock appears whole: it is written to a file of this process and hard-linked into
    /// place (`link` fails if the lock exists), so a racing process never reads a half-written
    /// lock. A stale lock is moved aside and checked to be the one judged stale; if another
    /// process took the lock in between, it is put back and this one is refused.
    pub fn lock(&self) -> Result<RunLock, SweepError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| SweepError::Io { path, source }
        };
        std::fs::create_dir_all(&self.dir).map_err(io(&self.dir))?;
        let path = self.lock_path();
        let info = LockInfo {
            pid: std::process::id(),
            host: host_name(),
            started_utc: utc_iso8601(SystemTime::now()),
            slurm_job_id: std::env::var("SLURM_JOB_ID").ok(),
            boot_id: boot_id(),
            start_ticks: process_stat(std::process::id()).map(|(_, start)| start),
        };
        let mine = self.dir.join(format!("run.lock.{}.tmp", std::process::id()));
        let written = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .open(&mine)
            .and_then(|mut f| f.write_all(serde_json::to_string(&info).expect("plain struct").as_bytes()).and_then(|_| f.sync_all()));
        let taken = written.map_err(io(&mine)).and_then(|_| self.link_lock(&mine, &path));
        let _ = std::fs::remove_file(&mine);
        taken
    }

    /// Links the written lock `mine` to `path`, taking over a stale lock (up to three tries).
    fn link_lock(&self, mine: &Path, path: &Path) -> Result<RunLock, SweepError> {
        let locked = |holder: Option<LockInfo>| {
            let h = holder.unwrap_or(LockInfo {
                pid: 0,
                host: "unknown".into(),
                started_utc: String::new(),
                slurm_job_id: None,
                boot_id: None,
                start_ticks: None,
            });
            SweepError::Locked { run: self.name.clone(), pid: h.pid, host: h.host, lock: path.to_path_buf() }
        };
        for _ in 0..3 {
            match std::fs::hard_link(mine, path) {
                Ok(()) => return Ok(RunLock { path: path.to_path_buf() }),
                Err(e) if e.kind() == ErrorKind::AlreadyExists => {
                    let judged = std::fs::read(path).ok();
                    if let Some(holder) = judged.as_deref().and_then(|b| live_holder(b, &self.name)) {
                        return Err(locked(Some(holder)));
                    }
                    // Stale (or unreadable): move it aside so that only one of several racing
                    // processes wins the next link.
                    let aside = self.dir.join(format!("run.lock.stale-{}", std::process::id()));
                    if std::fs::rename(path, &aside).is_ok() {
                        let moved = std::fs::read(&aside).ok();
                        if moved != judged {
                            // A live lock, taken since we looked: give it back.
                            let _ = std::fs::hard_link(&aside, path);
                            let _ = std::fs::remove_file(&aside);
                            return Err(locked(moved.and_then(|b| serde_json::from_slice(&b).ok())));
                        }
                        let _ = std::fs::remove_file(&aside);
                    }
                }
                Err(source) => return Err(SweepError::Io { path: path.to_path_buf(), source }),
            }
        }
        Err(locked(self.lock_holder()))
    }

    /// Records how this process ended the run.
    pub fn write_status(&self, status: &EndStatus) -> Result<(), SweepError> {
        let path = self.status_path();
        let tmp = self.dir.join("status.json.tmp");
        std::fs::write(&tmp, serde_json::to_string_pretty(status).expect("plain struct"))
            .and_then(|_| std::fs::rename(&tmp, &path))
            .map_err(|source| {
                // A full disk: leave no stray temporary file behind.
                let _ = std::fs::remove_file(&tmp);
                SweepError::Io { path, source }
            })
    }

    /// How the last process ended the run, if one did.
    pub fn end_status(&self) -> Option<EndStatus> {
        read_json(&self.status_path())
    }

    /// The latest checkpoint's header, if the folder has a readable one.
    pub fn checkpoint_header(&self) -> Option<checkpoint::CheckpointHeader> {
        let stem = checkpoint::find_run_stem(&self.dir).ok()?;
        checkpoint::read_header_file(&checkpoint::checkpoint_path(&self.dir, &stem))
            .or_else(|_| checkpoint::read_header_file(&checkpoint::previous_path(&self.dir, &stem)))
            .ok()
    }

    /// The run's state and numbers for `sweep status`.
    pub fn state(&self) -> FolderState {
        let progress: Option<ProgressInfo> = read_json(&self.progress_path());
        let header = self.checkpoint_header();
        let end = self.end_status();
        let steps = progress.as_ref().map(|p| p.global_step).max(header.as_ref().map(|h| h.global_step)).unwrap_or(0);
        let last_return_mean = progress.as_ref().and_then(|p| p.last_return_mean).or(header.as_ref().and_then(|h| h.last_return_mean));
        let mut s = FolderState { state: RunState::Pending, steps, last_return_mean, error: None, holder: None };
        if let Some(holder) = self.lock_holder() {
            s.state = RunState::Running;
            s.holder = Some(holder);
        } else if header.as_ref().is_some_and(|h| h.done) {
            s.state = RunState::Done;
        } else if end.as_ref().is_some_and(|e| e.state == END_FAILED) {
            s.state = RunState::Failed;
            s.error = end.map(|e| last_line(&e.message));
        } else if header.is_some() {
            s.state = RunState::Resumable;
            // Stopped by a full disk: say so (it resumes once space is free).
            s.error = end.filter(|e| e.state == END_NO_SPACE).map(|e| last_line(&e.message));
        }
        s
    }
}
