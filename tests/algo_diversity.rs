//! Diversity bonus R_bonus (spec §4) and D signal (spec §5) against hand computations.

use std::collections::HashMap;

use deoc::algo::diversity::{
    d_signal, d_signal_by_option, discrete_diversity_bonus, diversity_bonus, gaussian_symmetric_kl, sample_option_pairs,
    softmax_cross_entropy, DiversityEstimator, DiversityParams,
};
use deoc::algo::error::AlgoError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const E: f64 = std::f64::consts::E;

fn params() -> DiversityParams {
    DiversityParams { bonus_pair_factor: 2.0, bonus_scale: 0.1, max_pairs: 6 }
}

fn bonus(means: &[f64], log_stds: &[f64], k: usize, d: usize, est: DiversityEstimator, seed: u64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    diversity_bonus(means, log_stds, k, d, est, &params(), &mut rng).unwrap()
}

#[test]
fn softmax_ce_two_options_hand_computation() {
    // log σ = −30: σ ≈ 9e-14, so the sampled actions equal the means to ~1e-13.
    // p = softmax([0,0]) = [½, ½]; q = softmax([1,0]) = [e/(1+e), 1/(1+e)].
    // −Σ p log q = ½(ln(1+e) − 1) + ½ ln(1+e) = ln(1+e) − ½ ; CE = that / act_dim(2).
    let ce = ((1.0 + E).ln() - 0.5) / 2.0;
    assert!((ce - 0.4066308437591114).abs() < 1e-15);
    let b = bonus(&[0.0, 0.0, 1.0, 0.0], &[-30.0; 4], 2, 2, DiversityEstimator::SoftmaxCe, 1);
    // R = 2 × CE × 0.1 = 0.08132616875182229.
    assert!((b - 2.0 * ce * 0.1).abs() < 1e-11, "{b}");
    // CE is ordered (p from the lower-index option): softmax-CE([1,0] → [0,0]) = ln 2 / 2.
    assert!((softmax_cross_entropy(&[1.0, 0.0], &[0.0, 0.0]) - 2f64.ln() / 2.0).abs() < 1e-15);
}

#[test]
fn softmax_ce_three_options_all_pairs_hand_computation() {
    // Means: o0 = [0,0], o1 = [1,0], o2 = [0,2]; all 3 pairs (K ≤ 3).
    //   CE01 = (ln(1+e) − ½)/2
    //   CE02: q = [1/(1+e²), e²/(1+e²)] → −Σ½ log q = ln(1+e²) − 1; /2
    //   CE12: p = [e/(1+e), 1/(1+e)] → ln(1+e²) − 2/(1+e); /2
    let ce01 = ((1.0 + E).ln() - 0.5) / 2.0;
    let ce02 = ((1.0 + E * E).ln() - 1.0) / 2.0;
    let ce12 = ((1.0 + E * E).ln() - 2.0 / (1.0 + E)) / 2.0;
    let want = 2.0 * (ce01 + ce02 + ce12) / 3.0 * 0.1;
    assert!((want - 0.11764116222880594).abs() < 1e-15);
    let means = [0.0, 0.0, 1.0, 0.0, 0.0, 2.0];
    for seed in [0, 7, 123] {
        let b = bonus(&means, &[-30.0; 6], 3, 2, DiversityEstimator::SoftmaxCe, seed);
        assert!((b - want).abs() < 1e-11, "seed {seed}: {b} vs {want}");
    }
}

#[test]
fn softmax_ce_uses_fresh_seeded_draws() {
    // With σ = 1 the bonus is random: same seed → same value; consecutive calls differ.
    let means = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let log_stds = [0.0; 6];
    let a = bonus(&means, &log_stds, 2, 3, DiversityEstimator::SoftmaxCe, 42);
    let b = bonus(&means, &log_stds, 2, 3, DiversityEstimator::SoftmaxCe, 42);
    assert_eq!(a, b);
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let first = diversity_bonus(&means, &log_stds, 2, 3, DiversityEstimator::SoftmaxCe, &params(), &mut rng).unwrap();
    let second = diversity_bonus(&means, &log_stds, 2, 3, DiversityEstimator::SoftmaxCe, &params(), &mut rng).unwrap();
    assert_eq!(first, a);
    assert_ne!(first, second);
    // Identical deterministic options: CE of a distribution with itself = its entropy / d;
    // uniform over 3 dims → ln 3 / 3, so R = 2 · 0.1 · ln3/3.
    let det = bonus(&means, &[-30.0; 6], 2, 3, DiversityEstimator::SoftmaxCe, 0);
    assert!((det - 0.2 * 3f64.ln() / 3.0).abs() < 1e-11, "{det}");
}

#[test]
fn one_option_gives_zero() {
    let b = bonus(&[0.3, -0.2], &[0.0, 0.0], 1, 2, DiversityEstimator::SoftmaxCe, 0);
    assert_eq!(b, 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    assert_eq!(discrete_diversity_bonus(&[0.5, 0.5], 1, 2, &params(), &mut rng), Ok(0.0));
}

#[test]
fn pairs_for_k5_are_six_distinct_and_cover_all() {
    let mut counts: HashMap<(usize, usize), usize> = HashMap::new();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let draws = 2000;
    for _ in 0..draws {
        let pairs = sample_option_pairs(5, 6, &mut rng);
        assert_eq!(pairs.len(), 6);
        let mut sorted = pairs.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), 6, "duplicate pair in {pairs:?}");
        for &(i, j) in &pairs {
            assert!(i < j && j < 5, "bad pair ({i},{j})");
            *counts.entry((i, j)).or_default() += 1;
        }
    }
    // All 10 pairs appear, each with frequency ≈ 6/10 (binomial sd ≈ 0.011 per draw-mean).
    assert_eq!(counts.len(), 10);
    for (pair, c) in counts {
        let f = c as f64 / draws as f64;
        assert!((f - 0.6).abs() < 0.05, "pair {pair:?} frequency {f}");
    }
    // K ≤ 4: all pairs in lexicographic order, no randomness.
    assert_eq!(sample_option_pairs(3, 6, &mut rng), vec![(0, 1), (0, 2), (1, 2)]);
    assert_eq!(sample_option_pairs(4, 6, &mut rng).len(), 6);
    assert!(sample_option_pairs(1, 6, &mut rng).is_empty());
}

#[test]
fn k5_bonus_is_mean_over_sampled_pairs() {
    // 5 deterministic options; the bonus must equal the mean over the same 6 pairs the
    // sampler draws from the same seed (pair sampling happens first in the RNG stream).
    let means = [0.0, 0.0, 1.0, 0.0, 0.0, 2.0, -1.0, 1.0, 3.0, -2.0];
    let seed = 99;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pairs = sample_option_pairs(5, 6, &mut rng);
    let row = |o: usize| &means[2 * o..2 * o + 2];
    let want = 2.0 * 0.1 * pairs.iter().map(|&(i, j)| softmax_cross_entropy(row(i), row(j))).sum::<f64>() / 6.0;
    let got = bonus(&means, &[-30.0; 10], 5, 2, DiversityEstimator::SoftmaxCe, seed);
    assert!((got - want).abs() < 1e-11, "{got} vs {want}");
    // And it is not the all-pairs mean (the estimator really subsamples).
    let all =
        2.0 * 0.1 * (0..5).flat_map(|i| (i + 1..5).map(move |j| (i, j))).map(|(i, j)| softmax_cross_entropy(row(i), row(j))).sum::<f64>()
            / 10.0;
    assert!((got - all).abs() > 1e-6);
}

#[test]
fn gaussian_kl_hand_computation() {
    // Equal σ = 1, μ differ by 1 in one of 2 dims: KL = ½·1² both ways → sym 0.5; /2 dims = 0.25;
    // R = 2 · 0.25 · 0.1 = 0.05.
    let b = bonus(&[0.0, 0.0, 1.0, 0.0], &[0.0; 4], 2, 2, DiversityEstimator::GaussianKl, 3);
    assert!((b - 0.05).abs() < 1e-15, "{b}");
    // 1-D, equal means, σ_i = 1, σ_j = e:
    //   KL(i‖j) = ln e + 1/(2e²) − ½ = ½ + 1/(2e²);  KL(j‖i) = −1 + e²/2 − ½.
    let kl_ij = 0.5 + 1.0 / (2.0 * E * E);
    let kl_ji = -1.5 + E * E / 2.0;
    let sym = gaussian_symmetric_kl(&[0.0], &[0.0], &[0.0], &[1.0]);
    assert!((sym - 0.5 * (kl_ij + kl_ji)).abs() < 1e-14, "{sym}");
    assert!((sym - 1.3810978455418157).abs() < 1e-14);
    // Symmetric in its arguments.
    assert!((gaussian_symmetric_kl(&[0.0], &[1.0], &[0.0], &[0.0]) - sym).abs() < 1e-15);
}

#[test]
fn discrete_bonus_hand_computation_and_clipping() {
    let p = [0.5, 0.25, 0.25, 0.0];
    let u = [0.25; 4];
    let ps = DiversityParams { bonus_pair_factor: 2.0, bonus_scale: 0.01, max_pairs: 6 };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    // Pair (0,1) with p = option 0, q = uniform: −Σ p ln ¼ = ln 4; /4 actions → ln4/4.
    let probs: Vec<f64> = p.iter().chain(&u).copied().collect();
    let b = discrete_diversity_bonus(&probs, 2, 4, &ps, &mut rng).unwrap();
    assert!((b - 2.0 * 0.01 * 4f64.ln() / 4.0).abs() < 1e-15, "{b}");
    // Reversed: q has a 0 clipped to 1e-20:
    //   −(¼ ln ½ + ¼ ln ¼ + ¼ ln ¼ + ¼ ln 1e-20)/4 = (¼ ln2 + ½ ln4 + 5 ln10)/4 = 3.09483986016754.
    let probs: Vec<f64> = u.iter().chain(&p).copied().collect();
    let b = discrete_diversity_bonus(&probs, 2, 4, &ps, &mut rng).unwrap();
    let ce = (0.25 * 2f64.ln() + 0.5 * 4f64.ln() + 5.0 * 10f64.ln()) / 4.0;
    assert!((ce - 3.09483986016754).abs() < 1e-13);
    assert!((b - 2.0 * 0.01 * ce).abs() < 1e-14, "{b}");
}

#[test]
fn bonus_rejects_bad_shapes() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let p = params();
    let est = DiversityEstimator::SoftmaxCe;
    assert_eq!(
        diversity_bonus(&[0.0; 3], &[0.0; 4], 2, 2, est, &p, &mut rng),
        Err(AlgoError::LengthMismatch { name: "means", expected: 4, got: 3 })
    );
    assert_eq!(
        diversity_bonus(&[0.0; 4], &[0.0; 5], 2, 2, est, &p, &mut rng),
        Err(AlgoError::LengthMismatch { name: "log_stds", expected: 4, got: 5 })
    );
    assert_eq!(diversity_bonus(&[], &[], 0, 2, est, &p, &mut rng), Err(AlgoError::ZeroSize { name: "num_options" }));
    assert_eq!(diversity_bonus(&[], &[], 2, 0, est, &p, &mut rng), Err(AlgoError::ZeroSize { name: "act_dim" }));
    let no_pairs = DiversityParams { max_pairs: 0, ..p };
    assert_eq!(diversity_bonus(&[0.0; 4], &[0.0; 4], 2, 2, est, &no_pairs, &mut rng), Err(AlgoError::ZeroSize { name: "max_pairs" }));
}

#[test]
fn estimator_names_round_trip() {
    for e in DiversityEstimator::ALL {
        assert_eq!(e.as_str().parse::<DiversityEstimator>(), Ok(e));
        let json = serde_json::to_string(&e).unwrap();
        assert_eq!(json, format!("\"{}\"", e.as_str()));
    }
    assert!("softmax".parse::<DiversityEstimator>().is_err());
}

#[test]
fn d_signal_hand_computation() {
    // [1,2,3,4]: mean 2.5, std √1.25; D = (b − 2.5)/√1.25 × 10 = ±13.416..., ±4.472...
    let d = d_signal(&[1.0, 2.0, 3.0, 4.0], 10.0);
    let want = [-13.41640774499874, -4.47213591499958, 4.47213591499958, 13.41640774499874];
    for (g, w) in d.iter().zip(want) {
        assert!((g - w).abs() < 1e-12, "{d:?}");
    }
    // Scale enters linearly; a constant batch gives zeros (not NaN); empty gives empty.
    let d1 = d_signal(&[1.0, 2.0, 3.0, 4.0], 1.0);
    assert!((d1[3] - 1.341640774499874).abs() < 1e-12);
    // (mean of [0.2; 3] is 0.2 only up to rounding, so "zero" means |D| ≤ 1e-6, not NaN.)
    let flat = d_signal(&[0.2; 3], 10.0);
    assert_eq!(flat.len(), 3);
    assert!(flat.iter().all(|d| d.abs() < 1e-6), "{flat:?}");
    assert!(d_signal(&[], 10.0).is_empty());
}

#[test]
fn d_standardised_per_option_by_hand() {
    // Option 0 at steps 0, 2: bonuses 1, 3 → mean 2, std 1 → D = −10, +10. Option 1 at steps
    // 1, 3, 4: bonuses 10, 10, 13 → mean 11, std √2 → D = −10/√2, −10/√2, +20/√2. Option 2 never acts.
    let d = d_signal_by_option(&[1.0, 10.0, 3.0, 10.0, 13.0], &[0, 1, 0, 1, 1], 3, 10.0);
    let r = std::f64::consts::SQRT_2;
    let want = [-10.0, -10.0 / r, 10.0, -10.0 / r, 20.0 / r];
    for (g, w) in d.iter().zip(want) {
        assert!((g - w).abs() < 1e-6, "{d:?}");
    }
    // Batch-wide, option 1's steps are all above the mean: its D would average far above 0.
    let batch = d_signal(&[1.0, 10.0, 3.0, 10.0, 13.0], 10.0);
    assert!((batch[1] + batch[3] + batch[4]) / 3.0 > 5.0, "{batch:?}");
}
