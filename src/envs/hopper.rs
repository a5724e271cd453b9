//! Hopper-v4 (locomotion-tasks.md §2.2): hop forward while healthy.
use super::core::{alive_reward, expect_sizes, planar_obs_dim, planar_observe, sum_squares, TaskRules};
use super::shot::Shot;
use super::{EnvError, Noise, RewardTerm};
use crate::mujoco::{Data, Model};

const CTRL_COST_WEIGHT: f64 = 1e-3;
const HEALTHY_REWARD: f64 = 1.0;
/// |qpos[2:]| and |qvel| must stay below this (strictly).
const HEALTHY_STATE_LIMIT: f64 = 100.0;
/// Torso height must stay above this (strictly).
const HEALTHY_Z_MIN: f64 = 0.7;
/// |torso pitch| must stay below this (strictly).
const HEALTHY_ANGLE_LIMIT: f64 = 0.2;
/// Observed velocities are clipped to ±10.
const QVEL_CLIP: f64 = 10.0;

/// Hopper's rules.
pub struct Hopper;

impl TaskRules for Hopper {
    fn name(&self) -> &'static str {
        "hopper"
    }
    fn builtin_xml(&self) -> &'static str {
        include_str!("../../mjcf/hopper.xml")
    }
    fn frame_skip(&self) -> usize {
        4
    }
    fn obs_dim(&self, model: &Model) -> usize {
        planar_obs_dim(model)
    }
    fn bind(&mut self, model: &Model) -> Result<(), EnvError> {
        expect_sizes("hopper", model, 6, 6, 3)
    }
    fn forward_position(&self, data: &Data) -> f64 {
        data.qpos()[0]
    }
    /// obs = [qpos[1:], clip(qvel, −10, 10)] (11).
    fn observe(&self, data: &Data, out: &mut [f64]) {
        planar_observe(data, out, Some(QVEL_CLIP));
    }
    /// reward = v_x + 1 − 1e-3·Σa² (the healthy reward is paid on every step, v4).
    fn reward(&self, velocity: f64, action: &[f64], _data: &Data, terms: &mut Vec<RewardTerm>) -> f64 {
        alive_reward(velocity, HEALTHY_REWARD, CTRL_COST_WEIGHT * sum_squares(action), terms)
    }
    /// Not healthy: any |[qpos[2:], qvel]| ≥ 100, z ≤ 0.7, |pitch| ≥ 0.2, or a NaN.
    fn terminated(&self, data: &Data) -> bool {
        let (q, v) = (data.qpos(), data.qvel());
        let state_ok = q[2..].iter().chain(v).all(|s| -HEALTHY_STATE_LIMIT < *s && *s < HEALTHY_STATE_LIMIT);
        let z_ok = q[1] > HEALTHY_Z_MIN;
        let angle_ok = -HEALTHY_ANGLE_LIMIT < q[2] && q[2] < HEALTHY_ANGLE_LIMIT;
        !(state_ok && z_ok && angle_ok)
    }
    fn reset_noise(&self) -> (Noise, Noise) {
        (Noise::Uniform(5e-3), Noise::Uniform(5e-3))
    }
    /// Gymnasium v4: distance 3, look-at height 1.15, 20° above.
    fn shot(&self) -> Shot {
        Shot::side(3.0, 1.15)
    }
}
