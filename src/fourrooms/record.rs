//! Four-rooms results as the claims read them: the experiment's compact record (kept in
//! `results/fourrooms/`), and each run of a four-rooms log (full or compact) as a run of its own,
//! so that claims 4.1, 4.2a and 4.2b are judged like every other claim (groups, seeds, bootstrap).
//!
//! Decisions:
//! - The compact record is the experiment's log without the per-run termination maps and the
//!   tuning search: every run's steps per episode exact, its β near the hallways and elsewhere at
//!   the snapshot (`hallways::near_and_elsewhere`, the numbers claim 4.1 compares), the recovery
//!   statistics, the config and provenance; zstd like every compact record. 300 runs of each
//!   algorithm at 2,000 episodes: about 1.2 MB (the steps: 1.2 million numbers).
//! - A run read back is identified by its algorithm and its run index (its "seed" in the
//!   claims' tables: each run's RNG derives from the root seed, the algorithm and that index,
//!   `experiment::run_rng`); its experiment is [`EXPERIMENT`]; its episodes have the run's steps
//!   as lengths (return 0: the task has no return of its own) at cumulative steps; it is finished.
//! - The windows: steps before the move are the mean over the [`WINDOW`] (100) episodes before it
//!   (thesis: episodes 900–1000), after the move over the 100 from it (1000–1100), and the peak
//!   gap is searched in the `recovery::PEAK_EPISODES` (30) episodes from the move, as the
//!   four-rooms summary does. Windows cut short by the run's end or start are not used: the
//!   metric is undefined for that run.
use super::experiment::ExperimentResult;
use super::hallways::near_and_elsewhere;
use super::outputs::{write_run_log, LogDetail};
use super::recovery::RecoveryStats;
use crate::log::messages::{EpisodeRecord, Event, EventKind};
use crate::log::LogError;
use crate::results::runs::RunSeries;
use crate::results::topics::FOURROOMS_TOPIC;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The experiment name the claims give four-rooms results.
pub const EXPERIMENT: &str = "fourrooms";
/// The task name of a four-rooms run read back.
pub const TASK: &str = "fourrooms";
/// Episodes in the windows before and after the goal move.
pub const WINDOW: usize = 100;

/// Writes the compact record of `result` into `dir` as `<stem>.record.mcap`; returns its path.
pub fn write_record(result: &ExperimentResult, dir: &Path, stem: &str, recovery: Option<&RecoveryStats>) -> Result<PathBuf, LogError> {
    write_run_log(result, dir, stem, 0.0, recovery, None, LogDetail::Record)
}

/// One run of a four-rooms log as logged on [`FOURROOMS_TOPIC`] (the fields the claims read).
#[derive(Debug, Clone, Deserialize)]
pub struct LoggedRun {
    /// Algorithm name.
    pub algo: String,
    /// Run index.
    pub run: usize,
    /// Steps of every episode.
    pub steps_per_episode: Vec<u32>,
    /// Mean β near the hallways at the snapshot (logs from before it had only the maps).
    #[serde(default)]
    pub hallway_near: Option<f64>,
    /// Mean β elsewhere at the snapshot.
    #[serde(default)]
    pub hallway_elsewhere: Option<f64>,
    /// β as [option][cell] at the snapshot (empty in a compact record).
    #[serde(default)]
    pub termination_at_snapshot: Vec<Vec<f64>>,
}

impl LoggedRun {
    /// (β near the hallways, β elsewhere) at the snapshot: the logged means, or the maps' (older
    /// logs).
    pub fn hallways(&self) -> Option<(f64, f64)> {
        match (self.hallway_near, self.hallway_elsewhere) {
            (Some(n), Some(e)) => Some((n, e)),
            _ => near_and_elsewhere(&self.termination_at_snapshot).map(|(n, e, _)| (n, e)),
        }
    }
}

/// A four-rooms run read back (see the module docs), with the episode the goal moved at.
#[derive(Debug, Clone)]
pub struct FourRoomsRun {
    /// The run as logged.
    pub logged: LoggedRun,
    /// Episode at whose start the goal moved (config `goal_move_episode`).
    pub goal_move_episode: Option<usize>,
}

impl FourRoomsRun {
    /// The four-rooms run behind `run`, if it is one ([`expand`]'s output).
    pub fn of(run: &RunSeries) -> Option<FourRoomsRun> {
        if run.experiment.as_deref() != Some(EXPERIMENT) || run.task != TASK {
            return None;
        }
        let logged = LoggedRun::deserialize(&run.other_topics.get(FOURROOMS_TOPIC)?.first()?.json).ok()?;
        let goal_move_episode = run.config.get("goal_move_episode").and_then(|v| v.as_u64()).map(|m| m as usize);
        Some(FourRoomsRun { logged, goal_move_episode })
    }

    /// β near the hallways / β elsewhere at the snapshot (claim 4.1); undefined when β elsewhere is 0.
    pub fn hallway_ratio(&self) -> Option<f64> {
        self.logged.hallways().filter(|(_, e)| *e > 0.0).map(|(n, e)| n / e)
    }

    /// Steps of the episodes [from, to) as numbers, if the run has all of them.
    fn steps(&self, from: usize, to: usize) -> Option<Vec<f64>> {
        self.logged.steps_per_episode.get(from..to).map(|s| s.iter().map(|&x| f64::from(x)).collect())
    }

    /// Mean steps over the [`WINDOW`] episodes before the goal move.
    pub fn steps_before_move(&self) -> Option<f64> {
        let m = self.goal_move_episode?;
        self.steps(m.checked_sub(WINDOW)?, m).map(|s| crate::results::stats::mean(&s))
    }

    /// Mean steps over the [`WINDOW`] episodes from the goal move.
    pub fn steps_after_move(&self) -> Option<f64> {
        let m = self.goal_move_episode?;
        self.steps(m, m + WINDOW).map(|s| crate::results::stats::mean(&s))
    }

    /// Steps of each of the `recovery::PEAK_EPISODES` episodes from the goal move.
    pub fn recovery_curve(&self) -> Option<Vec<f64>> {
        let m = self.goal_move_episode?;
        self.steps(m, m + super::recovery::PEAK_EPISODES)
    }
}

/// Every run of the four-rooms log `log` as a run of its own (see the module docs); empty for a
/// log that is not a four-rooms log.
pub fn expand(log: &RunSeries) -> Vec<RunSeries> {
    let Some(messages) = log.other_topics.get(FOURROOMS_TOPIC) else { return Vec::new() };
    let finished = log.events.iter().any(|e| e.is(EventKind::RunEnd));
    messages
        .iter()
        .filter_map(|m| {
            let logged = LoggedRun::deserialize(&m.json).ok()?;
            let mut step = 0u64;
            let episodes = logged
                .steps_per_episode
                .iter()
                .map(|&s| {
                    step += u64::from(s);
                    EpisodeRecord { global_step: step, r#return: 0.0, length: u64::from(s), option_steps: None }
                })
                .collect();
            let events = if finished { vec![Event::new(EventKind::RunEnd, step, 0, "four-rooms run finished")] } else { Vec::new() };
            Some(RunSeries {
                name: format!("{}/{}-{}", log.name, logged.algo, logged.run),
                path: log.path.clone(),
                task: TASK.to_string(),
                algo: logged.algo.clone(),
                seed: logged.run.to_string(),
                iterations: Vec::new(),
                experiment: Some(EXPERIMENT.to_string()),
                overrides: crate::results::runs::NO_OVERRIDES.to_string(),
                episodes,
                events,
                other_topics: BTreeMap::from([(FOURROOMS_TOPIC.to_string(), vec![m.clone()])]),
                config: log.config.clone(),
                provenance: log.provenance.clone(),
                metadata: BTreeMap::new(),
                truncated: log.truncated,
            })
        })
        .collect()
}

/// Whether `run` is a four-rooms experiment's log (one file, every run of the experiment), not
/// one of [`expand`]'s runs.
pub fn is_fourrooms_log(run: &RunSeries) -> bool {
    run.experiment.is_none() && run.other_topics.contains_key(FOURROOMS_TOPIC)
}

/// The four-rooms compact records (`fourrooms-*.record.mcap`) in `out_dir`, sorted.
pub fn records_in(out_dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let suffix = crate::log::compact::RECORD_SUFFIX;
    let mut out: Vec<PathBuf> = std::fs::read_dir(out_dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("fourrooms-") && n.to_string_lossy().ends_with(suffix)))
        .collect();
    out.sort();
    Ok(out)
}
