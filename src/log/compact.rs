//! Compact records: a finished run reduced to what the report and the claims read, small enough to
//! commit (`results/<experiment>/runs/<run>.mcap`), readable by [`super::read_run`] like any run.
//!
//! Format decision: the compact record is itself an MCAP file of this harness's schema, so every
//! reader of run logs (the report, `plot`, `scripts/check_mcap.py`, Foxglove) reads it unchanged,
//! and one code path computes every number whether it starts from the full log or from the
//! record. What makes it small:
//! - one run, all parts joined ([`super::parts::join_parts`]: a resumed run's recomputed
//!   iterations are gone), in one file;
//! - only the channels the report needs: `/train/iteration`, `/event`, `/eval/episode`,
//!   `/train/trajectory`, and `/train/episode` only where the caller keeps it (the goal tasks'
//!   success rates are computed from episodes; a locomotion task's per-iteration means already
//!   carry what its scores need). Other channels are dropped and counted in the `compact`
//!   metadata;
//! - of `/train/trajectory` (episode paths, several MB for a TMaze run), the last
//!   [`PATHS_KEPT_PER_PHASE`] before and after the task switch: what the report draws;
//! - of `/train/iteration`, every field but the optimiser's diagnostics and the timings
//!   ([`DROPPED_ITERATION_FIELDS`]), the option diagnostics rounded ([`OPTION_DECIMALS`]), the
//!   per-option action statistics only where [`keeps_action_stats`] says (what a profile reads);
//!   returns, lengths, episode counts and option steps exact;
//! - one zstd-compressed chunk per [`CHUNK_BYTES`] at level [`ZSTD_LEVEL`] (JSON with repeated
//!   keys compresses about twentyfold), and no message indexes (they are optional in MCAP).
//!
//! Size, measured: see the README ("Results kept in the repository").
//!
//! Every message's log time is its global step (in the MCAP's nanosecond field), so the same run
//! always gives the same bytes (`git` sees no change when a record is written again) and Foxglove's
//! time axis reads as environment steps. All metadata records of the run's first part are kept;
//! the `compact` record adds the source files, each part's provenance, and what was dropped.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mcap::{Compression, WriteOptions};
use serde::Serialize;
use serde_json::{json, Value};

use super::error::LogError;
use super::messages::{
    EpisodeRecord, EvalEpisodeRecord, Event, IterationMetrics, LogMessage, TrajectoryRecord, EPISODE_TOPIC, EVAL_EPISODE_TOPIC,
    ITERATION_TOPIC, TRAJECTORY_TOPIC,
};
use super::read::{RunRecord, StampedMessage};
use super::schema::{FieldSpec, FieldType};
use super::topic::Topic;
use super::writer::RunLog;

/// Name of the metadata record a compact record adds (keys `source_files`, `parts`, `dropped`,
/// `made_by`).
pub const COMPACT_METADATA: &str = "compact";
/// File-name ending of a compact record beside its run's full log (in a sweep's run folder);
/// folder walks skip such files, since the full log is read instead.
pub const RECORD_SUFFIX: &str = ".record.mcap";
/// zstd level of a compact record's chunks.
pub const ZSTD_LEVEL: u32 = 19;
/// Uncompressed bytes per chunk (a larger chunk compresses better; records are read whole).
pub const CHUNK_BYTES: u64 = 8 << 20;

/// The MCAP writer settings of every compact record: zstd at [`ZSTD_LEVEL`], chunks of
/// [`CHUNK_BYTES`], and no message indexes (16 uncompressed bytes per message in the summary, a
/// third of a record, and optional in MCAP: readers scan the one or few chunks instead).
pub fn record_write_options() -> WriteOptions {
    WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_level(ZSTD_LEVEL)
        .chunk_size(Some(CHUNK_BYTES))
        .emit_message_indexes(false)
}

/// What to keep of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CompactOptions {
    /// Keep `/train/episode` (needed for the success rate of goal tasks).
    pub keep_episodes: bool,
}

/// What a compact record holds, for the caller to print.
#[derive(Debug, Clone, PartialEq)]
pub struct CompactSummary {
    /// The record written.
    pub path: PathBuf,
    /// Its size in bytes.
    pub bytes: u64,
    /// Messages kept, by topic.
    pub kept: BTreeMap<String, usize>,
    /// Messages dropped, by topic.
    pub dropped: BTreeMap<String, usize>,
}

/// The `/train/iteration` fields a compact record does not keep (written as `null`, or `[]` for
/// `log_std_mean`, and listed in the `compact` metadata): the optimiser's diagnostics and the
/// timings, which no report table, figure or claim reads, and the moments of the standardised
/// diversity D (0 and `d_scale` by construction, up to rounding noise). Each is a full-precision
/// float that compresses to about 8 bytes: together most of a record's size.
pub const DROPPED_ITERATION_FIELDS: [&str; 15] = [
    "d_mean",
    "d_std",
    "wall_time_s",
    "policy_loss",
    "value_loss",
    "omega_loss",
    "termination_loss",
    "entropy",
    "approx_kl",
    "clip_fraction",
    "explained_variance",
    "log_std_mean",
    "env_steps_per_s",
    "update_s",
    "rollout_s",
];

/// Decimals a compact record keeps of β's mean, quantiles and per-option means and of the
/// termination rate (the full log keeps every digit). Absolute decimals, not significant digits:
/// a DEOC run's β sinks to 10⁻⁴ and below, whose digits are noise to a figure or a claim.
pub const BETA_DECIMALS: i32 = 3;
/// Decimals a compact record keeps of the other option diagnostics: D's mean per option, β's
/// correlation with D, the per-option action means, stds and shares. With [`BETA_DECIMALS`], the
/// option durations to [`DURATION_DIGITS`] significant digits and the diversity bonus to 4, these
/// roundings are far below the noise over seeds; at full precision the option diagnostics were
/// half of a TDEOC record.
pub const OPTION_DECIMALS: i32 = 2;
/// Significant digits a compact record keeps of the option durations (steps).
pub const DURATION_DIGITS: i32 = 3;

/// Iterations apart of the per-option action statistics (`action_{mean,std,share}_by_option`) a
/// compact record keeps after its first `10 ×` this many iterations. They are K × action-dim
/// numbers an iteration, about half of a 4M-step record when kept on every one (Ant's 8
/// dimensions: 130 of 256 KB). Their reader, `results::options::OptionProfile`, reads the same
/// iterations from a full log, so a profile is the same from either.
pub const ACTION_STATS_STRIDE: u64 = 10;

/// Whether a compact record keeps iteration `iteration`'s per-option action statistics: the
/// first `10 ×` [`ACTION_STATS_STRIDE`] iterations (a short run's profile reads them all) and
/// every [`ACTION_STATS_STRIDE`]-th after.
pub fn keeps_action_stats(iteration: u64) -> bool {
    iteration < 10 * ACTION_STATS_STRIDE || iteration.is_multiple_of(ACTION_STATS_STRIDE)
}

/// `x` rounded to `decimals` decimal places.
fn rounded(x: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    (x * scale).round() / scale
}

/// `x` rounded to `digits` significant digits.
fn significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    rounded(x, digits - 1 - x.abs().log10().floor() as i32)
}

/// An iteration's metrics without the [`DROPPED_ITERATION_FIELDS`], the option diagnostics
/// rounded (see [`OPTION_DECIMALS`]).
fn thin(m: &IterationMetrics) -> IterationMetrics {
    let actions = |v: &Vec<f64>| match keeps_action_stats(m.iteration) {
        true => v.iter().map(|&a| rounded(a, OPTION_DECIMALS)).collect(),
        false => Vec::new(),
    };
    IterationMetrics {
        beta_mean: m.beta_mean.map(|b| rounded(b, BETA_DECIMALS)),
        beta_quantiles: m.beta_quantiles.iter().map(|&b| rounded(b, BETA_DECIMALS)).collect(),
        beta_d_correlation: m.beta_d_correlation.map(|r| rounded(r, OPTION_DECIMALS)),
        d_mean_by_option: m.d_mean_by_option.iter().map(|&d| rounded(d, OPTION_DECIMALS)).collect(),
        beta_mean_by_option: m.beta_mean_by_option.iter().map(|&b| rounded(b, BETA_DECIMALS)).collect(),
        termination_rate: m.termination_rate.map(|r| rounded(r, BETA_DECIMALS)),
        mean_option_duration: m.mean_option_duration.map(|d| significant(d, DURATION_DIGITS)),
        option_duration_quantiles: m.option_duration_quantiles.iter().map(|&d| significant(d, DURATION_DIGITS)).collect(),
        action_mean_by_option: actions(&m.action_mean_by_option),
        action_std_by_option: actions(&m.action_std_by_option),
        action_share_by_option: actions(&m.action_share_by_option),
        diversity_bonus_mean: m.diversity_bonus_mean.map(|b| significant(b, 4)),
        d_mean: None,
        d_std: None,
        wall_time_s: f64::NAN,
        policy_loss: f64::NAN,
        value_loss: f64::NAN,
        omega_loss: None,
        termination_loss: None,
        entropy: f64::NAN,
        approx_kl: f64::NAN,
        clip_fraction: f64::NAN,
        explained_variance: None,
        log_std_mean: Vec::new(),
        env_steps_per_s: f64::NAN,
        update_s: f64::NAN,
        rollout_s: f64::NAN,
        ..m.clone()
    }
}

/// The `/train/iteration` topic of a compact record: the full schema, with the dropped fields
/// typed `null` (the schema's name, `deoc.CompactIterationMetrics`, says which kind of file this is).
fn iteration_topic() -> Topic {
    let fields: Vec<FieldSpec> = IterationMetrics::FIELDS
        .iter()
        .map(|f| match DROPPED_ITERATION_FIELDS.contains(&f.name) {
            false => *f,
            true if f.ty == FieldType::NumberArray => {
                FieldSpec::req(f.name, FieldType::NumberArray, "Not kept in compact records (empty).")
            }
            true => FieldSpec::req(f.name, FieldType::Null, "Not kept in compact records (null)."),
        })
        .collect();
    Topic::from_fields(
        ITERATION_TOPIC,
        "deoc.CompactIterationMetrics",
        "Metrics of one training iteration, as a compact record keeps them.",
        &fields,
    )
}

/// The topic of a kept channel that is not decoded into a struct by the reader.
fn known_topic(name: &str) -> Option<Topic> {
    match name {
        EVAL_EPISODE_TOPIC => Some(EvalEpisodeRecord::topic()),
        TRAJECTORY_TOPIC => Some(TrajectoryRecord::topic()),
        _ => None,
    }
}

/// Recorded episode paths a compact record keeps of each phase (before and after a task switch):
/// the last ones, at least as many as the report draws (`report::trajectory::EPISODES_PER_PANEL`).
pub const PATHS_KEPT_PER_PHASE: usize = 10;

/// The last [`PATHS_KEPT_PER_PHASE`] `/train/trajectory` messages before the task switch and
/// after it, in log order.
fn last_paths(messages: &[StampedMessage]) -> Vec<&Value> {
    let switched = |m: &StampedMessage| m.json.get("task_switched").and_then(Value::as_bool).unwrap_or(false);
    let mut keep = Vec::new();
    for phase in [false, true] {
        let of_phase: Vec<&Value> = messages.iter().filter(|m| switched(m) == phase).map(|m| &m.json).collect();
        keep.extend_from_slice(&of_phase[of_phase.len().saturating_sub(PATHS_KEPT_PER_PHASE)..]);
    }
    keep.sort_by_key(|v| step_of(v));
    keep
}

/// The global step of a message of another topic (its `global_step` field, else 0).
fn step_of(json: &Value) -> u64 {
    json.get("global_step").and_then(Value::as_u64).unwrap_or(0)
}

/// The `compact` metadata: source files, every part's provenance, dropped channels, the writer.
fn compact_metadata(run: &RunRecord, dropped: &BTreeMap<String, usize>) -> BTreeMap<String, String> {
    let name = |p: &Path| p.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let parts: Vec<Value> = run
        .parts
        .iter()
        .map(|p| {
            json!({
                "part": p.part,
                "file": name(&p.path),
                "truncated": p.truncated,
                "resumed_from": p.resumed_from.map(|(i, g)| json!({"iteration": i, "global_step": g})),
                "provenance": p.provenance.as_ref().map(|pr| pr.to_metadata()),
            })
        })
        .collect();
    let files: Vec<String> = run.parts.iter().map(|p| name(&p.path)).collect();
    BTreeMap::from([
        ("source_files".to_string(), json!(files).to_string()),
        ("parts".to_string(), Value::Array(parts).to_string()),
        ("dropped".to_string(), json!(dropped).to_string()),
        ("dropped_iteration_fields".to_string(), json!(DROPPED_ITERATION_FIELDS).to_string()),
        ("made_by".to_string(), concat!("deoc-harness/", env!("CARGO_PKG_VERSION")).to_string()),
    ])
}

/// Logs `items` on `topic`, each at the log time `step(item)`; counts them in `kept`.
fn log_all<T: Serialize>(
    log: &mut RunLog,
    topic: &Topic,
    items: &[T],
    step: impl Fn(&T) -> u64,
    kept: &mut BTreeMap<String, usize>,
) -> Result<(), LogError> {
    for item in items {
        log.log(topic, step(item), item)?;
    }
    if !items.is_empty() {
        kept.insert(topic.name.clone(), items.len());
    }
    Ok(())
}

/// Writes the compact record of `run` (a run as [`super::read_run`] joined it) to `path`,
/// replacing the file if it exists (written to a temporary file first, then renamed).
pub fn write_compact(run: &RunRecord, path: &Path, options: CompactOptions) -> Result<CompactSummary, LogError> {
    let mut dropped: BTreeMap<String, usize> = BTreeMap::new();
    if !options.keep_episodes && !run.episodes.is_empty() {
        dropped.insert(EPISODE_TOPIC.to_string(), run.episodes.len());
    }
    for (topic, messages) in &run.other_topics {
        if known_topic(topic).is_none() {
            dropped.insert(topic.clone(), messages.len());
        } else if topic == TRAJECTORY_TOPIC && last_paths(messages).len() < messages.len() {
            dropped.insert(topic.clone(), messages.len() - last_paths(messages).len());
        }
    }
    let tmp = path.with_extension("mcap.tmp");
    // A write killed half-way leaves its temporary file; the record is rewritten from scratch.
    let _ = std::fs::remove_file(&tmp);
    let written = write_compact_to(run, &tmp, &dropped, options.keep_episodes).and_then(|kept| {
        std::fs::rename(&tmp, path).map_err(|source| LogError::Io { path: path.to_path_buf(), source })?;
        Ok(kept)
    });
    let kept = written.inspect_err(|_| {
        // A failed write (a full disk, most often) leaves no partial file behind.
        let _ = std::fs::remove_file(&tmp);
    })?;
    let bytes = std::fs::metadata(path).map_err(|source| LogError::Io { path: path.to_path_buf(), source })?.len();
    Ok(CompactSummary { path: path.to_path_buf(), bytes, kept, dropped })
}

/// Writes the compact record of `run` to the new file `tmp` (episodes if `keep_episodes`);
/// returns the messages kept, by topic.
fn write_compact_to(
    run: &RunRecord,
    tmp: &Path,
    dropped: &BTreeMap<String, usize>,
    keep_episodes: bool,
) -> Result<BTreeMap<String, usize>, LogError> {
    let mut log = RunLog::create_with(tmp, record_write_options())?;
    for (name, record) in &run.metadata {
        log.write_metadata(name, record.clone())?;
    }
    log.write_metadata(COMPACT_METADATA, compact_metadata(run, dropped))?;
    let mut kept = BTreeMap::new();
    let iterations: Vec<IterationMetrics> = run.iterations.iter().map(thin).collect();
    log_all(&mut log, &iteration_topic(), &iterations, |m| m.global_step, &mut kept)?;
    log_all(&mut log, &Event::topic(), &run.events, |e| e.global_step, &mut kept)?;
    if keep_episodes {
        log_all(&mut log, &EpisodeRecord::topic(), &run.episodes, |e| e.global_step, &mut kept)?;
    }
    for (topic, messages) in &run.other_topics {
        if let Some(t) = known_topic(topic) {
            let json: Vec<&Value> =
                if topic == TRAJECTORY_TOPIC { last_paths(messages) } else { messages.iter().map(|m| &m.json).collect() };
            log_all(&mut log, &t, &json, |v| step_of(v), &mut kept)?;
        }
    }
    log.finish()?;
    Ok(kept)
}
