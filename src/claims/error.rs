//! Typed errors of the claims file.
use std::path::PathBuf;

/// What can be wrong with `experiments/claims.toml`.
#[derive(Debug, thiserror::Error)]
pub enum ClaimsError {
    /// The file cannot be read.
    #[error("cannot read the claims file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key or a value of the wrong type (the message has line and column).
    #[error("{path}: {message}")]
    Toml {
        /// The file.
        path: PathBuf,
        /// The parser's message, with line, column and key.
        message: String,
    },
    /// A claim or one of its checks does not make sense.
    #[error("{path}: claim {claim}{}: {reason}", check.map_or(String::new(), |c| format!(", check {c}")))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The claim's id.
        claim: String,
        /// The check's number in the claim, from 1.
        check: Option<usize>,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// A file to hold the status table lacks its markers.
    #[error("{path} has no reproduction-status block: put the lines {begin} and {end} where the table goes")]
    NoStatusBlock {
        /// The file.
        path: PathBuf,
        /// The opening marker.
        begin: &'static str,
        /// The closing marker.
        end: &'static str,
    },
}
