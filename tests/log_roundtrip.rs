//! Writes a run with RunLog, reads it back with our reader and with the independent Python
//! `mcap` reader (scripts/check_mcap.py), and compares values.

use std::path::Path;

use deoc::log::messages::EventKind;
use deoc::log::{read_run, EpisodeRecord, Event, FieldSpec, FieldType, IterationMetrics, Provenance, RunLog, Topic};
use serde_json::json;

mod mcap_check;
use mcap_check::check_with_python;

/// Synthetic metrics of iteration `i` (K = 2 options), with distinct values per field.
fn metrics(i: u64) -> IterationMetrics {
    let x = i as f64;
    IterationMetrics {
        iteration: i,
        global_step: 2048 * (i + 1),
        wall_time_s: 1.5 * (x + 1.0),
        episode_return_mean: if i == 0 { None } else { Some(100.0 + 10.0 * x) },
        episode_length_mean: if i == 0 { None } else { Some(500.0 + x) },
        episodes: if i == 0 { 0 } else { 3 },
        option_steps: vec![1500 + i, 548 - i],
        termination_rate: Some(0.1 + 0.01 * x),
        option_switches: 7 + i,
        mean_option_duration: Some(12.5),
        diversity_bonus_mean: Some(0.25),
        d_mean: Some(0.5),
        d_std: Some(0.125),
        beta_mean: Some(0.0625),
        beta_quantiles: vec![0.03125, 0.0625, 0.125],
        beta_d_correlation: Some(-0.25),
        beta_mean_by_option: vec![0.25, 0.0625],
        d_mean_by_option: vec![0.5, -0.375],
        option_duration_quantiles: vec![1.0, 3.0, 7.5, 12.0],
        action_mean_by_option: vec![0.25, -0.5, 0.125, 0.0],
        action_std_by_option: vec![0.5, 0.75, 1.0, 0.0],
        action_share_by_option: Vec::new(),
        airborne_counts: vec![10, 3, 90, 4],
        policy_loss: -0.01 * x,
        value_loss: 3.0 - 0.1 * x,
        omega_loss: Some(0.75),
        termination_loss: Some(-0.5),
        entropy: 1.25,
        approx_kl: 0.003,
        clip_fraction: 0.15,
        explained_variance: Some(0.9),
        log_std_mean: vec![-0.5, -0.25 - 0.01 * x],
        env_steps_per_s: 1800.0,
        update_s: 0.4,
        rollout_s: 1.1,
    }
}

/// A four-rooms-like extra topic defined outside log/.
fn steps_topic() -> Topic {
    let fields = [
        FieldSpec::req("episode", FieldType::Integer, "Episode index."),
        FieldSpec::req("steps", FieldType::Integer, "Steps to the goal."),
    ];
    Topic::from_fields("/fourrooms/steps", "deoc.FourRoomsSteps", "Steps per episode.", &fields)
}

/// Writes the test run into `dir` and returns its path.
fn write_run(dir: &Path) -> std::path::PathBuf {
    let mut log = RunLog::create(dir, "hopper-deoc-s3-20261213T154300Z").expect("create");
    log.write_config(&json!({"task": "hopper", "algo": "deoc", "seed": 3, "lr": 0.0003, "options": 2})).expect("config");
    log.write_provenance(&Provenance::collect(3, "2.2.2")).expect("provenance");
    log.log_message(1, &Event::new(EventKind::RunStart, 0, 0, "start")).expect("event");
    for i in 0..5 {
        log.log_message(10 + i, &metrics(i)).expect("iteration");
        let ep = EpisodeRecord {
            global_step: 2048 * (i + 1),
            r#return: 12.5 * i as f64,
            length: 100 + i,
            option_steps: (i % 2 == 0).then(|| vec![60, 40 + i]),
        };
        log.log_message(10 + i, &ep).expect("episode");
        log.log(&steps_topic(), 10 + i, &json!({"episode": i, "steps": 400 - i})).expect("custom");
        log.flush().expect("flush");
    }
    let mut end = Event::new(EventKind::RunEnd, 10240, 4, "done");
    end.details = json!({"reason": "budget"});
    log.log_message(100, &end).expect("event");
    let path = log.path().to_path_buf();
    log.finish().expect("finish");
    path
}

#[test]
fn rust_reader_reads_back_every_value() {
    let dir = tempdir("roundtrip");
    let path = write_run(&dir);
    assert_eq!(path.file_name().unwrap(), "hopper-deoc-s3-20261213T154300Z.mcap");
    let run = read_run(&path).expect("read");
    assert!(!run.truncated);
    let expected: Vec<_> = (0..5).map(metrics).collect();
    assert_eq!(run.iterations, expected);
    assert_eq!(run.episodes.len(), 5);
    assert_eq!(run.episodes[2].option_steps, Some(vec![60, 42]));
    assert_eq!(run.episodes[1].option_steps, None);
    assert_eq!(run.episodes[4].r#return, 50.0);
    assert_eq!(run.events.len(), 2);
    assert_eq!(run.events[1].kind, "run_end");
    assert_eq!(run.events[1].details["reason"], "budget");
    assert_eq!(run.config["task"], "hopper");
    assert_eq!(run.config["seed"], 3);
    assert_eq!(run.config["lr"], 0.0003);
    assert_eq!(run.metadata["config"]["algo"], "\"deoc\"");
    let prov = run.provenance.expect("provenance");
    assert_eq!(prov.mujoco_version, "2.2.2");
    assert_eq!(prov.seed, "3");
    assert_eq!(prov.crate_version, env!("CARGO_PKG_VERSION"));
    let custom = &run.other_topics["/fourrooms/steps"];
    assert_eq!(custom.len(), 5);
    assert_eq!(custom[3].json["steps"], 397);
    assert_eq!(custom[3].log_time_ns, 13);
}

#[test]
fn refuses_to_overwrite() {
    let dir = tempdir("overwrite");
    write_run(&dir);
    let err = RunLog::create(&dir, "hopper-deoc-s3-20261213T154300Z").expect_err("must refuse");
    assert!(matches!(err, deoc::log::LogError::AlreadyExists { .. }), "{err}");
    assert!(err.to_string().contains("hopper-deoc-s3-20261213T154300Z.mcap"));
}

#[test]
fn python_mcap_reader_validates_every_channel_schema_and_metadata() {
    let dir = tempdir("python");
    let path = write_run(&dir);
    let summary = check_with_python(&path);
    assert_eq!(summary["truncated"], false, "{summary}");
    assert_eq!(summary["errors"], json!([]), "{summary}");
    let ch = &summary["channels"];
    for (topic, n) in [("/train/iteration", 5), ("/train/episode", 5), ("/event", 2), ("/fourrooms/steps", 5)] {
        assert_eq!(ch[topic]["messages"], n, "{topic}: {summary}");
        assert_eq!(ch[topic]["invalid"], 0, "{topic}");
        assert_eq!(ch[topic]["message_encoding"], "json");
    }
    assert_eq!(ch["/train/iteration"]["schema"], "deoc.IterationMetrics");
    for name in ["deoc.IterationMetrics", "deoc.EpisodeRecord", "deoc.Event", "deoc.FourRoomsSteps"] {
        assert_eq!(summary["schemas"][name]["encoding"], "jsonschema");
        assert_eq!(summary["schemas"][name]["parses"], true);
    }
    assert_eq!(summary["metadata"]["config"]["task"], "\"hopper\"");
    assert_eq!(summary["metadata"]["provenance"]["mujoco_version"], "2.2.2");
}

/// A fresh directory under the target dir for one test.
fn tempdir(name: &str) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("log_roundtrip_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}
