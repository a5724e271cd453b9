//! The tidy table `metrics.csv`: one row per (run, iteration, metric) with columns
//! run, task, algo, seed, global_step, metric, value. Every numeric field of `/train/iteration`
//! except `global_step` (already a column) is a metric; arrays become `name[i]`; undefined
//! values (JSON null) are left out.

use std::io::Write;
use std::path::Path;

use serde_json::Value;

use super::error::PlotError;
use crate::results::runs::RunSeries;

/// Column header of `metrics.csv`.
pub const CSV_HEADER: &str = "run,task,algo,seed,global_step,metric,value";

/// Quotes a CSV field if it holds a comma, quote or newline (RFC 4180).
pub fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The (metric, value) pairs of one iteration message, sorted by field name.
pub fn metric_values(json: &Value) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let Value::Object(map) = json else { return out };
    for (key, v) in map {
        match v {
            Value::Number(n) if key != "global_step" => out.push((key.clone(), n.to_string())),
            Value::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    if let Value::Number(n) = item {
                        out.push((format!("{key}[{i}]"), n.to_string()));
                    }
                }
            }
            _ => {}
        }
    }
    out
}

/// Writes `metrics.csv` for all runs.
pub fn write_metrics_csv(path: &Path, runs: &[RunSeries]) -> Result<(), PlotError> {
    let io_err = |source| PlotError::Io { path: path.to_path_buf(), source };
    let file = std::fs::File::create(path).map_err(io_err)?;
    let mut w = std::io::BufWriter::new(file);
    writeln!(w, "{CSV_HEADER}").map_err(io_err)?;
    for run in runs {
        let prefix = [&run.name, &run.task, &run.algo, &run.seed].map(|s| field(s)).join(",");
        for m in &run.iterations {
            let json = serde_json::to_value(m).unwrap_or(Value::Null);
            for (metric, value) in metric_values(&json) {
                writeln!(w, "{prefix},{},{},{value}", m.global_step, field(&metric)).map_err(io_err)?;
            }
        }
    }
    w.flush().map_err(io_err)
}
