//! Run logs: one MCAP file per training run (JSON messages with jsonschema schemas), readable in
//! Foxglove or any MCAP reader. Spec: /work/shared/spec/algorithms.md §11 ("What to log").
//!
//! Layout of a run file:
//! - metadata `config`: one key per top-level setting, each value the compact JSON text of that
//!   setting (strings keep their quotes, so every value parses back with `serde_json`);
//! - metadata `provenance`: see [`Provenance`];
//! - channels `/train/iteration`, `/train/episode`, `/event` plus any [`Topic`] other modules add.

pub mod compact;
pub mod error;
pub mod interrupt;
pub mod messages;
pub mod naming;
pub mod parts;
pub mod provenance;
pub mod read;
pub mod scan;
pub mod schema;
pub mod topic;
pub mod writer;

pub use error::LogError;
pub use interrupt::{install_interrupt_handler, install_stop_handler, StopFlag, StopReason, StopSource, EXIT_INTERRUPTED};
pub use messages::{EpisodeRecord, EvalEpisodeRecord, Event, IterationMetrics, TrajectoryRecord};
pub use naming::{part_file_stem, run_file_stem, split_part_file_name, unix_time_ns, utc_compact, utc_iso8601};
pub use parts::RunPart;
pub use provenance::Provenance;
pub use read::{read_run, read_run_part, RunRecord, StampedMessage};
pub use schema::{FieldSpec, FieldType};
pub use topic::Topic;
pub use writer::RunLog;
