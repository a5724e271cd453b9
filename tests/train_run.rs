//! Training runs end to end: the MCAP log read back by our reader and by the independent
//! Python reader, determinism, refusal of an unwritable log directory, and a learning smoke test.
use deoc::algo::config::{Algo, TrainConfig};
use deoc::algo::learner::Learner;
use deoc::envs::{make, EnvOptions};
use deoc::log::{read_run, IterationMetrics};
use deoc::train::{run, ProgressMode, RunError};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

mod mcap_check;
use mcap_check::check_with_python;

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("train_run_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn small(task: &str, algo: Algo, seed: u64, steps: u64) -> TrainConfig {
    let mut c = TrainConfig::for_task(task, algo).unwrap();
    c.seed = seed;
    c.total_steps = steps;
    c.steps_per_iteration = 512;
    c.epochs = 2;
    c
}

fn train(cfg: TrainConfig, dir: &Path) -> PathBuf {
    run(cfg, &EnvOptions::default(), dir, ProgressMode::Quiet, &AtomicBool::new(false)).unwrap().log
}

/// The metrics without the wall-clock fields.
fn deterministic_part(m: &IterationMetrics) -> IterationMetrics {
    IterationMetrics { wall_time_s: 0.0, env_steps_per_s: 0.0, update_s: 0.0, rollout_s: 0.0, ..m.clone() }
}

#[test]
fn tdeoc_run_log_has_every_channel_schema_and_metadata() {
    let dir = tmp("channels");
    let path = train(small("hopper", Algo::Tdeoc, 3, 1536), &dir);
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    assert!(name.starts_with("hopper-tdeoc-s3-") && name.ends_with("Z.mcap"), "{name}");

    let run = read_run(&path).unwrap();
    assert!(!run.truncated);
    assert_eq!(run.iterations.len(), 3);
    let last = run.iterations.last().unwrap();
    assert_eq!(last.global_step, 1536);
    assert_eq!(last.option_steps.len(), 2);
    assert_eq!(last.option_steps.iter().sum::<u64>(), 512, "every step is attributed to one option");
    assert!(last.diversity_bonus_mean.unwrap() > 0.0 && last.d_std.unwrap() > 0.0 && last.beta_mean.is_some());
    for m in &run.iterations {
        let q = &m.beta_quantiles;
        assert!(q.len() == 3 && q.windows(2).all(|w| w[0] <= w[1]) && q.iter().all(|b| (0.0..=1.0).contains(b)), "β at 10/50/90 %: {q:?}");
        assert!(m.beta_d_correlation.is_some_and(|r| (-1.0..=1.0).contains(&r)), "{:?}", m.beta_d_correlation);
        assert_eq!((m.d_mean_by_option.len(), m.beta_mean_by_option.len()), (2, 2));
        let (b, beta) = (&m.beta_mean_by_option, m.beta_mean.unwrap());
        assert!(
            beta >= b[0].min(b[1]) - 1e-12 && beta <= b[0].max(b[1]) + 1e-12,
            "the mean β lies between the options' means: {b:?} {beta}"
        );
        let n: Vec<f64> = m.option_steps.iter().map(|&s| s as f64).collect();
        let overall = (m.d_mean_by_option[0] * n[0] + m.d_mean_by_option[1] * n[1]) / (n[0] + n[1]);
        assert!(overall.abs() < 0.25 && m.d_mean_by_option.iter().any(|d| *d != 0.0), "D is standardised over the batch (episode ends included), so the options' means over their decisions average to near 0: {:?} → {overall}", m.d_mean_by_option);
    }
    let episodes: u64 = run.iterations.iter().map(|m| m.episodes).sum();
    assert_eq!(run.episodes.len() as u64, episodes, "one /train/episode message per finished episode");
    let kinds: Vec<&str> = run.events.iter().map(|e| e.kind.as_str()).collect();
    assert_eq!(kinds, ["run_start", "run_end"]);
    assert_eq!(run.config["algorithm"], "tdeoc");
    assert_eq!(run.config["num_options"], 2);
    assert_eq!(run.config["tau"], 0.2);
    let prov = run.provenance.unwrap();
    assert_eq!(prov.mujoco_version, "2.2.2");
    assert_eq!(prov.seed, "3");
    assert!(prov.rustc_version.starts_with("rustc "), "{}", prov.rustc_version);
    assert_eq!(run.metadata["rng"]["root_seed"], "3");
    assert_eq!(run.metadata["task"]["obs_dim"], "11");

    let py = check_with_python(&path);
    assert_eq!(py["errors"], serde_json::json!([]), "{py}");
    assert_eq!(py["truncated"], false);
    for (topic, schema, n) in [("/train/iteration", "deoc.IterationMetrics", 3), ("/event", "deoc.Event", 2)] {
        assert_eq!(py["channels"][topic]["messages"], n, "{py}");
        assert_eq!(py["channels"][topic]["schema"], schema);
        assert_eq!(py["channels"][topic]["invalid"], 0);
        assert_eq!(py["schemas"][schema]["encoding"], "jsonschema");
    }
    assert_eq!(py["channels"]["/train/episode"]["messages"], episodes);
    for record in ["config", "provenance", "rng", "task"] {
        assert!(py["metadata"][record].is_object(), "metadata {record} missing: {py}");
    }
    assert_eq!(py["metadata"]["provenance"]["seed"], "3");
}

#[test]
fn same_seed_and_config_give_identical_metrics() {
    use deoc::nn::Precision;
    let strip = |r: &deoc::log::RunRecord| r.iterations.iter().map(deterministic_part).collect::<Vec<_>>();
    let mut by_precision = Vec::new();
    for (algo, precision) in
        [(Algo::Ppo, Precision::F32), (Algo::Oc, Precision::F32), (Algo::Tdeoc, Precision::F32), (Algo::Tdeoc, Precision::F64)]
    {
        let cfg = |seed| TrainConfig { precision, ..small("hopper", algo, seed, 1024) };
        let a = read_run(&train(cfg(5), &tmp(&format!("det_a_{algo}_{precision}")))).unwrap();
        let b = read_run(&train(cfg(5), &tmp(&format!("det_b_{algo}_{precision}")))).unwrap();
        let c = read_run(&train(cfg(6), &tmp(&format!("det_c_{algo}_{precision}")))).unwrap();
        assert_eq!(strip(&a), strip(&b), "{algo} {precision}: same seed must reproduce every metric");
        assert_eq!(a.episodes, b.episodes, "{algo} {precision}: episodes");
        assert_ne!(strip(&a), strip(&c), "{algo} {precision}: another seed gives another run");
        assert_eq!(a.config["precision"], precision.as_str(), "the logged config names the precision");
        if algo == Algo::Tdeoc {
            by_precision.push(strip(&a));
        }
    }
    // f32 and f64 are two runs (close, not equal: tests/nn_precision.rs bounds the difference).
    assert_ne!(by_precision[0], by_precision[1]);
}

#[test]
fn unwritable_log_directory_fails_before_training() {
    let dir = tmp("unwritable");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let err =
        run(small("hopper", Algo::Ppo, 1, 512), &EnvOptions::default(), &file.join("runs"), ProgressMode::Quiet, &AtomicBool::new(false))
            .unwrap_err();
    assert!(matches!(err, RunError::Log(_)), "{err}");
    assert!(err.to_string().contains("a-file"), "{err}");
}

#[test]
fn a_stop_request_ends_the_file_cleanly() {
    let dir = tmp("stop");
    let stop = AtomicBool::new(true);
    let summary = run(small("hopper", Algo::Ppo, 1, 4096), &EnvOptions::default(), &dir, ProgressMode::Quiet, &stop).unwrap();
    assert!(summary.interrupted);
    let r = read_run(&summary.log).unwrap();
    assert!(!r.truncated, "the file was finished");
    assert_eq!(r.events.last().unwrap().kind, "interrupted");
}

/// PPO on Hopper, 12 iterations of the default 2048 steps: the mean return of the last two
/// iterations is clearly above the first iteration's (random-policy hops of ~15–20).
#[test]
fn ppo_learns_to_hop_on_a_small_budget() {
    let mut cfg = TrainConfig::for_task("hopper", Algo::Ppo).unwrap();
    cfg.total_steps = 12 * 2048;
    let mut learner = Learner::new(cfg, make("hopper", &EnvOptions::default()).unwrap()).unwrap();
    let mut returns = Vec::new();
    while !learner.done() {
        returns.push(learner.iterate().unwrap().metrics.episode_return_mean.unwrap());
    }
    let first = returns[0];
    let last = (returns[returns.len() - 1] + returns[returns.len() - 2]) / 2.0;
    eprintln!("PPO hopper returns per iteration: {returns:.1?}");
    assert!(first < 60.0, "a random policy falls at once: {first}");
    assert!(last > 2.5 * first && last > 120.0, "no clear improvement: {first} -> {last}");
}

/// A transfer task's switch is logged once as a `task_switch` event, at the first reset at or
/// after the switch point, with what changed.
#[test]
fn transfer_switch_is_logged_as_an_event() {
    use deoc::envs::TransferSwitch;
    let mut cfg = small("hopper-icewall", Algo::Oc, 2, 2048);
    cfg.total_steps = 2048;
    let options = EnvOptions { transfer: Some(TransferSwitch { switch_after_steps: 700, obstacle: None }), ..Default::default() };
    let log = run(cfg, &options, &tmp("transfer"), ProgressMode::Quiet, &AtomicBool::new(false)).unwrap().log;
    let r = read_run(&log).unwrap();
    let switches: Vec<_> = r.events.iter().filter(|e| e.kind == "task_switch").collect();
    assert_eq!(switches.len(), 1, "{:?}", r.events);
    let s = switches[0];
    assert!(s.global_step >= 700 && s.global_step < 2048, "{}", s.global_step);
    assert_eq!(s.iteration, s.global_step / 512, "logged with the iteration it happened in");
    assert_eq!(s.details["after"]["centre"][0], 3.3);
    assert_eq!(s.details["before"]["centre"][0], 2.8);
    // The switch happens at an episode boundary: an episode ended exactly there.
    assert!(r.episodes.iter().any(|e| e.global_step == s.global_step), "switch at a reset");
}

#[test]
fn d_standardised_per_option_gives_each_option_a_mean_d_near_zero() {
    let mut per_option = small("hopper", Algo::Tdeoc, 3, 2048);
    per_option.d_scope = deoc::algo::config::DScope::Option;
    let a = read_run(&train(per_option, &tmp("d_scope_option"))).unwrap();
    let b = read_run(&train(small("hopper", Algo::Tdeoc, 3, 2048), &tmp("d_scope_batch"))).unwrap();
    assert_eq!((a.config["d_scope"].as_str(), b.config["d_scope"].as_str()), (Some("option"), Some("batch")));
    let worst = |r: &deoc::log::RunRecord| r.iterations.iter().flat_map(|m| m.d_mean_by_option.iter().map(|d| d.abs())).fold(0.0, f64::max);
    // Over all steps each option's D would average exactly 0; over its decisions (episode ends
    // left out) nearly so, against means of several tenths of a standard deviation batch-wide.
    assert!(worst(&a) < 0.5 * worst(&b), "per option {} vs batch {}", worst(&a), worst(&b));
    assert_ne!(a.iterations[1].beta_mean, b.iterations[1].beta_mean, "the termination step saw another D");
}
