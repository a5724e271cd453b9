//! TrainConfig presets (spec §8, Table A.3; transfer-tasks.md), serde round trip, validation.

use deoc::algo::config::{Algo, LrSchedule, TerminationObjective, TrainConfig};
use deoc::algo::diversity::DiversityEstimator;
use deoc::algo::error::ConfigError;
use deoc::algo::presets::TASK_NAMES;

fn cfg(task: &str, algo: Algo) -> TrainConfig {
    TrainConfig::for_task(task, algo).unwrap()
}

#[test]
fn table_values_for_selected_pairs() {
    let c = cfg("hopper", Algo::Tdeoc);
    assert_eq!((c.lr, c.tau, c.num_options, c.minibatch_size), (1e-4, 0.2, 2, 32));
    assert_eq!((c.reward_scale, c.bonus_scale, c.clip_eps), (0.1, 0.1, 0.2));
    assert!((c.termination_lr - 1e-4 * 2.0 / 3.0).abs() < 1e-20);

    let c = cfg("humanoid", Algo::Ppo);
    assert_eq!((c.lr, c.clip_eps, c.num_options, c.minibatch_size), (1e-4, 0.1, 1, 64));
    assert_eq!((c.tau, c.reward_scale), (0.0, 1.0));

    let c = cfg("humanoid", Algo::Tdeoc);
    assert_eq!((c.lr, c.tau, c.clip_eps), (3.33e-5, 0.4, 0.1));

    let c = cfg("halfcheetah", Algo::Deoc);
    assert_eq!((c.lr, c.tau, c.reward_scale), (3e-4, 0.7, 0.1));

    let c = cfg("halfcheetah", Algo::Oc);
    assert_eq!((c.lr, c.tau), (3e-4, 0.0)); // τ is a DEOC/TDEOC setting only

    let c = cfg("tmaze", Algo::Tdeoc);
    assert_eq!((c.lr, c.tau, c.bonus_scale, c.reward_scale), (3e-5, 0.0, 0.01, 1.0));
    let c = cfg("tmaze", Algo::Oc);
    assert_eq!(c.lr, 1e-4);

    let c = cfg("halfcheetah-hurdle", Algo::Deoc);
    assert_eq!((c.lr, c.tau), (1e-4, 0.6));
    let c = cfg("hopper-icewall", Algo::Tdeoc);
    assert_eq!((c.lr, c.tau, c.total_steps), (1e-4, 0.4, 2 * 500 * 2048));
    assert_eq!(cfg("ant", Algo::Deoc).tau, 0.2);
    assert_eq!(cfg("walker2d", Algo::Tdeoc).tau, 0.2);
}

#[test]
fn shared_defaults() {
    let c = cfg("walker2d", Algo::Oc);
    assert_eq!((c.seed, c.total_steps, c.steps_per_iteration, c.epochs), (10, 1_000_000, 2048, 10));
    assert_eq!((c.gamma, c.gae_lambda, c.ent_coef, c.vf_coef, c.omega_ent_coef), (0.99, 0.95, 0.0, 1.0, 0.1));
    assert_eq!((c.adam_beta1, c.adam_beta2, c.adam_eps), (0.9, 0.999, 1e-5));
    assert_eq!((c.bonus_pair_factor, c.bonus_max_pairs, c.d_scale, c.deliberation_cost), (2.0, 6, 10.0, 0.0));
    assert_eq!(c.diversity, DiversityEstimator::SoftmaxCe);
    assert_eq!(c.lr_schedule, LrSchedule::Constant);
    assert!(c.bootstrap_truncation && c.standardize_advantages);
    assert_eq!(c.max_grad_norm, None);
    assert_eq!(c.hidden_sizes, vec![64, 64]);
    assert_eq!((c.obs_clip, c.obs_std_floor, c.obs_norm_init_count), (5.0, 0.1, 1e-2));
    assert_eq!((c.hidden_init_gain, c.head_init_gain, c.mean_head_init_gain, c.log_std_init), (1.0, 1.0, 0.01, 0.0));
    assert_eq!(c.num_iterations(), 489); // ⌈1e6 / 2048⌉
    let p = c.diversity_params();
    assert_eq!((p.bonus_pair_factor, p.bonus_scale, p.max_pairs), (2.0, 0.1, 6));
}

#[test]
fn reuse_min_depends_on_k() {
    let mut c = cfg("hopper", Algo::Oc);
    assert_eq!(c.reuse_min_samples(), 160); // K = 2
    c.num_options = 3;
    assert_eq!(c.reuse_min_samples(), 200);
    c.num_options = 8;
    assert_eq!(c.reuse_min_samples(), 200);
}

#[test]
fn every_preset_validates() {
    for task in TASK_NAMES {
        for algo in Algo::ALL {
            let c = cfg(task, algo);
            assert_eq!(c.validate(), Ok(()), "{task}/{algo}");
            assert_eq!(c.task, task);
            assert_eq!(c.num_options, if algo == Algo::Ppo { 1 } else { 2 });
        }
    }
}

#[test]
fn unknown_task_lists_valid_names() {
    let e = TrainConfig::for_task("cartpole", Algo::Ppo).unwrap_err();
    match &e {
        ConfigError::UnknownTask { name, valid } => {
            assert_eq!(name, "cartpole");
            for t in TASK_NAMES {
                assert!(valid.contains(t), "{valid}");
            }
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("hopper-icewall"));
}

#[test]
fn algo_names() {
    for (a, s) in Algo::ALL.into_iter().zip(["ppo", "oc", "deoc", "tdeoc"]) {
        assert_eq!(a.as_str(), s);
        assert_eq!(s.parse::<Algo>(), Ok(a));
        assert_eq!(a.to_string(), s);
        assert_eq!(serde_json::to_string(&a).unwrap(), format!("\"{s}\""));
    }
    assert!(matches!("PPO".parse::<Algo>(), Err(ConfigError::UnknownAlgo { .. })));
    assert_eq!(Algo::Ppo.termination_objective(), TerminationObjective::None);
    assert_eq!(Algo::Deoc.termination_objective(), TerminationObjective::OptionCriticAdvantage);
    assert_eq!(Algo::Tdeoc.termination_objective(), TerminationObjective::Diversity);
    assert!(!Algo::Oc.augments_reward() && Algo::Tdeoc.needs_diversity_bonus());
}

#[test]
fn serde_round_trip() {
    let mut c = cfg("humanoid", Algo::Tdeoc);
    c.diversity = DiversityEstimator::GaussianKl;
    c.max_grad_norm = Some(0.5);
    c.num_options = 4;
    let json = serde_json::to_string_pretty(&c).unwrap();
    assert!(json.contains("\"algorithm\": \"tdeoc\""));
    assert!(json.contains("\"diversity\": \"gaussian-kl\""));
    let back: TrainConfig = serde_json::from_str(&json).unwrap();
    assert_eq!(back, c);
    // Unknown fields are rejected (typos in config files must not pass silently).
    let bad = json.replacen("\"gamma\"", "\"gamam\"", 1);
    assert!(serde_json::from_str::<TrainConfig>(&bad).is_err());
}

#[test]
fn validation_errors() {
    let base = cfg("hopper", Algo::Oc);
    let check = |f: &dyn Fn(&mut TrainConfig), want: ConfigError| {
        let mut c = base.clone();
        f(&mut c);
        assert_eq!(c.validate(), Err(want));
    };
    check(&|c| c.num_options = 0, ConfigError::NoOptions);
    check(&|c| c.num_options = 1, ConfigError::TooFewOptions { algo: "oc", got: 1 });
    check(
        &|c| {
            c.algorithm = Algo::Ppo;
            c.num_options = 2;
        },
        ConfigError::PpoNeedsOneOption { got: 2 },
    );
    check(&|c| c.tau = 0.3, ConfigError::TauWithoutAugmentation { algo: "oc", tau: 0.3 });
    check(
        &|c| {
            c.algorithm = Algo::Deoc;
            c.tau = 1.5;
        },
        ConfigError::OutOfRange { field: "tau", value: 1.5, range: "[0, 1]" },
    );
    check(
        &|c| {
            c.algorithm = Algo::Tdeoc;
            c.tau = -0.1;
        },
        ConfigError::OutOfRange { field: "tau", value: -0.1, range: "[0, 1]" },
    );
    check(&|c| c.lr = -3e-4, ConfigError::OutOfRange { field: "lr", value: -3e-4, range: "(0, inf)" });
    check(&|c| c.lr = 0.0, ConfigError::OutOfRange { field: "lr", value: 0.0, range: "(0, inf)" });
    check(&|c| c.termination_lr = -1.0, ConfigError::OutOfRange { field: "termination_lr", value: -1.0, range: "[0, inf)" });
    check(&|c| c.minibatch_size = 0, ConfigError::ZeroCount { field: "minibatch_size" });
    check(&|c| c.minibatch_size = 4096, ConfigError::MinibatchTooLarge { minibatch: 4096, steps: 2048 });
    check(&|c| c.epochs = 0, ConfigError::ZeroCount { field: "epochs" });
    check(&|c| c.total_steps = 0, ConfigError::ZeroCount { field: "total_steps" });
    check(&|c| c.hidden_sizes = vec![], ConfigError::ZeroCount { field: "hidden_sizes.len()" });
    check(&|c| c.hidden_sizes = vec![64, 0], ConfigError::ZeroCount { field: "hidden_sizes[..]" });
    check(&|c| c.clip_eps = 1.0, ConfigError::OutOfRange { field: "clip_eps", value: 1.0, range: "(0, 1)" });
    check(&|c| c.gamma = 1.01, ConfigError::OutOfRange { field: "gamma", value: 1.01, range: "[0, 1]" });
    check(&|c| c.adam_beta2 = 1.0, ConfigError::OutOfRange { field: "adam_beta2", value: 1.0, range: "[0, 1)" });
    check(&|c| c.bonus_max_pairs = 0, ConfigError::ZeroCount { field: "bonus_max_pairs" });
    check(&|c| c.max_grad_norm = Some(0.0), ConfigError::OutOfRange { field: "max_grad_norm", value: 0.0, range: "(0, inf)" });
    // NaN fails (compare by variant: NaN ≠ NaN).
    let mut c = base.clone();
    c.gae_lambda = f64::NAN;
    assert!(matches!(c.validate(), Err(ConfigError::OutOfRange { field: "gae_lambda", .. })));
    // PPO with K = 1 and OC with K = 5 are fine.
    let mut c = base.clone();
    c.num_options = 5;
    assert_eq!(c.validate(), Ok(()));
}

#[test]
fn reuse_minimum_below_the_minibatch_is_refused() {
    let mut c = TrainConfig::for_task("hopper", Algo::Tdeoc).unwrap();
    c.minibatch_size = 200;
    assert!(matches!(c.validate(), Err(ConfigError::ReuseBelowMinibatch { min_samples: 160, minibatch: 200 })));
    // PPO has no reuse store.
    let mut p = TrainConfig::for_task("hopper", Algo::Ppo).unwrap();
    p.minibatch_size = 200;
    p.validate().unwrap();
}

/// Found by the CLI fuzzer (issue 19 §3): `--hidden 1000000000` and `--options 100000000` were
/// accepted and the run aborted on its first allocation (288 GB, 314 GB), and
/// `--steps-per-iteration 1000000000000` collected steps until memory ran out. Each size is now
/// bounded, at the bound accepted and one above refused naming the setting.
#[test]
fn sizes_above_their_bounds_are_refused() {
    use deoc::algo::validate::{MAX_HIDDEN_LAYERS, MAX_HIDDEN_WIDTH, MAX_OPTIONS, MAX_STEPS_PER_ITERATION};
    assert_eq!((MAX_OPTIONS, MAX_HIDDEN_WIDTH, MAX_HIDDEN_LAYERS, MAX_STEPS_PER_ITERATION), (64, 4096, 8, 1 << 20));
    let base = cfg("hopper", Algo::Oc);
    type Set = fn(&mut TrainConfig, usize);
    let cases: [(&str, Set, usize); 4] = [
        ("num_options", |c, v| c.num_options = v, MAX_OPTIONS),
        ("hidden_sizes[..]", |c, v| c.hidden_sizes = vec![64, v], MAX_HIDDEN_WIDTH),
        ("hidden_sizes.len()", |c, v| c.hidden_sizes = vec![64; v], MAX_HIDDEN_LAYERS),
        ("steps_per_iteration", |c, v| c.steps_per_iteration = v, MAX_STEPS_PER_ITERATION),
    ];
    for (field, set, max) in cases {
        let mut c = base.clone();
        set(&mut c, max);
        assert_eq!(c.validate(), Ok(()), "{field} = {max}");
        set(&mut c, max + 1);
        let err = c.validate().unwrap_err();
        assert!(
            matches!(err, ConfigError::TooLarge { field: f, value, max: m, .. } if f == field && value == max + 1 && m == max),
            "{err:?}"
        );
        assert!(err.to_string().contains(field), "{err}");
    }
}
