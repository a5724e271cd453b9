//! Central finite differences vs the hand-written backprop of every loss term (spec §6),
//! every head, K = 1, 2, 3, with odd sizes; stop-gradients; PPO clip behaviour.
#![allow(clippy::single_range_in_vec_init, clippy::needless_range_loop)]

mod common;

use std::ops::Range;

use common::*;
use deoc::nn::{LossCoefs, LossTerms, Minibatch, OptionCriticNet};

const H: f64 = 1e-5;

fn in_ranges(i: usize, ranges: &[Range<usize>]) -> bool {
    ranges.iter().any(|r| r.contains(&i))
}

/// Central finite-difference gradient of the loss wrt parameter i.
fn fd(net: &mut OptionCriticNet, mb: &Minibatch, coefs: &LossCoefs, i: usize) -> f64 {
    let p0 = net.params()[i];
    net.params_mut()[i] = p0 + H;
    let lp = net.loss(mb, coefs).unwrap().total;
    net.params_mut()[i] = p0 - H;
    let lm = net.loss(mb, coefs).unwrap().total;
    net.params_mut()[i] = p0;
    (lp - lm) / (2.0 * H)
}

fn analytic(net: &mut OptionCriticNet, mb: &Minibatch, coefs: &LossCoefs) -> Vec<f64> {
    let mut g = vec![f64::NAN; net.num_params()];
    net.loss_and_grad(mb, coefs, &mut g).unwrap();
    g
}

fn close(a: f64, n: f64) -> bool {
    (a - n).abs() <= 1e-7 + 1e-5 * a.abs().max(n.abs())
}

/// Checks: analytic == FD on `allowed`; analytic exactly 0 elsewhere. Returns the largest |FD|
/// outside `allowed` (non-zero where a stop-gradient cuts a real dependence).
fn check(net: &mut OptionCriticNet, mb: &Minibatch, coefs: &LossCoefs, allowed: &[Range<usize>], label: &str) -> f64 {
    let g = analytic(net, mb, coefs);
    let mut max_outside_fd: f64 = 0.0;
    let mut max_inside: f64 = 0.0;
    for i in 0..net.num_params() {
        let n = fd(net, mb, coefs, i);
        if in_ranges(i, allowed) {
            assert!(close(g[i], n), "{label}: param {i}: analytic {} vs fd {}", g[i], n);
            max_inside = max_inside.max(g[i].abs());
        } else {
            assert_eq!(g[i], 0.0, "{label}: param {i} outside the allowed set has gradient {}", g[i]);
            max_outside_fd = max_outside_fd.max(n.abs());
        }
    }
    assert!(max_inside > 1e-4, "{label}: gradient vanishes, the check would be vacuous");
    max_outside_fd
}

fn terms(policy: bool, value: bool, omega: bool, termination: bool) -> LossTerms {
    LossTerms { policy, value, omega, termination }
}

fn coefs(t: LossTerms) -> LossCoefs {
    LossCoefs { clip_eps: 0.2, ent_coef: 0.03, vf_coef: 0.7, omega_ent_coef: 0.1, terms: t }
}

fn policy_allowed(net: &OptionCriticNet, o: usize) -> Vec<Range<usize>> {
    let l = net.layout();
    let [w, b] = net.mean_head_option_ranges(o);
    vec![l.policy_trunk, w, b, net.log_std_range(o)]
}

#[test]
fn policy_term_gradient_and_stop_gradients() {
    for k in 1..=3 {
        for o in 0..k {
            let mut n = net(k, 10 + k as u64);
            let mb = minibatch(&mut n, o, 100 + o as u64, &RATIOS, &ADV_SIGN);
            let allowed = policy_allowed(&n, o);
            check(&mut n, &mb, &coefs(terms(true, false, false, false)), &allowed, &format!("policy K={k} o={o}"));
        }
    }
}

#[test]
fn value_term_gradient_and_stop_gradients() {
    for k in 1..=3 {
        let o = k - 1;
        let mut n = net(k, 20 + k as u64);
        let mb = minibatch(&mut n, o, 200, &RATIOS, &ADV_SIGN);
        let l = n.layout();
        check(&mut n, &mb, &coefs(terms(false, true, false, false)), &[l.value_trunk, l.q_head], &format!("value K={k}"));
    }
}

#[test]
fn omega_term_moves_only_pi_omega_head() {
    for k in 2..=3 {
        for o in 0..k {
            let mut n = net(k, 30 + k as u64);
            let mb = minibatch(&mut n, o, 300 + o as u64, &RATIOS, &ADV_SIGN);
            let l = n.layout();
            let outside = check(&mut n, &mb, &coefs(terms(false, false, true, false)), &[l.pi_omega_head], &format!("omega K={k} o={o}"));
            // The omega loss really depends on the policy trunk; the gradient is stopped there.
            assert!(outside > 1e-4, "omega K={k}: trunk dependence expected, got {outside}");
        }
    }
}

#[test]
fn termination_term_moves_only_beta_head() {
    for k in 2..=3 {
        for o in 0..k {
            let mut n = net(k, 40 + k as u64);
            let mb = minibatch(&mut n, o, 400 + o as u64, &RATIOS, &ADV_SIGN);
            let l = n.layout();
            let outside = check(&mut n, &mb, &coefs(terms(false, false, false, true)), &[l.beta_head], &format!("termination K={k} o={o}"));
            assert!(outside > 1e-4, "termination K={k}: value-trunk dependence expected, got {outside}");
        }
    }
}

#[test]
fn combined_loss_gradient_matches_sum_of_terms() {
    for k in 1..=3 {
        let o = k / 2;
        let mut n = net(k, 50 + k as u64);
        let mb = minibatch(&mut n, o, 500, &RATIOS, &ADV_SIGN);
        let all = coefs(LossTerms::ALL);
        let l = n.layout();
        let mut allowed = policy_allowed(&n, o);
        allowed.extend([l.value_trunk.clone(), l.q_head, l.pi_omega_head.clone(), l.beta_head.clone()]);
        // Trunk parameters: only the policy and value terms may move them (stop-gradients), so
        // their FD reference is that of policy + value; heads: FD of the whole loss.
        let trunk_terms = coefs(terms(true, true, false, false));
        let g = analytic(&mut n, &mb, &all);
        for i in 0..n.num_params() {
            if !in_ranges(i, &allowed) {
                assert_eq!(g[i], 0.0, "combined K={k}: param {i}");
                continue;
            }
            let trunk = l.value_trunk.contains(&i) || l.policy_trunk.contains(&i);
            let num = fd(&mut n, &mb, if trunk { &trunk_terms } else { &all }, i);
            assert!(close(g[i], num), "combined K={k}: param {i}: analytic {} vs fd {num}", g[i]);
        }
        // total and gradient are the sums of the separately computed terms
        let g_all = analytic(&mut n, &mb, &all);
        let s_all = n.loss(&mb, &all).unwrap();
        let mut g_sum = vec![0.0; n.num_params()];
        let mut total = 0.0;
        for t in [
            terms(true, false, false, false),
            terms(false, true, false, false),
            terms(false, false, true, false),
            terms(false, false, false, true),
        ] {
            let g = analytic(&mut n, &mb, &coefs(t));
            total += n.loss(&mb, &coefs(t)).unwrap().total;
            g_sum.iter_mut().zip(&g).for_each(|(s, x)| *s += x);
        }
        assert!((s_all.total - total).abs() < 1e-12);
        assert!((s_all.total - (s_all.policy_loss + s_all.value_loss + s_all.omega_loss + s_all.termination_loss)).abs() < 1e-12);
        for i in 0..g_all.len() {
            assert!((g_all[i] - g_sum[i]).abs() < 1e-12, "param {i}");
        }
    }
}

#[test]
fn k1_has_no_beta_or_pi_omega_and_their_losses_are_zero() {
    let mut n = net(1, 60);
    let l = n.layout();
    assert!(l.beta_head.is_empty() && l.pi_omega_head.is_empty());
    assert_eq!(n.num_params(), l.log_std.end);
    let mb = minibatch(&mut n, 0, 600, &RATIOS, &ADV_SIGN);
    let mut g = vec![1.0; n.num_params()];
    let s = n.loss_and_grad(&mb, &coefs(terms(false, false, true, true)), &mut g).unwrap();
    assert_eq!((s.omega_loss, s.termination_loss, s.total), (0.0, 0.0, 0.0));
    assert!(g.iter().all(|x| *x == 0.0));
    let groups = n.param_groups(3e-4, 2e-4);
    assert_eq!(groups[0].ranges, vec![0..n.num_params()]);
    assert!(groups[1].ranges.iter().all(|r| r.is_empty()));
}

#[test]
fn clip_active_samples_contribute_no_gradient() {
    let no_ent = LossCoefs { ent_coef: 0.0, ..coefs(terms(true, false, false, false)) };
    for k in 1..=3 {
        let o = k - 1;
        let mut n = net(k, 70 + k as u64);
        // all samples clip-active: gradient exactly zero, loss = −mean(clip(ρ)·A)
        let ratios = [1.5, 0.5, 1.3, 0.7];
        let signs = [1.0, -1.0, 1.0, -1.0];
        let mb = minibatch(&mut n, o, 700, &ratios, &signs);
        let mut g = vec![f64::NAN; n.num_params()];
        let s = n.loss_and_grad(&mb, &no_ent, &mut g).unwrap();
        assert!(g.iter().all(|x| *x == 0.0), "K={k}: clip-active samples leaked gradient");
        let clipped = [1.2, 0.8, 1.2, 0.8];
        let expect = -(0..4).map(|i| clipped[i] * mb.advantages[i]).sum::<f64>() / 4.0;
        assert!((s.policy_loss - expect).abs() < 1e-9, "{} vs {}", s.policy_loss, expect);
        assert_eq!(s.clip_fraction, 1.0);
        // FD agrees that the loss is locally flat
        for i in policy_allowed(&n, o).into_iter().flatten().step_by(7) {
            assert!(fd(&mut n, &mb, &no_ent, i).abs() < 1e-8);
        }

        // mixed batch: full-batch gradient × B equals the gradient of the non-clipped sub-batch × |sub|
        let mut full = minibatch(&mut n, o, 701, &RATIOS, &ADV_SIGN);
        let g_full = analytic(&mut n, &full, &no_ent);
        let keep: Vec<usize> = (0..B).filter(|i| !CLIP_ACTIVE.contains(i)).collect();
        let sub = Minibatch {
            option: o,
            obs: full.obs.select_rows(&keep),
            actions: full.actions.select_rows(&keep),
            old_log_prob: keep.iter().map(|&i| full.old_log_prob[i]).collect(),
            advantages: keep.iter().map(|&i| full.advantages[i]).collect(),
            returns: keep.iter().map(|&i| full.returns[i]).collect(),
            next_obs: full.next_obs.select_rows(&keep),
            termination_weight: keep.iter().map(|&i| full.termination_weight[i]).collect(),
        };
        let g_sub = analytic(&mut n, &sub, &no_ent);
        for i in 0..g_full.len() {
            let (a, b) = (g_full[i] * B as f64, g_sub[i] * keep.len() as f64);
            assert!((a - b).abs() <= 1e-10 * (1.0 + a.abs()), "K={k} param {i}: {a} vs {b}");
        }
        // and the diagnostics: approx_kl = mean(−ln ρ), clip_fraction = share with |ρ−1| > ε
        let s = n.loss(&full, &no_ent).unwrap();
        let kl = RATIOS.iter().map(|r| -r.ln()).sum::<f64>() / B as f64;
        assert!((s.approx_kl - kl).abs() < 1e-9, "{} vs {kl}", s.approx_kl);
        assert!((s.clip_fraction - 5.0 / 9.0).abs() < 1e-12); // 1.5, 0.5, 1.5, 0.5, 0.7
        full.option = k; // out of range → typed error
        assert!(n.loss(&full, &no_ent).is_err());
    }
}
