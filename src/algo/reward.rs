//! The reward entering learning (spec §3, §5): scaled task reward, deliberation cost at an
//! option switch, and the DEOC/TDEOC augmentation with the diversity bonus.

/// r' = (1 − τ)·(reward_scale·r − dc·switched) + τ·R_bonus (spec §3, §5).
///
/// `switched` is whether the option terminated at s_{t+1} (the deliberation cost dc is charged
/// then, in learning units — the same units as the `+ dc` of the termination loss, §6 — and
/// before the augmentation, as the rollout stores the reward first and augments the batch
/// afterwards). PPO/OC pass τ = 0, giving the scaled reward minus dc.
pub fn augmented_reward(
    task_reward: f64,
    reward_scale: f64,
    deliberation_cost: f64,
    switched: bool,
    diversity_bonus: f64,
    tau: f64,
) -> f64 {
    let dc = if switched { deliberation_cost } else { 0.0 };
    let r_scaled = reward_scale * task_reward - dc;
    (1.0 - tau) * r_scaled + tau * diversity_bonus
}
