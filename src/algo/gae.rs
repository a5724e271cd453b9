//! Generalised advantage estimation over option values (spec §5) and the batch statistics
//! used around it: advantage standardisation and explained variance.
//!
//! Caller contract for [`compute_gae`] (one entry per environment step t of the rollout, in
//! time order, for ONE environment stream; with several parallel envs call it once per env):
//! - `rewards[t]` = r'_t, the reward entering learning (already scaled, augmented with
//!   τ·R_bonus for DEOC/TDEOC, and with the deliberation cost subtracted);
//! - `option_values[t]` = Q(s_t, o_t), the option value of the option executed at t;
//! - `next_option_values[t]` = Q(s_{t+1}, o_{t+1}), where s_{t+1} is the observation the step
//!   produced — at a truncation (time limit) it MUST be the true final observation of the
//!   episode, taken before the reset, never the reset observation — and o_{t+1} is the option
//!   active at s_{t+1} after the termination draw of §3 (o_t itself if it did not terminate;
//!   the newly drawn option otherwise). At a truncation the caller evaluates β and, if needed,
//!   π_Ω at the final observation to obtain that option. At a termination the entry is ignored
//!   (any finite value). Inside an episode it normally equals `option_values[t+1]`, but it is
//!   read from this slice, never from `option_values`, so the two need not be consistent;
//! - `terminated[t]` = the MDP reached a terminal state at s_{t+1} (no bootstrap, ever);
//! - `truncated[t]` = the episode was cut by the time limit at s_{t+1}. If both flags are set,
//!   termination wins.
//!
//! The recursion (CleanRL/SB3 form) is A_t = δ_t + γλ·(1 − done_t)·A_{t+1}, with
//! done_t = terminated_t ∨ truncated_t, so the recursion never crosses an episode boundary, and
//! δ_t = r'_t + γ·bootstrap_t·Q(s_{t+1}, o_{t+1}) − Q(s_t, o_t), where bootstrap_t = 0 if
//! terminated_t, = `bootstrap_truncation` if truncated_t, and 1 otherwise (spec §9 item 1:
//! `bootstrap_truncation = false` treats a time limit as terminal, as the original code did).
//! The last step of the rollout (no done flag) bootstraps from `next_option_values[T−1]`.

use super::error::AlgoError;

/// Epsilon added to the standard deviation when standardising (as openai/baselines).
pub const STANDARDIZE_EPS: f64 = 1e-8;

/// GAE(γ, λ) over option values (spec §5); returns (advantages, returns = A + Q).
///
/// See the module documentation for what each slice must contain.
#[allow(clippy::too_many_arguments)]
pub fn compute_gae(
    rewards: &[f64],
    option_values: &[f64],
    next_option_values: &[f64],
    terminated: &[bool],
    truncated: &[bool],
    gamma: f64,
    lambda: f64,
    bootstrap_truncation: bool,
) -> Result<(Vec<f64>, Vec<f64>), AlgoError> {
    let t_len = rewards.len();
    check_len("option_values", t_len, option_values.len())?;
    check_len("next_option_values", t_len, next_option_values.len())?;
    check_len("terminated", t_len, terminated.len())?;
    check_len("truncated", t_len, truncated.len())?;
    check_unit("gamma", gamma)?;
    check_unit("lambda", lambda)?;

    let mut advantages = vec![0.0; t_len];
    let mut last_gae_lam = 0.0;
    for t in (0..t_len).rev() {
        let done = terminated[t] || truncated[t];
        let bootstrap = if terminated[t] {
            0.0
        } else if truncated[t] {
            if bootstrap_truncation {
                1.0
            } else {
                0.0
            }
        } else {
            1.0
        };
        // At a termination the next value is ignored entirely (it may be garbage).
        let next_value = if bootstrap > 0.0 { next_option_values[t] } else { 0.0 };
        let delta = rewards[t] + gamma * next_value - option_values[t];
        let carry = if done { 0.0 } else { gamma * lambda * last_gae_lam };
        last_gae_lam = delta + carry;
        advantages[t] = last_gae_lam;
    }
    let returns = advantages.iter().zip(option_values).map(|(a, q)| a + q).collect();
    Ok((advantages, returns))
}

/// Standardise in place to mean 0, std 1: x ← (x − mean)/(std + 1e-8), population std (spec §5).
///
/// An empty slice is left unchanged; a constant slice becomes all zeros.
pub fn standardize(values: &mut [f64]) {
    if values.is_empty() {
        return;
    }
    let (mean, std) = mean_std(values);
    let denom = std + STANDARDIZE_EPS;
    for v in values.iter_mut() {
        *v = (*v - mean) / denom;
    }
}

/// Explained variance 1 − Var(target − pred)/Var(target) (as baselines); NaN if Var(target) = 0.
///
/// 1 is a perfect prediction, 0 is no better than predicting the mean, negative is worse.
pub fn explained_variance(pred: &[f64], target: &[f64]) -> Result<f64, AlgoError> {
    check_len("pred", target.len(), pred.len())?;
    if target.is_empty() {
        return Ok(f64::NAN);
    }
    let var_target = mean_std(target).1.powi(2);
    if var_target == 0.0 {
        return Ok(f64::NAN);
    }
    let residual: Vec<f64> = target.iter().zip(pred).map(|(y, p)| y - p).collect();
    let var_residual = mean_std(&residual).1.powi(2);
    Ok(1.0 - var_residual / var_target)
}

/// Mean and population standard deviation of a non-empty slice.
pub(crate) fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// Error unless `got == expected`.
fn check_len(name: &'static str, expected: usize, got: usize) -> Result<(), AlgoError> {
    if got == expected {
        Ok(())
    } else {
        Err(AlgoError::LengthMismatch { name, expected, got })
    }
}

/// Error unless `value` ∈ [0, 1].
fn check_unit(name: &'static str, value: f64) -> Result<(), AlgoError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(AlgoError::OutOfRange { name, value, range: "[0, 1]" })
    }
}
