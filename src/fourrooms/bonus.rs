//! The tabular diversity bonus R_bonus(s) (spec sections 4 and 10; thesis Eq. 3.1 CE term).
//!
//! For a pair of options (i, j): p = π(·|s,o_i), q = π(·|s,o_j), both clipped to
//! [`clip`, 1]; CE_ij = −Σ_a p_a·log q_a / |A| (the spec's "divided by 4" is the division by the
//! number of actions, as in the original `get_op_entropy`). R_bonus = mean of CE over the pairs.
//! No `bonus_pair_factor`/`bonus_scale` on the tabular task (the original applies none).

use rand::Rng;

use super::config::PairSampling;
use super::env::NUM_ACTIONS;

pub use crate::algo::diversity::all_option_pairs as all_pairs;
/// Cross-entropy of two action distributions (clipped), divided by the number of actions.
pub use crate::algo::diversity::clipped_cross_entropy as pair_cross_entropy;
use crate::algo::diversity::sample_option_pairs;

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
            let chosen = sample_option_pairs(policies.len(), max_pairs, rng);
            chosen.iter().map(ce).sum::<f64>() / chosen.len() as f64
        }
        PairSampling::OriginalWithReplacement => {
            let n = policies.len().min(max_pairs);
            (0..n).map(|_| ce(&pairs[rng.gen_range(0..pairs.len())])).sum::<f64>() / n as f64
        }
    }
}
