//! Typed errors of the neural-network module.

use thiserror::Error;

/// Errors raised by the networks, the optimiser and the normaliser.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum NnError {
    /// A network dimension (observation, action, hidden, options) was zero.
    #[error("invalid network size: {what} must be at least 1 (got {got})")]
    InvalidSize {
        /// Which dimension.
        what: &'static str,
        /// The value given.
        got: usize,
    },
    /// An input had the wrong shape.
    #[error("shape mismatch for {what}: expected {expected}, got {got}")]
    ShapeMismatch {
        /// Which input.
        what: &'static str,
        /// Expected size (rows, columns or length, as described by `what`).
        expected: usize,
        /// Actual size.
        got: usize,
    },
    /// The requested option index is not below the number of options.
    #[error("option index {option} out of range (num_options = {num_options})")]
    OptionOutOfRange {
        /// Requested option.
        option: usize,
        /// Number of options K.
        num_options: usize,
    },
    /// An Adam parameter group range is out of bounds or overlaps another group.
    #[error("invalid Adam parameter group {group}: {reason}")]
    InvalidParamGroup {
        /// Group index.
        group: usize,
        /// What is wrong.
        reason: String,
    },
    /// An empty minibatch was passed.
    #[error("empty minibatch")]
    EmptyMinibatch,
    /// A stored discrete action is not an index below the number of actions.
    #[error("stored action {value} is not a discrete action index below {n_actions}")]
    ActionOutOfRange {
        /// The stored value.
        value: f64,
        /// Number of discrete actions.
        n_actions: usize,
    },
    /// A frame was given to a network that reads vector observations.
    #[error("this network reads vector observations, not pixel frames")]
    NotPixels,
    /// A vector observation was given to a network that reads pixel frames.
    #[error("this network reads pixel frames, not vector observations")]
    PixelsOnly,
}
