//! [`Task`]: the one vocabulary of a task, whichever kind it is — the locomotion and obstacle
//! tasks ([`LocomotionEnv`](super::LocomotionEnv), [`ObstacleEnv`](super::ObstacleEnv)), the
//! TMaze ([`TMaze`](super::TMaze)): f64 observations and continuous actions; the MiniWorld
//! pixel tasks ([`MiniWorldEnv`](super::miniworld::MiniWorldEnv)): u8 frames and discrete actions. The learner, the evaluation,
//! checkpoints, videos and the report ask a task what they need (its [`TaskSpec`]: observation
//! shape, actions, kind; its [`Snapshot`] and [`Shot`] for a video) through this trait, never
//! read it from its name. A discrete action arrives as one f64 value, its index.
use super::miniworld::MiniWorldState;
use super::registry::{find, Build, TaskKind, ALL_TASK_NAMES};
use super::shot::Shot;
use super::{EnvError, EnvOptions, EnvState, StepOutcome, TaskSwitch};
use crate::mujoco::{Data, Model};
use crate::nn::{ActionDist, ImageShape};
use std::sync::Arc;

/// An observation borrowed from a task.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObsRef<'a> {
    /// A vector observation.
    Vector(&'a [f64]),
    /// An RGB frame, height × width × 3, row 0 at the top.
    Pixels(&'a [u8]),
}

impl<'a> ObsRef<'a> {
    /// The vector observation (`None` for a frame).
    pub fn vector(self) -> Option<&'a [f64]> {
        match self {
            ObsRef::Vector(v) => Some(v),
            ObsRef::Pixels(_) => None,
        }
    }
    /// The frame (`None` for a vector observation).
    pub fn pixels(self) -> Option<&'a [u8]> {
        match self {
            ObsRef::Pixels(p) => Some(p),
            ObsRef::Vector(_) => None,
        }
    }
}

/// What a task's observations are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObsShape {
    /// Vectors of this length.
    Vector(usize),
    /// Frames of this shape.
    Pixels(ImageShape),
}

/// Sizes, bounds and kind of a task: everything a caller asks before stepping it.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskSpec {
    /// Task name (e.g. "hopper"), as on the command line.
    pub name: String,
    /// What kind of task it is (its registry entry's).
    pub kind: TaskKind,
    /// The observations.
    pub obs: ObsShape,
    /// The actions: Gaussian-policy continuous actions or discrete indices.
    pub actions: ActionDist,
    /// Lower action bounds (the actuators' ctrlrange; empty for discrete actions).
    pub action_low: Vec<f64>,
    /// Upper action bounds (empty for discrete actions).
    pub action_high: Vec<f64>,
    /// Episode length limit (truncation): 1000 for the locomotion and obstacle tasks, 500 for
    /// the TMaze, the MiniWorld task's own for a pixel task.
    pub max_episode_steps: usize,
    /// Simulated seconds per step, timestep × frame skip (`None` for the pixel tasks, which
    /// have no simulated time).
    pub dt: Option<f64>,
}

impl TaskSpec {
    /// Values of one observation: the vector's length or the frame's bytes.
    pub fn obs_dim(&self) -> usize {
        match self.obs {
            ObsShape::Vector(d) => d,
            ObsShape::Pixels(f) => f.len(),
        }
    }
    /// Values of one action: act_dim (continuous) or 1, the index (discrete).
    pub fn act_dim(&self) -> usize {
        self.actions.action_width()
    }
    /// Number of discrete actions (`None` for continuous actions).
    pub fn n_actions(&self) -> Option<usize> {
        match self.actions {
            ActionDist::Categorical { n_actions } => Some(n_actions),
            ActionDist::Gaussian { .. } => None,
        }
    }
    /// The frame shape of a pixel task (`None` for vector observations).
    pub fn frame(&self) -> Option<ImageShape> {
        match self.obs {
            ObsShape::Pixels(f) => Some(f),
            ObsShape::Vector(_) => None,
        }
    }
}

/// What a video keeps of a state to draw it again.
#[derive(Debug, Clone)]
pub enum Snapshot {
    /// A MuJoCo task: the model it runs on (a transfer task's changes at its switch) and `qpos`.
    Physics {
        /// The current model.
        model: Arc<Model>,
        /// Generalised positions.
        qpos: Vec<f64>,
    },
    /// A MiniWorld task: the observation (what the network got) and the world's state.
    World {
        /// Observation width and height (pixels).
        size: (usize, usize),
        /// The observation (height × width × 3 RGB, row 0 at the top).
        obs: Vec<u8>,
        /// Agent pose, entities, RNG.
        state: Box<MiniWorldState>,
    },
}

/// A task: what the learner, the evaluation, checkpoints, videos and the report drive and ask.
pub trait Task {
    /// Sizes, bounds and kind.
    fn spec(&self) -> &TaskSpec;
    /// Starts an episode with the task's reset noise; `Some(seed)` reseeds the task's RNG first
    /// (as Gymnasium's `reset(seed=...)`), `None` continues its stream. Returns the observation.
    fn reset(&mut self, seed: Option<u64>) -> Result<ObsRef<'_>, EnvError>;
    /// Starts an episode at the model's reference pose `qpos0` with zero velocity and no noise
    /// (physics tasks; the pixel tasks refuse).
    fn reset_exact(&mut self) -> Result<ObsRef<'_>, EnvError> {
        Err(EnvError::NoExactReset { task: self.spec().name.clone() })
    }
    /// One step with `action` (act_dim values, or one discrete index).
    fn step(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError>;
    /// The current observation.
    fn observation(&self) -> ObsRef<'_>;
    /// The simulation of a physics task (qpos, qvel, contacts, its model); `None` for the pixel
    /// tasks.
    fn physics(&self) -> Option<&Data> {
        None
    }
    /// The agent's position for episode paths (x–y of the first two generalised coordinates;
    /// MiniWorld's (x, z)).
    fn agent_position(&self) -> [f64; 2];
    /// Whether no geom touches the floor after the last step (`None` for a task without a
    /// floor geom): the hopper "in the air" of thesis Fig. 4.15.
    fn airborne(&self) -> Option<bool> {
        None
    }
    /// The task change applied by the last reset, returned once (then `None`); tasks without a
    /// switch always return `None`.
    fn take_task_switch(&mut self) -> Option<TaskSwitch> {
        None
    }
    /// Everything needed to continue exactly from here (mid-episode included), for checkpoints.
    fn save_state(&self) -> Result<EnvState, EnvError>;
    /// Continues from a state saved by the same task on the same model; the next `step` gives
    /// bit for bit what it would have given without the save.
    fn restore_state(&mut self, state: &EnvState) -> Result<(), EnvError>;
    /// What a video keeps of the current state (`None`: a task a video cannot film, e.g. a
    /// test's scripted task).
    fn snapshot(&self) -> Option<Snapshot> {
        None
    }
    /// The camera a video films this task from (`None` for the pixel tasks, whose video shows
    /// the agent's own view beside the world from above).
    fn shot(&self) -> Option<Shot> {
        None
    }
}

impl<T: Task + ?Sized> Task for Box<T> {
    fn spec(&self) -> &TaskSpec {
        self.as_ref().spec()
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<ObsRef<'_>, EnvError> {
        self.as_mut().reset(seed)
    }
    fn reset_exact(&mut self) -> Result<ObsRef<'_>, EnvError> {
        self.as_mut().reset_exact()
    }
    fn step(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError> {
        self.as_mut().step(action)
    }
    fn observation(&self) -> ObsRef<'_> {
        self.as_ref().observation()
    }
    fn physics(&self) -> Option<&Data> {
        self.as_ref().physics()
    }
    fn agent_position(&self) -> [f64; 2] {
        self.as_ref().agent_position()
    }
    fn airborne(&self) -> Option<bool> {
        self.as_ref().airborne()
    }
    fn take_task_switch(&mut self) -> Option<TaskSwitch> {
        self.as_mut().take_task_switch()
    }
    fn save_state(&self) -> Result<EnvState, EnvError> {
        self.as_ref().save_state()
    }
    fn restore_state(&mut self, state: &EnvState) -> Result<(), EnvError> {
        self.as_mut().restore_state(state)
    }
    fn snapshot(&self) -> Option<Snapshot> {
        self.as_ref().snapshot()
    }
    fn shot(&self) -> Option<Shot> {
        self.as_ref().shot()
    }
}

/// The x–y of a physics task's first two generalised coordinates (its agent's position).
pub(crate) fn planar_position(data: &Data) -> [f64; 2] {
    let q = data.qpos();
    [q.first().copied().unwrap_or(0.0), q.get(1).copied().unwrap_or(0.0)]
}

/// A physics task's [`Snapshot`].
pub(crate) fn physics_snapshot(data: &Data) -> Option<Snapshot> {
    Some(Snapshot::Physics { model: data.model().clone(), qpos: data.qpos().to_vec() })
}

/// Builds any task by name from `options` (its registry entry's constructor); an unknown name
/// lists the valid ones, an option that does not apply to the task is refused.
pub fn make(name: &str, options: &EnvOptions) -> Result<Box<dyn Task>, EnvError> {
    let Some(entry) = find(name) else {
        return Err(EnvError::UnknownTask { name: name.to_string(), valid: ALL_TASK_NAMES.join(", ") });
    };
    match entry.build {
        Build::Physics(build) => {
            if options.pixel_actions != Default::default() {
                return Err(EnvError::BadOption {
                    task: name.to_string(),
                    option: "pixel_actions",
                    reason: "only the pixel tasks (oneroom, miniworld-tmaze, sidewalk) have discrete action sets",
                });
            }
            if options.contact_forces && !entry.contact_forces {
                return Err(EnvError::BadOption {
                    task: name.to_string(),
                    option: "contact_forces",
                    reason: "only Ant has contact-force observations",
                });
            }
            if options.transfer.is_some() && entry.switch.is_none() {
                return Err(EnvError::BadOption {
                    task: name.to_string(),
                    option: "transfer",
                    reason: "only the transfer tasks (halfcheetah-hurdle, hopper-icewall, tmaze) switch mid-run",
                });
            }
            build(options)
        }
        Build::Pixel(_) => Ok(Box::new(super::registry::make_pixel_env(name, super::registry::pixel_task_config(name, options)?)?)),
    }
}
