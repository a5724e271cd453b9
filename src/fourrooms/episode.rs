//! One learning episode of the tabular option-critic loop (spec section 10; order documented on
//! [`crate::fourrooms::agent`]).

use rand::Rng;

use super::agent::{OptionCriticAgent, Transition};
use super::config::Algorithm;
use super::env::FourRooms;
use super::error::FourRoomsError;

/// What one episode produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeStats {
    /// Environment steps taken (1..=max_steps); the original logged this minus one.
    pub steps: u32,
    /// True when the goal was reached (false = step cap).
    pub reached_goal: bool,
    /// Number of terminations that fired (a re-draw of the same option counts).
    pub option_switches: u32,
    /// Mean R_bonus over the episode's steps (0 for OC, which does not compute it).
    pub mean_bonus: f64,
}

/// Runs one episode from `env.reset`, learning online at every step.
pub fn run_episode(agent: &mut OptionCriticAgent, env: &mut FourRooms, rng: &mut impl Rng) -> Result<EpisodeStats, FourRoomsError> {
    let tdeoc = agent.algorithm() == Algorithm::Tdeoc;
    let mut state = env.reset(rng);
    let mut option = agent.sample_option(state, rng);
    let mut action = agent.sample_action(state, option, rng);
    agent.begin_episode(state, option);
    let mut switches = 0u32;
    let mut bonus_total = 0.0;
    loop {
        let outcome = env.step(action, rng)?;
        let next_state = outcome.state;
        // Termination is sampled for the option that was active on arrival in s'.
        let mut next_option = option;
        if agent.sample_termination(next_state, option, rng) {
            next_option = agent.sample_option(next_state, rng);
            switches += 1;
        }
        let next_action = agent.sample_action(next_state, next_option, rng);
        let (bonus, bonus_mean) = if tdeoc {
            let b = agent.diversity_bonus(next_state, rng);
            (b, agent.record_bonus(b))
        } else {
            (0.0, 0.0)
        };
        bonus_total += bonus;
        agent.update_critics(&Transition { state, option, action, reward: outcome.reward, next_state, next_option, done: outcome.done });
        agent.update_intra_option_policy(next_state, next_option, next_action);
        agent.update_termination(next_state, next_option, bonus, bonus_mean);
        if outcome.done || outcome.truncated {
            let steps = env.steps() as u32;
            return Ok(EpisodeStats {
                steps,
                reached_goal: outcome.done,
                option_switches: switches,
                mean_bonus: bonus_total / f64::from(steps),
            });
        }
        state = next_state;
        option = next_option;
        action = next_action;
    }
}
