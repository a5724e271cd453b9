//! Hand-computed checks of the building blocks: normc (spec §2), Adam with two groups (spec §7),
//! the observation normaliser (spec §2), the distributions, and forward-path consistency.
#![allow(clippy::single_range_in_vec_init, clippy::needless_range_loop)]

mod common;

use common::*;
use deoc::nn::dist::*;
use deoc::nn::{
    ActOutputs, Adam, AdamConfig, AdamVariant, Linear, NnError, ObsNormalizer, ObsNormalizerConfig, OptionCriticNet, ParamGroup,
};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn row_norms(l: &Linear, params: &[f64]) -> Vec<f64> {
    params[l.weight_range()].chunks(l.in_dim).map(|r| r.iter().map(|w| w * w).sum::<f64>().sqrt()).collect()
}

#[test]
fn normc_rescales_each_output_unit_to_gain() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let l = Linear::new(7, 4, 3);
    let mut p = vec![9.0; 3 + l.num_params() + 2];
    l.init_normc(&mut p, 0.01, &mut rng);
    for n in row_norms(&l, &p) {
        assert!((n - 0.01).abs() < 1e-15, "{n}");
    }
    assert!(p[l.bias_range()].iter().all(|b| *b == 0.0));
    assert_eq!(&p[..3], &[9.0; 3]); // neighbours untouched
    assert_eq!(&p[l.range().end..], &[9.0; 2]);
    // different units get different directions
    assert_ne!(p[l.weight_range()][0], p[l.weight_range()][7]);
}

#[test]
fn network_init_follows_spec_gains() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let net = OptionCriticNet::<f64>::new(OBS_DIM, ACT_DIM, 2, &HIDDEN, &mut rng).unwrap();
    let l = net.layout();
    let p = net.params();
    assert!(p[l.log_std.clone()].iter().all(|v| *v == 0.0));
    // mean head: norm 0.01 per output unit; K·act_dim = 6 rows of width 6
    let mean = Linear::new(6, 6, l.action_head.start);
    assert!(row_norms(&mean, p).iter().all(|n| (n - 0.01).abs() < 1e-15));
    for (range, width) in [(l.q_head.clone(), 6), (l.beta_head.clone(), 6), (l.pi_omega_head.clone(), 6)] {
        let head = Linear::new(width, 2, range.start);
        assert_eq!(head.range(), range);
        assert!(row_norms(&head, p).iter().all(|n| (n - 1.0).abs() < 1e-14));
        assert!(p[head.bias_range()].iter().all(|b| *b == 0.0));
    }
    let first = Linear::new(OBS_DIM, 7, l.policy_trunk.start);
    assert!(row_norms(&first, p).iter().all(|n| (n - 1.0).abs() < 1e-14));
    // layout is contiguous and covers every parameter once
    let order = [&l.value_trunk, &l.q_head, &l.policy_trunk, &l.action_head, &l.log_std, &l.pi_omega_head, &l.beta_head];
    assert_eq!(order[0].start, 0);
    for w in order.windows(2) {
        assert_eq!(w[0].end, w[1].start);
    }
    assert_eq!(l.beta_head.end, net.num_params());
    // sizes: trunk 5·7+7+7·6+6 = 90; Q 6·2+2; mean 6·6+6; log-std 6; π_Ω and β 6·2+2 each
    assert_eq!(net.num_params(), 90 + 14 + 90 + 42 + 6 + 14 + 14);
    let g = net.param_groups(3e-4, 2e-4);
    assert_eq!(g[0].ranges, vec![0..l.beta_head.start]);
    assert_eq!(g[1].ranges, vec![l.beta_head.clone()]);
    assert_eq!((g[0].lr, g[1].lr), (3e-4, 2e-4));
}

#[test]
fn invalid_sizes_are_typed_errors() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    assert!(matches!(OptionCriticNet::<f64>::new(0, 2, 2, &[4], &mut rng), Err(NnError::InvalidSize { what: "obs_dim", .. })));
    assert!(matches!(OptionCriticNet::<f64>::new(3, 2, 0, &[4], &mut rng), Err(NnError::InvalidSize { .. })));
    assert!(OptionCriticNet::<f64>::new(3, 2, 2, &[4, 0], &mut rng).is_err());
    let mut net = OptionCriticNet::<f64>::new(3, 2, 2, &[4], &mut rng).unwrap();
    let mut out = ActOutputs::new(2, 2);
    assert!(matches!(net.act_outputs(&[0.0; 4], &mut out), Err(NnError::ShapeMismatch { .. })));
    assert!(net.batch_outputs(&DMatrix::zeros(2, 4)).is_err());
}

/// Two Adam steps by hand (computed with the formulas in a separate script): params
/// [1, 2, 3, −1], group A = {0} lr 0.1, group B = {1, 3} lr 0.01, index 2 in no group.
#[test]
fn adam_two_steps_two_groups_match_hand_computation() {
    let groups = vec![ParamGroup { ranges: vec![0..1], lr: 0.1 }, ParamGroup { ranges: vec![1..2, 3..4], lr: 0.01 }];
    let grads = [[0.5, -1.0, 7.0, 1e-3], [0.2, 0.4, 7.0, -2e-3]];
    let expect_baselines = [
        [0.9000632055784856, 2.0099968387220235, 3.0, -1.0075974692664795],
        [0.8102584430389691, 2.0134518823278773, 3.0, -1.0043900736065654],
    ];
    let expect_pytorch =
        [[0.9000019999600007, 2.009999900001, 3.0, -1.00990099009901], [0.8101468396423617, 2.0134559130922294, 3.0, -1.0062629602971032]];
    for (variant, expect) in [(AdamVariant::Baselines, expect_baselines), (AdamVariant::PyTorch, expect_pytorch)] {
        let cfg = AdamConfig { variant, ..AdamConfig::default() };
        assert_eq!((cfg.beta1, cfg.beta2, cfg.eps), (0.9, 0.999, 1e-5));
        let mut adam = Adam::new(4, groups.clone(), cfg).unwrap();
        let mut p = [1.0f64, 2.0, 3.0, -1.0];
        for (g, e) in grads.iter().zip(expect) {
            adam.step(&mut p, g).unwrap();
            for i in 0..4 {
                assert!((p[i] - e[i]).abs() < 1e-13, "{variant:?} step {} param {i}: {} vs {}", adam.steps(), p[i], e[i]);
            }
        }
    }
    // first step of the baselines form by hand: m = 0.05, v = 2.5e-4,
    // θ = 1 − 0.1·√0.001/0.1 · 0.05/(√2.5e-4 + 1e-5)
    let first = 1.0 - 0.1 * 0.001f64.sqrt() / 0.1 * 0.05 / (2.5e-4f64.sqrt() + 1e-5);
    assert!((first - expect_baselines[0][0]).abs() < 1e-15);
}

#[test]
fn adam_rejects_bad_groups_and_lengths() {
    let cfg = AdamConfig::default();
    assert!(Adam::<f64>::new(3, vec![ParamGroup { ranges: vec![0..4], lr: 1.0 }], cfg).is_err());
    let overlap = vec![ParamGroup { ranges: vec![0..2], lr: 1.0 }, ParamGroup { ranges: vec![1..3], lr: 1.0 }];
    assert!(matches!(Adam::<f64>::new(3, overlap, cfg), Err(NnError::InvalidParamGroup { group: 1, .. })));
    let mut adam = Adam::new(3, vec![ParamGroup { ranges: vec![0..3], lr: 1.0 }], cfg).unwrap();
    assert!(adam.step(&mut [0.0; 3], &[0.0; 2]).is_err());
    assert!(adam.set_lr(1, 0.5).is_err());
    adam.set_lr(0, 0.5).unwrap();
    assert_eq!(adam.groups[0].lr, 0.5);
}

/// Batch rows [1, 10, 0] and [3, 10, 0]: count = 2.01, sum = [4, 20, 0], sumsq = [10.01, 200.01, 0.01].
#[test]
fn normalizer_matches_hand_computation_with_floor_and_clip() {
    let mut n = ObsNormalizer::new(3, ObsNormalizerConfig::default());
    assert_eq!(n.mean(), &[0.0; 3]);
    assert_eq!(n.std(), &[1.0; 3]); // 0.01/0.01 − 0 = 1
    n.update(&[1.0, 10.0, 0.0, 3.0, 10.0, 0.0]).unwrap();
    let mean = [4.0 / 2.01, 20.0 / 2.01, 0.0];
    let var0: f64 = 10.01 / 2.01 - mean[0] * mean[0];
    let var1: f64 = 200.01 / 2.01 - mean[1] * mean[1];
    assert!((var0 - 1.0198014900621266).abs() < 1e-12);
    assert!((var1 - 0.5000123759312771).abs() < 1e-9);
    let std = [var0.sqrt(), var1.sqrt(), 0.1]; // dim 2: 0.01/2.01 < 1e-2 → floored, std 0.1
    for i in 0..3 {
        assert!((n.mean()[i] - mean[i]).abs() < 1e-14);
        assert!((n.std()[i] - std[i]).abs() < 1e-12, "dim {i}");
    }
    assert!((n.count() - 2.01).abs() < 1e-15);
    let out = n.normalize(&[2.5, 10.0, 0.3]).unwrap();
    assert!((out[0] - (2.5 - mean[0]) / std[0]).abs() < 1e-12);
    assert!((out[1] - (10.0 - mean[1]) / std[1]).abs() < 1e-12);
    assert!((out[2] - 3.0).abs() < 1e-12); // (0.3 − 0)/0.1, the floored std
    assert_eq!(n.normalize(&[0.0, 0.0, 1.0]).unwrap()[2], 5.0); // 10 → clipped
    assert_eq!(n.normalize(&[0.0, 0.0, -1.0]).unwrap()[2], -5.0);
    // matrix API agrees with the slice API; serde round-trip keeps the statistics
    let mut m = ObsNormalizer::new(3, ObsNormalizerConfig::default());
    m.update_matrix(&DMatrix::from_row_slice(2, 3, &[1.0, 10.0, 0.0, 3.0, 10.0, 0.0])).unwrap();
    assert_eq!(m, n);
    let mut x = DMatrix::from_row_slice(1, 3, &[2.5, 10.0, 0.3]);
    m.normalize_matrix_in_place(&mut x).unwrap();
    assert_eq!(x.row(0).iter().cloned().collect::<Vec<_>>(), out);
    let json = serde_json::to_string(&n).unwrap();
    let back: ObsNormalizer = serde_json::from_str(&json).unwrap();
    assert_eq!(back, n);
    assert!(n.update(&[1.0, 2.0]).is_err());
}

#[test]
fn gaussian_log_prob_matches_closed_form() {
    let (a, mu, ls) = ([0.3, -1.2], [0.1, 0.5], [0.2, -0.4]);
    let lp = gaussian_log_prob(&a, &mu, &ls);
    assert!((lp - (-4.867190109001673)).abs() < 1e-12, "{lp}");
    // product of the 1-D densities 1/(σ√(2π))·exp(−(a−μ)²/(2σ²))
    let dens: f64 = (0..2)
        .map(|i| {
            let s = f64::exp(ls[i]);
            (-(a[i] - mu[i]).powi(2) / (2.0 * s * s)).exp() / (s * (2.0 * std::f64::consts::PI).sqrt())
        })
        .product();
    assert!((lp - dens.ln()).abs() < 1e-12);
    let (mut dm, mut dls) = ([0.0; 2], [0.0; 2]);
    assert_eq!(gaussian_log_prob_grad(&a, &mu, &ls, &mut dm, &mut dls), lp);
    let h = 1e-6;
    for i in 0..2 {
        let (mut mp, mut mm, mut lsp, mut lsm) = (mu, mu, ls, ls);
        mp[i] += h;
        mm[i] -= h;
        lsp[i] += h;
        lsm[i] -= h;
        let fd_m = (gaussian_log_prob(&a, &mp, &ls) - gaussian_log_prob(&a, &mm, &ls)) / (2.0 * h);
        let fd_s = (gaussian_log_prob(&a, &mu, &lsp) - gaussian_log_prob(&a, &mu, &lsm)) / (2.0 * h);
        assert!((dm[i] - fd_m).abs() < 1e-8 && (dls[i] - fd_s).abs() < 1e-8);
    }
    // entropy: Σ(logσ + ½ln(2πe))
    let e = 0.5 * (2.0 * std::f64::consts::PI * std::f64::consts::E).ln();
    assert!((gaussian_entropy(&ls) - (ls[0] + ls[1] + 2.0 * e)).abs() < 1e-14);
}

#[test]
fn softmax_entropy_and_sigmoid() {
    let z = [0.3, -1.0, 2.0];
    let mut p = [0.0; 3];
    softmax(&z, &mut p);
    let s: f64 = z.iter().map(|v| f64::exp(*v)).sum();
    for i in 0..3 {
        assert!((p[i] - z[i].exp() / s).abs() < 1e-15);
    }
    let mut lp = [0.0; 3];
    log_softmax(&[1000.0, 0.0, 1000.0], &mut lp); // stable for huge logits
    assert!((lp[0] - (0.5f64).ln()).abs() < 1e-12 && lp[1] < -999.0);
    let h = categorical_entropy(&p);
    assert!((h + p.iter().map(|q| q * q.ln()).sum::<f64>()).abs() < 1e-15);
    assert!((categorical_entropy(&[0.5, 0.5, 0.0]) - 2f64.ln()).abs() < 1e-15);
    let (mut g_h, mut g_lp) = ([0.0; 3], [0.0; 3]);
    categorical_entropy_grad(&p, &mut g_h);
    log_softmax_grad(&p, 1, &mut g_lp);
    let eps = 1e-6;
    for j in 0..3 {
        let (mut zp, mut zm) = (z, z);
        zp[j] += eps;
        zm[j] -= eps;
        let (mut pp, mut pm, mut lpp, mut lpm) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
        softmax(&zp, &mut pp);
        softmax(&zm, &mut pm);
        log_softmax(&zp, &mut lpp);
        log_softmax(&zm, &mut lpm);
        let fd_h = (categorical_entropy(&pp) - categorical_entropy(&pm)) / (2.0 * eps);
        assert!((g_h[j] - fd_h).abs() < 1e-8);
        assert!((g_lp[j] - (lpp[1] - lpm[1]) / (2.0 * eps)).abs() < 1e-8);
    }
    assert_eq!(sigmoid(0.0), 0.5);
    assert!((sigmoid(2.0) - 1.0 / (1.0 + (-2.0f64).exp())).abs() < 1e-16);
    assert!((sigmoid(-800.0)).abs() < 1e-300 && sigmoid(800.0) == 1.0);
    assert!((sigmoid_grad_from_value(sigmoid(0.7)) - (sigmoid(0.7 + 1e-6) - sigmoid(0.7 - 1e-6)) / 2e-6).abs() < 1e-9);
}

/// The single-observation hot path and the batched path give the same numbers.
#[test]
fn act_outputs_agree_with_evaluate() {
    for k in 1..=3 {
        let mut n = net(k, 80 + k as u64);
        let mb = minibatch(&mut n, 0, 800, &RATIOS, &ADV_SIGN);
        let batch = n.batch_outputs(&mb.obs).unwrap();
        let v = batch.value();
        let mut out = ActOutputs::new(k, ACT_DIM);
        for i in 0..B {
            let row: Vec<f64> = mb.obs.row(i).iter().cloned().collect();
            n.act_outputs(&row, &mut out).unwrap();
            for o in 0..k {
                assert!((out.q[o] - batch.q[(i, o)]).abs() < 1e-13);
                assert!((out.beta[o] - batch.beta[(i, o)]).abs() < 1e-13);
                assert!((out.pi_omega[o] - batch.pi_omega[(i, o)]).abs() < 1e-13);
            }
            assert!((out.value() - v[i]).abs() < 1e-12);
            assert!((out.pi_omega.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            if k == 1 {
                assert_eq!((out.beta[0], out.pi_omega[0]), (0.0, 1.0));
            }
            assert_eq!(out.log_std_of(k - 1), &n.params()[n.log_std_range(k - 1)]);
        }
        // stored old log-prob = log π of the rollout action under the same outputs
        let row: Vec<f64> = mb.obs.row(0).iter().cloned().collect();
        n.act_outputs(&row, &mut out).unwrap();
        let a: Vec<f64> = mb.actions.row(0).iter().cloned().collect();
        assert!((n.log_prob(&out, 0, &a) - (mb.old_log_prob[0] + RATIOS[0].ln())).abs() < 1e-12);
    }
}

/// Adam with the network's two groups moves the β head with the termination lr only.
#[test]
fn param_groups_drive_adam_per_group() {
    let mut n = net(2, 90);
    let l = n.layout();
    let mut adam = Adam::new(n.num_params(), n.param_groups(1e-3, 0.0), AdamConfig::default()).unwrap();
    let mb = minibatch(&mut n, 1, 900, &RATIOS, &ADV_SIGN);
    let mut g = vec![0.0; n.num_params()];
    n.loss_and_grad(&mb, &deoc::nn::LossCoefs::default(), &mut g).unwrap();
    let before = n.params().to_vec();
    let mut p = n.params().to_vec();
    adam.step(&mut p, &g).unwrap();
    n.params_mut().copy_from_slice(&p);
    assert_eq!(&n.params()[l.beta_head.clone()], &before[l.beta_head.clone()]);
    let moved = (0..l.beta_head.start).filter(|&i| n.params()[i] != before[i]).count();
    assert!(moved > 100, "{moved}");
}
