//! MiniWorld's OneRoom, TMaze and Sidewalk (thesis 4.1.3; facts in pixel-tasks.md), rebuilt on
//! MuJoCo: the worlds are generated MJCF rendered offscreen by MuJoCo ([`crate::mujoco::render`]),
//! movement, collision, placement, rewards and episode rules are MiniWorld's, in Rust.
//! Observations are 80 × 60 × 3 u8 RGB, row 0 at the top.
//!
//! [`MiniWorldEnv`] implements [`crate::envs::Task`] (pixels, discrete actions); each world is a
//! [`task::MiniWorldTask`], its building block (one file per world).
//!
//! Decisions the spec left open:
//! - Placement follows the 2020 release (the thesis's) by default; 2.1.0's regions are
//!   [`PlacementVersion::Miniworld2_1`]. Draw order is MiniWorld's, but the RNG is this crate's
//!   (ChaCha8 seeded by `reset(Some(seed))`, as every task here), so a seed gives other episodes
//!   than numpy's MT19937 or PCG64 would.
//! - The 4 thesis actions by default ([`ActionSet::Thesis4`]); an action outside the set is an
//!   error (MiniWorld ignores it).
//! - Domain randomisation (off by default, as in all three tasks) covers the per-step movement
//!   parameters and the per-reset camera; MiniWorld's sky, light, colour and texture
//!   randomisation is not implemented.
//! - Pixels are MuJoCo's, not MiniWorld's: geometry, camera, texture coordinates and the
//!   lighting formula are matched (see [`mjcf`]); MSAA is 4 samples (what Mesa gave
//!   MiniWorld's request for 8). For the same poses the frames equal MiniWorld's to rounding
//!   (tests/miniworld_reference.rs).
//! - MiniWorld's light is directional, from (1, 3.5, 1), not the positional light at
//!   (0, 2.5, 0) that pixel-tasks.md §2 describes: MiniWorld's code adds 1 to `light_pos`
//!   through a numpy broadcast and leaves w = 0 (see [`mjcf`]). The code is followed, since
//!   that is what the thesis's agents saw; with the spec's light the frames differed by
//!   25/255 on average.
//! - The top view is a near-orthographic perspective from 1 km up (MuJoCo 2.2 has no
//!   orthographic camera); its background is black, not the sky colour.
//! - The assets (Apache-2.0) ship in `mjcf/miniworld/` with MiniWorld's licence (NOTICE.md).
pub mod agent;
pub mod assets;
pub mod config;
pub mod env;
pub mod error;
pub mod mjcf;
pub mod oneroom;
pub mod params;
pub mod room;
pub mod sidewalk;
pub mod task;
pub mod tmaze;
pub mod world;

pub use agent::{Action, Agent};
pub use config::{ActionSet, MiniWorldConfig, PlacementVersion};
pub use env::{success_reward, MiniWorldEnv, MiniWorldState, TopRegion};
pub use error::MiniWorldError;
pub use oneroom::OneRoom;
pub use sidewalk::Sidewalk;
pub use tmaze::{MiniWorldTMaze, TMazeGoal};

/// Where things are in the current episode (MiniWorld's frame: (x, z), yaw in rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeState {
    /// Agent position.
    pub agent_pos: [f64; 2],
    /// Agent yaw (not wrapped).
    pub agent_dir: f64,
    /// Goal box position.
    pub goal_pos: [f64; 2],
    /// Steps taken this episode.
    pub step_count: u32,
}
