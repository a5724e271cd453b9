//! Where the four-rooms options terminate (thesis Fig. 4.1, claim 4.1: "terminations concentrate
//! near the hallways"): per run, the mean β(s, o) over the options at the cells near a hallway
//! against the mean elsewhere, at the snapshot (`snapshot_after_episodes`, 1,000: before the goal
//! moves), summarised over runs as an IQM with a 95 % percentile-bootstrap CI.
//!
//! Decisions: a hallway is a free cell with walls on both sides along one axis (the four
//! doorways of the layout); "near" is a hallway and its free 4-neighbours (12 of the 104 cells).
//! β is averaged uniformly over those cells and the options, not weighted by visits: the tabular
//! β is defined everywhere, and visits depend on where the goal is.
use super::config::Algorithm;
use super::env::{GRID_SIZE, LAYOUT};
use super::experiment::{ExperimentResult, RunResult};
use crate::results::stats::{mean, Bootstrap, Estimate};

/// Whether the cell at (row, column) is free.
fn free(row: usize, col: usize) -> bool {
    LAYOUT.get(row).and_then(|r| r.as_bytes().get(col)).is_some_and(|&c| c != b'w')
}

/// The free cells as (row, column), in state order (row-major).
fn cells() -> Vec<(usize, usize)> {
    (0..GRID_SIZE).flat_map(|r| (0..GRID_SIZE).map(move |c| (r, c))).filter(|&(r, c)| free(r, c)).collect()
}

/// The hallway states: free cells walled on both sides along one axis.
pub fn hallway_states() -> Vec<usize> {
    let wall = |r: usize, c: usize| !free(r, c);
    cells()
        .iter()
        .enumerate()
        .filter(|(_, &(r, c))| (wall(r - 1, c) && wall(r + 1, c)) || (wall(r, c - 1) && wall(r, c + 1)))
        .map(|(s, _)| s)
        .collect()
}

/// The states near a hallway: the hallways and their free 4-neighbours, sorted.
pub fn near_hallway_states() -> Vec<usize> {
    let cells = cells();
    let hallways: Vec<(usize, usize)> = hallway_states().iter().map(|&s| cells[s]).collect();
    (0..cells.len()).filter(|&s| hallways.iter().any(|&(r, c)| cells[s].0.abs_diff(r) + cells[s].1.abs_diff(c) <= 1)).collect()
}

/// Mean β near the hallways, mean β elsewhere, and their ratio, of one `[option][state]` map
/// (`None` for an empty map; the ratio is `None` when β elsewhere is 0).
pub fn near_and_elsewhere(termination: &[Vec<f64>]) -> Option<(f64, f64, Option<f64>)> {
    let near = near_hallway_states();
    let (mut inside, mut outside) = (Vec::new(), Vec::new());
    for map in termination {
        for (s, &b) in map.iter().enumerate() {
            if near.binary_search(&s).is_ok() {
                inside.push(b);
            } else {
                outside.push(b);
            }
        }
    }
    if inside.is_empty() || outside.is_empty() {
        return None;
    }
    let (i, o) = (mean(&inside), mean(&outside));
    Some((i, o, (o > 0.0).then(|| i / o)))
}

/// One algorithm's row: runs, mean β near the hallways and elsewhere (means over runs), ratio.
#[derive(Debug, Clone, PartialEq)]
pub struct HallwayRow {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Runs with a snapshot.
    pub runs: usize,
    /// Mean over runs of the mean β near the hallways.
    pub near: f64,
    /// Mean over runs of the mean β elsewhere.
    pub elsewhere: f64,
    /// IQM over runs of the ratio, with its 95 % bootstrap CI (`None` if no run has one).
    pub ratio: Option<Estimate>,
}

/// The rows of every algorithm of `result` at the snapshot.
pub fn hallway_rows(result: &ExperimentResult) -> Vec<HallwayRow> {
    let bootstrap = Bootstrap { resamples: result.config.bootstrap_resamples, ..Bootstrap::default() };
    result
        .algorithms
        .iter()
        .filter_map(|a| {
            let per_run: Vec<(f64, f64, Option<f64>)> =
                a.runs.iter().filter_map(|r: &RunResult| near_and_elsewhere(&r.termination_at_snapshot)).collect();
            if per_run.is_empty() {
                return None;
            }
            let ratios: Vec<f64> = per_run.iter().filter_map(|p| p.2).collect();
            Some(HallwayRow {
                algorithm: a.algorithm,
                runs: per_run.len(),
                near: mean(&per_run.iter().map(|p| p.0).collect::<Vec<_>>()),
                elsewhere: mean(&per_run.iter().map(|p| p.1).collect::<Vec<_>>()),
                ratio: (!ratios.is_empty()).then(|| bootstrap.iqm(&format!("fourrooms/hallways/{}", a.algorithm.name()), &ratios)),
            })
        })
        .collect()
}

/// The rows as a Markdown table.
pub fn hallway_table(rows: &[HallwayRow], snapshot_after: usize) -> String {
    let mut s = format!(
        "Where the options terminate after {snapshot_after} episodes (Fig. 4.1): mean β(s, o) at the {} cells near a hallway and elsewhere (means over runs), and their ratio (IQM [95 % bootstrap CI over runs]):\n\n| algorithm | runs | β near hallways | β elsewhere | ratio |\n|---|---|---|---|---|\n",
        near_hallway_states().len()
    );
    for r in rows {
        let ratio = r.ratio.as_ref().map_or("—".to_string(), |e| format!("{:.2} [{:.2}, {:.2}]", e.point, e.lo, e.hi));
        s += &format!("| {} | {} | {:.3} | {:.3} | {ratio} |\n", r.algorithm.name().to_uppercase(), r.runs, r.near, r.elsewhere);
    }
    s
}
