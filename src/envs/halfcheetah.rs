//! HalfCheetah-v4 (locomotion-tasks.md §2.1): run forward; never terminates.
use super::core::{expect_sizes, planar_obs_dim, planar_observe, sum_squares, TaskRules};
use super::shot::Shot;
use super::{EnvError, Noise, RewardTerm};
use crate::mujoco::{Data, Model};

/// Weight of the control cost.
const CTRL_COST_WEIGHT: f64 = 0.1;
/// Weight of the forward velocity.
const FORWARD_REWARD_WEIGHT: f64 = 1.0;

/// HalfCheetah's rules.
pub struct HalfCheetah;

impl TaskRules for HalfCheetah {
    fn name(&self) -> &'static str {
        "halfcheetah"
    }
    fn builtin_xml(&self) -> &'static str {
        include_str!("../../mjcf/half_cheetah.xml")
    }
    fn frame_skip(&self) -> usize {
        5
    }
    fn obs_dim(&self, model: &Model) -> usize {
        planar_obs_dim(model)
    }
    fn bind(&mut self, model: &Model) -> Result<(), EnvError> {
        expect_sizes("halfcheetah", model, 9, 9, 6)
    }
    fn forward_position(&self, data: &Data) -> f64 {
        data.qpos()[0]
    }
    /// obs = [qpos[1:], qvel] (17), no clipping.
    fn observe(&self, data: &Data, out: &mut [f64]) {
        planar_observe(data, out, None);
    }
    /// reward = v_x − 0.1·Σa².
    fn reward(&self, velocity: f64, action: &[f64], _data: &Data, terms: &mut Vec<RewardTerm>) -> f64 {
        let forward = FORWARD_REWARD_WEIGHT * velocity;
        let ctrl = CTRL_COST_WEIGHT * sum_squares(action);
        terms.extend([("forward", forward), ("ctrl_cost", ctrl)]);
        forward - ctrl
    }
    fn terminated(&self, _data: &Data) -> bool {
        false
    }
    fn reset_noise(&self) -> (Noise, Noise) {
        (Noise::Uniform(0.1), Noise::Normal(0.1))
    }
    /// Gymnasium v4: distance 4 (which also shows the hurdle ~2 m ahead), look-at height 0.6.
    fn shot(&self) -> Shot {
        Shot::side(4.0, 0.6)
    }
}
