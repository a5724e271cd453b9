//! A run as read back from its log: identity (task, algo, seed, sweep settings), its
//! per-iteration metrics, and everything else its log holds (episodes, events, other topics,
//! config, provenance, metadata).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use crate::log::{EpisodeRecord, Event, IterationMetrics, Provenance, RunRecord, StampedMessage};

/// Name of the metadata record a sweep writes into each of its runs (keys `experiment`, `run`,
/// `overrides`).
pub const SWEEP_METADATA: &str = "sweep";
/// Settings text of a run that overrides nothing (or was not started by a sweep).
pub const NO_OVERRIDES: &str = "{}";

/// One run's identity and metrics.
#[derive(Debug, Clone)]
pub struct RunSeries {
    /// Run name: the file stem, e.g. `hopper-deoc-s3-20261213T154300Z`.
    pub name: String,
    /// The run file.
    pub path: PathBuf,
    /// Task name (config key `task`).
    pub task: String,
    /// Algorithm name (config key `algorithm`).
    pub algo: String,
    /// Seed (config key `seed`, else provenance), as text.
    pub seed: String,
    /// `/train/iteration` messages in order.
    pub iterations: Vec<IterationMetrics>,
    /// Sweep experiment name (metadata `sweep`, key `experiment`), if the run came from a sweep.
    pub experiment: Option<String>,
    /// Settings that distinguish this run besides task, algo and seed: compact JSON object text
    /// from metadata `sweep` key `overrides`, [`NO_OVERRIDES`] when absent.
    pub overrides: String,
    /// `/train/episode` messages in order.
    pub episodes: Vec<EpisodeRecord>,
    /// `/event` messages in order.
    pub events: Vec<Event>,
    /// Messages of all other topics (e.g. `/eval/episode`, `/train/trajectory`), by topic.
    pub other_topics: BTreeMap<String, Vec<StampedMessage>>,
    /// The `config` metadata parsed back into settings.
    pub config: Map<String, Value>,
    /// The `provenance` metadata, if present.
    pub provenance: Option<Provenance>,
    /// Every metadata record, by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// The log lacked its footer (killed run): only its readable prefix is here.
    pub truncated: bool,
}

/// A config value as plain text (strings without quotes).
fn text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Parses `<task>-<algo>-s<seed>-<stamp>` from the right (task names may contain '-').
fn parse_stem(stem: &str) -> Option<(String, String, String)> {
    let mut parts = stem.rsplitn(4, '-');
    let _stamp = parts.next()?;
    let seed = parts.next()?.strip_prefix('s')?.to_string();
    let algo = parts.next()?.to_string();
    let task = parts.next()?.to_string();
    Some((task, algo, seed))
}

impl RunSeries {
    /// Identity from the `config` metadata (keys `task`, `algorithm`, `seed`), falling back to the
    /// provenance seed and to the file-name convention of `run_file_stem`, else "unknown".
    pub fn from_record(path: &Path, record: RunRecord) -> RunSeries {
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let from_stem = parse_stem(&name);
        let pick =
            |key: &str, idx: usize| record.config.get(key).map(text).or_else(|| from_stem.as_ref().map(|(t, a, s)| [t, a, s][idx].clone()));
        let unknown = || "unknown".to_string();
        let seed = record
            .config
            .get("seed")
            .map(text)
            .or_else(|| record.provenance.as_ref().map(|p| p.seed.clone()).filter(|s| s != "unknown"))
            .or_else(|| pick("seed", 2))
            .unwrap_or_else(unknown);
        let sweep = record.metadata.get(SWEEP_METADATA);
        let overrides = sweep.and_then(|m| m.get("overrides")).map(|o| canonical_overrides(o)).unwrap_or_else(|| NO_OVERRIDES.to_string());
        RunSeries {
            task: pick("task", 0).unwrap_or_else(unknown),
            algo: pick("algorithm", 1).unwrap_or_else(unknown),
            seed,
            name,
            path: path.to_path_buf(),
            experiment: sweep.and_then(|m| m.get("experiment")).cloned(),
            overrides,
            iterations: record.iterations,
            episodes: record.episodes,
            events: record.events,
            other_topics: record.other_topics,
            config: record.config,
            provenance: record.provenance,
            metadata: record.metadata,
            truncated: record.truncated,
        }
    }
}

/// (mean return, episodes finished) of each iteration of a run: the input of
/// [`super::stats::final_score`] and of the adaptation numbers.
pub fn iteration_returns(run: &RunSeries) -> Vec<(Option<f64>, u64)> {
    run.iterations.iter().map(|m| (m.episode_return_mean, m.episodes)).collect()
}

/// The overrides text in one canonical form (compact JSON, keys sorted), so that `{"a":1, "b":2}`
/// and `{"b":2,"a":1}` group together; text that is not a JSON object is kept as written.
fn canonical_overrides(text: &str) -> String {
    match serde_json::from_str::<Value>(text) {
        Ok(v @ Value::Object(_)) => v.to_string(),
        _ => text.trim().to_string(),
    }
}
