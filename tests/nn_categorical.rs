//! Categorical intra-option policies (pixel tasks): log-probs, sampling and the mode from the
//! softmax; the clipped surrogate with entropy bonus on them against central finite differences
//! in f64 (with the stop-gradients of spec §2); the diversity bonus of categorical options
//! (spec §4) against a hand computation.
#![allow(clippy::needless_range_loop)]

use deoc::algo::diversity::{policy_diversity_bonus, DiversityEstimator, DiversityParams};
use deoc::nn::{ActOutputs, ActionDist, LossCoefs, LossTerms, Minibatch, OptionCriticNet};
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

const OBS_DIM: usize = 5;
const N_ACTIONS: usize = 4;
const HIDDEN: [usize; 2] = [7, 6];
const H: f64 = 1e-5;
/// PPO ratios; (1.5, +) and (0.5, −) are clip-active.
const RATIOS: [f64; 8] = [1.0, 1.1, 0.9, 1.5, 0.5, 1.05, 0.7, 1.3];
const SIGNS: [f64; 8] = [1.0, -1.0, 1.0, 1.0, -1.0, 1.0, -1.0, -1.0];

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample(StandardNormal)
}

fn net(k: usize, seed: u64) -> OptionCriticNet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut net = OptionCriticNet::with_dist(OBS_DIM, ActionDist::Categorical { n_actions: N_ACTIONS }, k, &HIDDEN, &mut rng).unwrap();
    for p in net.params_mut() {
        *p += 0.3 * normal(&mut rng);
    }
    net
}

fn minibatch(net: &mut OptionCriticNet, option: usize, seed: u64) -> Minibatch {
    let b = RATIOS.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let obs = DMatrix::from_fn(b, OBS_DIM, |_, _| normal(&mut rng));
    let next_obs = DMatrix::from_fn(b, OBS_DIM, |_, _| normal(&mut rng));
    let mut actions = DMatrix::zeros(b, 1);
    let mut old_log_prob = vec![0.0; b];
    let mut out = ActOutputs::with_dist(net.num_options(), net.action_dist());
    let mut a = [0.0];
    for i in 0..b {
        let row: Vec<f64> = obs.row(i).iter().cloned().collect();
        net.act_outputs(&row, &mut out).unwrap();
        out.sample_action(option, &mut rng, &mut a);
        actions[(i, 0)] = a[0];
        old_log_prob[i] = out.log_prob(option, &a) - RATIOS[i].ln();
    }
    Minibatch {
        option,
        obs,
        actions,
        old_log_prob,
        advantages: SIGNS.iter().map(|s| s * (0.5 + rng.gen::<f64>())).collect(),
        returns: (0..b).map(|_| normal(&mut rng)).collect(),
        next_obs,
        termination_weight: (0..b).map(|_| normal(&mut rng)).collect(),
    }
}

fn coefs(terms: LossTerms) -> LossCoefs {
    LossCoefs { clip_eps: 0.2, ent_coef: 0.1, vf_coef: 0.7, omega_ent_coef: 0.1, terms }
}

#[test]
fn softmax_outputs_log_probs_sampling_and_mode() {
    let mut n = net(3, 1);
    assert_eq!(n.act_dim(), 1);
    assert!(n.layout().log_std.is_empty(), "categorical policies have no log-std parameters");
    let mut out = ActOutputs::with_dist(3, n.action_dist());
    n.act_outputs(&[0.3, -1.0, 0.5, 2.0, -0.2], &mut out).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for o in 0..3 {
        let p: Vec<f64> = out.log_pi_of(o).iter().map(|l| l.exp()).collect();
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        for a in 0..N_ACTIONS {
            assert_eq!(out.log_prob(o, &[a as f64]), out.log_pi_of(o)[a]);
        }
        // Not an action: probability 0.
        assert_eq!(out.log_prob(o, &[N_ACTIONS as f64]), f64::NEG_INFINITY);
        assert_eq!(out.log_prob(o, &[0.5]), f64::NEG_INFINITY);
        let mut mode = [0.0];
        out.mode_action(o, &mut mode);
        let best = (0..N_ACTIONS).max_by(|&i, &j| p[i].partial_cmp(&p[j]).unwrap()).unwrap();
        assert_eq!(mode[0], best as f64);
        // Sampling frequencies within 4 standard errors of the probabilities.
        let draws = 40_000;
        let mut counts = [0usize; N_ACTIONS];
        let mut a = [0.0];
        for _ in 0..draws {
            out.sample_action(o, &mut rng, &mut a);
            counts[a[0] as usize] += 1;
        }
        for i in 0..N_ACTIONS {
            let f = counts[i] as f64 / draws as f64;
            let se = (p[i] * (1.0 - p[i]) / draws as f64).sqrt();
            assert!((f - p[i]).abs() < 4.0 * se + 1e-9, "option {o} action {i}: frequency {f} vs probability {}", p[i]);
        }
    }
}

/// Analytic gradient of `terms` vs central differences of the loss on every parameter; the
/// parameters outside `allowed` must have exactly zero analytic gradient.
fn check(n: &mut OptionCriticNet, mb: &Minibatch, terms: LossTerms, allowed: &[std::ops::Range<usize>], label: &str) {
    let c = coefs(terms);
    let mut g = vec![f64::NAN; n.num_params()];
    n.loss_and_grad(mb, &c, &mut g).unwrap();
    let mut largest: f64 = 0.0;
    for i in 0..n.num_params() {
        let p0 = n.params()[i];
        n.params_mut()[i] = p0 + H;
        let lp = n.loss(mb, &c).unwrap().total;
        n.params_mut()[i] = p0 - H;
        let lm = n.loss(mb, &c).unwrap().total;
        n.params_mut()[i] = p0;
        let fd = (lp - lm) / (2.0 * H);
        if allowed.iter().any(|r| r.contains(&i)) {
            assert!((g[i] - fd).abs() <= 1e-7 + 1e-5 * g[i].abs().max(fd.abs()), "{label}: param {i}: analytic {} vs fd {fd}", g[i]);
            largest = largest.max(g[i].abs());
        } else {
            assert_eq!(g[i], 0.0, "{label}: param {i} outside the allowed set moved");
        }
    }
    assert!(largest > 1e-3, "{label}: vacuous check (largest gradient {largest})");
}

#[test]
fn clipped_surrogate_with_entropy_gradient_matches_finite_differences() {
    for k in 1..=3 {
        for o in 0..k {
            let mut n = net(k, 10 + k as u64);
            let mb = minibatch(&mut n, o, 100 + o as u64);
            let l = n.layout();
            let [w, b] = n.mean_head_option_ranges(o);
            let policy_only = LossTerms { policy: true, value: false, omega: false, termination: false };
            check(&mut n, &mb, policy_only, &[l.policy_trunk.clone(), w, b], &format!("policy K={k} o={o}"));
            // Policy and critic together (the terms that move trunks; the π_Ω and β terms are
            // the Gaussian network's, unchanged, tests/nn_gradcheck.rs).
            let mut both = vec![l.policy_trunk, l.value_trunk, l.q_head];
            both.extend(n.mean_head_option_ranges(o));
            let terms = LossTerms { policy: true, value: true, omega: false, termination: false };
            check(&mut n, &mb, terms, &both, &format!("policy + value K={k} o={o}"));
        }
    }
}

#[test]
fn clip_active_samples_and_entropy_values() {
    let mut n = net(2, 3);
    let mb = minibatch(&mut n, 1, 30);
    let s = n.loss(&mb, &coefs(LossTerms::ALL)).unwrap();
    // Four of the eight ratios (1.5, 0.5, 0.7, 1.3) are outside [1 − ε, 1 + ε] = [0.8, 1.2].
    assert!((s.clip_fraction - 4.0 / 8.0).abs() < 1e-12, "clip fraction {}", s.clip_fraction);
    // Entropy: mean over samples of −Σ p log p of option 1, between 0 and ln 4.
    let mut out = ActOutputs::with_dist(2, n.action_dist());
    let mut h = 0.0;
    for i in 0..mb.obs.nrows() {
        let row: Vec<f64> = mb.obs.row(i).iter().cloned().collect();
        n.act_outputs(&row, &mut out).unwrap();
        h -= out.log_pi_of(1).iter().map(|l| l.exp() * l).sum::<f64>();
    }
    assert!((s.entropy - h / 8.0).abs() < 1e-12);
    assert!(s.entropy > 0.0 && s.entropy < (N_ACTIONS as f64).ln());
    // approx-KL = mean(old − new) = mean(−ln ρ).
    let kl = -RATIOS.iter().map(|r| r.ln()).sum::<f64>() / 8.0;
    assert!((s.approx_kl - kl).abs() < 1e-12, "approx_kl {} vs {kl}", s.approx_kl);
}

#[test]
fn stored_action_that_is_not_an_index_is_an_error() {
    let mut n = net(2, 4);
    let mut mb = minibatch(&mut n, 0, 40);
    mb.actions[(0, 0)] = 4.0;
    assert!(n.loss(&mb, &coefs(LossTerms::ALL)).is_err());
    mb.actions[(0, 0)] = 1.5;
    assert!(n.loss(&mb, &coefs(LossTerms::ALL)).is_err());
}

#[test]
fn categorical_diversity_bonus_matches_hand_computation() {
    // K = 2, 4 actions: π_0 = (0.5, 0.5, 0, 0), π_1 = (0.4, 0.3, 0.2, 0.1).
    let mut out = ActOutputs::with_dist(2, ActionDist::Categorical { n_actions: 4 });
    let p0 = [0.5, 0.5, 0.0, 0.0];
    let p1 = [0.4, 0.3, 0.2, 0.1];
    out.log_pi = p0.iter().chain(&p1).map(|p: &f64| p.ln()).collect();
    // CE(π_0, π_1)/4 = −(0.5 ln 0.4 + 0.5 ln 0.3 + 1e-20 ln 0.2 + 1e-20 ln 0.1)/4 (p clipped to
    // [1e-20, 1]); R_bonus = 2 × CE/4 × 0.01 (pixel tasks' scale).
    let ce = -(0.5 * 0.4f64.ln() + 0.5 * 0.3f64.ln()) / 4.0;
    let params = DiversityParams { bonus_pair_factor: 2.0, bonus_scale: 0.01, max_pairs: 6 };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let before = rng.clone();
    let mut buf = Vec::new();
    let r = policy_diversity_bonus(&out, DiversityEstimator::SoftmaxCe, &params, &mut rng, &mut buf).unwrap();
    assert!((r - 2.0 * ce * 0.01).abs() < 1e-15, "bonus {r} vs {}", 2.0 * ce * 0.01);
    assert!((r - 0.005_300_66).abs() < 1e-8);
    // No randomness for K = 2 (the only pair, no sampled actions).
    assert_eq!(rng, before);
    // Identical options: CE = entropy/4; uniform over 4: ln 4 / 4 → 2 × 0.01 × ln4/4.
    out.log_pi = vec![0.25f64.ln(); 8];
    let r = policy_diversity_bonus(&out, DiversityEstimator::SoftmaxCe, &params, &mut rng, &mut buf).unwrap();
    assert!((r - 0.02 * 4f64.ln() / 4.0).abs() < 1e-15);
}
