//! Episodes of a policy recorded for filming: per state the positions (`qpos`), the option
//! that acts there and whether the previous option terminated there; frames are rendered
//! afterwards from these (a 1000-step episode is kilobytes, not a gigabyte of pixels).
//!
//! Indexing: states s_0 … s_L of an episode of L steps; step t acts in s_t with option o_t,
//! receives r_t and reaches s_{t+1}. `terminated[t]` (t ≥ 1) means o_{t−1} terminated at s_t
//! and o_t was picked there (it may be o_{t−1} again).
use super::error::VideoError;
use crate::algo::evaluate::{EpisodeStepper, OptionRule};
use crate::envs::Env;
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

/// One recorded episode.
#[derive(Debug, Clone)]
pub struct EpisodeTrace {
    /// The model the episode ran on (a transfer task's model changes at its switch).
    pub model: Arc<Model>,
    /// The reset seed of this episode (`None`: it continued the previous episode's reset stream).
    pub reset_seed: Option<u64>,
    /// `qpos` of s_0 … s_L (L + 1 entries).
    pub qpos: Vec<Vec<f64>>,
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
        self.rewards[..t.min(self.len())].iter().sum()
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

/// Runs `episodes` episodes with `stepper` on `env` (the first reset seeded with `seed`, later
/// ones continuing its stream, as the evaluation does), each stopped after `max_steps` steps if
/// given, and records them.
pub fn record_episodes<R: OptionRule>(stepper: &mut EpisodeStepper<'_, R>, env: &mut Box<dyn Env>, episodes: usize, seed: u64, max_steps: Option<usize>) -> Result<Vec<EpisodeTrace>, VideoError> {
    let mut out = Vec::with_capacity(episodes);
    for episode in 0..episodes {
        let reset_seed = (episode == 0).then_some(seed);
        stepper.reset(env, reset_seed)?;
        let mut e = EpisodeTrace {
            model: env.model().clone(),
            reset_seed,
            qpos: vec![env.qpos().to_vec()],
            options: Vec::new(),
            terminated: vec![false],
            rewards: Vec::new(),
            cut: false,
        };
        loop {
            if max_steps.is_some_and(|m| e.len() >= m) {
                // The option picked at the last state never acts: that state carries no mark.
                e.cut = true;
                *e.terminated.last_mut().expect("s_0 is recorded") = false;
                break;
            }
            let s = stepper.step(env)?;
            e.options.push(s.option);
            e.rewards.push(s.reward);
            e.qpos.push(env.qpos().to_vec());
            e.terminated.push(s.terminated);
            if s.end {
                break;
            }
        }
        out.push(e);
    }
    Ok(out)
}
