//! `sweep status`: one row per run — its state (done / running / resumable / failed / pending),
//! steps done, last return, the failure's last error line, and its Slurm state when the sweep
//! was submitted as arrays (`squeue`, then `sacct -c` for jobs squeue has forgotten).
use super::folder::{RunFolder, RunState};
use super::plan::RunPlan;
use super::slurm::{self, SlurmTask};
use serde_json::json;
use std::collections::BTreeMap;
use std::path::Path;

/// One run's row.
#[derive(Debug, Clone, PartialEq)]
pub struct StatusRow {
    /// The run's folder name.
    pub run: String,
    /// Task.
    pub task: String,
    /// Algorithm.
    pub algo: String,
    /// Seed.
    pub seed: u64,
    /// State.
    pub state: RunState,
    /// Steps done.
    pub steps: u64,
    /// The budget.
    pub total_steps: u64,
    /// Mean return of the last iteration that finished an episode.
    pub last_return_mean: Option<f64>,
    /// For failed runs: the error's last line.
    pub error: Option<String>,
    /// The Slurm array task that last ran or will run it, if submitted.
    pub slurm: Option<SlurmTask>,
}

/// The rows of every run of `plans` in `sweep_dir`.
pub fn status_rows(plans: &[RunPlan], sweep_dir: &Path) -> Vec<StatusRow> {
    let slurm_states = slurm::task_states(sweep_dir);
    plans
        .iter()
        .map(|p| {
            let st = RunFolder::new(sweep_dir, &p.name).state();
            StatusRow {
                run: p.name.clone(),
                task: p.task.clone(),
                algo: p.algo.as_str().to_string(),
                seed: p.seed,
                state: st.state,
                steps: st.steps,
                total_steps: p.cfg.total_steps,
                last_return_mean: st.last_return_mean,
                error: st.error,
                slurm: slurm_states.get(&p.name).cloned(),
            }
        })
        .collect()
}

/// The rows as a JSON array (`--json`): `run`, `task`, `algo`, `seed`, `state`, `steps`,
/// `total_steps`, `last_return`, `error`, and `slurm` (`job`, `state`, `restarts`) or null.
pub fn to_json(rows: &[StatusRow]) -> serde_json::Value {
    serde_json::Value::Array(
        rows.iter()
            .map(|r| {
                json!({
                    "run": r.run, "task": r.task, "algo": r.algo, "seed": r.seed, "state": r.state.as_str(),
                    "steps": r.steps, "total_steps": r.total_steps, "last_return": r.last_return_mean, "error": r.error,
                    "slurm": r.slurm.as_ref().map(|s| json!({"job": s.job, "state": s.state, "restarts": s.restarts})),
                })
            })
            .collect(),
    )
}

/// The rows as a Markdown table, with a count per state under it.
pub fn to_table(rows: &[StatusRow]) -> String {
    let slurm = rows.iter().any(|r| r.slurm.is_some());
    let mut s = String::from("| run | state | steps | last return |");
    s += if slurm { " slurm |" } else { "" };
    s += " error |\n|---|---|---|---|";
    s += if slurm { "---|" } else { "" };
    s += "---|\n";
    for r in rows {
        let ret = r.last_return_mean.map_or("—".to_string(), |v| format!("{v:.1}"));
        let pct = 100.0 * r.steps as f64 / r.total_steps.max(1) as f64;
        s += &format!("| {} | {} | {}/{} ({pct:.0}%) | {ret} |", r.run, r.state.as_str(), r.steps, r.total_steps);
        if slurm {
            s += &r.slurm.as_ref().map_or(" — |".to_string(), |t| {
                format!(" {} {}{} |", t.job, t.state, if t.restarts > 0 { format!(" (requeued {}×)", t.restarts) } else { String::new() })
            });
        }
        s += &format!(" {} |\n", r.error.as_deref().unwrap_or(""));
    }
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for r in rows {
        *counts.entry(r.state.as_str()).or_default() += 1;
    }
    let order = ["done", "running", "resumable", "failed", "pending"];
    s += &format!(
        "\n{} runs: {}\n",
        rows.len(),
        order.iter().map(|k| format!("{} {k}", counts.get(k).unwrap_or(&0))).collect::<Vec<_>>().join(", ")
    );
    s
}
