//! Evaluation episodes (as SB3's `evaluate_policy` and CleanRL's eval loops): the deterministic
//! policy on a separate environment instance, never touching the training RNG streams, the
//! training environment or the weights.
//!
//! The deterministic policy: the Gaussian's mean action; the option with the largest π_Ω at the
//! episode start and after each termination; a termination when β(s', o) > 0.5 (thresholded,
//! not sampled, so that an evaluation needs no random numbers at all). Each round starts its
//! first episode with the reset seed `seeding::eval_seed(root, iteration)`; later episodes
//! continue that reset stream. For transfer tasks the evaluation env is first put in the training
//! env's state (the same obstacle or goals), so it evaluates the task the agent currently faces.
use super::rollout::RolloutError;
use crate::envs::{Env, EnvError};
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

/// Runs `episodes` episodes of the deterministic policy on `env`, the first reset seeded with
/// `seed`.
pub fn evaluate(net: &mut dyn Policy, norm: &ObsNormalizer, env: &mut dyn Env, episodes: usize, seed: u64) -> Result<Vec<EvalEpisode>, RolloutError> {
    let k = net.num_options();
    let mut out = ActOutputs::new(k, net.act_dim());
    let mut buf = vec![0.0; net.obs_dim()];
    let mut results = Vec::with_capacity(episodes);
    for episode in 0..episodes {
        let reset_seed = (episode == 0).then_some(seed);
        env.reset(reset_seed).map_err(|source| RolloutError::Env { step: 0, source })?;
        norm.normalize_into(env.obs(), &mut buf)?;
        net.act_outputs(&buf, &mut out)?;
        let mut option = argmax(&out.pi_omega);
        let mut e = EvalEpisode { r#return: 0.0, length: 0, option_steps: vec![0; k] };
        loop {
            let action = out.mean_of(option).to_vec();
            e.option_steps[option] += 1;
            e.length += 1;
            let (reward, end) = match env.step(&action) {
                Ok(s) => (s.reward, s.terminated || s.truncated),
                // A physics warning ends the episode, as in training.
                Err(EnvError::Mujoco(MjError::PhysicsWarning { .. })) => (0.0, true),
                Err(source) => return Err(RolloutError::Env { step: e.length, source }),
            };
            e.r#return += reward;
            if end {
                break;
            }
            norm.normalize_into(env.obs(), &mut buf)?;
            net.act_outputs(&buf, &mut out)?;
            if k > 1 && out.beta[option] > EVAL_TERMINATION_THRESHOLD {
                option = argmax(&out.pi_omega);
            }
        }
        results.push(e);
    }
    Ok(results)
}
