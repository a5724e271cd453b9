//! Where the camera of a task's video stands ([`crate::envs::Task::shot`], as Gymnasium's
//! `DEFAULT_CAMERA_CONFIG` lives with its task): a tracking camera beside (or behind) the robot
//! for the locomotion and obstacle tasks, a fixed camera above the maze for the TMaze.
//!
//! The tracking camera is MuJoCo's `mjCAMERA_TRACKING` geometry (look-at point, distance,
//! azimuth, elevation; Gymnasium v4's `DEFAULT_CAMERA_CONFIG` distances and elevation) with one
//! change: it follows the tracked body in x and y only and keeps its look-at height fixed, so
//! the floor stays still in the picture and a jump shows as the robot rising in the frame.
use crate::mujoco::render::CameraPose;

/// Vertical field of view of every shot (degrees; MuJoCo's default `fovy`).
pub const FOVY_DEG: f64 = 45.0;

/// How one task is filmed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shot {
    /// Follows a body in x and y at a fixed distance and direction.
    Tracking {
        /// The body followed (its frame origin, `xpos`).
        body: &'static str,
        /// Distance from the look-at point (m).
        distance: f64,
        /// Azimuth of the viewing direction (degrees; 90 looks along +y, so +x runs to the right).
        azimuth_deg: f64,
        /// Elevation of the viewing direction (degrees; negative looks down).
        elevation_deg: f64,
        /// Height of the look-at point (m).
        lookat_z: f64,
    },
    /// Looks straight down at a fixed point, +y up in the picture.
    Top {
        /// The point looked at.
        centre: [f64; 3],
        /// Height of the camera above it (m).
        distance: f64,
    },
}

impl Shot {
    /// The side view of a planar robot: tracks the torso at `distance` m, looking along +y from
    /// 20° above, at the look-at height `lookat_z` (Gymnasium v4's distances and elevation).
    pub const fn side(distance: f64, lookat_z: f64) -> Shot {
        Shot::Tracking { body: "torso", distance, azimuth_deg: 90.0, elevation_deg: -20.0, lookat_z }
    }

    /// The camera for a tracked body at `body_pos` (ignored by a top shot).
    pub fn camera(&self, body_pos: [f64; 3]) -> CameraPose {
        match *self {
            Shot::Tracking { distance, azimuth_deg, elevation_deg, lookat_z, .. } => {
                let (az, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
                let forward = [az.cos() * el.cos(), az.sin() * el.cos(), el.sin()];
                let lookat = [body_pos[0], body_pos[1], lookat_z];
                let eye = [lookat[0] - distance * forward[0], lookat[1] - distance * forward[1], lookat[2] - distance * forward[2]];
                CameraPose { eye, forward, up: [0.0, 0.0, 1.0], fovy_deg: FOVY_DEG, near: 0.05, far: 100.0 }
            }
            Shot::Top { centre, distance } => CameraPose {
                eye: [centre[0], centre[1], centre[2] + distance],
                forward: [0.0, 0.0, -1.0],
                up: [0.0, 1.0, 0.0],
                fovy_deg: FOVY_DEG,
                near: 0.01,
                far: 10.0,
            },
        }
    }

    /// The tracked body, if any.
    pub fn body(&self) -> Option<&'static str> {
        match self {
            Shot::Tracking { body, .. } => Some(body),
            Shot::Top { .. } => None,
        }
    }
}
