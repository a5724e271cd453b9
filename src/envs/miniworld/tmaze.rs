//! MiniWorld-TMaze-v0 and its Left/Right variants (pixel-tasks.md §4): a stem x −1..8 joined at
//! x = 8 to a crossbar x 8..12, z −8..8; the box at the end of one arm; 280 steps. Named
//! `miniworld-tmaze` here (the continuous `tmaze` task keeps its name).
use super::error::MiniWorldError;
use super::room::{connect_rooms, Room, RoomTextures, Span};
use super::task::{MiniWorldTask, Placer};
use super::world::PlaceRequest;
use rand::Rng;
use std::f64::consts::FRAC_PI_4;

/// Task name of MiniWorld-TMaze-v0.
pub const TMAZE_NAME: &str = "miniworld-tmaze";
/// Task name of TMazeLeft-v0.
pub const TMAZE_LEFT_NAME: &str = "miniworld-tmaze-left";
/// Task name of TMazeRight-v0.
pub const TMAZE_RIGHT_NAME: &str = "miniworld-tmaze-right";
/// Episode length limit.
pub const TMAZE_MAX_STEPS: u32 = 280;
/// TMazeLeft's target (x, z): the −z arm, the agent's left when it faces +x.
pub const TMAZE_LEFT_TARGET: [f64; 2] = [10.0, -6.0];
/// TMazeRight's target (x, z).
pub const TMAZE_RIGHT_TARGET: [f64; 2] = [10.0, 6.0];
/// Index of the stem room.
const STEM: usize = 0;
/// Index of the crossbar room.
const CROSSBAR: usize = 1;

/// Where the box goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TMazeGoal {
    /// TMaze-v0: one draw picks the arm (0: z ∈ [−8, −6], 1: z ∈ [6, 8]).
    #[default]
    RandomArm,
    /// TMazeLeft-v0: around (10, −6).
    Left,
    /// TMazeRight-v0: around (10, 6).
    Right,
}

/// MiniWorld's TMaze (distinct from the continuous transfer task `envs::TMaze`).
#[derive(Debug, Clone, Copy, Default)]
pub struct MiniWorldTMaze {
    /// Where the box goes.
    pub goal: TMazeGoal,
}

impl MiniWorldTask for MiniWorldTMaze {
    fn name(&self) -> &'static str {
        match self.goal {
            TMazeGoal::RandomArm => TMAZE_NAME,
            TMazeGoal::Left => TMAZE_LEFT_NAME,
            TMazeGoal::Right => TMAZE_RIGHT_NAME,
        }
    }
    fn max_episode_steps(&self) -> u32 {
        TMAZE_MAX_STEPS
    }
    fn rooms(&self) -> Result<Vec<Room>, MiniWorldError> {
        let mut stem = Room::rect(-1.0, 8.0, -2.0, 2.0, RoomTextures::default());
        let mut crossbar = Room::rect(8.0, 12.0, -8.0, 8.0, RoomTextures::default());
        connect_rooms(&mut stem, &mut crossbar, Span::Z(-2.0, 2.0))?;
        Ok(vec![stem, crossbar])
    }
    /// Arm (1 draw, TMaze-v0 only) → box loop → box yaw → agent yaw U(−π/4, π/4) → agent loop.
    /// Left/Right pass the target as min = max bounds with no room, so each try picks a room by
    /// area and the box lands within its radius of the target (pixel-tasks.md §4).
    fn place(&self, placer: &mut Placer<'_>) -> Result<([f64; 2], f64), MiniWorldError> {
        let (_, _, z0, z1) = placer.world.rooms()[CROSSBAR].bounds();
        let target =
            |t: [f64; 2]| PlaceRequest { min_x: Some(t[0]), max_x: Some(t[0]), min_z: Some(t[1]), max_z: Some(t[1]), ..Default::default() };
        let req = match self.goal {
            TMazeGoal::RandomArm => {
                if placer.rng.gen_range(0..2) == 0 {
                    PlaceRequest { room: Some(CROSSBAR), max_z: Some(z0 + 2.0), ..Default::default() }
                } else {
                    PlaceRequest { room: Some(CROSSBAR), min_z: Some(z1 - 2.0), ..Default::default() }
                }
            }
            TMazeGoal::Left => target(TMAZE_LEFT_TARGET),
            TMazeGoal::Right => target(TMAZE_RIGHT_TARGET),
        };
        placer.place_box(&req)?;
        let dir = placer.rng.gen_range(-FRAC_PI_4..FRAC_PI_4);
        placer.place_agent(&PlaceRequest { room: Some(STEM), dir: Some(dir), ..Default::default() })
    }
}
