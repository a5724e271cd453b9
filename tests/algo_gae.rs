//! GAE over option values against hand computations (spec §5, §9 item 1), standardisation and
//! explained variance.

use deoc::algo::error::AlgoError;
use deoc::algo::gae::{compute_gae, explained_variance, standardize};

fn assert_close(got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "lengths: {got:?} vs {want:?}");
    for (t, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= tol, "index {t}: got {g}, want {w} (all: {got:?})");
    }
}

/// Rollout of T = 6 steps with three episodes:
///   t = 0,1,2: episode 1, TERMINATED at t = 2 (its next value 99 must be ignored);
///   t = 3,4:   episode 2, TRUNCATED at t = 4 (final-observation value 10);
///   t = 5:     episode 3, cut by the rollout end (bootstrap value 7).
/// γ = 0.5, λ = 0.5, so γλ = 0.25.
struct Rollout {
    r: [f64; 6],
    q: [f64; 6],
    q_next: [f64; 6],
    term: [bool; 6],
    trunc: [bool; 6],
}

fn rollout() -> Rollout {
    Rollout {
        r: [0.5, 1.0, 2.0, -1.0, 3.0, 0.0],
        q: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        q_next: [2.0, 3.0, 99.0, 5.0, 10.0, 7.0],
        term: [false, false, true, false, false, false],
        trunc: [false, false, false, false, true, false],
    }
}

fn run(ro: &Rollout, bootstrap_truncation: bool) -> (Vec<f64>, Vec<f64>) {
    compute_gae(&ro.r, &ro.q, &ro.q_next, &ro.term, &ro.trunc, 0.5, 0.5, bootstrap_truncation).unwrap()
}

#[test]
fn gae_hand_computation_with_truncation_bootstrap() {
    // δ_t = r_t + γ·Q_next_t·bootstrap_t − Q_t:
    //   δ0 = 0.5 + 0.5·2 − 1 = 0.5
    //   δ1 = 1.0 + 0.5·3 − 2 = 0.5
    //   δ2 = 2.0 − 3 = −1.0                (terminated: no bootstrap, 99 ignored)
    //   δ3 = −1 + 0.5·5 − 4 = −2.5
    //   δ4 = 3 + 0.5·10 − 5 = 3.0          (truncated, bootstrap from the final obs)
    //   δ5 = 0 + 0.5·7 − 6 = −2.5          (rollout end bootstraps)
    // A_t = δ_t + 0.25·A_{t+1}·(1 − done_t):
    //   A5 = −2.5
    //   A4 = 3.0                            (no carry across the truncation)
    //   A3 = −2.5 + 0.25·3.0 = −1.75
    //   A2 = −1.0                           (no carry across the termination)
    //   A1 = 0.5 + 0.25·(−1.0) = 0.25
    //   A0 = 0.5 + 0.25·0.25 = 0.5625
    let (adv, ret) = run(&rollout(), true);
    assert_close(&adv, &[0.5625, 0.25, -1.0, -1.75, 3.0, -2.5], 1e-12);
    // Returns = A + Q.
    assert_close(&ret, &[1.5625, 2.25, 2.0, 2.25, 8.0, 3.5], 1e-12);
}

#[test]
fn gae_hand_computation_truncation_as_terminal() {
    // bootstrap_truncation = false (original code): δ4 = 3 − 5 = −2.0, A4 = −2.0,
    // A3 = −2.5 + 0.25·(−2.0) = −3.0; every other entry as with bootstrapping.
    let (adv, ret) = run(&rollout(), false);
    assert_close(&adv, &[0.5625, 0.25, -1.0, -3.0, -2.0, -2.5], 1e-12);
    assert_close(&ret, &[1.5625, 2.25, 2.0, 1.0, 3.0, 3.5], 1e-12);
}

#[test]
fn gae_terminated_wins_over_truncated() {
    // Both flags at t = 4: terminal, so δ4 = 3 − 5 = −2 even with bootstrapping on.
    let mut ro = rollout();
    ro.term[4] = true;
    let (adv, _) = run(&ro, true);
    assert!((adv[4] - (-2.0)).abs() < 1e-12, "{adv:?}");
    assert!((adv[3] - (-3.0)).abs() < 1e-12, "{adv:?}");
}

#[test]
fn gae_ignores_next_value_at_termination_even_if_nan() {
    // The caller may pass anything (even NaN) as Q(s_{t+1}, ·) at a termination.
    let mut ro = rollout();
    ro.q_next[2] = f64::NAN;
    let (adv, _) = run(&ro, true);
    assert_close(&adv, &[0.5625, 0.25, -1.0, -1.75, 3.0, -2.5], 1e-12);
}

#[test]
fn gae_thesis_constants_hand_computation() {
    // γ = 0.99, λ = 0.95, r = 1, Q = 0 everywhere, no dones: δ = 1, γλ = 0.9405.
    //   A2 = 1, A1 = 1 + 0.9405 = 1.9405, A0 = 1 + 0.9405·1.9405 = 2.82504025.
    let (adv, ret) = compute_gae(&[1.0; 3], &[0.0; 3], &[0.0; 3], &[false; 3], &[false; 3], 0.99, 0.95, true).unwrap();
    assert_close(&adv, &[2.82504025, 1.9405, 1.0], 1e-12);
    assert_close(&ret, &adv, 0.0);
}

#[test]
fn gae_lambda_one_is_discounted_return_minus_value() {
    // λ = 1, no dones, Q_next_t = Q_{t+1}: A_t = Σ_k γ^k r_{t+k} + γ^{T−t} Q_next_{T−1} − Q_t.
    let r = [0.3, -1.2, 2.0, 0.7, 1.1];
    let q = [0.5, 1.5, -0.5, 2.0, 1.0];
    let last = 4.0;
    let q_next = [q[1], q[2], q[3], q[4], last];
    let gamma: f64 = 0.9;
    let (adv, _) = compute_gae(&r, &q, &q_next, &[false; 5], &[false; 5], gamma, 1.0, true).unwrap();
    for t in 0..5 {
        let mc: f64 = (t..5).map(|k| gamma.powi((k - t) as i32) * r[k]).sum::<f64>() + gamma.powi((5 - t) as i32) * last;
        assert!((adv[t] - (mc - q[t])).abs() < 1e-12, "t={t}: {} vs {}", adv[t], mc - q[t]);
    }
    // λ = 0: A_t = δ_t.
    let (adv0, _) = compute_gae(&r, &q, &q_next, &[false; 5], &[false; 5], gamma, 0.0, true).unwrap();
    for t in 0..5 {
        assert!((adv0[t] - (r[t] + gamma * q_next[t] - q[t])).abs() < 1e-12);
    }
}

#[test]
fn gae_rejects_bad_input() {
    let e = compute_gae(&[1.0; 3], &[0.0; 2], &[0.0; 3], &[false; 3], &[false; 3], 0.99, 0.95, true);
    assert_eq!(e, Err(AlgoError::LengthMismatch { name: "option_values", expected: 3, got: 2 }));
    let e = compute_gae(&[1.0; 3], &[0.0; 3], &[0.0; 3], &[false; 3], &[false; 4], 0.99, 0.95, true);
    assert!(matches!(e, Err(AlgoError::LengthMismatch { name: "truncated", .. })));
    let e = compute_gae(&[1.0; 3], &[0.0; 3], &[0.0; 3], &[false; 3], &[false; 3], 1.5, 0.95, true);
    assert!(matches!(e, Err(AlgoError::OutOfRange { name: "gamma", .. })));
    let e = compute_gae(&[1.0], &[0.0], &[0.0], &[false], &[false], 0.99, f64::NAN, true);
    assert!(matches!(e, Err(AlgoError::OutOfRange { name: "lambda", .. })));
    // Empty rollout is fine.
    assert_eq!(compute_gae(&[], &[], &[], &[], &[], 0.99, 0.95, true), Ok((vec![], vec![])));
}

#[test]
fn standardize_hand_computation() {
    // [1,2,3,4]: mean 2.5, population std √1.25 = 1.118033988749895.
    let mut x = [1.0, 2.0, 3.0, 4.0];
    standardize(&mut x);
    let s = 1.25f64.sqrt() + 1e-8;
    assert_close(&x, &[-1.5 / s, -0.5 / s, 0.5 / s, 1.5 / s], 1e-15);
    assert!((x[0] - (-1.3416407864998738)).abs() < 1e-7);
    let mean: f64 = x.iter().sum::<f64>() / 4.0;
    let var: f64 = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 4.0;
    assert!(mean.abs() < 1e-15 && (var - 1.0).abs() < 1e-7, "mean {mean} var {var}");
    // Constant input: zeros, not NaN; empty input: no-op.
    let mut c = [3.0; 5];
    standardize(&mut c);
    assert_eq!(c, [0.0; 5]);
    let mut e: [f64; 0] = [];
    standardize(&mut e);
}

#[test]
fn explained_variance_hand_computation() {
    // target [1,2,4]: mean 7/3, Var = (16/9 + 1/9 + 25/9)/3 = 14/9.
    // residual [0,0,1]: mean 1/3, Var = (1/9 + 1/9 + 4/9)/3 = 2/9.  EV = 1 − (2/9)/(14/9) = 6/7.
    let ev = explained_variance(&[1.0, 2.0, 3.0], &[1.0, 2.0, 4.0]).unwrap();
    assert!((ev - 6.0 / 7.0).abs() < 1e-12, "{ev}");
    // Perfect prediction: 1; predicting the mean: 0; anti-correlated: 1 − Var(2y)/Var(y) = −3.
    let y = [1.0, 2.0, 4.0];
    assert!((explained_variance(&y, &y).unwrap() - 1.0).abs() < 1e-12);
    let m = 7.0 / 3.0;
    assert!(explained_variance(&[m; 3], &y).unwrap().abs() < 1e-12);
    let neg: Vec<f64> = y.iter().map(|v| 2.0 * m - v).collect();
    assert!((explained_variance(&neg, &y).unwrap() - (-3.0)).abs() < 1e-12);
    // Zero-variance target: NaN (as baselines); mismatched lengths: error.
    assert!(explained_variance(&[1.0, 2.0], &[5.0, 5.0]).unwrap().is_nan());
    assert!(matches!(explained_variance(&[1.0], &[1.0, 2.0]), Err(AlgoError::LengthMismatch { name: "pred", expected: 2, got: 1 })));
}
