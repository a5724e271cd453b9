//! [`Task`]: what the learner needs of a task, whichever kind it is — the locomotion, transfer
//! and TMaze tasks ([`Env`]: f64 observations, continuous actions) and the MiniWorld pixel
//! tasks ([`PixelEnv`]: u8 frames, discrete actions) — so that one rollout, evaluation and
//! checkpoint path serves both. A discrete action arrives as one f64 value, its index.
use super::miniworld::{MiniWorldConfig, MiniWorldEnv, PixelEnv};
use super::registry::{kind_of, make_pixel_env};
use super::{make, Env, EnvError, EnvOptions, EnvState, StepOutcome, TaskSwitch};
use crate::nn::{ActionDist, ImageShape};

/// An observation borrowed from a task.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObsRef<'a> {
    /// A vector observation.
    Vector(&'a [f64]),
    /// An RGB frame, height × width × 3, row 0 at the top.
    Pixels(&'a [u8]),
}

/// What a task's observations are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObsShape {
    /// Vectors of this length.
    Vector(usize),
    /// Frames of this shape.
    Pixels(ImageShape),
}

/// A task as the learner drives it.
pub trait Task {
    /// Task name as on the command line.
    fn task_name(&self) -> &str;
    /// The actions: Gaussian-policy continuous actions or discrete indices.
    fn action_dist(&self) -> ActionDist;
    /// The observations.
    fn obs_shape(&self) -> ObsShape;
    /// Episode length limit.
    fn max_episode_steps(&self) -> usize;
    /// Simulated seconds per step (physics tasks; `None` for the pixel tasks).
    fn control_dt(&self) -> Option<f64> {
        None
    }
    /// Starts an episode (`Some(seed)` reseeds the task's RNG first).
    fn begin(&mut self, seed: Option<u64>) -> Result<(), EnvError>;
    /// One step with `action` (act_dim values, or one discrete index).
    fn act(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError>;
    /// The current observation.
    fn current_obs(&self) -> ObsRef<'_>;
    /// The agent's position for episode paths (x–y of the first two generalised coordinates;
    /// MiniWorld's (x, z)).
    fn agent_position(&self) -> [f64; 2];
    /// Whether the agent touches nothing on the floor after the last step ([`Env::airborne`];
    /// `None` for tasks without a floor).
    fn airborne(&self) -> Option<bool> {
        None
    }
    /// The task change applied by the last reset, once (transfer tasks).
    fn task_switch(&mut self) -> Option<TaskSwitch>;
    /// Everything needed to continue exactly from here (checkpoints).
    fn save_task_state(&self) -> Result<EnvState, EnvError>;
    /// Continues from a state saved by the same task.
    fn restore_task_state(&mut self, state: &EnvState) -> Result<(), EnvError>;
}

impl Task for Box<dyn Env> {
    fn task_name(&self) -> &str {
        &self.spec().name
    }
    fn action_dist(&self) -> ActionDist {
        ActionDist::Gaussian { act_dim: self.spec().act_dim }
    }
    fn obs_shape(&self) -> ObsShape {
        ObsShape::Vector(self.spec().obs_dim)
    }
    fn max_episode_steps(&self) -> usize {
        self.spec().max_episode_steps
    }
    fn control_dt(&self) -> Option<f64> {
        Some(self.spec().dt)
    }
    fn begin(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.reset(seed).map(|_| ())
    }
    fn act(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError> {
        self.step(action)
    }
    fn current_obs(&self) -> ObsRef<'_> {
        ObsRef::Vector(self.obs())
    }
    fn agent_position(&self) -> [f64; 2] {
        let q = self.qpos();
        [q.first().copied().unwrap_or(0.0), q.get(1).copied().unwrap_or(0.0)]
    }
    fn airborne(&self) -> Option<bool> {
        Env::airborne(self.as_ref())
    }
    fn task_switch(&mut self) -> Option<TaskSwitch> {
        self.take_task_switch()
    }
    fn save_task_state(&self) -> Result<EnvState, EnvError> {
        self.save_state()
    }
    fn restore_task_state(&mut self, state: &EnvState) -> Result<(), EnvError> {
        self.restore_state(state)
    }
}

impl Task for Box<dyn Task> {
    fn task_name(&self) -> &str {
        self.as_ref().task_name()
    }
    fn action_dist(&self) -> ActionDist {
        self.as_ref().action_dist()
    }
    fn obs_shape(&self) -> ObsShape {
        self.as_ref().obs_shape()
    }
    fn max_episode_steps(&self) -> usize {
        self.as_ref().max_episode_steps()
    }
    fn control_dt(&self) -> Option<f64> {
        self.as_ref().control_dt()
    }
    fn begin(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.as_mut().begin(seed)
    }
    fn act(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError> {
        self.as_mut().act(action)
    }
    fn current_obs(&self) -> ObsRef<'_> {
        self.as_ref().current_obs()
    }
    fn agent_position(&self) -> [f64; 2] {
        self.as_ref().agent_position()
    }
    fn airborne(&self) -> Option<bool> {
        self.as_ref().airborne()
    }
    fn task_switch(&mut self) -> Option<TaskSwitch> {
        self.as_mut().task_switch()
    }
    fn save_task_state(&self) -> Result<EnvState, EnvError> {
        self.as_ref().save_task_state()
    }
    fn restore_task_state(&mut self, state: &EnvState) -> Result<(), EnvError> {
        self.as_mut().restore_task_state(state)
    }
}

impl Task for MiniWorldEnv {
    fn task_name(&self) -> &str {
        PixelEnv::spec(self).name
    }
    fn action_dist(&self) -> ActionDist {
        ActionDist::Categorical { n_actions: PixelEnv::spec(self).n_actions }
    }
    fn obs_shape(&self) -> ObsShape {
        let s = PixelEnv::spec(self);
        ObsShape::Pixels(ImageShape { height: s.height, width: s.width, channels: 3 })
    }
    fn max_episode_steps(&self) -> usize {
        PixelEnv::spec(self).max_episode_steps as usize
    }
    fn begin(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        PixelEnv::reset(self, seed)?;
        Ok(())
    }
    fn act(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError> {
        let n = PixelEnv::spec(self).n_actions;
        let value = action.first().copied().unwrap_or(f64::NAN);
        let index = crate::nn::dist::action_index(value, n).ok_or_else(|| EnvError::BadDiscreteAction {
            task: self.task_name().to_string(),
            value,
            n_actions: n,
        })?;
        Ok(PixelEnv::step(self, index)?)
    }
    fn current_obs(&self) -> ObsRef<'_> {
        ObsRef::Pixels(PixelEnv::obs(self))
    }
    fn agent_position(&self) -> [f64; 2] {
        self.agent().pos
    }
    fn task_switch(&mut self) -> Option<TaskSwitch> {
        None
    }
    fn save_task_state(&self) -> Result<EnvState, EnvError> {
        Ok(EnvState::MiniWorld(self.save_state()))
    }
    fn restore_task_state(&mut self, state: &EnvState) -> Result<(), EnvError> {
        match state {
            EnvState::MiniWorld(s) => Ok(self.restore_state(s)?),
            other => Err(EnvError::StateMismatch {
                task: self.task_name().to_string(),
                reason: format!("a {} state cannot be restored into a pixel task", other.kind()),
            }),
        }
    }
}

/// True if `name` is a pixel task (MiniWorld), as its registry entry says.
pub fn is_pixel_task(name: &str) -> bool {
    kind_of(name).is_some_and(super::TaskKind::observes_pixels)
}

/// The MiniWorld settings a pixel task `name` is made with from `options` (its action set;
/// the locomotion options are refused).
pub fn pixel_task_config(name: &str, options: &EnvOptions) -> Result<MiniWorldConfig, EnvError> {
    if options.contact_forces || options.model_path.is_some() || options.transfer.is_some() {
        return Err(EnvError::BadOption {
            task: name.to_string(),
            option: "contact_forces / model / transfer",
            reason: "pixel tasks have none of these options",
        });
    }
    Ok(MiniWorldConfig { actions: options.pixel_actions, ..MiniWorldConfig::default() })
}

/// Builds any task by name: a pixel task with the options' action set, or [`make`]'s.
pub fn make_task(name: &str, options: &EnvOptions) -> Result<Box<dyn Task>, EnvError> {
    if is_pixel_task(name) {
        return Ok(Box::new(make_pixel_env(name, pixel_task_config(name, options)?)?));
    }
    if options.pixel_actions != Default::default() {
        return Err(EnvError::BadOption {
            task: name.to_string(),
            option: "pixel_actions",
            reason: "only the pixel tasks (oneroom, miniworld-tmaze, sidewalk) have discrete action sets",
        });
    }
    Ok(Box::new(make(name, options)?))
}
