//! Runs side by side: the training steps/s of one run alone and of N identical runs at once (each
//! its own process, as a local sweep runs them), alternating rounds in one invocation, so that
//! the ratio "each of N at once / alone" is measured under the same machine load.
use super::train::TrainMeasurement;
use std::path::Path;
use std::process::{Child, Command, Stdio};

/// One round's numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct ParallelRound {
    /// Steps/s of the run alone.
    pub alone: f64,
    /// Steps/s of each run when N ran at once.
    pub together: Vec<f64>,
}

fn spawn(exe: &Path, task: &str, algo: &str, iterations: u64) -> std::io::Result<Child> {
    Command::new(exe)
        .args(["bench", "train-one", task, algo, &iterations.to_string()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
}

fn collect(child: Child) -> Result<f64, Box<dyn std::error::Error>> {
    let out = child.wait_with_output()?;
    if !out.status.success() {
        return Err(format!("bench train-one failed: {}", String::from_utf8_lossy(&out.stderr)).into());
    }
    Ok(serde_json::from_slice::<TrainMeasurement>(&out.stdout)?.steps_per_s)
}

/// `rounds` rounds of: the run alone, then `n` copies at once.
pub fn measure(
    exe: &Path,
    task: &str,
    algo: &str,
    iterations: u64,
    n: usize,
    rounds: usize,
) -> Result<Vec<ParallelRound>, Box<dyn std::error::Error>> {
    let mut out = Vec::new();
    for _ in 0..rounds.max(1) {
        let alone = collect(spawn(exe, task, algo, iterations)?)?;
        let children: Vec<Child> = (0..n).map(|_| spawn(exe, task, algo, iterations)).collect::<Result<_, _>>()?;
        let together = children.into_iter().map(collect).collect::<Result<Vec<_>, _>>()?;
        out.push(ParallelRound { alone, together });
    }
    Ok(out)
}

/// The table: per round, alone, each of the N, and the ratio of their mean to alone; then the
/// median ratio over rounds.
pub fn table(task: &str, algo: &str, n: usize, rounds: &[ParallelRound]) -> String {
    let mut s = format!("task: {task}, {algo}, {n} runs at once vs one alone (steps/s, whole iterations)\n\n| round | alone | each of {n} at once | mean / alone | min / alone |\n|---|---|---|---|---|\n");
    let mut ratios = Vec::new();
    for (i, r) in rounds.iter().enumerate() {
        let mean = r.together.iter().sum::<f64>() / r.together.len().max(1) as f64;
        let min = r.together.iter().copied().fold(f64::INFINITY, f64::min);
        ratios.push(mean / r.alone);
        let each: Vec<String> = r.together.iter().map(|v| format!("{v:.0}")).collect();
        s += &format!("| {} | {:.0} | {} | {:.3} | {:.3} |\n", i + 1, r.alone, each.join(" / "), mean / r.alone, min / r.alone);
    }
    ratios.sort_by(f64::total_cmp);
    if let Some(m) = ratios.get(ratios.len() / 2) {
        s += &format!("\nmedian over rounds of (mean of {n} at once) / alone: {m:.3}\n");
    }
    s
}
