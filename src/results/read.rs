//! Reading runs back from their logs: every run file under the inputs, each as a [`RunSeries`],
//! and a [`ReadReport`] of what was used, truncated or skipped.
//!
//! Decisions: an unreadable file is skipped (with the reason), never fatal; a truncated log (no
//! MCAP footer: a killed run) is used up to its last complete chunk and named; a resumed run's
//! later part files are read together with its first part (`crate::log::read_run`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::error::ResultsError;
use super::inputs::collect_run_files;
use super::runs::RunSeries;
use crate::log::read_run;

/// What reading a set of run files found: which files were used, truncated or skipped.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadReport {
    /// Run files whose data was used (complete or truncated).
    pub used: Vec<PathBuf>,
    /// Run files that were truncated (killed runs): their readable prefix was used.
    pub truncated: Vec<PathBuf>,
    /// Files that could not be read at all, with the reason (e.g. not MCAP).
    pub skipped: Vec<(PathBuf, String)>,
}

impl ReadReport {
    /// Appends what `other` found.
    pub fn extend(&mut self, other: ReadReport) {
        self.used.extend(other.used);
        self.truncated.extend(other.truncated);
        self.skipped.extend(other.skipped);
    }
}

/// Reads every run under `inputs`; unreadable files go to `skipped`, truncated ones are used
/// (their readable prefix) and listed in `truncated`.
pub fn load_runs(inputs: &[PathBuf]) -> Result<(Vec<RunSeries>, ReadReport), ResultsError> {
    let mut report = ReadReport::default();
    let mut runs = Vec::new();
    for path in collect_run_files(inputs)? {
        match read_run(&path) {
            Ok(record) => {
                if record.truncated {
                    report.truncated.push(path.clone());
                }
                report.used.push(path.clone());
                runs.push(RunSeries::from_record(&path, record));
            }
            Err(e) => report.skipped.push((path, e.to_string())),
        }
    }
    Ok((runs, report))
}

/// Reads every run under `dir`, one folder at a time, telling `progress` about each folder.
/// Returns the runs, what was used, truncated and skipped, and how many run files were found.
pub fn read_runs(dir: &Path, progress: &mut dyn FnMut(&str)) -> Result<(Vec<RunSeries>, ReadReport, usize), ResultsError> {
    let files = collect_run_files(&[dir.to_path_buf()])?;
    let mut by_folder: BTreeMap<PathBuf, Vec<PathBuf>> = BTreeMap::new();
    for f in &files {
        by_folder.entry(f.parent().map(Path::to_path_buf).unwrap_or_default()).or_default().push(f.clone());
    }
    let (mut runs, mut report) = (Vec::new(), ReadReport::default());
    let total = by_folder.len();
    for (i, (folder, parts)) in by_folder.iter().enumerate() {
        let bytes: u64 = parts.iter().filter_map(|p| std::fs::metadata(p).ok()).map(|m| m.len()).sum();
        progress(&format!(
            "[{}/{total}] reading {} ({} file{}, {:.1} MB)",
            i + 1,
            folder.display(),
            parts.len(),
            if parts.len() == 1 { "" } else { "s" },
            bytes as f64 / 1e6
        ));
        // A folder without nested run logs is read as a folder (so a run's part files stay
        // together); otherwise its own files are passed one by one.
        let nested = files.iter().any(|f| f.starts_with(folder) && f.parent() != Some(folder.as_path()));
        let inputs = if nested { parts.clone() } else { vec![folder.clone()] };
        let (r, rep) = load_runs(&inputs)?;
        runs.extend(r);
        report.extend(rep);
    }
    Ok((runs, report, files.len()))
}
