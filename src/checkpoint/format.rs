//! The checkpoint file format (see the module docs of `checkpoint`): encoding and decoding in
//! memory, with the checksum and version checks.
use super::{Checkpoint, CheckpointError, RunSpec};
use crate::algo::learner::LearnerState;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// First bytes of every checkpoint file.
pub const MAGIC: &[u8; 10] = b"DEOC-CKPT\n";
/// The format version this build writes and reads (2: parameters and Adam moments at the run's
/// precision, `LearnerState::model`; 3: observations as vectors or u8 frames, pixel-task states).
pub const FORMAT_VERSION: u32 = 3;

/// The summary at the start of a checkpoint (JSON, readable without decoding the payload).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckpointHeader {
    /// Format version ([`FORMAT_VERSION`]).
    pub format_version: u32,
    /// Crate version that wrote it.
    pub crate_version: String,
    /// The run's file stem (its MCAP parts are `<stem>.mcap`, `<stem>.part2.mcap`, …).
    pub run_stem: String,
    /// [`RunSpec::hash`] of the run.
    pub config_hash: String,
    /// Iterations done.
    pub iteration: u64,
    /// Environment steps done.
    pub global_step: u64,
    /// The run's budget.
    pub total_steps: u64,
    /// The budget is used up: the run has finished.
    pub done: bool,
    /// Mean return of the last iteration that finished an episode.
    pub last_return_mean: Option<f64>,
    /// When it was written (ISO 8601 UTC).
    pub created_utc: String,
}

#[derive(Serialize, Deserialize)]
struct Payload {
    spec_json: String,
    learner: LearnerState,
}

/// The bytes of a checkpoint file.
pub fn encode(c: &Checkpoint) -> Result<Vec<u8>, String> {
    let header = serde_json::to_vec(&c.header).map_err(|e| e.to_string())?;
    let spec_json = serde_json::to_string(&c.spec).map_err(|e| e.to_string())?;
    let payload = postcard::to_allocvec(&Payload { spec_json, learner: c.learner.clone() }).map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(MAGIC.len() + 16 + header.len() + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(&header);
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    Ok(out)
}

/// A cursor over the file's bytes that reports truncation by name.
struct Reader<'a> {
    path: &'a Path,
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], CheckpointError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len()).ok_or_else(|| CheckpointError::Truncated {
            path: self.path.to_path_buf(),
            what: format!("the {what} needs {n} bytes at offset {}, the file has {}", self.at, self.bytes.len()),
        })?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
}

/// Reads the magic and the header; returns the header and the reader after it.
fn header_of<'a>(path: &'a Path, bytes: &'a [u8]) -> Result<(CheckpointHeader, Reader<'a>), CheckpointError> {
    if !bytes.starts_with(MAGIC) {
        if MAGIC.starts_with(bytes) {
            return Err(CheckpointError::Truncated { path: path.to_path_buf(), what: format!("only {} bytes", bytes.len()) });
        }
        return Err(CheckpointError::NotCheckpoint { path: path.to_path_buf() });
    }
    let mut r = Reader { path, bytes, at: MAGIC.len() };
    let len = u32::from_le_bytes(r.take(4, "header length")?.try_into().expect("4 bytes")) as usize;
    let raw = r.take(len, "header")?;
    let header: CheckpointHeader = serde_json::from_slice(raw).map_err(|e| CheckpointError::Decode {
        path: path.to_path_buf(),
        part: "header",
        reason: e.to_string(),
    })?;
    if header.format_version != FORMAT_VERSION {
        return Err(CheckpointError::FormatVersion {
            path: path.to_path_buf(),
            found: header.format_version,
            supported: FORMAT_VERSION,
            crate_version: header.crate_version.clone(),
        });
    }
    Ok((header, r))
}

/// Only the header of a checkpoint file's bytes (versions checked, payload not verified).
pub fn read_header(path: &Path, bytes: &[u8]) -> Result<CheckpointHeader, CheckpointError> {
    header_of(path, bytes).map(|(h, _)| h)
}

/// Decodes a whole checkpoint, verifying length, checksum and version.
pub fn decode(path: &Path, bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
    let (header, mut r) = header_of(path, bytes)?;
    let len = u64::from_le_bytes(r.take(8, "payload length")?.try_into().expect("8 bytes"));
    let len = usize::try_from(len)
        .map_err(|_| CheckpointError::Truncated { path: path.to_path_buf(), what: format!("payload length {len} is impossible") })?;
    let payload = r.take(len, "payload")?;
    let body_end = r.at;
    let stored = u32::from_le_bytes(r.take(4, "checksum")?.try_into().expect("4 bytes"));
    let found = crc32fast::hash(&bytes[..body_end]);
    if found != stored {
        return Err(CheckpointError::Checksum { path: path.to_path_buf(), expected: stored, found });
    }
    if r.at != bytes.len() {
        return Err(CheckpointError::Decode {
            path: path.to_path_buf(),
            part: "payload",
            reason: format!("{} bytes after the checksum", bytes.len() - r.at),
        });
    }
    let bad = |reason: String| CheckpointError::Decode { path: path.to_path_buf(), part: "payload", reason };
    let p: Payload = postcard::from_bytes(payload).map_err(|e| bad(e.to_string()))?;
    let spec: RunSpec = serde_json::from_str(&p.spec_json).map_err(|e| bad(format!("run spec: {e}")))?;
    Ok(Checkpoint { header, spec, learner: p.learner })
}
