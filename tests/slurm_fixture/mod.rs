//! A real single-node Slurm for tests: `scripts/slurm-local up` in a fresh temporary folder
//! (its own ports, state and logs, so test binaries and tests run side by side), `down` on drop.
//! Helpers submit batch scripts, poll `squeue` (never `sbatch --wait`) and read `sacct -c`.
//!
//! Decisions the spec left open:
//! - Skipped (print `SKIPPED: <reason>`) only where Slurm is not installed or we are not root;
//!   with `CI` or `DEOC_REQUIRE_SLURM=1` set, that is a failure instead, and a Slurm that is
//!   installed but does not start is always a failure (with the daemons' log tails).
//! - One cluster per [`LocalSlurm`], 4 CPUs by default (one-CPU tasks of a 4-task array run at once).
//! - The folder is removed on drop, except after a panic (its path is printed, logs inside) until
//!   the next fixture start, which also stops the clusters of test processes that were killed.
#![allow(dead_code)]

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Why a Slurm test did not run (printed as `SKIPPED: <reason>`).
#[derive(Debug)]
pub struct Skip(pub String);

/// A running slurmctld + slurmd started by `scripts/slurm-local`, stopped on drop.
pub struct LocalSlurm {
    dir: PathBuf,
    conf: PathBuf,
}

/// One job (or array task) as `squeue` reports it.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskState {
    /// The raw job id (`%A`; for an array task its own id, which `sacct -c` uses).
    pub job_id: u64,
    /// The array's job id (equal to `job_id` for a plain job).
    pub array_job_id: u64,
    /// `SLURM_ARRAY_TASK_ID`, `None` for a plain job.
    pub array_task_id: Option<u32>,
    /// `PENDING`, `RUNNING`, `COMPLETING`, `COMPLETED`, `FAILED`, `TIMEOUT`, …
    pub state: String,
    /// How often it was requeued (`SLURM_RESTART_COUNT` of its next start).
    pub restarts: u32,
    /// Why it waits (`None`, `BeginTime`, `Resources`, …).
    pub reason: String,
}

/// One record of the jobcomp file (`sacct -c`): a requeue writes one, the end another.
#[derive(Debug, Clone, PartialEq)]
pub struct JobRecord {
    /// The raw job id (sacct -c knows no array ids: map them with [`TaskState::job_id`]).
    pub job_id: u64,
    /// `COMPLETED`, `FAILED`, `TIMEOUT`, … or `PENDING` for the record a requeue writes.
    pub state: String,
    /// `exit:signal`, e.g. `0:0`.
    pub exit_code: String,
}

/// States after which a job does not run again (a requeued job goes back to `PENDING`).
pub const FINAL_STATES: [&str; 9] =
    ["COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "NODE_FAIL", "PREEMPTED", "OUT_OF_MEMORY", "BOOT_FAIL", "DEADLINE"];

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/slurm-local");
/// `scripts/slurm-local` exit codes that mean "cannot run here" rather than "broken".
const EXIT_NOT_INSTALLED: i32 = 3;
const EXIT_NOT_ROOT: i32 = 4;

/// Starts a Slurm, or prints `SKIPPED: <reason>` and returns `None`: `let Some(slurm) = start_or_skip() else { return };`.
pub fn start_or_skip() -> Option<LocalSlurm> {
    match LocalSlurm::start() {
        Ok(slurm) => Some(slurm),
        Err(Skip(reason)) => {
            println!("SKIPPED: {reason}");
            None
        }
    }
}

fn skipping_allowed() -> bool {
    let set = |k: &str| std::env::var(k).map(|v| !v.is_empty() && v != "0" && v != "false").unwrap_or(false);
    !(set("CI") || set("DEOC_REQUIRE_SLURM"))
}

/// stdout and stderr of a finished command, for messages.
pub fn output_text(out: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr))
}

/// Runs `scripts/slurm-local CMD --dir DIR EXTRA…` (the one implementation of starting and stopping).
pub fn slurm_local(cmd: &str, dir: &Path, extra: &[&str]) -> Output {
    Command::new("bash")
        .arg(SCRIPT)
        .arg(cmd)
        .arg("--dir")
        .arg(dir)
        .args(extra)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {SCRIPT}: {e}"))
}

/// True if /proc/PID exists and is not a zombie.
pub fn pid_alive(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .map(|s| s.rsplit_once(") ").map(|(_, rest)| !rest.starts_with('Z')).unwrap_or(false))
        .unwrap_or(false)
}

/// Where the fixture's folders go: the temp dir, or /tmp if that path is long (unix socket
/// paths under it are limited to 108 bytes).
fn base_dir() -> PathBuf {
    if std::env::temp_dir().as_os_str().len() > 40 {
        PathBuf::from("/tmp")
    } else {
        std::env::temp_dir()
    }
}

/// Stops the clusters of test processes that died without dropping their fixture (killed
/// `cargo test`): folders `deoc-slurm-<pid>-<n>` whose pid is gone. Only their pid files' daemons.
fn stop_orphans() {
    let Ok(entries) = std::fs::read_dir(base_dir()) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(owner) = name.strip_prefix("deoc-slurm-").and_then(|r| r.split('-').next()).and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if owner != std::process::id() && !pid_alive(owner) && entry.path().join(".slurm-local").exists() {
            eprintln!("stopping the Slurm of dead test process {owner} in {}", entry.path().display());
            slurm_local("down", &entry.path(), &[]);
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

/// A fresh folder name `deoc-slurm-<pid>-<n>` (short: see [`base_dir`]).
pub fn fresh_dir() -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let base = base_dir();
    loop {
        let dir = base.join(format!("deoc-slurm-{}-{}", std::process::id(), N.fetch_add(1, Ordering::SeqCst)));
        if !dir.exists() {
            return dir;
        }
    }
}

impl LocalSlurm {
    /// A fresh cluster with 4 CPUs (see [`LocalSlurm::start_with_cpus`]).
    pub fn start() -> Result<LocalSlurm, Skip> {
        Self::start_with_cpus(4)
    }

    /// A fresh cluster whose node declares `cpus` CPUs; `Err(Skip)` only where Slurm cannot run here.
    pub fn start_with_cpus(cpus: u32) -> Result<LocalSlurm, Skip> {
        static ORPHANS: std::sync::Once = std::sync::Once::new();
        ORPHANS.call_once(stop_orphans);
        let dir = fresh_dir();
        let out = slurm_local("up", &dir, &["--cpus", &cpus.to_string()]);
        match out.status.code() {
            Some(0) => {}
            Some(code @ (EXIT_NOT_INSTALLED | EXIT_NOT_ROOT)) => {
                let _ = std::fs::remove_dir_all(&dir);
                let reason = String::from_utf8_lossy(&out.stderr).trim().to_string();
                if skipping_allowed() {
                    return Err(Skip(reason));
                }
                panic!("Slurm is required here (CI or DEOC_REQUIRE_SLURM is set) but cannot run (exit {code}): {reason}");
            }
            _ => panic!("scripts/slurm-local up failed ({}); its output:\n{}", out.status, output_text(&out)),
        }
        let stdout = String::from_utf8_lossy(&out.stdout);
        let conf = stdout
            .lines()
            .find_map(|l| l.strip_prefix("export SLURM_CONF="))
            .map(PathBuf::from)
            .unwrap_or_else(|| panic!("scripts/slurm-local up printed no `export SLURM_CONF=` line:\n{}", output_text(&out)));
        let slurm = LocalSlurm { dir, conf };
        std::fs::create_dir_all(slurm.work_dir()).expect("work folder");
        Ok(slurm)
    }

    /// The cluster's folder (etc/, state/, spool/, run/, log/, work/).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The pid in `run/<daemon>.pid` (`slurmctld` or `slurmd`).
    pub fn daemon_pid(&self, daemon: &str) -> Option<u32> {
        std::fs::read_to_string(self.dir.join("run").join(format!("{daemon}.pid"))).ok()?.trim().parse().ok()
    }

    /// A folder for the test's scripts and the jobs' output (`dir/work`).
    pub fn work_dir(&self) -> PathBuf {
        self.dir.join("work")
    }

    /// The `slurm.conf` every client command needs in `SLURM_CONF`.
    pub fn conf(&self) -> &Path {
        &self.conf
    }

    /// The jobcomp file (`sacct -c` reads it).
    pub fn jobcomp_file(&self) -> PathBuf {
        self.dir.join("log/jobcomp.txt")
    }

    /// Environment for a child command that talks to this cluster.
    pub fn env(&self) -> Vec<(OsString, OsString)> {
        vec![("SLURM_CONF".into(), self.conf.clone().into_os_string())]
    }

    /// `program` set up for this cluster: `SLURM_CONF` set, inherited `SLURM_*`/`SBATCH_*`/`SQUEUE_*`
    /// variables (an outer allocation, user defaults) removed.
    pub fn command(&self, program: &str) -> Command {
        let mut cmd = Command::new(program);
        for (key, _) in std::env::vars_os() {
            let k = key.to_string_lossy();
            if k.starts_with("SLURM_") || k.starts_with("SBATCH_") || k.starts_with("SQUEUE_") || k.starts_with("SACCT_") {
                cmd.env_remove(&key);
            }
        }
        cmd.envs(self.env());
        cmd
    }

    /// Runs a client command; panics with its output (and the daemons' log tails) if it fails.
    pub fn run(&self, program: &str, args: &[&str]) -> String {
        let out = self.command(program).args(args).output().unwrap_or_else(|e| panic!("cannot run {program}: {e}"));
        if !out.status.success() {
            panic!("`{program} {}` failed ({}):\n{}\n{}", args.join(" "), out.status, output_text(&out), self.log_tails());
        }
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// Writes an executable script `work/<name>` and returns its path.
    pub fn write_script(&self, name: &str, body: &str) -> PathBuf {
        use std::os::unix::fs::PermissionsExt;
        let path = self.work_dir().join(name);
        std::fs::write(&path, body).expect("write script");
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).expect("chmod script");
        path
    }

    /// `sbatch --parsable --chdir work/ ARGS SCRIPT`; returns the (array) job id.
    pub fn sbatch(&self, script: &Path, args: &[&str]) -> u64 {
        let work = self.work_dir();
        let mut all = vec!["--parsable", "--chdir", work.to_str().expect("utf-8 path")];
        all.extend_from_slice(args);
        all.push(script.to_str().expect("utf-8 path"));
        let out = self.run("sbatch", &all);
        // `--parsable` prints `ID` or `ID;CLUSTER`
        out.trim().split(';').next().and_then(|id| id.parse().ok()).unwrap_or_else(|| panic!("sbatch printed no job id: {out:?}"))
    }

    /// Every task of `job` (pending array tasks expanded), from `squeue -h -t all -r -O …`;
    /// empty once Slurm forgot the job (MinJobAge=300 s after it ended).
    pub fn tasks(&self, job: u64) -> Vec<TaskState> {
        let out = self
            .command("squeue")
            .args([
                "-h",
                "-t",
                "all",
                "-r",
                "-j",
                &job.to_string(),
                "-O",
                "JobID:|,ArrayJobID:|,ArrayTaskID:|,State:|,RestartCnt:|,Reason:|",
            ])
            .output()
            .expect("run squeue");
        if !out.status.success() {
            let text = output_text(&out);
            if text.contains("Invalid job id") {
                return Vec::new();
            }
            panic!("squeue failed: {text}\n{}", self.log_tails());
        }
        let mut tasks: Vec<TaskState> =
            String::from_utf8_lossy(&out.stdout).lines().filter(|l| !l.trim().is_empty()).map(parse_squeue_line).collect();
        tasks.sort_by_key(|t| (t.array_task_id, t.job_id));
        tasks
    }

    /// Polls `squeue` every 200 ms until `done(tasks)`; panics after `timeout` with the last answer.
    pub fn wait_for(&self, job: u64, timeout: Duration, what: &str, done: impl Fn(&[TaskState]) -> bool) -> Vec<TaskState> {
        let start = Instant::now();
        loop {
            let tasks = self.tasks(job);
            if done(&tasks) {
                return tasks;
            }
            if start.elapsed() > timeout {
                panic!("job {job}: not {what} after {timeout:?}; squeue says {tasks:#?}\n{}", self.log_tails());
            }
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    /// Waits until every task of `job` is in a final state (see [`FINAL_STATES`]).
    pub fn wait_done(&self, job: u64, timeout: Duration) -> Vec<TaskState> {
        self.wait_for(job, timeout, "finished", |tasks| !tasks.is_empty() && tasks.iter().all(|t| FINAL_STATES.contains(&t.state.as_str())))
    }

    /// Every record of the jobcomp file, in order, from `sacct -c -P -n -o JobIDRaw,State,ExitCode`.
    pub fn jobcomp(&self) -> Vec<JobRecord> {
        // sacct -c warns "Unknown type ArrayJobId" on stderr for every array record: harmless.
        let out = self.command("sacct").args(["-c", "-P", "-n", "-o", "JobIDRaw,State,ExitCode"]).output().expect("run sacct");
        assert!(out.status.success(), "sacct -c failed: {}", output_text(&out));
        String::from_utf8_lossy(&out.stdout).lines().filter(|l| !l.trim().is_empty()).map(parse_sacct_line).collect()
    }

    /// The jobcomp records of one raw job id, in order (requeues first, the end last).
    pub fn jobcomp_of(&self, job_id: u64) -> Vec<JobRecord> {
        self.jobcomp().into_iter().filter(|r| r.job_id == job_id).collect()
    }

    /// The last lines of the daemons' logs, for failure messages.
    pub fn log_tails(&self) -> String {
        let mut text = String::new();
        for name in ["slurmctld.log", "slurmd.log"] {
            let path = self.dir.join("log").join(name);
            let content = std::fs::read_to_string(&path).unwrap_or_default();
            let lines: Vec<&str> = content.lines().collect();
            text += &format!("---- last lines of {}\n{}\n", path.display(), lines[lines.len().saturating_sub(20)..].join("\n"));
        }
        text
    }
}

fn parse_squeue_line(line: &str) -> TaskState {
    let f: Vec<&str> = line.split('|').collect();
    fn field<T: std::str::FromStr>(line: &str, f: &[&str], i: usize) -> T {
        f.get(i)
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("unexpected squeue line {line:?} (want JobID|ArrayJobID|ArrayTaskID|State|RestartCnt|Reason|)"))
    }
    TaskState {
        job_id: field(line, &f, 0),
        array_job_id: field(line, &f, 1),
        array_task_id: if f.get(2) == Some(&"N/A") { None } else { Some(field(line, &f, 2)) },
        state: field(line, &f, 3),
        restarts: field(line, &f, 4),
        reason: field(line, &f, 5),
    }
}

fn parse_sacct_line(line: &str) -> JobRecord {
    let f: Vec<&str> = line.split('|').collect();
    assert!(f.len() >= 3, "unexpected sacct -c line {line:?} (want JobIDRaw|State|ExitCode)");
    JobRecord {
        job_id: f[0].parse().unwrap_or_else(|_| panic!("unexpected job id in sacct -c line {line:?}")),
        state: f[1].to_string(),
        exit_code: f[2].to_string(),
    }
}

impl Drop for LocalSlurm {
    fn drop(&mut self) {
        let out = slurm_local("down", &self.dir, &[]);
        if !out.status.success() {
            eprintln!("scripts/slurm-local down failed: {}", output_text(&out));
        }
        if std::thread::panicking() {
            eprintln!("kept the Slurm folder {} (logs in log/, job output in work/)", self.dir.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}
