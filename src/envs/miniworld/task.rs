//! What a MiniWorld task defines (its `_gen_world` and `step` override): rooms, static meshes,
//! per-episode placement in MiniWorld's RNG order, and any rule beyond the goal test.
use super::config::PlacementVersion;
use super::error::MiniWorldError;
use super::room::Room;
use super::world::{EntityKind, PlaceRequest, World, AGENT_RADIUS, BOX_RADIUS};
use rand_chacha::ChaCha8Rng;

/// A static mesh entity of a task (MiniWorld's `MeshEnt(mesh_name, height)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshEntity {
    /// Mesh name (file stem under `meshes/`).
    pub name: &'static str,
    /// Height it is scaled to (m).
    pub height: f64,
}

/// Places the entities of one episode, drawing from the episode RNG.
pub struct Placer<'a> {
    /// The world being filled (rooms set, entities appended in placement order).
    pub world: &'a mut World,
    /// The episode RNG (ChaCha8, seeded at reset).
    pub rng: &'a mut ChaCha8Rng,
    /// Placement regions in force.
    pub version: PlacementVersion,
    /// Collision radius of each of the task's meshes, by index.
    pub mesh_radii: &'a [f64],
}

impl Placer<'_> {
    /// Places the goal box.
    pub fn place_box(&mut self, req: &PlaceRequest) -> Result<(), MiniWorldError> {
        self.world.place(self.rng, EntityKind::GoalBox, BOX_RADIUS, req, self.version).map(|_| ())
    }

    /// Places mesh `index` of the task's list at `pos`, with yaw `dir` or U(−π, π) (1 draw).
    pub fn place_mesh(&mut self, index: usize, pos: [f64; 2], dir: Option<f64>) -> Result<(), MiniWorldError> {
        let req = PlaceRequest { pos: Some(pos), dir, ..Default::default() };
        self.world.place(self.rng, EntityKind::Mesh(index), self.mesh_radii[index], &req, self.version).map(|_| ())
    }

    /// Samples the agent's position and yaw (the agent is not an entity of the world).
    pub fn place_agent(&mut self, req: &PlaceRequest) -> Result<([f64; 2], f64), MiniWorldError> {
        self.world.sample_placement(self.rng, req, AGENT_RADIUS, self.version)
    }
}

/// One MiniWorld task.
pub trait MiniWorldTask {
    /// Name, as on the command line.
    fn name(&self) -> &'static str;
    /// Episode length limit (truncation).
    fn max_episode_steps(&self) -> u32;
    /// The rooms, joined (the same every episode).
    fn rooms(&self) -> Result<Vec<Room>, MiniWorldError>;
    /// The static meshes, in placement order.
    fn meshes(&self) -> Vec<MeshEntity> {
        Vec::new()
    }
    /// Places meshes, the box and the agent (returns its position and yaw), in MiniWorld's order.
    fn place(&self, placer: &mut Placer<'_>) -> Result<([f64; 2], f64), MiniWorldError>;
    /// A rule checked after each move, before the goal test: `true` ends the episode with
    /// reward 0 (Sidewalk's street). None by default.
    fn fails(&self, _world: &World, _agent_pos: [f64; 2]) -> bool {
        false
    }
}
