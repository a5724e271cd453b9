//! Distributions used by the option-critic heads (spec §2, §6): diagonal Gaussian with
//! state-independent log-std, softmax (π_Ω) and sigmoid (β), with their gradients.

/// 0.5·ln(2π).
pub const HALF_LN_2PI: f64 = 0.918_938_533_204_672_8;

/// log N(action; mean, diag(exp(log_std)²)) = −½Σ((a−μ)/σ)² − Σlogσ − ½·d·ln(2π).
pub fn gaussian_log_prob(action: &[f64], mean: &[f64], log_std: &[f64]) -> f64 {
    action
        .iter()
        .zip(mean)
        .zip(log_std)
        .map(|((a, m), ls)| {
            let z = (a - m) * (-ls).exp();
            -0.5 * z * z - ls - HALF_LN_2PI
        })
        .sum()
}

/// Gaussian log-prob and its gradients: d/dμ = (a−μ)/σ², d/dlogσ = ((a−μ)/σ)² − 1
/// (written, not accumulated, into `d_mean` and `d_log_std`).
pub fn gaussian_log_prob_grad(action: &[f64], mean: &[f64], log_std: &[f64], d_mean: &mut [f64], d_log_std: &mut [f64]) -> f64 {
    let mut logp = 0.0;
    for d in 0..action.len() {
        let inv_std = (-log_std[d]).exp();
        let z = (action[d] - mean[d]) * inv_std;
        logp += -0.5 * z * z - log_std[d] - HALF_LN_2PI;
        d_mean[d] = z * inv_std;
        d_log_std[d] = z * z - 1.0;
    }
    logp
}

/// Entropy of the diagonal Gaussian: Σ(logσ + ½ln(2πe)); its gradient wrt each logσ is 1.
pub fn gaussian_entropy(log_std: &[f64]) -> f64 {
    log_std.iter().map(|ls| ls + HALF_LN_2PI + 0.5).sum()
}

/// Log-softmax of `logits` into `out` (numerically stable).
pub fn log_softmax(logits: &[f64], out: &mut [f64]) {
    let max = logits.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let lse = max + logits.iter().map(|z| (z - max).exp()).sum::<f64>().ln();
    for (o, z) in out.iter_mut().zip(logits) {
        *o = z - lse;
    }
}

/// Softmax of `logits` into `out`.
pub fn softmax(logits: &[f64], out: &mut [f64]) {
    log_softmax(logits, out);
    out.iter_mut().for_each(|v| *v = v.exp());
}

/// Gradient of log softmax(z)_index wrt z: δ_{index,k} − p_k (written into `out`).
pub fn log_softmax_grad(probs: &[f64], index: usize, out: &mut [f64]) {
    for (k, (o, p)) in out.iter_mut().zip(probs).enumerate() {
        *o = if k == index { 1.0 } else { 0.0 } - p;
    }
}

/// Entropy −Σ p log p of a categorical distribution (0·log 0 = 0).
pub fn categorical_entropy(probs: &[f64]) -> f64 {
    -probs.iter().filter(|p| **p > 0.0).map(|p| p * p.ln()).sum::<f64>()
}

/// Gradient of the softmax entropy wrt the logits: −p_k(log p_k + H) (written into `out`).
pub fn categorical_entropy_grad(probs: &[f64], out: &mut [f64]) {
    let h = categorical_entropy(probs);
    for (o, p) in out.iter_mut().zip(probs) {
        *o = if *p > 0.0 { -p * (p.ln() + h) } else { 0.0 };
    }
}

/// Logistic sigmoid 1/(1+e^−x), stable for large |x|.
pub fn sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        1.0 / (1.0 + (-x).exp())
    } else {
        let e = x.exp();
        e / (1.0 + e)
    }
}

/// Derivative of the sigmoid given its value s: s(1−s).
pub fn sigmoid_grad_from_value(s: f64) -> f64 {
    s * (1.0 - s)
}

/// The intra-option policies' action distribution: a diagonal Gaussian per option over
/// `act_dim` continuous actions (locomotion), or a softmax per option over `n_actions`
/// discrete actions (four-rooms-style and pixel tasks). A discrete action is stored as one
/// value, its index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum ActionDist {
    /// Gaussian with a state-independent log-std vector per option.
    Gaussian {
        /// Action dimension.
        act_dim: usize,
    },
    /// Categorical: softmax over the logits of option o's block of the policy head.
    Categorical {
        /// Number of discrete actions.
        n_actions: usize,
    },
}

impl ActionDist {
    /// Policy-head outputs per option: the means (Gaussian) or the logits (categorical).
    pub fn head_width(self) -> usize {
        match self {
            ActionDist::Gaussian { act_dim } => act_dim,
            ActionDist::Categorical { n_actions } => n_actions,
        }
    }

    /// Values of one stored action: act_dim (Gaussian) or 1, the index (categorical).
    pub fn action_width(self) -> usize {
        match self {
            ActionDist::Gaussian { act_dim } => act_dim,
            ActionDist::Categorical { .. } => 1,
        }
    }

    /// log-std parameters per option: act_dim (Gaussian) or none (categorical).
    pub fn log_std_len(self) -> usize {
        match self {
            ActionDist::Gaussian { act_dim } => act_dim,
            ActionDist::Categorical { .. } => 0,
        }
    }

    /// True for the categorical distribution.
    pub fn is_categorical(self) -> bool {
        matches!(self, ActionDist::Categorical { .. })
    }
}

/// The index a stored discrete action holds, if it is a valid index below `n_actions`.
pub fn action_index(value: f64, n_actions: usize) -> Option<usize> {
    (value >= 0.0 && value.fract() == 0.0 && value < n_actions as f64).then_some(value as usize)
}

/// Draws an index from a discrete distribution (probabilities summing to 1) with one uniform
/// draw; the last index if rounding leaves the sum below the draw.
pub fn draw_index(probs: impl IntoIterator<Item = f64>, rng: &mut impl rand::Rng) -> usize {
    let u: f64 = rng.gen();
    let mut acc = 0.0;
    let mut last = 0;
    for (i, p) in probs.into_iter().enumerate() {
        acc += p;
        last = i;
        if u < acc {
            return i;
        }
    }
    last
}

/// One sample's PPO clipped surrogate (spec §6, ε = `eps`): min(ρA, clip(ρ, 1−ε, 1+ε)A) with
/// ρ = exp(logπ_new − logπ_old), its derivative d(−min)/d logπ_new (−Aρ where the unclipped
/// term is the minimum, else 0), and whether |ρ − 1| > ε (the clip fraction's count).
pub fn clipped_surrogate(log_prob: f64, old_log_prob: f64, advantage: f64, eps: f64) -> (f64, f64, bool) {
    let ratio = (log_prob - old_log_prob).exp();
    let unclipped = ratio * advantage;
    let clipped = ratio.clamp(1.0 - eps, 1.0 + eps) * advantage;
    let d_log_prob = if unclipped <= clipped { -advantage * ratio } else { 0.0 };
    (unclipped.min(clipped), d_log_prob, (ratio - 1.0).abs() > eps)
}
