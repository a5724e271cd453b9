//! Typed errors of the four-rooms module.

use thiserror::Error;

/// Everything that can go wrong when configuring or running four-rooms.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FourRoomsError {
    /// A state index outside the 104 free cells.
    #[error("state {state} is not a free cell (there are {num_states} free cells)")]
    InvalidState {
        /// The offending state index.
        state: usize,
        /// Number of free cells.
        num_states: usize,
    },
    /// An action index outside up/down/left/right.
    #[error("action {action} is not one of the 4 actions (0=up, 1=down, 2=left, 3=right)")]
    InvalidAction {
        /// The offending action index.
        action: usize,
    },
    /// A configuration field with an unusable value.
    #[error("invalid configuration: {field} = {value} ({reason})")]
    InvalidConfig {
        /// Name of the configuration field.
        field: &'static str,
        /// The value, formatted.
        value: String,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// An algorithm name that is neither `oc` nor `tdeoc`.
    #[error("unknown four-rooms algorithm {0:?} (expected \"oc\" or \"tdeoc\")")]
    UnknownAlgorithm(String),
    /// A named choice got a value that is not one of its choices.
    #[error("unknown value {value:?} for {setting}; valid values: {valid}")]
    UnknownChoice {
        /// The setting.
        setting: &'static str,
        /// The value given.
        value: String,
        /// The valid values, comma-separated.
        valid: String,
    },
    /// Tuning and evaluation would use the same seed (the thesis evaluated on fresh seeds).
    #[error("the evaluation seed {seed} equals the tuning seed; pass a different --seed or --tune-seed so the chosen settings are evaluated on fresh runs")]
    TuneSeedReused {
        /// The seed given for both.
        seed: u64,
    },
    /// A worker thread panicked (a bug, reported rather than propagated).
    #[error("worker thread failed: {0}")]
    Worker(String),
}
