//! Humanoid-v4 (locomotion-tasks.md §2.5): walk forward (centre of mass) while upright.
use super::core::{alive_reward, expect_sizes, put, sum_squares, TaskRules};
use super::shot::Shot;
use super::{EnvError, Noise, RewardTerm};
use crate::mujoco::{Data, Model};

const FORWARD_REWARD_WEIGHT: f64 = 1.25;
const CTRL_COST_WEIGHT: f64 = 0.1;
const HEALTHY_REWARD: f64 = 5.0;
/// Healthy torso height range (exclusive).
const HEALTHY_Z: (f64, f64) = (1.0, 2.0);

/// Humanoid's rules.
pub struct Humanoid;

impl TaskRules for Humanoid {
    fn name(&self) -> &'static str {
        "humanoid"
    }
    fn builtin_xml(&self) -> &'static str {
        include_str!("../../mjcf/humanoid.xml")
    }
    fn frame_skip(&self) -> usize {
        5
    }
    fn obs_dim(&self, model: &Model) -> usize {
        (model.nq() - 2) + model.nv() + 10 * model.nbody() + 6 * model.nbody() + model.nv() + 6 * model.nbody()
    }
    fn bind(&mut self, model: &Model) -> Result<(), EnvError> {
        expect_sizes("humanoid", model, 24, 23, 17)
    }
    /// Mass-weighted mean of the bodies' COM x (`xipos`), world body (mass 0) included.
    fn forward_position(&self, data: &Data) -> f64 {
        let mass = data.body_mass();
        let x: f64 = mass.iter().zip(data.xipos().chunks(3)).map(|(m, p)| m * p[0]).sum();
        x / mass.iter().sum::<f64>()
    }
    /// obs = [qpos[2:], qvel, cinert, cvel, qfrc_actuator, cfrc_ext] (376), as `mj_step` +
    /// `mj_rnePostConstraint` left them (no mj_forward: RK4's last stage, as Gym reads them).
    fn observe(&self, data: &Data, out: &mut [f64]) {
        let rest = put(out, &data.qpos()[2..]);
        let rest = put(rest, data.qvel());
        let rest = put(rest, data.cinert());
        let rest = put(rest, data.cvel());
        let rest = put(rest, data.qfrc_actuator());
        put(rest, data.cfrc_ext());
    }
    /// reward = 1.25·v_com,x + 5 − 0.1·Σctrl² (ctrl = the raw action; v4 has no contact cost).
    fn reward(&self, velocity: f64, _action: &[f64], data: &Data, terms: &mut Vec<RewardTerm>) -> f64 {
        alive_reward(FORWARD_REWARD_WEIGHT * velocity, HEALTHY_REWARD, CTRL_COST_WEIGHT * sum_squares(data.ctrl()), terms)
    }
    /// Not healthy: torso z ∉ (1, 2).
    fn terminated(&self, data: &Data) -> bool {
        let z = data.qpos()[2];
        !(HEALTHY_Z.0 < z && z < HEALTHY_Z.1)
    }
    fn reset_noise(&self) -> (Noise, Noise) {
        (Noise::Uniform(0.01), Noise::Uniform(0.01))
    }
    /// Distance 4, look-at height 1.2.
    fn shot(&self) -> Shot {
        Shot::side(4.0, 1.2)
    }
}
