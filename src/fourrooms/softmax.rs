//! Numerically stable softmax, sigmoid and categorical sampling for the tabular agent.

use rand::Rng;

/// Writes softmax(values / temperature) into `out` (max subtracted before `exp`).
pub fn softmax_into(values: &[f64], temperature: f64, out: &mut [f64]) {
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut total = 0.0;
    for (o, &v) in out.iter_mut().zip(values) {
        *o = ((v - max) / temperature).exp();
        total += *o;
    }
    for o in out.iter_mut() {
        *o /= total;
    }
}

/// The logistic function 1 / (1 + e^(−x)), the termination probability β of a weight.
pub fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

/// Draws an index from a probability vector (inverse CDF; the last positive entry absorbs
/// rounding so the result is always an index with nonzero probability).
pub fn sample_categorical(probs: &[f64], rng: &mut impl Rng) -> usize {
    let u: f64 = rng.gen();
    let mut cumulative = 0.0;
    let mut last_positive = 0;
    for (i, &p) in probs.iter().enumerate() {
        if p > 0.0 {
            last_positive = i;
            cumulative += p;
            if u < cumulative {
                return i;
            }
        }
    }
    last_positive
}
