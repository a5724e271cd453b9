//! `mujoco-train report`: one self-contained HTML page (plus figures, `scores.csv` and
//! `summary.md`) that says what a sweep found, with rliable's statistics.
pub mod collect;
pub mod error;
pub mod stats;
pub mod topics;
pub mod transfer;
