//! Checkpoints (experiments.md "Checkpoints"): everything a run needs to continue bit for bit —
//! the learner's [`LearnerState`] (weights, both Adam groups, the normaliser, every RNG stream,
//! the reuse stores, iteration and global step, the task mid-episode with MuJoCo's warm start),
//! written atomically with a format version, the run's configuration and its hash, and a checksum.
//!
//! File layout (`<run stem>.ckpt`, all integers little-endian):
//! `DEOC-CKPT\n` · u32 header length · header (JSON, [`CheckpointHeader`]) · u64 payload length ·
//! payload (postcard of the [`RunSpec`] JSON text and the [`LearnerState`]) · u32 CRC-32 of every
//! byte before it. The header is plain JSON so `head -c 2000 run.ckpt` shows what a file holds.
//!
//! Decisions the spec leaves open:
//! - A checkpoint is taken between iterations (never mid-rollout): on a signal the current
//!   iteration finishes first (≤ a few seconds on every task), so no partial batch is saved.
//! - The last two checkpoints are kept: `<stem>.ckpt` and `<stem>.prev.ckpt`. A new one is written
//!   to `<stem>.ckpt.tmp` and fsynced, the old one renamed to `.prev.ckpt`, the new one renamed into
//!   place, then the folder is fsynced. A corrupt or missing latest one falls back to the previous.
//! - The configuration check covers the whole [`RunSpec`] (every `TrainConfig` field and the task
//!   options): a resume with any other setting, the budget included, is refused and the differing
//!   settings are named.
mod error;
mod format;
mod store;

pub use error::CheckpointError;
pub use format::{decode, encode, read_header, CheckpointHeader, FORMAT_VERSION, MAGIC};
pub use store::{
    checkpoint_path, corrupt_path, find_run_stem, load_latest, previous_path, read_header_file, save, set_aside_latest, Loaded,
};

use crate::algo::config::TrainConfig;
use crate::algo::learner::LearnerState;
use crate::envs::EnvOptions;
use serde::{Deserialize, Serialize};

/// What defines a run besides its seed-derived randomness: the configuration and the task
/// options. A checkpoint resumes only under the same spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    /// Every setting of the learner.
    pub config: TrainConfig,
    /// The task's options (Ant contact forces, a model file, the transfer switch).
    pub env_options: EnvOptions,
}

impl RunSpec {
    /// Canonical JSON (keys sorted): what the hash covers.
    pub fn canonical_json(&self) -> String {
        // serde_json's map is a BTreeMap (no `preserve_order`), so keys come out sorted.
        serde_json::to_value(self).map(|v| v.to_string()).unwrap_or_default()
    }

    /// FNV-1a 64 of the canonical JSON, as 16 hex digits.
    pub fn hash(&self) -> String {
        format!("{:016x}", fnv1a64(self.canonical_json().as_bytes()))
    }

    /// The settings that differ between two specs, as `key: ours -> theirs` lines.
    pub fn differences(&self, other: &RunSpec) -> Vec<String> {
        let flat = |s: &RunSpec| {
            let mut out = std::collections::BTreeMap::new();
            if let Ok(serde_json::Value::Object(top)) = serde_json::to_value(s) {
                for (section, v) in top {
                    match v {
                        serde_json::Value::Object(m) => out.extend(m.into_iter().map(|(k, v)| (format!("{section}.{k}"), v.to_string()))),
                        other => {
                            out.insert(section, other.to_string());
                        }
                    }
                }
            }
            out
        };
        let (a, b) = (flat(self), flat(other));
        let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
        let missing = "(absent)".to_string();
        keys.into_iter()
            .filter(|k| a.get(*k) != b.get(*k))
            .map(|k| format!("{k}: {} -> {}", a.get(k).unwrap_or(&missing), b.get(k).unwrap_or(&missing)))
            .collect()
    }
}

/// FNV-1a, 64 bits.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// A checkpoint in memory: its header, the run's spec and the learner's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// Summary fields (also readable without decoding the payload).
    pub header: CheckpointHeader,
    /// The run's configuration and task options.
    pub spec: RunSpec,
    /// The learner's state.
    pub learner: LearnerState,
}
