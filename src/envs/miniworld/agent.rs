//! The agent: pose, camera and MiniWorld's movement rules (pixel-tasks.md §2 "Agent",
//! "Actions", "Collision"): a move is cancelled whole if the new position collides (no sliding);
//! turns are never blocked; `dir` is not wrapped.
use super::world::{World, AGENT_RADIUS};

/// The discrete actions, in MiniWorld's index order (the 3-action set is the first three).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// dir += turn_step.
    TurnLeft = 0,
    /// dir −= turn_step.
    TurnRight = 1,
    /// pos += forward_step·forward + forward_drift·right, unless that collides.
    MoveForward = 2,
    /// pos −= forward_step·forward, + forward_drift·right, unless that collides.
    MoveBack = 3,
}

impl Action {
    /// All actions by index.
    pub const ALL: [Action; 4] = [Action::TurnLeft, Action::TurnRight, Action::MoveForward, Action::MoveBack];

    /// The action with index `i`, if there is one.
    pub fn from_index(i: usize) -> Option<Action> {
        Action::ALL.get(i).copied()
    }

    /// Short name, as the render command accepts it.
    pub fn name(self) -> &'static str {
        match self {
            Action::TurnLeft => "left",
            Action::TurnRight => "right",
            Action::MoveForward => "forward",
            Action::MoveBack => "back",
        }
    }
}

/// The camera of one episode (MiniWorld's per-reset camera parameters).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AgentCamera {
    /// Eye height above the floor (m).
    pub height: f64,
    /// Eye displacement along the agent's forward direction (m).
    pub fwd_disp: f64,
    /// Pitch (degrees, up positive).
    pub pitch_deg: f64,
    /// Vertical field of view (degrees).
    pub fov_y_deg: f64,
}

/// The agent's pose in MiniWorld's frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Agent {
    /// Position (x, z).
    pub pos: [f64; 2],
    /// Yaw (rad), not wrapped.
    pub dir: f64,
    /// Camera of this episode.
    pub camera: AgentCamera,
}

impl Agent {
    /// Unit vector of forward movement, (x, z) = (cos dir, −sin dir).
    pub fn forward(&self) -> [f64; 2] {
        [self.dir.cos(), -self.dir.sin()]
    }

    /// Unit vector to the agent's right, (x, z) = (sin dir, cos dir).
    pub fn right(&self) -> [f64; 2] {
        [self.dir.sin(), self.dir.cos()]
    }

    /// Moves `distance` forward (negative: back) and `drift` to the right, unless the new
    /// position is within the agent's radius of a wall or an entity; returns whether it moved.
    pub fn try_move(&mut self, world: &World, distance: f64, drift: f64) -> bool {
        let (f, r) = (self.forward(), self.right());
        let next = [self.pos[0] + distance * f[0] + drift * r[0], self.pos[1] + distance * f[1] + drift * r[1]];
        if world.intersects(next, AGENT_RADIUS, None) {
            return false;
        }
        self.pos = next;
        true
    }

    /// Turns by `degrees` (positive: left).
    pub fn turn(&mut self, degrees: f64) {
        self.dir += degrees * std::f64::consts::PI / 180.0;
    }

    /// Eye position (x, y, z): pos + fwd_disp·forward + height·Y.
    pub fn eye(&self) -> [f64; 3] {
        let f = self.forward();
        [self.pos[0] + self.camera.fwd_disp * f[0], self.camera.height, self.pos[1] + self.camera.fwd_disp * f[1]]
    }

    /// Look direction (x, y, z): cos(pitch)·forward + sin(pitch)·Y.
    pub fn look(&self) -> [f64; 3] {
        let f = self.forward();
        let p = self.camera.pitch_deg.to_radians();
        [p.cos() * f[0], p.sin(), p.cos() * f[1]]
    }
}
