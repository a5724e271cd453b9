//! A run resumed from a checkpoint writes one MCAP file per process ("parts": `<stem>.mcap`,
//! `<stem>.part2.mcap`, …); this module finds a run's parts and joins them into one record.
//!
//! Joining: part k ≥ 2 starts with a `resumed` event naming the iteration i and global step g of
//! its checkpoint. Everything the earlier parts logged from iteration i on was recomputed by
//! part k (bit for bit), so it is dropped: iterations ≥ i, episodes that ended after step g,
//! events of iterations ≥ i and other messages whose `iteration` field is ≥ i. Lifecycle
//! events (`run_start`, `interrupted`, `error`, `resumed`) are always kept: they say what
//! happened to each process. The joined record has the first part's metadata and the
//! truncation state of the last part; every part's path and provenance are in `parts`.
use std::path::{Path, PathBuf};

use super::messages::{Event, EventKind};
use super::naming::split_part_file_name;
use super::provenance::Provenance;
use super::read::RunRecord;

/// One part (process) of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunPart {
    /// The part's file.
    pub path: PathBuf,
    /// Its number, from 1.
    pub part: u32,
    /// Its provenance (each process has its own: host, start time, Slurm restart count).
    pub provenance: Option<Provenance>,
    /// The part lacks its footer (the process was killed).
    pub truncated: bool,
    /// For resumed parts: (iteration, global step) of the checkpoint it continued from.
    pub resumed_from: Option<(u64, u64)>,
}

/// The part files of the run that `path` belongs to, in part order (`path` included).
pub fn part_files(path: &Path) -> Vec<(PathBuf, u32)> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let Some((stem, _)) = path.file_name().and_then(|n| split_part_file_name(&n.to_string_lossy())) else {
        return vec![(path.to_path_buf(), 1)];
    };
    let mut parts: Vec<(PathBuf, u32)> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .filter_map(|e| {
                    let name = e.file_name().to_string_lossy().into_owned();
                    split_part_file_name(&name).filter(|(s, _)| *s == stem).map(|(_, n)| (dir.join(&name), n))
                })
                .collect()
        })
        .unwrap_or_default();
    if parts.is_empty() {
        parts.push((path.to_path_buf(), split_part_file_name(&path.file_name().unwrap_or_default().to_string_lossy()).map_or(1, |p| p.1)));
    }
    parts.sort_by_key(|p| p.1);
    parts
}

/// True for a later part (`*.partN.mcap`) whose first part `<stem>.mcap` is beside it: directory
/// walks list the first part only, and reading it reads all parts.
pub fn is_later_part(path: &Path) -> bool {
    let Some((stem, n)) = path.file_name().and_then(|f| split_part_file_name(&f.to_string_lossy())) else { return false };
    n >= 2 && path.with_file_name(format!("{stem}.mcap")).exists()
}

/// (iteration, global step) of a part's `resumed` event.
fn resumed_from(events: &[Event]) -> Option<(u64, u64)> {
    events.iter().find(|e| e.is(EventKind::Resumed)).map(|e| (e.iteration, e.global_step))
}

fn is_lifecycle(e: &Event) -> bool {
    [EventKind::RunStart, EventKind::Interrupted, EventKind::Error, EventKind::Resumed].into_iter().any(|k| e.is(k))
}

/// Joins the records of one run's parts (in part order) into one record (see the module docs).
pub fn join_parts(parts: Vec<(RunRecord, u32)>) -> RunRecord {
    let mut joined: Option<RunRecord> = None;
    let mut infos = Vec::new();
    for (record, number) in parts {
        let from = resumed_from(&record.events);
        infos.push(RunPart {
            path: record.path.clone(),
            part: number,
            provenance: record.provenance.clone(),
            truncated: record.truncated,
            resumed_from: from,
        });
        let Some(acc) = joined.as_mut() else {
            joined = Some(record);
            continue;
        };
        if let Some((i, g)) = from {
            acc.iterations.retain(|m| m.iteration < i);
            acc.episodes.retain(|e| e.global_step <= g);
            acc.events.retain(|e| e.iteration < i || is_lifecycle(e));
            for messages in acc.other_topics.values_mut() {
                messages.retain(|m| m.json.get("iteration").and_then(|v| v.as_u64()).is_none_or(|it| it < i));
            }
        }
        acc.iterations.extend(record.iterations);
        acc.episodes.extend(record.episodes);
        acc.events.extend(record.events);
        for (topic, messages) in record.other_topics {
            acc.other_topics.entry(topic).or_default().extend(messages);
        }
        acc.truncated = record.truncated;
    }
    let mut run = joined.unwrap_or_default();
    run.parts = infos;
    run
}
