//! MiniWorld-Sidewalk-v0 (pixel-tasks.md §5): a 3 × 12 m sidewalk open onto a 6 × 160 m street,
//! no ceilings, a building and five cones; the box at the far end of the sidewalk; stepping into
//! the street ends the episode with reward 0; 150 steps.
use super::error::MiniWorldError;
use super::room::{connect_rooms, Room, RoomTextures, Span};
use super::task::{MeshEntity, MiniWorldTask, Placer};
use super::world::{PlaceRequest, World};
use std::f64::consts::PI;

/// Task name.
pub const SIDEWALK_NAME: &str = "sidewalk";
/// Episode length limit.
pub const SIDEWALK_MAX_STEPS: u32 = 150;
/// Number of cones, at (1, 2i) for i = 1…5.
pub const CONES: usize = 5;
const SIDEWALK: usize = 0;
const STREET: usize = 1;
const BUILDING: MeshEntity = MeshEntity { name: "building", height: 30.0 };
const CONE: MeshEntity = MeshEntity { name: "cone", height: 0.75 };

/// MiniWorld's Sidewalk.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sidewalk;

impl MiniWorldTask for Sidewalk {
    fn name(&self) -> &'static str {
        SIDEWALK_NAME
    }
    fn max_episode_steps(&self) -> u32 {
        SIDEWALK_MAX_STEPS
    }
    fn rooms(&self) -> Result<Vec<Room>, MiniWorldError> {
        let mut sidewalk = Room::rect(-3.0, 0.0, 0.0, 12.0, RoomTextures { floor: "concrete_tiles", wall: "brick_wall", ceiling: None });
        let mut street = Room::rect(0.0, 6.0, -80.0, 80.0, RoomTextures { floor: "asphalt", wall: "concrete", ceiling: None });
        connect_rooms(&mut sidewalk, &mut street, Span::Z(0.0, 12.0))?;
        Ok(vec![sidewalk, street])
    }
    fn meshes(&self) -> Vec<MeshEntity> {
        std::iter::once(BUILDING).chain(std::iter::repeat_n(CONE, CONES)).collect()
    }
    /// Building at (30, 30) yaw −π (no draws) → 5 cone yaws → box loop (z ∈ [10, 12]) → box
    /// yaw → agent loop (z ∈ [0, 1.5]) → agent yaw.
    fn place(&self, placer: &mut Placer<'_>) -> Result<([f64; 2], f64), MiniWorldError> {
        placer.place_mesh(0, [30.0, 30.0], Some(-PI))?;
        for i in 1..=CONES {
            placer.place_mesh(i, [1.0, 2.0 * i as f64], None)?;
        }
        let (_, _, _, z1) = placer.world.rooms()[SIDEWALK].bounds();
        placer.place_box(&PlaceRequest { room: Some(SIDEWALK), min_z: Some(z1 - 2.0), max_z: Some(z1), ..Default::default() })?;
        placer.place_agent(&PlaceRequest { room: Some(SIDEWALK), min_z: Some(0.0), max_z: Some(1.5), ..Default::default() })
    }
    /// The agent's centre strictly inside the street.
    fn fails(&self, world: &World, agent_pos: [f64; 2]) -> bool {
        world.rooms()[STREET].point_inside(agent_pos)
    }
}
