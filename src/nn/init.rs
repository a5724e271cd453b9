//! "normc" initialisation (spec §2): weights N(0,1), each output unit's incoming weight vector
//! rescaled to norm `gain`; biases 0 (set by the caller, the flat parameter vector starts at 0).

use rand::Rng;
use rand_distr::StandardNormal;

/// Fills `weights` (out-unit-major: the `in_dim` incoming weights of each output unit are
/// contiguous) with N(0,1) draws, then rescales each output unit's vector to Euclidean norm `gain`.
pub fn normc(weights: &mut [f64], in_dim: usize, gain: f64, rng: &mut impl Rng) {
    if in_dim == 0 {
        return;
    }
    for unit in weights.chunks_mut(in_dim) {
        for w in unit.iter_mut() {
            *w = rng.sample(StandardNormal);
        }
        let norm = unit.iter().map(|w| w * w).sum::<f64>().sqrt();
        if norm > 0.0 {
            for w in unit.iter_mut() {
                *w *= gain / norm;
            }
        }
    }
}
