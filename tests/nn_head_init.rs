//! `head_init = spec | original` (algorithms.md §2, §9 row 9): the original's `dense3D2` heads
//! normalise their normc draw over the OPTION axis. Checked with numbers: the per-(input,
//! output) option vectors have norm g exactly, so Σ_o ‖w_o‖² = in·g² for every output; the
//! learner applies it only to the Q, β and mean heads; β at init is far more often saturated.
use deoc::algo::config::{Algo, SpecOrOriginal, TrainConfig};
use deoc::algo::learner::{Learner, ModelState};
use deoc::envs::{make, EnvOptions};
use deoc::nn::init::{normc_option_axis, original_head_init};
use deoc::nn::{ActOutputs, ObsNormalizer, ObsNormalizerConfig, OptionCriticNet};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// ‖(w[0,i,j], …, w[K−1,i,j])‖ for the option-major, out-unit-major layout.
fn option_axis_norm(w: &[f64], k: usize, p: usize, in_dim: usize, i: usize, j: usize) -> f64 {
    (0..k).map(|o| w[(o * p + j) * in_dim + i].powi(2)).sum::<f64>().sqrt()
}

/// ‖w of output unit u‖ (its `in_dim` incoming weights).
fn unit_norm(w: &[f64], in_dim: usize, u: usize) -> f64 {
    w[u * in_dim..(u + 1) * in_dim].iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[test]
fn option_axis_vectors_have_the_gain_as_norm() {
    let (k, p, in_dim, gain) = (3, 2, 5, 0.7);
    let mut w = vec![0.0; k * p * in_dim];
    normc_option_axis(&mut w, k, p, in_dim, gain, &mut ChaCha8Rng::seed_from_u64(1));
    for i in 0..in_dim {
        for j in 0..p {
            assert!((option_axis_norm(&w, k, p, in_dim, i, j) - gain).abs() < 1e-12);
        }
    }
    // Not the per-unit normc: unit norms are not the gain (they sum, squared, to in·g² per output).
    for j in 0..p {
        let total: f64 = (0..k).map(|o| unit_norm(&w, in_dim, o * p + j).powi(2)).sum();
        assert!((total - in_dim as f64 * gain * gain).abs() < 1e-12, "Σ_o ‖w_o‖² = in·g²");
        assert!((0..k).any(|o| (unit_norm(&w, in_dim, o * p + j) - gain).abs() > 0.05));
    }
}

#[test]
fn original_head_init_touches_only_the_q_mean_and_beta_heads() {
    let (obs_dim, act_dim, k, hidden) = (6, 3, 2, [64, 64]);
    let mut net = OptionCriticNet::new(obs_dim, act_dim, k, &hidden, &mut ChaCha8Rng::seed_from_u64(2)).unwrap();
    let before = net.params().to_vec();
    original_head_init(&mut net, 1.0, 0.01, &mut ChaCha8Rng::seed_from_u64(3));
    let l = net.layout();
    let p = net.params();
    for r in [l.value_trunk.clone(), l.policy_trunk.clone(), l.pi_omega_head.clone(), l.log_std.clone()] {
        assert_eq!(p[r.clone()], before[r], "untouched");
    }
    let h = 64;
    for (range, per_option, gain) in [(l.q_head.clone(), 1, 1.0), (l.action_head.clone(), act_dim, 0.01), (l.beta_head.clone(), 1, 1.0)] {
        assert_ne!(p[range.clone()], before[range.clone()]);
        let (w, b) = p[range].split_at(k * per_option * h);
        assert!(b.iter().all(|&x| x == 0.0), "biases 0");
        for i in 0..h {
            for j in 0..per_option {
                assert!((option_axis_norm(w, k, per_option, h, i, j) - gain).abs() < 1e-12);
            }
        }
        // Each option's incoming vector: ≈ g·√(h/K) = 5.66·g for h = 64, K = 2 (the spec's is g).
        for u in 0..k * per_option {
            let n = unit_norm(w, h, u) / gain;
            assert!((4.5..6.8).contains(&n), "unit {u}: norm/g = {n}");
        }
    }
}

fn learner(head_init: SpecOrOriginal) -> Learner {
    let mut cfg = TrainConfig::for_task("hopper", Algo::Tdeoc).unwrap();
    cfg.head_init = head_init;
    cfg.precision = deoc::nn::Precision::F64;
    Learner::new(cfg, make("hopper", &EnvOptions::default()).unwrap()).unwrap()
}

#[test]
fn learner_applies_the_setting_to_the_heads_only() {
    let (spec, original) = (learner(SpecOrOriginal::Spec), learner(SpecOrOriginal::Original));
    let l = OptionCriticNet::<f64>::new(11, 3, 2, &[64, 64], &mut ChaCha8Rng::seed_from_u64(0)).unwrap().layout();
    let params = |learner: &Learner| match learner.save_state().unwrap().model {
        ModelState::F64 { params, .. } => params,
        ModelState::F32 { .. } => unreachable!("the learners are built in f64"),
    };
    let (a, b) = (&params(&spec), &params(&original));
    for r in [l.value_trunk.clone(), l.policy_trunk.clone(), l.pi_omega_head.clone(), l.log_std.clone()] {
        assert_eq!(a[r.clone()], b[r], "same trunks, π_Ω head and log-std from the same seed");
    }
    for r in [l.q_head.clone(), l.action_head.clone(), l.beta_head.clone()] {
        assert_ne!(a[r.clone()], b[r]);
    }
    // The spec's heads are per-unit normc: every Q and β unit has norm exactly 1.
    for r in [l.q_head.clone(), l.beta_head.clone()] {
        for u in 0..2 {
            assert!((unit_norm(&a[r.clone()], 64, u) - 1.0).abs() < 1e-12);
        }
    }
    // Logged config carries the setting.
    let json = serde_json::to_value(original.config()).unwrap();
    assert_eq!(json["head_init"], "original");
    assert_eq!(serde_json::to_value(spec.config()).unwrap()["head_init"], "spec");
}

/// β at init on Hopper states (random actions, normaliser fitted to them): the spec's per-unit
/// normc keeps β near ½, the original's option-axis init saturates it on a large share of states
/// (spec §9 row 9 says ≈ 40 % outside [0.1, 0.9]).
#[test]
fn original_head_init_saturates_beta_on_many_states() {
    let mut env = make("hopper", &EnvOptions::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut states = Vec::new();
    env.reset(Some(5)).unwrap();
    while states.len() < 2000 * 11 {
        let a: Vec<f64> = (0..3).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let out = env.step(&a).unwrap();
        states.extend_from_slice(env.observation().vector().unwrap());
        if out.terminated || out.truncated {
            env.reset(None).unwrap();
        }
    }
    let mut norm = ObsNormalizer::new(11, ObsNormalizerConfig { init_count: 1e-2, var_floor: 1e-2, clip: 5.0 });
    norm.update(&states).unwrap();
    let outside = |mut l: Learner| {
        let mut out = ActOutputs::new(2, 3);
        let mut n = 0;
        for s in states.chunks(11) {
            l.net_mut().act_outputs(&norm.normalize(s).unwrap(), &mut out).unwrap();
            n += out.beta.iter().filter(|&&b| !(0.1..=0.9).contains(&b)).count();
        }
        n as f64 / (2 * states.len() / 11) as f64
    };
    let (spec, original) = (outside(learner(SpecOrOriginal::Spec)), outside(learner(SpecOrOriginal::Original)));
    eprintln!("share of (state, option) with β outside [0.1, 0.9] at init: spec {spec:.3}, original {original:.3}");
    assert!(spec < 0.05, "spec {spec}");
    assert!(original > 0.2, "original {original}");
}

#[test]
fn original_head_init_is_refused_for_ppo() {
    let mut cfg = TrainConfig::for_task("hopper", Algo::Ppo).unwrap();
    cfg.head_init = SpecOrOriginal::Original;
    let err = cfg.validate().unwrap_err();
    assert!(err.to_string().contains("PPO (K = 1) used plain dense heads"), "{err}");
}
