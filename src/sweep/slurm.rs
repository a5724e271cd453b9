//! Slurm job arrays (experiments.md "Facts about the user's world").
use super::error::SweepError;
use std::process::Command;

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
    let out = Command::new("scontrol").args(["requeue", &id]).output().map_err(|e| SweepError::Slurm { command: format!("scontrol requeue {id}"), reason: format!("{e} (is slurm-client installed?)") })?;
    if !out.status.success() {
        return Err(SweepError::Slurm { command: format!("scontrol requeue {id}"), reason: String::from_utf8_lossy(&out.stderr).trim().to_string() });
    }
    Ok(Some(id))
}
