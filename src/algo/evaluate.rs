//! Evaluation episodes (as SB3's `evaluate_policy` and CleanRL's eval loops): the deterministic
//! policy on a separate environment instance, never touching the training RNG streams, the
//! training environment or the weights.
//!
//! The deterministic policy: the Gaussian's mean action (categorical: the most likely action); the option with the largest π_Ω at the
//! episode start and after each termination; a termination when β(s', o) > 0.5 (thresholded,
//! not sampled, so that an evaluation needs no random numbers at all). Each round starts its
//! first episode with the reset seed `seeding::eval_seed(root, iteration)`; later episodes
//! continue that reset stream. For transfer tasks the evaluation env is first put in the training
//! env's state (the same obstacle or goals), so it evaluates the task the agent currently faces.
//!
//! The episode loop is an [`EpisodeStepper`] driven by an [`OptionRule`] (here [`Deterministic`]),
//! so that other consumers (the `video` command) step the very same policy and see each step's
//! option and termination.
use super::rollout::{Collector, RolloutError};
use crate::envs::{EnvError, Task};
use crate::mujoco::MjError;
use crate::nn::{ActOutputs, ObsNormalizer, Policy};

/// β above which the deterministic policy terminates its option.
pub const EVAL_TERMINATION_THRESHOLD: f64 = 0.5;

/// One evaluation episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalEpisode {
    /// Unscaled task return.
    pub r#return: f64,
    /// Length in steps.
    pub length: u64,
    /// Steps each option was active.
    pub option_steps: Vec<u64>,
}

fn argmax(x: &[f64]) -> usize {
    x.iter().enumerate().fold(0, |best, (i, v)| if *v > x[best] { i } else { best })
}

/// How a policy over options acts, given the network's outputs at the current state: the option
/// taken at an episode start and after a termination, whether the active option terminates,
/// and the action.
pub trait OptionRule {
    /// The option picked at an episode start or after a termination.
    fn pick_option(&mut self, out: &ActOutputs) -> usize;
    /// Whether `option` terminates at the state `out` was computed for (asked only when K > 1).
    fn terminates(&mut self, out: &ActOutputs, option: usize) -> bool;
    /// The action of `option` (written into `action`, act_dim long).
    fn action(&mut self, out: &ActOutputs, option: usize, action: &mut [f64]);
}

/// The deterministic evaluation policy: greedy option, β > [`EVAL_TERMINATION_THRESHOLD`], the
/// mean action (Gaussian) or the most likely one (categorical).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Deterministic;

impl OptionRule for Deterministic {
    fn pick_option(&mut self, out: &ActOutputs) -> usize {
        argmax(&out.pi_omega)
    }
    fn terminates(&mut self, out: &ActOutputs, option: usize) -> bool {
        out.beta[option] > EVAL_TERMINATION_THRESHOLD
    }
    fn action(&mut self, out: &ActOutputs, option: usize, action: &mut [f64]) {
        out.mode_action(option, action);
    }
}

/// What one step of an [`EpisodeStepper`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyStep {
    /// The option that acted.
    pub option: usize,
    /// The task reward (0 for a step that ended in a physics warning).
    pub reward: f64,
    /// The episode ended with this step (terminated, truncated, or a physics warning).
    pub end: bool,
    /// The option terminated at the state this step reached and the next one was picked (it
    /// may be the same option again, see [`EpisodeStepper::option`]); never set at an episode end.
    pub terminated: bool,
}

/// Steps a policy over options through episodes of an env, one step at a time: the one
/// implementation of the deterministic policy's episode loop (and of any other [`OptionRule`]).
pub struct EpisodeStepper<'a, R: OptionRule> {
    net: &'a mut dyn Policy,
    norm: &'a ObsNormalizer,
    rule: R,
    out: ActOutputs,
    buf: Vec<f64>,
    action: Vec<f64>,
    option: usize,
    length: u64,
}

impl<'a, R: OptionRule> EpisodeStepper<'a, R> {
    /// A stepper for the policy of `net` and `norm`, acting by `rule`.
    pub fn new(net: &'a mut dyn Policy, norm: &'a ObsNormalizer, rule: R) -> Self {
        let out = ActOutputs::with_dist(net.num_options(), net.action_dist());
        let (buf, action) = (vec![0.0; norm.obs_dim()], vec![0.0; net.act_dim()]);
        EpisodeStepper { net, norm, rule, out, buf, action, option: 0, length: 0 }
    }

    /// Resets `env` (reseeded with `seed` if given) and picks the first option, which it returns.
    pub fn reset(&mut self, env: &mut dyn Task, seed: Option<u64>) -> Result<usize, RolloutError> {
        env.reset(seed).map(|_| ()).map_err(|source| RolloutError::Env { step: 0, source })?;
        self.length = 0;
        self.observe(env)?;
        self.option = self.rule.pick_option(&self.out);
        Ok(self.option)
    }

    /// The active option.
    pub fn option(&self) -> usize {
        self.option
    }

    fn observe(&mut self, env: &dyn Task) -> Result<(), RolloutError> {
        Collector::policy_outputs(self.net, self.norm, env.observation(), &mut self.buf, &mut self.out)?;
        Ok(())
    }

    /// One step of the active option; at the state reached (unless the episode ended) the
    /// option may terminate and the next be picked.
    pub fn step(&mut self, env: &mut dyn Task) -> Result<PolicyStep, RolloutError> {
        let option = self.option;
        self.rule.action(&self.out, option, &mut self.action);
        self.length += 1;
        let (reward, end) = match env.step(&self.action) {
            Ok(s) => (s.reward, s.terminated || s.truncated),
            // A physics warning ends the episode, as in training.
            Err(EnvError::Mujoco(MjError::PhysicsWarning { .. })) => (0.0, true),
            Err(source) => return Err(RolloutError::Env { step: self.length, source }),
        };
        if end {
            return Ok(PolicyStep { option, reward, end, terminated: false });
        }
        self.observe(env)?;
        let terminated = self.net.num_options() > 1 && self.rule.terminates(&self.out, option);
        if terminated {
            self.option = self.rule.pick_option(&self.out);
        }
        Ok(PolicyStep { option, reward, end, terminated })
    }
}

/// Runs `episodes` episodes of the deterministic policy on `env`, the first reset seeded with
/// `seed`.
pub fn evaluate(
    net: &mut dyn Policy,
    norm: &ObsNormalizer,
    env: &mut dyn Task,
    episodes: usize,
    seed: u64,
) -> Result<Vec<EvalEpisode>, RolloutError> {
    let k = net.num_options();
    let mut stepper = EpisodeStepper::new(net, norm, Deterministic);
    let mut results = Vec::with_capacity(episodes);
    for episode in 0..episodes {
        stepper.reset(env, (episode == 0).then_some(seed))?;
        let mut e = EvalEpisode { r#return: 0.0, length: 0, option_steps: vec![0; k] };
        loop {
            let s = stepper.step(env)?;
            e.option_steps[s.option] += 1;
            e.length += 1;
            e.r#return += s.reward;
            if s.end {
                break;
            }
        }
        results.push(e);
    }
    Ok(results)
}
