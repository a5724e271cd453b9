//! The diversity bonus R_bonus(s) (spec §4, thesis Eq. 3.1 cross-entropy term) and the
//! standardised termination signal D(s) (spec §5).
//!
//! Pair selection (spec §4, thesis A.1.2): with P = K(K−1)/2 unordered pairs, if
//! P ≤ `max_pairs` (6) every pair i<j is used, in lexicographic order, and no randomness is
//! consumed (K = 2, 3, 4 — for K = 4 the "6 random pairs" are all 6 pairs); otherwise
//! `max_pairs` DISTINCT pairs are drawn uniformly WITHOUT replacement (`rand::seq::index::sample`)
//! and used in the order drawn. For K = 1 the bonus is 0 and no randomness is consumed.
//!
//! RNG consumption of `SoftmaxCe`: pair sampling first (if any), then for each pair in order,
//! act_dim standard normals for a_i followed by act_dim for a_j (fresh draws per pair, so an
//! option in several pairs is sampled several times, independent of the executed action).

use std::fmt;
use std::str::FromStr;

use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::error::{AlgoError, ConfigError};
use super::gae::{mean_std, STANDARDIZE_EPS};

/// Lower clip of the softmax probabilities before the logarithm (spec §4).
pub const PROB_CLIP_MIN: f64 = 1e-20;

/// How R_bonus is estimated from the per-option Gaussians (spec §4: a named choice).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DiversityEstimator {
    /// Thesis-era code: CE of softmax(a_i) and softmax(a_j) of one fresh sample per option.
    #[default]
    SoftmaxCe,
    /// Closed-form SYMMETRISED KL ½[KL(π_i‖π_j) + KL(π_j‖π_i)] of the diagonal Gaussians,
    /// divided by act_dim; deterministic given the pairs (consumes RNG only for pair sampling).
    GaussianKl,
}

impl DiversityEstimator {
    /// All estimators, in CLI order.
    pub const ALL: [DiversityEstimator; 2] = [DiversityEstimator::SoftmaxCe, DiversityEstimator::GaussianKl];

    /// CLI / config name (`softmax-ce`, `gaussian-kl`).
    pub fn as_str(self) -> &'static str {
        match self {
            DiversityEstimator::SoftmaxCe => "softmax-ce",
            DiversityEstimator::GaussianKl => "gaussian-kl",
        }
    }
}

impl fmt::Display for DiversityEstimator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for DiversityEstimator {
    type Err = ConfigError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|e| e.as_str() == s)
            .ok_or_else(|| ConfigError::UnknownEstimator { name: s.to_string(), valid: Self::ALL.map(|e| e.as_str()).join(", ") })
    }
}

/// Scalars of the bonus: R_bonus = bonus_pair_factor × mean over pairs × bonus_scale (spec §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiversityParams {
    /// Multiplier of the pair mean (2.0 in the thesis-era code).
    pub bonus_pair_factor: f64,
    /// Overall scale (0.1 locomotion, 0.01 TMaze and pixel tasks).
    pub bonus_scale: f64,
    /// Maximum number of pairs averaged; more pairs than this are subsampled (6, thesis A.1.2).
    pub max_pairs: usize,
}

impl Default for DiversityParams {
    fn default() -> Self {
        DiversityParams { bonus_pair_factor: 2.0, bonus_scale: 0.1, max_pairs: 6 }
    }
}

/// All unordered option pairs (i < j) in lexicographic order.
pub fn all_option_pairs(num_options: usize) -> Vec<(usize, usize)> {
    (0..num_options).flat_map(|i| (i + 1..num_options).map(move |j| (i, j))).collect()
}

/// The unordered option pairs (i<j) the bonus averages over; see the module docs.
pub fn sample_option_pairs(num_options: usize, max_pairs: usize, rng: &mut impl Rng) -> Vec<(usize, usize)> {
    let all = all_option_pairs(num_options);
    if all.len() <= max_pairs {
        return all;
    }
    rand::seq::index::sample(rng, all.len(), max_pairs).into_iter().map(|k| all[k]).collect()
}

/// Numerically stable softmax over a vector of action components.
pub fn softmax(x: &[f64]) -> Vec<f64> {
    let max = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let exps: Vec<f64> = x.iter().map(|v| (v - max).exp()).collect();
    let sum: f64 = exps.iter().sum();
    exps.into_iter().map(|e| e / sum).collect()
}

/// CE of two distributions clipped to [1e-20, 1], per dimension: −Σ_d p_d·log q_d / len.
pub fn categorical_cross_entropy(p: &[f64], q: &[f64]) -> f64 {
    clipped_cross_entropy(p, q, PROB_CLIP_MIN)
}

/// CE of two distributions clipped to [`clip`, 1], per dimension: −Σ_d p_d·log q_d / len.
pub fn clipped_cross_entropy(p: &[f64], q: &[f64], clip: f64) -> f64 {
    let clip = |x: f64| x.clamp(clip, 1.0);
    -p.iter().zip(q).map(|(&pd, &qd)| clip(pd) * clip(qd).ln()).sum::<f64>() / p.len() as f64
}

/// Softmax-CE of two sampled actions: CE(softmax(a_i), softmax(a_j)) / act_dim (spec §4).
pub fn softmax_cross_entropy(a_i: &[f64], a_j: &[f64]) -> f64 {
    categorical_cross_entropy(&softmax(a_i), &softmax(a_j))
}

/// KL(N(μ_i, σ_i²) ‖ N(μ_j, σ_j²)) of two diagonal Gaussians, summed over dimensions.
pub fn gaussian_kl(mu_i: &[f64], log_std_i: &[f64], mu_j: &[f64], log_std_j: &[f64]) -> f64 {
    (0..mu_i.len())
        .map(|d| {
            let var_i = (2.0 * log_std_i[d]).exp();
            let var_j = (2.0 * log_std_j[d]).exp();
            log_std_j[d] - log_std_i[d] + (var_i + (mu_i[d] - mu_j[d]).powi(2)) / (2.0 * var_j) - 0.5
        })
        .sum()
}

/// Symmetrised Gaussian KL per action dimension: ½[KL(i‖j) + KL(j‖i)] / act_dim.
pub fn gaussian_symmetric_kl(mu_i: &[f64], log_std_i: &[f64], mu_j: &[f64], log_std_j: &[f64]) -> f64 {
    0.5 * (gaussian_kl(mu_i, log_std_i, mu_j, log_std_j) + gaussian_kl(mu_j, log_std_j, mu_i, log_std_i)) / mu_i.len() as f64
}

/// R_bonus(s) for Gaussian options (spec §4). `means`, `log_stds`: row-major K × act_dim.
///
/// Returns 0 for K = 1. Errors on zero sizes, wrong lengths, or `max_pairs` = 0 with K ≥ 2.
pub fn diversity_bonus(
    means: &[f64],
    log_stds: &[f64],
    num_options: usize,
    act_dim: usize,
    estimator: DiversityEstimator,
    params: &DiversityParams,
    rng: &mut impl Rng,
) -> Result<f64, AlgoError> {
    check_shape("means", means.len(), num_options, act_dim, params)?;
    check_shape("log_stds", log_stds.len(), num_options, act_dim, params)?;
    if num_options == 1 {
        return Ok(0.0);
    }
    let pairs = sample_option_pairs(num_options, params.max_pairs, rng);
    let mut total = 0.0;
    for &(i, j) in &pairs {
        total += match estimator {
            DiversityEstimator::SoftmaxCe => {
                let a_i = sample_gaussian(row(means, i, act_dim), row(log_stds, i, act_dim), rng);
                let a_j = sample_gaussian(row(means, j, act_dim), row(log_stds, j, act_dim), rng);
                softmax_cross_entropy(&a_i, &a_j)
            }
            DiversityEstimator::GaussianKl => {
                gaussian_symmetric_kl(row(means, i, act_dim), row(log_stds, i, act_dim), row(means, j, act_dim), row(log_stds, j, act_dim))
            }
        };
    }
    Ok(params.bonus_pair_factor * (total / pairs.len() as f64) * params.bonus_scale)
}

/// R_bonus(s) for categorical options (four-rooms, pixel tasks; spec §4, §10).
///
/// `action_probs`: row-major K × num_actions, each row π(·|s,o) (the caller applies its own
/// softmax/temperature). Per pair i<j: CE(π_i, π_j) / num_actions with clipping as [`categorical_cross_entropy`];
/// pairs, factor and scale as [`diversity_bonus`]. RNG is used only for pair sampling.
pub fn discrete_diversity_bonus(
    action_probs: &[f64],
    num_options: usize,
    num_actions: usize,
    params: &DiversityParams,
    rng: &mut impl Rng,
) -> Result<f64, AlgoError> {
    check_shape("action_probs", action_probs.len(), num_options, num_actions, params)?;
    if num_options == 1 {
        return Ok(0.0);
    }
    let pairs = sample_option_pairs(num_options, params.max_pairs, rng);
    let total: f64 =
        pairs.iter().map(|&(i, j)| categorical_cross_entropy(row(action_probs, i, num_actions), row(action_probs, j, num_actions))).sum();
    Ok(params.bonus_pair_factor * (total / pairs.len() as f64) * params.bonus_scale)
}

/// R_bonus(s) of a network's intra-option policies at s (spec §4): [`diversity_bonus`] of the
/// Gaussians' means and log-stds with `estimator`, or [`discrete_diversity_bonus`] of the
/// softmax distributions (categorical policies; `probs` is a reused buffer).
pub fn policy_diversity_bonus(
    out: &crate::nn::ActOutputs,
    estimator: DiversityEstimator,
    params: &DiversityParams,
    rng: &mut impl Rng,
    probs: &mut Vec<f64>,
) -> Result<f64, AlgoError> {
    match out.dist {
        crate::nn::ActionDist::Gaussian { act_dim } => {
            diversity_bonus(&out.mean, &out.log_std, out.num_options, act_dim, estimator, params, rng)
        }
        crate::nn::ActionDist::Categorical { n_actions } => {
            out.action_probs_into(probs);
            discrete_diversity_bonus(probs, out.num_options, n_actions, params, rng)
        }
    }
}

/// D(s) = (R_bonus(s) − mean_batch)/(std_batch + 1e-8) × d_scale (spec §5), population std.
///
/// The epsilon (as in [`super::gae::standardize`]) makes a constant batch give D = 0, not NaN.
pub fn d_signal(bonuses: &[f64], d_scale: f64) -> Vec<f64> {
    if bonuses.is_empty() {
        return Vec::new();
    }
    let (mean, std) = mean_std(bonuses);
    bonuses.iter().map(|b| (b - mean) / (std + STANDARDIZE_EPS) * d_scale).collect()
}

/// D standardised over each option's own steps ([`d_signal`] on the steps of each option,
/// `options[i]` being step i's option): every option's D has mean 0.
pub fn d_signal_by_option(bonuses: &[f64], options: &[usize], k: usize, d_scale: f64) -> Vec<f64> {
    let mut d = vec![0.0; bonuses.len()];
    for o in 0..k {
        let steps: Vec<usize> = (0..bonuses.len()).filter(|&i| options[i] == o).collect();
        let own: Vec<f64> = steps.iter().map(|&i| bonuses[i]).collect();
        for (&i, v) in steps.iter().zip(d_signal(&own, d_scale)) {
            d[i] = v;
        }
    }
    d
}

/// Row `o` of a row-major K × dim slice.
fn row(x: &[f64], o: usize, dim: usize) -> &[f64] {
    &x[o * dim..(o + 1) * dim]
}

/// a = μ + exp(log σ)·z, z ~ N(0, I) (the policy's sampling rule, spec §2).
fn sample_gaussian(mean: &[f64], log_std: &[f64], rng: &mut impl Rng) -> Vec<f64> {
    mean.iter()
        .zip(log_std)
        .map(|(m, ls)| {
            let z: f64 = rng.sample(StandardNormal);
            m + ls.exp() * z
        })
        .collect()
}

/// Validate a K × dim row-major slice and the pair budget.
fn check_shape(name: &'static str, len: usize, num_options: usize, dim: usize, params: &DiversityParams) -> Result<(), AlgoError> {
    if num_options == 0 {
        return Err(AlgoError::ZeroSize { name: "num_options" });
    }
    if dim == 0 {
        return Err(AlgoError::ZeroSize { name: "act_dim" });
    }
    if num_options >= 2 && params.max_pairs == 0 {
        return Err(AlgoError::ZeroSize { name: "max_pairs" });
    }
    let expected = num_options * dim;
    if len != expected {
        return Err(AlgoError::LengthMismatch { name, expected, got: len });
    }
    Ok(())
}
