//! Reading a run file back: metadata plus every message of the known topics. Tolerant of
//! truncated files (a run killed mid-way): the readable prefix is returned with `truncated`.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use mcap::records::Record;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value};

use super::error::LogError;
use super::messages::{EpisodeRecord, Event, IterationMetrics, EPISODE_TOPIC, EVENT_TOPIC, ITERATION_TOPIC};
use super::parts::{join_parts, part_files, RunPart};
use super::provenance::{Provenance, PROVENANCE_METADATA};
use super::scan::{Records, ScanError};
use super::writer::CONFIG_METADATA;

/// A message of a topic this reader does not decode, kept as JSON.
#[derive(Debug, Clone, PartialEq)]
pub struct StampedMessage {
    /// MCAP log time, ns since the Unix epoch.
    pub log_time_ns: u64,
    /// The message's JSON.
    pub json: Value,
}

/// Everything read from one run file.
#[derive(Debug, Clone, Default)]
pub struct RunRecord {
    /// The file read.
    pub path: PathBuf,
    /// Every metadata record, by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// The `config` metadata parsed back into settings (a value that is not JSON stays a string).
    pub config: Map<String, Value>,
    /// The `provenance` metadata, if present.
    pub provenance: Option<Provenance>,
    /// `/train/iteration` messages in file order.
    pub iterations: Vec<IterationMetrics>,
    /// `/train/episode` messages in file order.
    pub episodes: Vec<EpisodeRecord>,
    /// `/event` messages in file order.
    pub events: Vec<Event>,
    /// Messages of all other topics, by topic name.
    pub other_topics: BTreeMap<String, Vec<StampedMessage>>,
    /// True if the file (for a resumed run: its last part) lacks its footer or end magic
    /// (killed run): only the readable prefix was returned.
    pub truncated: bool,
    /// The run's parts (one per process; one for a run that was never resumed).
    pub parts: Vec<RunPart>,
}

/// Decodes one message of a known topic.
fn decode<T: DeserializeOwned>(path: &Path, topic: &str, data: &[u8]) -> Result<T, LogError> {
    serde_json::from_slice(data).map_err(|source| LogError::Decode { path: path.to_path_buf(), topic: topic.to_string(), source })
}

/// Parses the `config` metadata values back into JSON.
fn parse_config(m: &BTreeMap<String, String>) -> Map<String, Value> {
    m.iter().map(|(k, v)| (k.clone(), serde_json::from_str(v).unwrap_or_else(|_| Value::String(v.clone())))).collect()
}

/// Reads the run `path` belongs to: all of its parts, joined (see `log::parts`); a truncated
/// part yields its readable prefix. `path` may be any part.
pub fn read_run(path: &Path) -> Result<RunRecord, LogError> {
    let files = part_files(path);
    if files.len() == 1 {
        let mut run = read_run_part(&files[0].0)?;
        run.parts = vec![RunPart {
            path: run.path.clone(),
            part: files[0].1,
            provenance: run.provenance.clone(),
            truncated: run.truncated,
            resumed_from: None,
        }];
        return Ok(run);
    }
    let mut records = Vec::with_capacity(files.len());
    for (file, number) in &files {
        records.push((read_run_part(file)?, *number));
    }
    Ok(join_parts(records))
}

/// Reads one MCAP file only (one part of a run): metadata and messages; a truncated file yields
/// its readable prefix.
pub fn read_run_part(path: &Path) -> Result<RunRecord, LogError> {
    let buf = std::fs::read(path).map_err(|source| LogError::Io { path: path.to_path_buf(), source })?;
    let mut run = RunRecord { path: path.to_path_buf(), ..RunRecord::default() };
    if !buf.starts_with(mcap::MAGIC) {
        // A run killed before its first flush leaves an empty file (or a piece of the magic).
        if mcap::MAGIC.starts_with(&buf) {
            run.truncated = true;
            return Ok(run);
        }
        return Err(LogError::NotMcap { path: path.to_path_buf() });
    }
    // Every length the file claims is bounded (`scan::MAX_RECORD_BYTES`); a record that does not
    // scan ends the readable prefix, as a truncated file's does.
    let reader = Records::new(&buf);
    let mut topics: HashMap<u16, String> = HashMap::new();
    let mut saw_footer = false;
    for record in reader {
        let record = match record {
            Ok(r) => r,
            // A length above the bound is damage, not a cut-off write: refused by name.
            Err(e @ (ScanError::TooLarge(_) | ScanError::FieldTooLong { .. })) => {
                return Err(LogError::RecordTooLarge { path: path.to_path_buf(), reason: e.to_string() });
            }
            Err(ScanError::Mcap(_)) => break,
        };
        match record {
            Record::Channel(c) => {
                topics.insert(c.id, c.topic);
            }
            Record::Metadata(m) => {
                run.metadata.insert(m.name, m.metadata);
            }
            Record::Message { header, data } => {
                let Some(topic) = topics.get(&header.channel_id) else {
                    continue;
                };
                match topic.as_str() {
                    ITERATION_TOPIC => run.iterations.push(decode(path, topic, &data)?),
                    EPISODE_TOPIC => run.episodes.push(decode(path, topic, &data)?),
                    EVENT_TOPIC => run.events.push(decode(path, topic, &data)?),
                    other => {
                        let json = decode(path, other, &data)?;
                        let msg = StampedMessage { log_time_ns: header.log_time, json };
                        run.other_topics.entry(other.to_string()).or_default().push(msg);
                    }
                }
            }
            Record::Footer(_) => {
                saw_footer = true;
                break;
            }
            _ => {}
        }
    }
    run.truncated = !(saw_footer && buf.ends_with(mcap::MAGIC));
    if let Some(m) = run.metadata.get(CONFIG_METADATA) {
        run.config = parse_config(m);
    }
    run.provenance = run.metadata.get(PROVENANCE_METADATA).map(Provenance::from_metadata);
    Ok(run)
}
