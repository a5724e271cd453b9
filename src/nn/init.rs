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

/// normc over the OPTION axis, as the original code's `dense3D2` heads were initialised (spec §9
/// row 9): the original stores a head as a [K, in, P] tensor (P outputs per option) and its
/// normc initialiser normalises over axis 0, so for every input i and output j the K weights
/// w[·, i, j] form a vector of norm `gain`. Here `weights` is the harness's out-unit-major
/// layout with option-major units (unit o·P + j holds its `in_dim` weights contiguously): the
/// same numbers, w[o, i, j] = weights[(o·P + j)·in_dim + i]. Each option's incoming vector then
/// has norm ≈ gain·√(in_dim/K) instead of gain.
pub fn normc_option_axis(weights: &mut [f64], num_options: usize, outputs_per_option: usize, in_dim: usize, gain: f64, rng: &mut impl Rng) {
    debug_assert_eq!(weights.len(), num_options * outputs_per_option * in_dim);
    for w in weights.iter_mut() {
        *w = rng.sample(StandardNormal);
    }
    let at = |o: usize, i: usize, j: usize| (o * outputs_per_option + j) * in_dim + i;
    for j in 0..outputs_per_option {
        for i in 0..in_dim {
            let norm = (0..num_options).map(|o| weights[at(o, i, j)].powi(2)).sum::<f64>().sqrt();
            if norm > 0.0 {
                (0..num_options).for_each(|o| weights[at(o, i, j)] *= gain / norm);
            }
        }
    }
}

/// Re-initialises the Q, Gaussian-mean and β heads of `net` with [`normc_option_axis`]
/// (`head_init = original`, spec §9 row 9), in that order from `rng`; biases 0. The π_Ω head
/// (a plain dense layer in the original) and the trunks are left as they are.
pub fn original_head_init<T: super::Float>(net: &mut super::OptionCriticNet<T>, head_gain: f64, mean_gain: f64, rng: &mut impl Rng) {
    let k = net.num_options;
    let act_dim = net.act_dim;
    let heads = [
        Some((net.q_head.clone(), 1, head_gain)),
        Some((net.action_head.clone(), act_dim, mean_gain)),
        net.beta_head.clone().map(|b| (b, 1, head_gain)),
    ];
    for (layer, per_option, gain) in heads.into_iter().flatten() {
        let mut w = vec![0.0; layer.weight_range().len()];
        normc_option_axis(&mut w, k, per_option, layer.in_dim, gain, rng);
        net.params[layer.weight_range()].iter_mut().zip(&w).for_each(|(p, v)| *p = T::of_f64(*v));
        net.params[layer.bias_range()].iter_mut().for_each(|b| *b = T::of_f64(0.0));
    }
}
