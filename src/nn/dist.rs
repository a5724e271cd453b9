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
pub fn gaussian_log_prob_grad(
    action: &[f64],
    mean: &[f64],
    log_std: &[f64],
    d_mean: &mut [f64],
    d_log_std: &mut [f64],
) -> f64 {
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
    -probs
        .iter()
        .filter(|p| **p > 0.0)
        .map(|p| p * p.ln())
        .sum::<f64>()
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
