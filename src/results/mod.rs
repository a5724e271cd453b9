//! Results read back from run logs, with no drawing: the runs ([`runs`], [`read`]), their
//! groups in display order ([`group`]), the numbers derived per run ([`view`], [`eval`],
//! [`success`], [`transfer`], [`summary`]), curves ([`curves`], [`smooth`]), per-run scores and
//! normalisation ([`scores`]), runs read up to a step ([`cut`]) and the rliable statistics
//! ([`stats`]).
//!
//! `crate::plot` draws these and `crate::report` composes them into a page; nothing here imports
//! either. Each module lists the decisions it makes; the main ones:
//! - Final score of a run: the mean return of the episodes that finished in the last 10 % of its
//!   iterations ([`stats::final_score`]); evaluation: the rounds in that window, else the last
//!   round ([`eval::final_eval_score`]).
//! - Groups: (task, algorithm, sweep overrides), in the display order PPO, OC, DEOC, TDEOC, then
//!   the others ([`group::ALGORITHM_ORDER`]); in a folder holding runs of several experiments the
//!   experiment joins the overrides (`{"experiment":…}`), since fixed settings and budgets differ.
//! - Bootstrap: [`stats::Bootstrap`] (2,000 resamples, 95 %, seed 0 by default; each estimate on
//!   its own ChaCha8 stream named by the estimate, so the numbers are the same on every run).
pub mod curves;
pub mod cut;
pub mod error;
pub mod eval;
pub mod group;
pub mod inputs;
pub mod localisation;
pub mod options;
pub mod read;
pub mod runs;
pub mod scores;
pub mod smooth;
pub mod stats;
pub mod success;
pub mod summary;
pub mod topics;
pub mod transfer;
pub mod view;

pub use error::ResultsError;
