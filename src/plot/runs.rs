//! A run as the plots see it: identity (task, algo, seed) and its per-iteration metrics.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::log::{IterationMetrics, RunRecord};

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
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let from_stem = parse_stem(&name);
        let pick = |key: &str, idx: usize| {
            record
                .config
                .get(key)
                .map(text)
                .or_else(|| from_stem.as_ref().map(|(t, a, s)| [t, a, s][idx].clone()))
        };
        let unknown = || "unknown".to_string();
        let seed = record
            .config
            .get("seed")
            .map(text)
            .or_else(|| {
                record
                    .provenance
                    .as_ref()
                    .map(|p| p.seed.clone())
                    .filter(|s| s != "unknown")
            })
            .or_else(|| pick("seed", 2))
            .unwrap_or_else(unknown);
        RunSeries {
            task: pick("task", 0).unwrap_or_else(unknown),
            algo: pick("algorithm", 1).unwrap_or_else(unknown),
            seed,
            name,
            path: path.to_path_buf(),
            iterations: record.iterations,
        }
    }
}
