//! MiniWorld-OneRoom-v0 (pixel-tasks.md §3): one 10 × 10 m room, a red box anywhere, the agent
//! anywhere else; 180 steps.
use super::error::MiniWorldError;
use super::room::{Room, RoomTextures};
use super::task::{MiniWorldTask, Placer};
use super::world::PlaceRequest;

/// Task name.
pub const ONEROOM_NAME: &str = "oneroom";
/// Side of the room (m).
pub const ONEROOM_SIZE: f64 = 10.0;
/// Episode length limit.
pub const ONEROOM_MAX_STEPS: u32 = 180;

/// MiniWorld-OneRoom-v0.
#[derive(Debug, Clone, Copy, Default)]
pub struct OneRoom;

impl MiniWorldTask for OneRoom {
    fn name(&self) -> &'static str {
        ONEROOM_NAME
    }
    fn max_episode_steps(&self) -> u32 {
        ONEROOM_MAX_STEPS
    }
    fn rooms(&self) -> Result<Vec<Room>, MiniWorldError> {
        Ok(vec![Room::rect(0.0, ONEROOM_SIZE, 0.0, ONEROOM_SIZE, RoomTextures::default())])
    }
    /// Box loop (room choice + 3 uniforms per try) → box yaw → agent loop → agent yaw.
    fn place(&self, placer: &mut Placer<'_>) -> Result<([f64; 2], f64), MiniWorldError> {
        placer.place_box(&PlaceRequest::default())?;
        placer.place_agent(&PlaceRequest::default())
    }
}
