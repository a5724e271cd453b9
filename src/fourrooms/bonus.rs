//! The tabular diversity bonus R_bonus(s) (spec sections 4 and 10; thesis Eq. 3.1 CE term).
//!
//! For a pair of options (i, j): p = π(·|s,o_i), q = π(·|s,o_j), both clipped to
//! [`clip`, 1]; CE_ij = −Σ_a p_a·log q_a / |A| (the spec's "divided by 4" is the division by the
//! number of actions, as in the original `get_op_entropy`). R_bonus = mean of CE over the pairs.
//! No `bonus_pair_factor`/`bonus_scale` on the tabular task (the original applies none).

use rand::seq::index::sample;
use rand::Rng;

use super::config::PairSampling;
use super::env::NUM_ACTIONS;

/// Cross-entropy of two action distributions divided by the number of actions.
pub fn pair_cross_entropy(p: &[f64], q: &[f64], clip: f64) -> f64 {
    let sum: f64 = p
        .iter()
        .zip(q)
        .map(|(&pa, &qa)| pa.clamp(clip, 1.0) * qa.clamp(clip, 1.0).ln())
        .sum();
    -sum / p.len() as f64
}

/// All unordered option pairs (i < j) in lexicographic order.
pub fn all_pairs(num_options: usize) -> Vec<(usize, usize)> {
    (0..num_options)
        .flat_map(|i| (i + 1..num_options).map(move |j| (i, j)))
        .collect()
}

/// R_bonus from the per-option action distributions `policies[o]`, averaging over the pairs
/// chosen by `sampling` (see [`PairSampling`]); `pairs` must be `all_pairs(policies.len())`.
pub fn diversity_bonus(
    policies: &[[f64; NUM_ACTIONS]],
    pairs: &[(usize, usize)],
    max_pairs: usize,
    sampling: PairSampling,
    clip: f64,
    rng: &mut impl Rng,
) -> f64 {
    let ce = |&(i, j): &(usize, usize)| pair_cross_entropy(&policies[i], &policies[j], clip);
    match sampling {
        PairSampling::WithoutReplacement => {
            if pairs.len() <= max_pairs {
                pairs.iter().map(ce).sum::<f64>() / pairs.len() as f64
            } else {
                let chosen = sample(rng, pairs.len(), max_pairs);
                chosen.iter().map(|k| ce(&pairs[k])).sum::<f64>() / max_pairs as f64
            }
        }
        PairSampling::OriginalWithReplacement => {
            let n = policies.len().min(max_pairs);
            (0..n).map(|_| ce(&pairs[rng.gen_range(0..pairs.len())])).sum::<f64>() / n as f64
        }
    }
}
