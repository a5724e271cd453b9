//! Pure, environment-free pieces of the learners (spec: algorithms.md §1, §3–§9):
//! GAE over option values, the diversity bonus and D signal, PPOC's sample-reuse store,
//! and the training configuration.

pub mod config;
pub mod diversity;
pub mod error;
pub mod learner;
pub mod gae;
pub mod presets;
pub mod reuse;
pub mod reward;
pub mod rollout;
pub mod sample;
pub mod termination;
pub mod seeding;
pub mod update;
mod validate;
