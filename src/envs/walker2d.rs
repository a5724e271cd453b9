//! Walker2d-v4 (locomotion-tasks.md §2.3): walk forward while healthy.
use super::core::{alive_reward, expect_sizes, planar_obs_dim, planar_observe, sum_squares, TaskRules};
use super::shot::Shot;
use super::{EnvError, Noise, RewardTerm};
use crate::mujoco::{Data, Model};

const CTRL_COST_WEIGHT: f64 = 1e-3;
const HEALTHY_REWARD: f64 = 1.0;
/// Healthy torso height range (exclusive).
const HEALTHY_Z: (f64, f64) = (0.8, 2.0);
/// Healthy torso pitch range (exclusive).
const HEALTHY_ANGLE: (f64, f64) = (-1.0, 1.0);
const QVEL_CLIP: f64 = 10.0;

/// Walker2d's rules.
pub struct Walker2d;

impl TaskRules for Walker2d {
    fn name(&self) -> &'static str {
        "walker2d"
    }
    fn builtin_xml(&self) -> &'static str {
        include_str!("../../mjcf/walker2d.xml")
    }
    fn frame_skip(&self) -> usize {
        4
    }
    fn obs_dim(&self, model: &Model) -> usize {
        planar_obs_dim(model)
    }
    fn bind(&mut self, model: &Model) -> Result<(), EnvError> {
        expect_sizes("walker2d", model, 9, 9, 6)
    }
    fn forward_position(&self, data: &Data) -> f64 {
        data.qpos()[0]
    }
    /// obs = [qpos[1:], clip(qvel, −10, 10)] (17).
    fn observe(&self, data: &Data, out: &mut [f64]) {
        planar_observe(data, out, Some(QVEL_CLIP));
    }
    /// reward = v_x + 1 − 1e-3·Σa².
    fn reward(&self, velocity: f64, action: &[f64], _data: &Data, terms: &mut Vec<RewardTerm>) -> f64 {
        alive_reward(velocity, HEALTHY_REWARD, CTRL_COST_WEIGHT * sum_squares(action), terms)
    }
    /// Not healthy: z ∉ (0.8, 2.0) or pitch ∉ (−1, 1) (no state-range or finiteness check, v4).
    fn terminated(&self, data: &Data) -> bool {
        let q = data.qpos();
        let healthy = HEALTHY_Z.0 < q[1] && q[1] < HEALTHY_Z.1 && HEALTHY_ANGLE.0 < q[2] && q[2] < HEALTHY_ANGLE.1;
        !healthy
    }
    fn reset_noise(&self) -> (Noise, Noise) {
        (Noise::Uniform(5e-3), Noise::Uniform(5e-3))
    }
    /// Distance 3 (Gymnasium v4 says 4; closer so the thin legs read at 480×360), look-at height 1.15.
    fn shot(&self) -> Shot {
        Shot::side(3.0, 1.15)
    }
}
