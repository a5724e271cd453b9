//! The mechanics shared by the locomotion tasks (locomotion-tasks.md §1): model load, frame
//! skip, `mj_rnePostConstraint`, reset noise, time limit. Each task supplies its [`TaskRules`]
//! (the building block of one file per task); [`LocomotionEnv`] is the [`Task`] over them.
use super::error::EnvError;
use super::noise::Noise;
use super::registry::TaskKind;
use super::shot::Shot;
use super::task::{physics_snapshot, planar_position, ObsRef, ObsShape, Snapshot, Task, TaskSpec};
use super::{EnvState, RewardTerm, StepOutcome};
use crate::mujoco::{Data, Model, PhysicsState};
use crate::nn::ActionDist;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

/// Episode length limit of all five tasks (Gymnasium's `max_episode_steps`).
pub const MAX_EPISODE_STEPS: usize = 1000;

/// What distinguishes one locomotion task from another.
pub trait TaskRules: Send + 'static {
    /// Task name as on the command line.
    fn name(&self) -> &'static str;
    /// The built-in MJCF text.
    fn builtin_xml(&self) -> &'static str;
    /// MuJoCo steps per environment step.
    fn frame_skip(&self) -> usize;
    /// Observation length for a model of this task.
    fn obs_dim(&self, model: &Model) -> usize;
    /// Checks a (possibly user-supplied) model and caches ids the task needs.
    fn bind(&mut self, model: &Model) -> Result<(), EnvError>;
    /// The position whose change over a step is the forward velocity (read before and after).
    fn forward_position(&self, data: &Data) -> f64;
    /// Writes the observation, read from `data` exactly as the last step left it.
    fn observe(&self, data: &Data, out: &mut [f64]);
    /// Reward terms after a step; `velocity` = forward velocity, `action` = the raw action.
    fn reward(&self, velocity: f64, action: &[f64], data: &Data, terms: &mut Vec<RewardTerm>) -> f64;
    /// Whether the episode ends (not healthy).
    fn terminated(&self, data: &Data) -> bool;
    /// Reset noise for (qpos, qvel).
    fn reset_noise(&self) -> (Noise, Noise);
    /// The camera its video is filmed from.
    fn shot(&self) -> Shot;
}

/// Sum of squares of the action (the control cost's core; Gym uses the raw, unclipped action).
pub fn sum_squares(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum()
}

/// reward = forward + healthy − ctrl_cost (Hopper, Walker2d, Ant, Humanoid v4: the healthy
/// reward is paid on every step), recording the three terms.
pub fn alive_reward(forward: f64, healthy: f64, ctrl_cost: f64, terms: &mut Vec<RewardTerm>) -> f64 {
    terms.extend([("forward", forward), ("healthy", healthy), ("ctrl_cost", ctrl_cost)]);
    forward + healthy - ctrl_cost
}

/// A locomotion task: MuJoCo model + data + the task's rules.
pub struct LocomotionEnv<R: TaskRules> {
    rules: R,
    data: Data,
    spec: TaskSpec,
    obs: Vec<f64>,
    /// `forward_position` as the last reset or step left the data (the next step's "before").
    position: f64,
    rng: ChaCha8Rng,
    elapsed: usize,
    total_steps: u64,
    needs_reset: bool,
    /// The geom named `floor`, if the model has one (for [`Task::airborne`]).
    floor: Option<usize>,
}

/// A locomotion task's saved state: the physics, what the task read from the data after the
/// last step (observation, forward position: they come from quantities `mj_step` computes at
/// its start, which a restored state cannot recompute), episode counters and the reset RNG.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocomotionState {
    /// Task name (checked on restore).
    pub task: String,
    /// The MuJoCo state.
    pub physics: PhysicsState,
    /// The current observation.
    pub obs: Vec<f64>,
    /// The forward position the next step's velocity is measured from.
    pub position: f64,
    /// Steps into the current episode.
    pub elapsed: usize,
    /// Successful steps over the env's lifetime.
    pub total_steps: u64,
    /// The episode has ended (or never started).
    pub needs_reset: bool,
    /// The reset-noise RNG.
    pub rng: ChaCha8Rng,
}

impl<R: TaskRules> LocomotionEnv<R> {
    /// Loads the task's model (built-in, or from `model_path`) and allocates its data.
    pub fn new(rules: R, model_path: Option<&Path>) -> Result<Self, EnvError> {
        let model = match model_path {
            Some(p) => Model::from_xml_path(p)?,
            None => Model::from_xml_str_named(rules.builtin_xml(), &format!("mjcf/{} (built-in)", rules.name()))?,
        };
        Self::with_model(rules, Arc::new(model))
    }

    /// The task on an already compiled model.
    pub fn with_model(mut rules: R, model: Arc<Model>) -> Result<Self, EnvError> {
        rules.bind(&model)?;
        let range = model.actuator_ctrlrange();
        let spec = TaskSpec {
            name: rules.name().to_string(),
            kind: TaskKind::Locomotion,
            obs: ObsShape::Vector(rules.obs_dim(&model)),
            actions: ActionDist::Gaussian { act_dim: model.nu() },
            action_low: range.chunks(2).map(|r| r[0]).collect(),
            action_high: range.chunks(2).map(|r| r[1]).collect(),
            max_episode_steps: MAX_EPISODE_STEPS,
            dt: Some(model.timestep() * rules.frame_skip() as f64),
        };
        let obs = vec![0.0; spec.obs_dim()];
        let floor = model.id(crate::mujoco::ObjKind::Geom, "floor").ok();
        let data = Data::new(model)?;
        Ok(LocomotionEnv {
            rules,
            data,
            spec,
            obs,
            position: 0.0,
            rng: ChaCha8Rng::seed_from_u64(0),
            elapsed: 0,
            total_steps: 0,
            needs_reset: true,
            floor,
        })
    }

    /// Moves the task onto another model of the same sizes (a transfer task's switch); the
    /// episode must be reset afterwards. The reset-noise RNG stream carries on.
    pub fn replace_model(&mut self, model: Arc<Model>) -> Result<(), EnvError> {
        self.rules.bind(&model)?;
        if self.rules.obs_dim(&model) != self.spec.obs_dim() || model.nu() != self.spec.act_dim() {
            return Err(EnvError::ModelMismatch {
                task: self.rules.name(),
                origin: model.origin().to_string(),
                reason: "sizes differ from the current model".into(),
            });
        }
        self.data = Data::new(model)?;
        self.needs_reset = true;
        Ok(())
    }

    /// The task's rules.
    pub fn rules(&self) -> &R {
        &self.rules
    }

    /// Mutable access to the task's rules.
    pub fn rules_mut(&mut self) -> &mut R {
        &mut self.rules
    }

    /// Successful steps over the env's lifetime (transfer switch points count these).
    pub fn total_steps(&self) -> u64 {
        self.total_steps
    }

    /// Marks the task as a kind built on the locomotion mechanics (the obstacle tasks).
    pub(crate) fn set_kind(&mut self, kind: TaskKind) {
        self.spec.kind = kind;
    }

    /// The saved state (see [`LocomotionState`]).
    pub fn save(&self) -> LocomotionState {
        LocomotionState {
            task: self.spec.name.clone(),
            physics: self.data.physics_state(),
            obs: self.obs.clone(),
            position: self.position,
            elapsed: self.elapsed,
            total_steps: self.total_steps,
            needs_reset: self.needs_reset,
            rng: self.rng.clone(),
        }
    }

    /// Continues from a saved state of this task on this model.
    pub fn restore(&mut self, s: &LocomotionState) -> Result<(), EnvError> {
        let mismatch = |reason: String| EnvError::StateMismatch { task: self.spec.name.clone(), reason };
        if s.task != self.spec.name {
            return Err(mismatch(format!("it was saved by task {}", s.task)));
        }
        if s.obs.len() != self.spec.obs_dim() {
            return Err(mismatch(format!("its observation has {} values, the task {}", s.obs.len(), self.spec.obs_dim())));
        }
        self.data.restore_physics_state(&s.physics)?;
        self.obs.copy_from_slice(&s.obs);
        self.position = s.position;
        self.elapsed = s.elapsed;
        self.total_steps = s.total_steps;
        self.needs_reset = s.needs_reset;
        self.rng = s.rng.clone();
        Ok(())
    }

    /// Control interval (s): timestep × frame skip of the model the task was made on.
    fn dt(&self) -> f64 {
        self.spec.dt.unwrap_or(f64::NAN)
    }

    fn finish_reset(&mut self) -> Result<ObsRef<'_>, EnvError> {
        // Gym's set_state: copy qpos/qvel, then mj_forward; the observation reads that data.
        self.data.forward()?;
        self.rules.observe(&self.data, &mut self.obs);
        self.position = self.rules.forward_position(&self.data);
        self.elapsed = 0;
        self.needs_reset = false;
        Ok(ObsRef::Vector(&self.obs))
    }

    fn simulate(&mut self, action: &[f64]) -> Result<(), EnvError> {
        self.data.set_ctrl(action)?;
        for _ in 0..self.rules.frame_skip() {
            self.data.step()?;
        }
        // v4: one mj_rnePostConstraint after the frame-skip loop fills cfrc_ext.
        self.data.rne_post_constraint()?;
        Ok(())
    }
}

impl<R: TaskRules> Task for LocomotionEnv<R> {
    fn airborne(&self) -> Option<bool> {
        let floor = self.floor?;
        Some(!self.data.contact_geoms().any(|(a, b)| a == floor || b == floor))
    }

    fn spec(&self) -> &TaskSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<ObsRef<'_>, EnvError> {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        self.data.reset();
        let (qpos_noise, qvel_noise) = self.rules.reset_noise();
        // qpos noise is drawn first, then qvel noise (as Gym's reset_model); qpos0 and qvel = 0
        // come from mj_resetData; quaternions are not renormalised.
        qpos_noise.apply(self.data.qpos_mut(), &mut self.rng);
        qvel_noise.apply(self.data.qvel_mut(), &mut self.rng);
        self.finish_reset()
    }

    fn reset_exact(&mut self) -> Result<ObsRef<'_>, EnvError> {
        self.data.reset();
        self.finish_reset()
    }

    fn step(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError> {
        check_action(&self.spec, self.needs_reset, action)?;
        let before = self.position;
        if let Err(e) = self.simulate(action) {
            self.needs_reset = true;
            return Err(e);
        }
        self.total_steps += 1;
        let after = self.rules.forward_position(&self.data);
        self.position = after;
        let velocity = (after - before) / self.dt();
        let mut terms = Vec::with_capacity(4);
        let reward = self.rules.reward(velocity, action, &self.data, &mut terms);
        let terminated = self.rules.terminated(&self.data);
        self.rules.observe(&self.data, &mut self.obs);
        self.elapsed += 1;
        let truncated = self.elapsed >= self.spec.max_episode_steps;
        self.needs_reset = terminated || truncated;
        Ok(StepOutcome { reward, terminated, truncated, terms })
    }

    fn observation(&self) -> ObsRef<'_> {
        ObsRef::Vector(&self.obs)
    }
    fn physics(&self) -> Option<&Data> {
        Some(&self.data)
    }
    fn agent_position(&self) -> [f64; 2] {
        planar_position(&self.data)
    }
    fn snapshot(&self) -> Option<Snapshot> {
        physics_snapshot(&self.data)
    }
    fn shot(&self) -> Option<Shot> {
        Some(self.rules.shot())
    }
    fn save_state(&self) -> Result<EnvState, EnvError> {
        Ok(EnvState::Locomotion(self.save()))
    }
    fn restore_state(&mut self, state: &EnvState) -> Result<(), EnvError> {
        match state {
            EnvState::Locomotion(s) => self.restore(s),
            other => {
                Err(EnvError::StateMismatch { task: self.spec.name.clone(), reason: format!("it is a {} task's state", other.kind()) })
            }
        }
    }
}

/// Refuses an action of the wrong length, a NaN or infinite action (before anything is
/// simulated), and a step outside an episode.
pub(crate) fn check_action(spec: &TaskSpec, needs_reset: bool, action: &[f64]) -> Result<(), EnvError> {
    let task = || spec.name.clone();
    if action.len() != spec.act_dim() {
        return Err(EnvError::ActionLength { task: task(), expected: spec.act_dim(), got: action.len() });
    }
    if let Some((index, &value)) = action.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(EnvError::NonFiniteAction { task: task(), index, value });
    }
    if needs_reset {
        return Err(EnvError::NeedsReset { task: task() });
    }
    Ok(())
}

/// Checks that a model has the sizes a task's observation and reward code index into.
pub(crate) fn expect_sizes(task: &'static str, model: &Model, nq: usize, nv: usize, nu: usize) -> Result<(), EnvError> {
    if (model.nq(), model.nv(), model.nu()) == (nq, nv, nu) {
        return Ok(());
    }
    Err(EnvError::ModelMismatch {
        task,
        origin: model.origin().to_string(),
        reason: format!("expected nq/nv/nu = {nq}/{nv}/{nu}, the model has {}/{}/{}", model.nq(), model.nv(), model.nu()),
    })
}

/// Copies `src` into the front of `out` and returns the rest of `out`.
pub(crate) fn put<'a>(out: &'a mut [f64], src: &[f64]) -> &'a mut [f64] {
    let (head, tail) = out.split_at_mut(src.len());
    head.copy_from_slice(src);
    tail
}

/// Like [`put`], clipping each value to [−limit, limit].
pub(crate) fn put_clipped<'a>(out: &'a mut [f64], src: &[f64], limit: f64) -> &'a mut [f64] {
    let (head, tail) = out.split_at_mut(src.len());
    for (h, s) in head.iter_mut().zip(src) {
        *h = s.clamp(-limit, limit);
    }
    tail
}

/// Observation of the planar tasks (HalfCheetah, Hopper, Walker2d): [qpos[1:], qvel], the
/// velocities clipped to ±`qvel_clip` when given. Its length is nq − 1 + nv.
pub(crate) fn planar_observe(data: &Data, out: &mut [f64], qvel_clip: Option<f64>) {
    let rest = put(out, &data.qpos()[1..]);
    match qvel_clip {
        Some(limit) => put_clipped(rest, data.qvel(), limit),
        None => put(rest, data.qvel()),
    };
}

/// Length of [`planar_observe`]'s observation.
pub(crate) fn planar_obs_dim(model: &Model) -> usize {
    model.nq() - 1 + model.nv()
}
