//! Episodes of a policy recorded for filming: per state what is needed to draw it again (a
//! [`Scene`]: `qpos` of a MuJoCo task; a pixel task's observation and world state), the option
//! that acts there and whether the previous option terminated there; frames are rendered
//! afterwards from these (a 1000-step MuJoCo episode is kilobytes, not a gigabyte of pixels; a
//! pixel task keeps its 14,400-byte observations, exactly what the network saw).
//!
//! Indexing: states s_0 … s_L of an episode of L steps; step t acts in s_t with option o_t,
//! receives r_t and reaches s_{t+1}. `terminated[t]` (t ≥ 1) means o_{t−1} terminated at s_t
//! and o_t was picked there (it may be o_{t−1} again).
use super::error::VideoError;
use crate::algo::evaluate::{EpisodeStepper, OptionRule};
use crate::envs::miniworld::MiniWorldState;
use crate::envs::{Snapshot, Task};
use crate::mujoco::Model;
use std::sync::Arc;

/// What happened to the option at a state (ordered: a switch outranks a re-pick).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Mark {
    /// The option went on.
    None,
    /// The option terminated and was picked again.
    Terminated,
    /// The option terminated and another one was picked.
    Switched,
}

/// A MuJoCo task's states s_0 … s_L.
#[derive(Debug, Clone)]
pub struct MujocoScene {
    /// The model the episode ran on (a transfer task's model changes at its switch).
    pub model: Arc<Model>,
    /// `qpos` of s_0 … s_L (L + 1 entries).
    pub qpos: Vec<Vec<f64>>,
}

/// A pixel task's states s_0 … s_L: the observation at each (what the network got) and the
/// task's state there (agent pose, entities), from which the top view is drawn.
#[derive(Debug, Clone)]
pub struct PixelScene {
    /// Observation width and height (pixels).
    pub size: (usize, usize),
    /// The observations of s_0 … s_L (height × width × 3 RGB, row 0 at the top).
    pub obs: Vec<Vec<u8>>,
    /// The task's state at s_0 … s_L.
    pub states: Vec<MiniWorldState>,
}

/// What a trace keeps of its states to draw them again, by kind of task.
#[derive(Debug, Clone)]
pub enum Scene {
    /// A MuJoCo task (locomotion, transfer, TMaze).
    Mujoco(MujocoScene),
    /// A MiniWorld pixel task.
    Pixels(PixelScene),
}

impl From<MujocoScene> for Scene {
    fn from(s: MujocoScene) -> Scene {
        Scene::Mujoco(s)
    }
}

impl From<PixelScene> for Scene {
    fn from(s: PixelScene) -> Scene {
        Scene::Pixels(s)
    }
}

impl Scene {
    /// The kind of task, for error messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Scene::Mujoco(_) => "MuJoCo",
            Scene::Pixels(_) => "pixel",
        }
    }
    /// A MuJoCo task's states (an error for a pixel task's).
    pub fn mujoco(&self) -> Result<&MujocoScene, VideoError> {
        match self {
            Scene::Mujoco(m) => Ok(m),
            Scene::Pixels(_) => Err(VideoError::SceneKind { view: "MuJoCo", scene: self.kind() }),
        }
    }
    /// A pixel task's states (an error for a MuJoCo task's).
    pub fn pixels(&self) -> Result<&PixelScene, VideoError> {
        match self {
            Scene::Pixels(p) => Ok(p),
            Scene::Mujoco(_) => Err(VideoError::SceneKind { view: "pixel", scene: self.kind() }),
        }
    }
}

impl Scene {
    /// The record of an episode whose first state is `first` ([`Task::snapshot`]).
    pub fn starting_at(first: Snapshot) -> Scene {
        match first {
            Snapshot::Physics { model, qpos } => Scene::Mujoco(MujocoScene { model, qpos: vec![qpos] }),
            Snapshot::World { size, obs, state } => Scene::Pixels(PixelScene { size, obs: vec![obs], states: vec![*state] }),
        }
    }

    /// Adds the next state (a snapshot of the same kind of task; another kind is an error).
    pub fn push(&mut self, next: Snapshot) -> Result<(), VideoError> {
        match (self, next) {
            (Scene::Mujoco(m), Snapshot::Physics { qpos, .. }) => m.qpos.push(qpos),
            (Scene::Pixels(p), Snapshot::World { obs, state, .. }) => {
                p.obs.push(obs);
                p.states.push(*state);
            }
            (scene, Snapshot::Physics { .. }) => return Err(VideoError::SceneKind { view: "MuJoCo", scene: scene.kind() }),
            (scene, Snapshot::World { .. }) => return Err(VideoError::SceneKind { view: "pixel", scene: scene.kind() }),
        }
        Ok(())
    }
}

/// One recorded episode.
#[derive(Debug, Clone)]
pub struct EpisodeTrace {
    /// The reset seed of this episode (`None`: it continued the previous episode's reset stream).
    pub reset_seed: Option<u64>,
    /// The states s_0 … s_L (L + 1 of them).
    pub scene: Scene,
    /// o_0 … o_{L−1}: the option that acted in each state.
    pub options: Vec<usize>,
    /// Per state s_0 … s_L: the previous option terminated there (never at s_0 or s_L).
    pub terminated: Vec<bool>,
    /// r_0 … r_{L−1}.
    pub rewards: Vec<f64>,
    /// The episode was stopped at the step limit of the video, not by the task.
    pub cut: bool,
}

impl EpisodeTrace {
    /// Number of steps L.
    pub fn len(&self) -> usize {
        self.options.len()
    }
    /// True for an episode of no steps.
    pub fn is_empty(&self) -> bool {
        self.options.is_empty()
    }
    /// The option shown at state t: o_t, or o_{L−1} at the final state.
    pub fn option_at(&self, t: usize) -> usize {
        self.options[t.min(self.len().saturating_sub(1))]
    }
    /// Sum of the rewards received before state t.
    pub fn return_until(&self, t: usize) -> f64 {
        // + 0.0: an empty float sum is −0.0, which would print as "-0.0".
        self.rewards[..t.min(self.len())].iter().sum::<f64>() + 0.0
    }
    /// The episode's return.
    pub fn total_return(&self) -> f64 {
        self.return_until(self.len())
    }
    /// The states at which an option terminated.
    pub fn termination_states(&self) -> Vec<usize> {
        (0..self.terminated.len()).filter(|&t| self.terminated[t]).collect()
    }
    /// The states at which an option terminated and another one was picked (a switch).
    pub fn switch_states(&self) -> Vec<usize> {
        self.termination_states().into_iter().filter(|&t| self.options[t] != self.options[t - 1]).collect()
    }
    /// What happened at state t: nothing, a termination re-picking the same option, or a switch.
    pub fn mark_at(&self, t: usize) -> Mark {
        match self.terminated.get(t) {
            Some(true) if self.options[t] != self.options[t - 1] => Mark::Switched,
            Some(true) => Mark::Terminated,
            _ => Mark::None,
        }
    }
    /// Steps each option acted.
    pub fn option_steps(&self, num_options: usize) -> Vec<u64> {
        let mut steps = vec![0; num_options];
        for &o in &self.options {
            steps[o] += 1;
        }
        steps
    }
}

/// What `env` keeps of its current state (an error for a task a video cannot film).
fn snapshot(env: &dyn Task) -> Result<Snapshot, VideoError> {
    env.snapshot().ok_or_else(|| VideoError::NoShot { task: env.spec().name.clone() })
}

/// Runs `episodes` episodes with `stepper` on `env` (the first reset seeded with `seed`, later
/// ones continuing its stream, as the evaluation does), each stopped after `max_steps` steps if
/// given, and records them.
pub fn record_episodes<R: OptionRule>(
    stepper: &mut EpisodeStepper<'_, R>,
    env: &mut dyn Task,
    episodes: usize,
    seed: u64,
    max_steps: Option<usize>,
) -> Result<Vec<EpisodeTrace>, VideoError> {
    let mut out = Vec::with_capacity(episodes);
    for episode in 0..episodes {
        let reset_seed = (episode == 0).then_some(seed);
        stepper.reset(env, reset_seed)?;
        let mut scene = Scene::starting_at(snapshot(env)?);
        let (mut options, mut rewards, mut terminated) = (Vec::new(), Vec::new(), vec![false]);
        let mut cut = false;
        loop {
            if max_steps.is_some_and(|m| options.len() >= m) {
                // The option picked at the last state never acts: that state carries no mark.
                cut = true;
                *terminated.last_mut().expect("s_0 is recorded") = false;
                break;
            }
            let s = stepper.step(env)?;
            options.push(s.option);
            rewards.push(s.reward);
            scene.push(snapshot(env)?)?;
            terminated.push(s.terminated);
            if s.end {
                break;
            }
        }
        out.push(EpisodeTrace { reset_seed, scene, options, terminated, rewards, cut });
    }
    Ok(out)
}
