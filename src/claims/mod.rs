//! The thesis's claims as verdicts: `experiments/claims.toml` ([`spec`]) judged on the runs of a
//! folder ([`judge`]), each check on the runs of its experiment read up to its cut
//! ([`crate::results::cut`]), on
//! per-run numbers ([`metric`]) with the report's bootstrap; written as `claims.csv`,
//! `claims.md` and the Claims section of the report ([`output`]).
pub mod error;
pub mod judge;
pub mod metric;
pub mod output;
pub mod spec;

pub use error::ClaimsError;
pub use judge::{judge_all, ClaimVerdict, Finding, Verdict};
pub use spec::{Check, CheckKind, Claim, ClaimSet, GroupSel, Metric};

/// Where the claims file is in the repository.
pub const CLAIMS_FILE: &str = "experiments/claims.toml";

/// The claims file this binary was built with (used when no claims file is at hand).
pub const BUILT_IN_CLAIMS: &str = include_str!("../../experiments/claims.toml");

impl ClaimSet {
    /// The claims this binary was built with ([`BUILT_IN_CLAIMS`]).
    pub fn built_in() -> Result<ClaimSet, ClaimsError> {
        ClaimSet::parse(std::path::Path::new(CLAIMS_FILE), BUILT_IN_CLAIMS)
    }

    /// `file` if given, else [`CLAIMS_FILE`] if it is here, else the built-in copy.
    pub fn load_or_default(file: Option<&std::path::Path>) -> Result<ClaimSet, ClaimsError> {
        match file {
            Some(path) => ClaimSet::load(path),
            None if std::path::Path::new(CLAIMS_FILE).exists() => ClaimSet::load(std::path::Path::new(CLAIMS_FILE)),
            None => ClaimSet::built_in(),
        }
    }
}
