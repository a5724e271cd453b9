//! `RunLog`: the MCAP writer of one training run.
//!
//! Durability: [`RunLog::flush`] ends the current MCAP chunk and flushes the file, so a process
//! killed (even by SIGKILL) after a flush leaves a file whose prefix up to that flush is a valid,
//! streamable MCAP data section; only the summary/footer written by [`RunLog::finish`] is missing.

use std::collections::hash_map::Entry;
use std::collections::{BTreeMap, HashMap};
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, ErrorKind};
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};
use mcap::{WriteOptions, Writer};
use serde::Serialize;

use super::error::LogError;
use super::messages::LogMessage;
use super::provenance::{Provenance, PROVENANCE_METADATA};
use super::topic::Topic;

/// Name of the MCAP metadata record holding the run configuration.
pub const CONFIG_METADATA: &str = "config";
/// MCAP message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "json";
/// MCAP schema encoding of every schema.
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// A channel registered on first use: its id, the schema it was registered with, and a
/// per-channel message sequence counter.
struct ChannelState {
    id: u16,
    schema_name: String,
    sequence: u32,
}

/// Writer of one run's MCAP file.
pub struct RunLog {
    path: PathBuf,
    writer: Option<Writer<BufWriter<File>>>,
    channels: HashMap<String, ChannelState>,
}

/// Creates `dir` if needed and checks that a file can be created in it (run before training).
pub fn ensure_writable_dir(dir: &Path) -> Result<(), LogError> {
    let not_writable = |source| LogError::DirNotWritable { path: dir.to_path_buf(), source };
    std::fs::create_dir_all(dir).map_err(not_writable)?;
    let probe = dir.join(format!(".deoc-write-probe-{}", std::process::id()));
    File::create(&probe).map_err(not_writable)?;
    std::fs::remove_file(&probe).map_err(not_writable)?;
    Ok(())
}

impl RunLog {
    /// Creates `<dir>/<file_stem>.mcap` (creating `dir`); never overwrites an existing file.
    pub fn create(dir: &Path, file_stem: &str) -> Result<RunLog, LogError> {
        ensure_writable_dir(dir)?;
        Self::create_with(&dir.join(format!("{file_stem}.mcap")), WriteOptions::new())
    }

    /// Creates the file `path` with the MCAP writer `options` (the library name is set here);
    /// never overwrites an existing file.
    pub fn create_with(path: &Path, options: WriteOptions) -> Result<RunLog, LogError> {
        let path = path.to_path_buf();
        let file = OpenOptions::new().write(true).create_new(true).open(&path).map_err(|e| {
            if e.kind() == ErrorKind::AlreadyExists {
                LogError::AlreadyExists { path: path.clone() }
            } else {
                LogError::Io { path: path.clone(), source: e }
            }
        })?;
        let writer = options
            .library(concat!("deoc-harness/", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(|source| LogError::Mcap { path: path.clone(), source })?;
        Ok(RunLog { path, writer: Some(writer), channels: HashMap::new() })
    }

    /// Path of the run file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Maps an MCAP error to a [`LogError`] naming this file.
    fn mcap_err(&self, source: mcap::McapError) -> LogError {
        LogError::Mcap { path: self.path.clone(), source }
    }

    /// The live writer, or `Finished`.
    fn writer(&mut self) -> Result<&mut Writer<BufWriter<File>>, LogError> {
        let path = self.path.clone();
        self.writer.as_mut().ok_or(LogError::Finished { path })
    }

    /// Writes the `config` metadata: one key per top-level setting, value = compact JSON text.
    pub fn write_config<C: Serialize>(&mut self, config: &C) -> Result<(), LogError> {
        let value = serde_json::to_value(config).map_err(|source| LogError::Serialize { topic: CONFIG_METADATA.into(), source })?;
        let serde_json::Value::Object(settings) = value else {
            return Err(LogError::ConfigNotObject { got: value.to_string().chars().take(40).collect() });
        };
        let metadata: BTreeMap<String, String> = settings.into_iter().map(|(k, v)| (k, v.to_string())).collect();
        self.write_metadata(CONFIG_METADATA, metadata)
    }

    /// Writes the `provenance` metadata record.
    pub fn write_provenance(&mut self, provenance: &Provenance) -> Result<(), LogError> {
        self.write_metadata(PROVENANCE_METADATA, provenance.to_metadata())
    }

    /// Writes any metadata record.
    pub fn write_metadata(&mut self, name: &str, metadata: BTreeMap<String, String>) -> Result<(), LogError> {
        let record = Metadata { name: name.to_string(), metadata };
        let res = self.writer()?.write_metadata(&record);
        res.map_err(|e| self.mcap_err(e))
    }

    /// Returns the channel of `topic`, registering schema and channel on first use.
    fn channel_for(&mut self, topic: &Topic) -> Result<&mut ChannelState, LogError> {
        let path = &self.path;
        match self.channels.entry(topic.name.clone()) {
            Entry::Occupied(e) => {
                if e.get().schema_name != topic.schema_name {
                    return Err(LogError::TopicConflict {
                        topic: topic.name.clone(),
                        existing: e.get().schema_name.clone(),
                        requested: topic.schema_name.clone(),
                    });
                }
                Ok(e.into_mut())
            }
            Entry::Vacant(v) => {
                let writer = self.writer.as_mut().ok_or_else(|| LogError::Finished { path: path.clone() })?;
                let id = writer
                    .add_schema(&topic.schema_name, SCHEMA_ENCODING, topic.schema_json.as_bytes())
                    .and_then(|schema_id| writer.add_channel(schema_id, &topic.name, MESSAGE_ENCODING, &BTreeMap::new()))
                    .map_err(|source| LogError::Mcap { path: path.clone(), source })?;
                Ok(v.insert(ChannelState { id, schema_name: topic.schema_name.clone(), sequence: 0 }))
            }
        }
    }

    /// Logs one message as JSON on `topic` at `log_time_ns` (ns since the Unix epoch).
    pub fn log<T: Serialize>(&mut self, topic: &Topic, log_time_ns: u64, msg: &T) -> Result<(), LogError> {
        let data = serde_json::to_vec(msg).map_err(|source| LogError::Serialize { topic: topic.name.clone(), source })?;
        let channel = self.channel_for(topic)?;
        let header = MessageHeader { channel_id: channel.id, sequence: channel.sequence, log_time: log_time_ns, publish_time: log_time_ns };
        channel.sequence = channel.sequence.wrapping_add(1);
        let res = self.writer()?.write_to_known_channel(&header, &data);
        res.map_err(|e| self.mcap_err(e))
    }

    /// Logs a message of a known type on its own topic.
    pub fn log_message<M: LogMessage>(&mut self, log_time_ns: u64, msg: &M) -> Result<(), LogError> {
        self.log(&M::topic(), log_time_ns, msg)
    }

    /// Ends the current chunk and flushes to the OS: everything logged so far survives a kill.
    /// Call after every iteration.
    pub fn flush(&mut self) -> Result<(), LogError> {
        let res = self.writer()?.flush();
        res.map_err(|e| self.mcap_err(e))
    }

    /// Writes the summary section and footer, flushes and syncs the file. Idempotent.
    pub fn finish(&mut self) -> Result<(), LogError> {
        let Some(mut writer) = self.writer.take() else {
            return Ok(());
        };
        writer.finish().map_err(|e| self.mcap_err(e))?;
        let file = writer.into_inner().into_inner().map_err(|e| LogError::Io { path: self.path.clone(), source: e.into_error() })?;
        file.sync_all().map_err(|source| LogError::Io { path: self.path.clone(), source })
    }
}

impl std::fmt::Debug for RunLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunLog").field("path", &self.path).field("finished", &self.writer.is_none()).finish()
    }
}

impl Drop for RunLog {
    /// Finishes the file if the caller did not (errors cannot be reported from `drop`).
    fn drop(&mut self) {
        let _ = self.finish();
    }
}
