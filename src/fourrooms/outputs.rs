//! What a four-rooms experiment leaves behind: the MCAP log (per-run steps per episode and
//! termination maps, the recovery statistics, the tuning search), Fig. 4.2 and Fig. 4.1 (PNG and
//! SVG), and the summary tables.
use super::config::{Algorithm, ExperimentConfig};
use super::experiment::ExperimentResult;
use super::hallways::near_and_elsewhere;
use super::recovery::RecoveryStats;
use super::summary::{mean_termination_map, oc_minus_tdeoc, steps_mean_std, window_table};
use super::tune::TuneResult;
use crate::log::messages::{Event, EventKind};
use crate::log::naming::unix_time_ns;
use crate::log::{LogError, Provenance, RunLog, Topic};
use crate::plot::error::PlotError;
use crate::plot::fourrooms::{write_steps_figure, write_termination_figure, StepsCurve, StepsFigure, TerminationFigure};
use crate::results::smooth::moving_average_segments;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// Topic of the per-run records.
pub use crate::results::topics::FOURROOMS_TOPIC as RUN_TOPIC;
/// Topic of the recovery statistics (one message, `recovery::RecoveryStats`).
pub const RECOVERY_TOPIC: &str = "/fourrooms/recovery";
/// Topic of the tuning search (one message per algorithm, `tune::AlgorithmTuning` plus the search settings).
pub const TUNE_TOPIC: &str = "/fourrooms/tune";

/// One run's record on [`RUN_TOPIC`].
#[derive(Debug, Serialize)]
pub struct RunMessage<'a> {
    /// Algorithm name (oc, tdeoc).
    pub algo: &'a str,
    /// Run index.
    pub run: usize,
    /// The goal at the start of the run (free-cell index; differs from 62 only with goal carry-over).
    pub initial_goal: usize,
    /// Where the goal moved (free-cell index), if it moved.
    pub moved_goal: Option<usize>,
    /// Steps of every episode.
    pub steps_per_episode: &'a [u32],
    /// β(s, o) as [option][free cell] after the snapshot episode count (1000).
    pub termination_at_snapshot: &'a [Vec<f64>],
    /// β(s, o) as [option][free cell] at the end of the run.
    pub termination_final: &'a [Vec<f64>],
    /// Mean β(s, o) at the cells near a hallway after the snapshot episode count (`hallways`).
    pub hallway_near: Option<f64>,
    /// Mean β(s, o) at the other cells then.
    pub hallway_elsewhere: Option<f64>,
}

fn run_topic() -> Topic {
    let schema = serde_json::json!({
        "type": "object",
        "title": "deoc.FourRoomsRun",
        "description": "One four-rooms run: steps per episode and per-option termination probabilities.",
        "properties": {
            "algo": {"type": "string", "description": "oc or tdeoc"},
            "run": {"type": "integer", "description": "Run index."},
            "initial_goal": {"type": "integer", "description": "Free-cell index of the goal at the start of the run."},
            "moved_goal": {"type": ["integer", "null"], "description": "Free-cell index the goal moved to."},
            "steps_per_episode": {"type": "array", "items": {"type": "integer"}, "description": "Steps of every episode."},
            "termination_at_snapshot": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}, "description": "beta[option][cell] after 1000 episodes."},
            "termination_final": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}, "description": "beta[option][cell] at the end."},
            "hallway_near": {"type": ["number", "null"], "description": "Mean beta at the cells near a hallway after 1000 episodes."},
            "hallway_elsewhere": {"type": ["number", "null"], "description": "Mean beta at the other cells after 1000 episodes."}
        },
        "required": ["algo", "run", "initial_goal", "moved_goal", "steps_per_episode", "termination_at_snapshot", "termination_final"]
    });
    Topic::new(RUN_TOPIC, "deoc.FourRoomsRun", &schema.to_string())
}

fn recovery_topic() -> Topic {
    let estimate = serde_json::json!({"type": "object", "properties": {"value": {"type": "number"}, "ci_low": {"type": "number"}, "ci_high": {"type": "number"}}, "required": ["value", "ci_low", "ci_high"]});
    let recovery = serde_json::json!({
        "type": "object",
        "properties": {
            "peak": {"type": "object", "properties": {"episode": {"type": "integer"}, "steps": estimate}, "required": ["episode", "steps"]},
            "windows": {"type": "array", "items": {"type": "object", "properties": {"start": {"type": "integer"}, "end": {"type": "integer"}, "mean": estimate}, "required": ["start", "end", "mean"]}}
        },
        "required": ["peak", "windows"]
    });
    let schema = serde_json::json!({
        "type": "object",
        "title": "deoc.FourRoomsRecovery",
        "description": "Steps after the goal move: peak per-episode mean over runs in the 30 episodes after the move and window means, per algorithm and OC - TDEOC, with 95% bootstrap CIs over runs.",
        "properties": {
            "move_episode": {"type": "integer"},
            "peak_episodes": {"type": "integer"},
            "resamples": {"type": "integer"},
            "confidence": {"type": "number"},
            "algorithms": {"type": "array", "items": {"type": "object", "properties": {"algorithm": {"type": "string"}, "runs": {"type": "integer"}, "recovery": recovery}, "required": ["algorithm", "runs", "recovery"]}},
            "gap": {"oneOf": [recovery, {"type": "null"}], "description": "OC minus TDEOC (positive: TDEOC faster)."}
        },
        "required": ["move_episode", "peak_episodes", "resamples", "confidence", "algorithms", "gap"]
    });
    Topic::new(RECOVERY_TOPIC, "deoc.FourRoomsRecovery", &schema.to_string())
}

fn tune_topic() -> Topic {
    let rates = serde_json::json!({"type": "object", "properties": {"critic": {"type": "number"}, "action_critic": {"type": "number"}, "intra": {"type": "number"}, "termination": {"type": "number"}}, "required": ["critic", "action_critic", "intra", "termination"]});
    let schema = serde_json::json!({
        "type": "object",
        "title": "deoc.FourRoomsTuning",
        "description": "One algorithm's learning-rate grid search: every point's score (mean steps over the window after the move) and the chosen point.",
        "properties": {
            "factors": {"type": "array", "items": {"type": "number"}},
            "runs": {"type": "integer"},
            "seed": {"type": "integer"},
            "window": {"type": "array", "items": {"type": "integer"}},
            "algorithm": {"type": "string"},
            "points": {"type": "array", "items": {"type": "object", "properties": {"learning_rates": rates, "score": {"type": "number"}, "std_error": {"type": "number"}}, "required": ["learning_rates", "score", "std_error"]}},
            "chosen": {"type": "integer"},
            "untuned": {"type": ["integer", "null"]}
        },
        "required": ["factors", "runs", "seed", "window", "algorithm", "points", "chosen", "untuned"]
    });
    Topic::new(TUNE_TOPIC, "deoc.FourRoomsTuning", &schema.to_string())
}

/// Writes the experiment's MCAP log into `dir` (with the recovery statistics and, after
/// `--tune`, the search), and its compact record beside it (`record::write_record`); returns
/// the log's path and the record's.
pub fn write_log(
    result: &ExperimentResult,
    dir: &Path,
    wall_time_s: f64,
    recovery: Option<&RecoveryStats>,
    tuning: Option<&TuneResult>,
) -> Result<(PathBuf, PathBuf), LogError> {
    let cfg = &result.config;
    let algos: Vec<&str> = cfg.algorithms.iter().map(|a| a.name()).collect();
    let stem = format!("fourrooms-{}-s{}-{}", algos.join("+"), cfg.root_seed, crate::log::utc_compact(SystemTime::now()));
    let log = write_run_log(result, dir, &stem, wall_time_s, recovery, tuning, LogDetail::Full)?;
    let record = super::record::write_record(result, dir, &stem, recovery)?;
    Ok((log, record))
}

/// How much of an experiment a log keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogDetail {
    /// Everything: `<stem>.mcap`, log times in wall-clock nanoseconds.
    Full,
    /// The compact record (`super::record`): no termination maps, no tuning, zstd,
    /// `<stem>.record.mcap`, every log time 0 (the same experiment gives the same messages).
    Record,
}

/// Writes `result` as a log of the given detail into `dir`; returns its path.
pub fn write_run_log(
    result: &ExperimentResult,
    dir: &Path,
    stem: &str,
    wall_time_s: f64,
    recovery: Option<&RecoveryStats>,
    tuning: Option<&TuneResult>,
    detail: LogDetail,
) -> Result<PathBuf, LogError> {
    let cfg = &result.config;
    let full = detail == LogDetail::Full;
    let mut log = if full {
        RunLog::create(dir, stem)?
    } else {
        crate::log::writer::ensure_writable_dir(dir)?;
        RunLog::create_with(
            &dir.join(format!("{stem}{}", crate::log::compact::RECORD_SUFFIX)),
            crate::log::compact::record_write_options(),
        )?
    };
    log.write_config(cfg)?;
    log.write_provenance(&Provenance::collect(cfg.root_seed, "n/a (tabular)"))?;
    let t = if full { unix_time_ns(SystemTime::now()) } else { 0 };
    log.log_message(t, &Event::new(EventKind::RunStart, 0, 0, "four-rooms experiment"))?;
    let topic = run_topic();
    for a in &result.algorithms {
        for (i, r) in a.runs.iter().enumerate() {
            let hallways = near_and_elsewhere(&r.termination_at_snapshot);
            let msg = RunMessage {
                algo: a.algorithm.name(),
                run: i,
                initial_goal: r.initial_goal,
                moved_goal: r.moved_goal,
                steps_per_episode: &r.steps_per_episode,
                termination_at_snapshot: if full { &r.termination_at_snapshot } else { &[] },
                termination_final: if full { &r.termination_final } else { &[] },
                hallway_near: hallways.map(|h| h.0),
                hallway_elsewhere: hallways.map(|h| h.1),
            };
            log.log(&topic, t, &msg)?;
        }
    }
    if let Some(stats) = recovery {
        log.log(&recovery_topic(), t, stats)?;
    }
    if let Some(tuning) = tuning.filter(|_| full) {
        let topic = tune_topic();
        for a in &tuning.algorithms {
            let msg = serde_json::json!({
                "factors": tuning.config.factors, "runs": tuning.config.runs, "seed": tuning.config.seed, "window": [tuning.window.0, tuning.window.1],
                "algorithm": a.algorithm, "points": a.points, "chosen": a.chosen, "untuned": a.untuned,
            });
            log.log(&topic, t, &msg)?;
        }
    }
    let mut end = Event::new(EventKind::RunEnd, 0, 0, "all runs finished");
    end.details = serde_json::json!({ "wall_time_s": wall_time_s });
    log.log_message(t, &end)?;
    log.finish()?;
    Ok(log.path().to_path_buf())
}

/// The episode windows of the summary table.
pub const WINDOWS: [(usize, usize); 4] = [(900, 1000), (1000, 1100), (1100, 1200), (1900, 2000)];

/// The summary table: mean steps per episode ± standard error per window, and OC − TDEOC.
pub fn summary_table(result: &ExperimentResult) -> String {
    let episodes = result.config.episodes;
    let windows: Vec<(usize, usize)> = WINDOWS.iter().copied().filter(|w| w.1 <= episodes).collect();
    let names: Vec<String> = result.algorithms.iter().map(|a| a.algorithm.name().to_uppercase()).collect();
    let mut s = format!("| episodes | {} | OC − TDEOC |\n|---|{}---|\n", names.join(" | "), "---|".repeat(names.len()));
    for (w, row) in windows.iter().zip(window_table(result, &windows)) {
        let cells: Vec<String> = row.iter().map(|(_, m)| format!("{:.1} ± {:.1}", m.mean, m.std_error)).collect();
        let gap = oc_minus_tdeoc(result, w.0, w.1).map_or("—".into(), |g| format!("{g:.1}"));
        s += &format!("| {}–{} | {} | {gap} |\n", w.0, w.1, cells.join(" | "));
    }
    s
}

/// Writes Fig. 4.2 (steps per episode) and Fig. 4.1 (termination maps) into `dir`.
pub fn write_figures(result: &ExperimentResult, dir: &Path, smooth_half_width: usize) -> Result<Vec<PathBuf>, PlotError> {
    let cfg: &ExperimentConfig = &result.config;
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io { path: dir.to_path_buf(), source })?;
    let breaks: Vec<usize> = cfg.goal_move_episode.into_iter().collect();
    let curves = result
        .algorithms
        .iter()
        .map(|a| {
            let (mean, std) = steps_mean_std(&a.runs);
            StepsCurve {
                label: a.algorithm.name().to_uppercase(),
                mean: moving_average_segments(&mean, smooth_half_width, &breaks),
                std: moving_average_segments(&std, smooth_half_width, &breaks),
            }
        })
        .collect();
    let fig = StepsFigure {
        title: format!("Four-rooms: goal moves at episode {} ({} runs)", cfg.goal_move_episode.unwrap_or(0), cfg.runs),
        curves,
        goal_move_episode: cfg.goal_move_episode,
        y_max: 500.0,
        band_std: 0.5,
        x_caption: format!(
            "episode (mean ± 0.5 std over runs, centred moving average of {} episodes, not across the goal move)",
            2 * smooth_half_width + 1
        ),
    };
    let mut files = Vec::new();
    let mut write = |name: &str, f: &dyn Fn(&Path, &Path) -> Result<(), PlotError>| -> Result<(), PlotError> {
        let (png, svg) = (dir.join(format!("{name}.png")), dir.join(format!("{name}.svg")));
        f(&png, &svg)?;
        files.extend([png, svg]);
        Ok(())
    };
    write("fig4_2_steps", &|png, svg| write_steps_figure(&fig, png, svg))?;
    for a in &result.algorithms {
        let name = a.algorithm.name();
        let mean = TerminationFigure {
            title: format!(
                "{}: mean termination probability over {} runs after {} episodes",
                name.to_uppercase(),
                cfg.runs,
                cfg.snapshot_after_episodes
            ),
            beta: mean_termination_map(&a.runs, true),
            normalise_per_panel: true,
            goal: Some(cfg.env.initial_goal),
        };
        write(&format!("fig4_1_{name}"), &|png, svg| write_termination_figure(&mean, png, svg))?;
        let run0 = TerminationFigure {
            title: format!("{}: termination probability after {} episodes (run 0)", name.to_uppercase(), cfg.snapshot_after_episodes),
            beta: a.runs[0].termination_at_snapshot.clone(),
            normalise_per_panel: true,
            goal: Some(cfg.env.initial_goal),
        };
        write(&format!("fig4_1_{name}_run0"), &|png, svg| write_termination_figure(&run0, png, svg))?;
    }
    Ok(files)
}

/// The algorithm list from names (for the CLI).
pub fn parse_algorithms(names: &[String]) -> Result<Vec<Algorithm>, super::error::FourRoomsError> {
    names.iter().map(|n| n.parse()).collect()
}
