//! Ant-v4 (locomotion-tasks.md §2.4): walk forward in x; optional contact forces.
use super::core::{alive_reward, expect_sizes, put, put_clipped, sum_squares, TaskRules};
use super::shot::Shot;
use super::{EnvError, Noise, RewardTerm};
use crate::mujoco::{Data, Model, ObjKind};

const CTRL_COST_WEIGHT: f64 = 0.5;
const CONTACT_COST_WEIGHT: f64 = 5e-4;
const HEALTHY_REWARD: f64 = 1.0;
/// Healthy torso height range (inclusive).
const HEALTHY_Z: (f64, f64) = (0.2, 1.0);
/// Contact forces are clipped to ±1 in the observation and the cost.
const CONTACT_FORCE_CLIP: f64 = 1.0;

/// Ant's rules.
pub struct Ant {
    contact_forces: bool,
    torso: usize,
}

impl Ant {
    /// Ant; `contact_forces` = v4's `use_contact_forces`.
    pub fn new(contact_forces: bool) -> Ant {
        Ant { contact_forces, torso: 1 }
    }
}

impl TaskRules for Ant {
    fn name(&self) -> &'static str {
        "ant"
    }
    fn builtin_xml(&self) -> &'static str {
        include_str!("../../mjcf/ant.xml")
    }
    fn frame_skip(&self) -> usize {
        5
    }
    fn obs_dim(&self, model: &Model) -> usize {
        let base = model.nq() - 2 + model.nv();
        if self.contact_forces {
            base + 6 * model.nbody()
        } else {
            base
        }
    }
    fn bind(&mut self, model: &Model) -> Result<(), EnvError> {
        expect_sizes("ant", model, 15, 14, 8)?;
        self.torso = model.id(ObjKind::Body, "torso").map_err(|e| EnvError::ModelMismatch {
            task: "ant",
            origin: model.origin().to_string(),
            reason: e.to_string(),
        })?;
        Ok(())
    }
    /// The torso body's frame position (`xpos`, Gym's get_body_com), x component.
    fn forward_position(&self, data: &Data) -> f64 {
        data.xpos()[3 * self.torso]
    }
    /// obs = [qpos[2:], qvel] (27), plus clip(cfrc_ext, −1, 1) (14×6) with contact forces (111).
    fn observe(&self, data: &Data, out: &mut [f64]) {
        let rest = put(out, &data.qpos()[2..]);
        let rest = put(rest, data.qvel());
        if self.contact_forces {
            put_clipped(rest, data.cfrc_ext(), CONTACT_FORCE_CLIP);
        }
    }
    /// reward = v_x + 1 − 0.5·Σa² (− 5e-4·Σclip(cfrc_ext)² with contact forces).
    fn reward(&self, velocity: f64, action: &[f64], data: &Data, terms: &mut Vec<RewardTerm>) -> f64 {
        let mut reward = alive_reward(velocity, HEALTHY_REWARD, CTRL_COST_WEIGHT * sum_squares(action), terms);
        if self.contact_forces {
            let contact: f64 = data.cfrc_ext().iter().map(|f| f.clamp(-CONTACT_FORCE_CLIP, CONTACT_FORCE_CLIP).powi(2)).sum();
            let cost = CONTACT_COST_WEIGHT * contact;
            terms.push(("contact_cost", cost));
            reward -= cost;
        }
        reward
    }
    /// Not healthy: a non-finite state or torso z ∉ [0.2, 1.0].
    fn terminated(&self, data: &Data) -> bool {
        let (q, v) = (data.qpos(), data.qvel());
        let finite = q.iter().chain(v).all(|s| s.is_finite());
        !(finite && HEALTHY_Z.0 <= q[2] && q[2] <= HEALTHY_Z.1)
    }
    fn reset_noise(&self) -> (Noise, Noise) {
        (Noise::Uniform(0.1), Noise::Normal(0.1))
    }
    /// The ant walks in the plane: seen from behind-left and above, so its legs do not hide each other.
    fn shot(&self) -> Shot {
        Shot::Tracking { body: "torso", distance: 5.0, azimuth_deg: 45.0, elevation_deg: -35.0, lookat_z: 0.5 }
    }
}
