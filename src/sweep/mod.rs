//! Experiments at scale: an experiment file ([`experiment`]) expands into runs ([`plan`]); each
//! run lives in its own folder ([`folder`]: MCAP parts, checkpoints, stderr, a lock, status
//! files) and is run by [`exec`] — the same command locally ([`local`], N processes at a time)
//! and as a Slurm array task ([`slurm`]). The run folder is the only shared state; [`naming`]
//! gives each run a folder name of its own.
pub mod error;
pub mod exec;
pub mod experiment;
pub mod folder;
pub mod local;
pub mod naming;
pub mod parent;
pub mod plan;
pub mod record;
pub mod settings;
pub mod slurm;
pub mod status;

pub use error::{FilePos, SweepError, EXIT_HELD_ELSEWHERE, EXIT_NO_SPACE};
pub use experiment::{Experiment, GridAxis, Overrides, Setting};
pub use plan::{plan, RunPlan};
