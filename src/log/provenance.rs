//! Where a run came from: code revision, toolchain, simulator, host, start time, seed. Written as
//! the MCAP metadata record `provenance` (one key per field, plain string values).

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::time::SystemTime;

use super::naming::utc_iso8601;

/// Name of the MCAP metadata record holding the provenance.
pub const PROVENANCE_METADATA: &str = "provenance";

/// Provenance of one run; every field is a string so it maps 1:1 onto MCAP metadata.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Provenance {
    /// `git rev-parse HEAD` of the source the binary was built from ([`build_git`]), or "unknown".
    pub git_revision: String,
    /// "true" if the binary's inputs differed from that revision, "false" if not, "unknown" without git.
    pub git_dirty: String,
    /// Crate version (`CARGO_PKG_VERSION`).
    pub crate_version: String,
    /// `rustc -V` captured at build time (see [`rustc_version`]).
    pub rustc_version: String,
    /// MuJoCo version string, passed in by the caller (e.g. from `mj_versionString`).
    pub mujoco_version: String,
    /// Host name, or "unknown".
    pub host: String,
    /// Run start time, ISO 8601 UTC.
    pub start_time_utc: String,
    /// Root seed of the run.
    pub seed: String,
    /// Slurm's job identity when the run is a Slurm job (`slurm_job_id`, `slurm_array_job_id`,
    /// `slurm_array_task_id`, `slurm_restart_count`, `slurm_node`); empty otherwise.
    pub slurm: BTreeMap<String, String>,
}

/// The Slurm environment variables recorded in the provenance, by provenance key.
pub const SLURM_VARIABLES: [(&str, &str); 5] = [
    ("slurm_job_id", "SLURM_JOB_ID"),
    ("slurm_array_job_id", "SLURM_ARRAY_JOB_ID"),
    ("slurm_array_task_id", "SLURM_ARRAY_TASK_ID"),
    ("slurm_restart_count", "SLURM_RESTART_COUNT"),
    ("slurm_node", "SLURMD_NODENAME"),
];

/// The Slurm variables of this process's environment (see [`SLURM_VARIABLES`]); a job that
/// has never been requeued has no `SLURM_RESTART_COUNT`, recorded as "0".
pub fn slurm_environment() -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    if std::env::var_os("SLURM_JOB_ID").is_none() {
        return m;
    }
    for (key, var) in SLURM_VARIABLES {
        if let Ok(v) = std::env::var(var) {
            m.insert(key.to_string(), v);
        }
    }
    m.entry("slurm_restart_count".to_string()).or_insert_with(|| "0".to_string());
    m
}

/// The compiler version recorded at build time by `build_rustc_version.rs` (`DEOC_RUSTC_VERSION`),
/// or "unknown" if the build script did not set it.
pub fn rustc_version() -> String {
    option_env!("DEOC_RUSTC_VERSION").unwrap_or("unknown").to_string()
}

/// Runs `git -C dir args...`, returning trimmed stdout on success.
fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git").arg("-C").arg(dir).args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// Host name from the kernel, then `$HOSTNAME`, else "unknown".
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".to_string())
}

/// The source revision this binary was built from and whether its inputs differed from it
/// ("true"/"false"/"unknown"), recorded by `build.rs` at build time — not the checkout's state
/// at run time, which may have moved on since (a campaign runs a binary for days).
pub fn build_git() -> (String, String) {
    (
        option_env!("DEOC_BUILD_GIT_REVISION").unwrap_or("unknown").to_string(),
        option_env!("DEOC_BUILD_GIT_DIRTY").unwrap_or("unknown").to_string(),
    )
}

/// `git rev-parse HEAD` and whether `git status --porcelain` lists anything, of the checkout
/// `dir` as it is now ("unknown" without git).
pub fn checkout_git(dir: &Path) -> (String, String) {
    let revision = git(dir, &["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty = if revision == "unknown" {
        "unknown".to_string()
    } else {
        git(dir, &["status", "--porcelain"]).map_or_else(|| "unknown".to_string(), |s| (!s.is_empty()).to_string())
    };
    (revision, dirty)
}

impl Provenance {
    /// Collects the provenance now; the git revision is the binary's ([`build_git`]).
    pub fn collect(seed: u64, mujoco_version: &str) -> Provenance {
        Self::with_git(build_git(), seed, mujoco_version, SystemTime::now())
    }

    /// Like [`Provenance::collect`], with the git state of the checkout `src_dir` as it is now
    /// ([`checkout_git`]) and an explicit start time.
    pub fn collect_in(src_dir: &Path, seed: u64, mujoco_version: &str, start: SystemTime) -> Provenance {
        Self::with_git(checkout_git(src_dir), seed, mujoco_version, start)
    }

    /// The provenance with the given (revision, dirty) and start time.
    fn with_git((git_revision, git_dirty): (String, String), seed: u64, mujoco_version: &str, start: SystemTime) -> Provenance {
        Provenance {
            git_revision,
            git_dirty,
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            rustc_version: rustc_version(),
            mujoco_version: mujoco_version.to_string(),
            host: host_name(),
            start_time_utc: utc_iso8601(start),
            seed: seed.to_string(),
            slurm: slurm_environment(),
        }
    }

    /// The metadata map written to the MCAP file.
    pub fn to_metadata(&self) -> BTreeMap<String, String> {
        [
            ("git_revision", &self.git_revision),
            ("git_dirty", &self.git_dirty),
            ("crate_version", &self.crate_version),
            ("rustc_version", &self.rustc_version),
            ("mujoco_version", &self.mujoco_version),
            ("host", &self.host),
            ("start_time_utc", &self.start_time_utc),
            ("seed", &self.seed),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .chain(self.slurm.iter().map(|(k, v)| (k.clone(), v.clone())))
        .collect()
    }

    /// Reads a provenance back from its metadata map; missing keys become "unknown".
    pub fn from_metadata(m: &BTreeMap<String, String>) -> Provenance {
        let get = |k: &str| m.get(k).cloned().unwrap_or_else(|| "unknown".to_string());
        Provenance {
            git_revision: get("git_revision"),
            git_dirty: get("git_dirty"),
            crate_version: get("crate_version"),
            rustc_version: get("rustc_version"),
            mujoco_version: get("mujoco_version"),
            host: get("host"),
            start_time_utc: get("start_time_utc"),
            seed: get("seed"),
            slurm: m.iter().filter(|(k, _)| k.starts_with("slurm_")).map(|(k, v)| (k.clone(), v.clone())).collect(),
        }
    }
}
