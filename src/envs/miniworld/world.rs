//! The world of one episode: rooms, wall segments and entities; MiniWorld's collision test
//! (`intersect`) and entity placement (`place_entity`), pixel-tasks.md §2 "Collision",
//! "Placement".
use super::config::PlacementVersion;
use super::error::MiniWorldError;
use super::room::{distance_to_segment, Room, WallSegment};
use rand::Rng;
use std::f64::consts::PI;

/// The agent's collision radius (m); MiniWorld's `bot_radius` parameter is never used.
pub const AGENT_RADIUS: f64 = 0.4;
/// Side of the goal box (m).
pub const BOX_SIZE: f64 = 0.8;
/// The box's collision radius: half its x–z diagonal, 0.8·√2/2.
pub const BOX_RADIUS: f64 = BOX_SIZE * std::f64::consts::SQRT_2 / 2.0;
/// Placement gives up after this many rejected samples (MiniWorld retries forever).
pub const MAX_PLACEMENT_TRIES: usize = 100_000;

/// What an entity is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum EntityKind {
    /// The red goal box.
    GoalBox,
    /// A static mesh (MiniWorld's `MeshEnt`), by index into the task's mesh list.
    Mesh(usize),
}

/// An object in the world (the agent is kept apart, see [`super::agent::Agent`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Entity {
    /// What it is.
    pub kind: EntityKind,
    /// Position (x, z) of its base centre.
    pub pos: [f64; 2],
    /// Yaw (rad).
    pub dir: f64,
    /// Collision radius (m).
    pub radius: f64,
}

/// Where to place an entity (MiniWorld's `place_entity` arguments).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlaceRequest {
    /// The room to place in; `None` picks one per try, weighted by area.
    pub room: Option<usize>,
    /// Overrides of the room's bounds (min_x, max_x, min_z, max_z).
    pub min_x: Option<f64>,
    /// See `min_x`.
    pub max_x: Option<f64>,
    /// See `min_x`.
    pub min_z: Option<f64>,
    /// See `min_x`.
    pub max_z: Option<f64>,
    /// Exact position: no sampling and no collision check.
    pub pos: Option<[f64; 2]>,
    /// Yaw; `None` draws U(−π, π) after the position.
    pub dir: Option<f64>,
}

/// Rooms, their wall segments and the entities placed so far.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    rooms: Vec<Room>,
    segments: Vec<WallSegment>,
    /// Entities in placement order.
    pub entities: Vec<Entity>,
}

impl World {
    /// A world of `rooms` (joined already) with no entities.
    pub fn new(rooms: Vec<Room>) -> World {
        let segments = rooms.iter().flat_map(Room::wall_segments).collect();
        World { rooms, segments, entities: Vec::new() }
    }

    /// The rooms, in the order the task added them.
    pub fn rooms(&self) -> &[Room] {
        &self.rooms
    }

    /// The floor-level wall segments of all rooms.
    pub fn segments(&self) -> &[WallSegment] {
        &self.segments
    }

    /// (min_x, max_x, min_z, max_z) over all rooms.
    pub fn bounds(&self) -> (f64, f64, f64, f64) {
        self.rooms.iter().map(Room::bounds).fold((f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY), |a, b| {
            (a.0.min(b.0), a.1.max(b.1), a.2.min(b.2), a.3.max(b.3))
        })
    }

    /// MiniWorld's `intersect`: a circle of `radius` at `pos` is closer than `radius` to a wall
    /// segment, or closer than `radius + r` to an entity of radius r (entity `skip` excepted).
    pub fn intersects(&self, pos: [f64; 2], radius: f64, skip: Option<usize>) -> bool {
        self.segments.iter().any(|s| distance_to_segment(pos, s) < radius)
            || self
                .entities
                .iter()
                .enumerate()
                .any(|(i, e)| Some(i) != skip && (e.pos[0] - pos[0]).hypot(e.pos[1] - pos[1]) < radius + e.radius)
    }

    /// Picks a room index with probability proportional to area, from one uniform draw
    /// (numpy's `choice(n, p=...)`: the first index whose cumulative probability exceeds it).
    fn choose_room(&self, rng: &mut impl Rng) -> usize {
        let total: f64 = self.rooms.iter().map(Room::area).sum();
        let u: f64 = rng.gen();
        let mut cumulative = 0.0;
        for (i, r) in self.rooms.iter().enumerate() {
            cumulative += r.area() / total;
            if u < cumulative {
                return i;
            }
        }
        self.rooms.len() - 1
    }

    /// MiniWorld's `place_entity` for an entity of `radius`: returns (position, yaw), drawing
    /// per try a room (if none is given: 1 draw) and a uniform 3-vector (3 draws, y = 0) over
    /// the bounds shrunk (2020) or grown (2.1.0) by the radius, until the point is strictly
    /// inside the room and collides with nothing; then the yaw (1 draw) unless given.
    pub fn sample_placement(
        &self,
        rng: &mut impl Rng,
        req: &PlaceRequest,
        radius: f64,
        version: PlacementVersion,
    ) -> Result<([f64; 2], f64), MiniWorldError> {
        let yaw = |rng: &mut dyn rand::RngCore| req.dir.unwrap_or_else(|| rng.gen_range(-PI..PI));
        if let Some(pos) = req.pos {
            return Ok((pos, yaw(rng)));
        }
        let margin = match version {
            PlacementVersion::Miniworld2020 => radius,
            PlacementVersion::Miniworld2_1 => -radius,
        };
        for _ in 0..MAX_PLACEMENT_TRIES {
            let room = &self.rooms[req.room.unwrap_or_else(|| self.choose_room(rng))];
            let (rx0, rx1, rz0, rz1) = room.bounds();
            let (lx, hx) = (req.min_x.unwrap_or(rx0) + margin, req.max_x.unwrap_or(rx1) - margin);
            let (lz, hz) = (req.min_z.unwrap_or(rz0) + margin, req.max_z.unwrap_or(rz1) - margin);
            // numpy's uniform(low, high) = low + (high − low)·U[0, 1), also when low > high.
            let x = lx + (hx - lx) * rng.gen::<f64>();
            let _y: f64 = rng.gen();
            let z = lz + (hz - lz) * rng.gen::<f64>();
            let pos = [x, z];
            if !room.point_inside(pos) || self.intersects(pos, radius, None) {
                continue;
            }
            return Ok((pos, yaw(rng)));
        }
        Err(MiniWorldError::PlacementFailed { tries: MAX_PLACEMENT_TRIES })
    }

    /// Places an entity as [`World::sample_placement`] does and adds it; returns its index.
    pub fn place(
        &mut self,
        rng: &mut impl Rng,
        kind: EntityKind,
        radius: f64,
        req: &PlaceRequest,
        version: PlacementVersion,
    ) -> Result<usize, MiniWorldError> {
        let (pos, dir) = self.sample_placement(rng, req, radius, version)?;
        self.entities.push(Entity { kind, pos, dir, radius });
        Ok(self.entities.len() - 1)
    }
}
