//! The agent's path through an episode with its options (thesis Fig. 4.13: TMaze trajectories
//! coloured by the active option, terminations marked; Fig. 4.15's hops). The collector records
//! every episode while recording is on and keeps the ones that end in a sampled iteration.
//! Positions are `qpos[0], qpos[1]`: x–y for the TMaze, Ant and Humanoid; x and height for the
//! planar tasks.
use serde::{Deserialize, Serialize};

/// One episode's path (or the part recorded so far).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Global step at the episode's end.
    pub global_step: u64,
    /// x of s_0 … s_n.
    pub x: Vec<f64>,
    /// y of s_0 … s_n.
    pub y: Vec<f64>,
    /// The option that acted at step t (n values).
    pub option: Vec<u64>,
    /// The option terminated at s_{t+1} (n values; never at the episode's end).
    pub terminated: Vec<bool>,
    /// The task switch (transfer tasks) had happened before the episode started.
    pub task_switched: bool,
}

impl Trajectory {
    /// Starts a path at `position` (x, y of s_0).
    pub fn start(position: [f64; 2], task_switched: bool) -> Trajectory {
        Trajectory { x: vec![position[0]], y: vec![position[1]], task_switched, ..Default::default() }
    }

    /// Adds one step: the option that acted, the position reached, and whether it terminated there.
    pub fn push(&mut self, option: usize, position: [f64; 2], terminated: bool) {
        self.option.push(option as u64);
        self.x.push(position[0]);
        self.y.push(position[1]);
        self.terminated.push(terminated);
    }
}

/// x, y of an environment's state: its first two generalised coordinates.
pub fn position(qpos: &[f64]) -> [f64; 2] {
    [qpos.first().copied().unwrap_or(0.0), qpos.get(1).copied().unwrap_or(0.0)]
}
