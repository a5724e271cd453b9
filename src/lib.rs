//! Research harness for "Diversity Enriched Option-Critic": PPO, option-critic (PPOC), DEOC and
//! TDEOC on MuJoCo 2.2 locomotion tasks, with MCAP logs.
#![deny(missing_docs)]

pub mod algo;
pub mod bench;
pub mod checkpoint;
pub mod claims;
pub mod cli;
pub mod envs;
pub mod fourrooms;
pub mod log;
pub mod mujoco;
pub mod nn;
pub mod plot;
pub mod replay;
pub mod report;
pub mod results;
pub mod settings;
pub mod sweep;
pub mod train;
pub mod video;
