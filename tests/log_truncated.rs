//! Durability: after `flush()`, the bytes on disk (writer never finished, as after SIGKILL) are a
//! readable MCAP prefix for our reader and for the Python `mcap` streaming reader.

use std::path::{Path, PathBuf};

use deoc::log::{read_run, IterationMetrics, RunLog};
use serde_json::json;

mod mcap_check;
use mcap_check::check_with_python;

/// Minimal iteration message number `i`.
fn metrics(i: u64) -> IterationMetrics {
    IterationMetrics {
        iteration: i,
        global_step: 1000 * (i + 1),
        episode_return_mean: Some(i as f64),
        option_steps: vec![i, 10],
        log_std_mean: vec![-0.5, -0.5],
        ..Default::default()
    }
}

/// A fresh directory for one test.
fn tempdir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("log_truncated_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn flushed_prefix_of_unfinished_writer_is_readable() {
    let dir = tempdir("flush");
    let mut log = RunLog::create(&dir, "run").unwrap();
    log.write_config(&json!({"task": "hopper", "algo": "ppo", "seed": 1})).unwrap();
    for i in 0..3 {
        log.log_message(i, &metrics(i)).unwrap();
        log.flush().unwrap();
    }
    // Simulated SIGKILL: copy the bytes as they are on disk, writer still open.
    let killed = dir.join("killed.mcap");
    std::fs::copy(log.path(), &killed).unwrap();
    // Unflushed messages after the flush must not spoil the prefix either.
    log.log_message(3, &metrics(3)).unwrap();
    let killed_mid = dir.join("killed_mid.mcap");
    std::fs::copy(log.path(), &killed_mid).unwrap();

    let run = read_run(&killed).unwrap();
    assert!(run.truncated);
    assert_eq!(run.iterations, (0..3).map(metrics).collect::<Vec<_>>());
    assert_eq!(run.config["algo"], "ppo");
    let mid = read_run(&killed_mid).unwrap();
    assert!(mid.truncated);
    assert!(mid.iterations.len() >= 3);

    let py = check_with_python(&killed);
    assert_eq!(py["truncated"], true, "{py}");
    assert_eq!(py["errors"], json!([]), "{py}");
    assert_eq!(py["channels"]["/train/iteration"]["messages"], 3, "{py}");
    assert_eq!(py["metadata"]["config"]["algo"], "\"ppo\"");

    log.finish().unwrap();
    let done = read_run(log.path()).unwrap();
    assert!(!done.truncated);
    assert_eq!(done.iterations.len(), 4);
}

#[test]
fn every_cut_of_a_file_reads_as_a_growing_prefix() {
    let dir = tempdir("cuts");
    let mut log = RunLog::create(&dir, "run").unwrap();
    for i in 0..4 {
        log.log_message(i, &metrics(i)).unwrap();
        log.flush().unwrap();
    }
    log.finish().unwrap();
    let bytes = std::fs::read(log.path()).unwrap();
    let cut_path = dir.join("cut.mcap");
    let mut last = 0;
    for cut in (0..bytes.len()).step_by(7) {
        std::fs::write(&cut_path, &bytes[..cut]).unwrap();
        let run = read_run(&cut_path).unwrap_or_else(|e| panic!("cut at {cut}: {e}"));
        assert!(run.truncated, "cut at {cut} of {}", bytes.len());
        assert!(run.iterations.len() >= last, "prefix shrank at {cut}");
        assert_eq!(run.iterations, (0..run.iterations.len() as u64).map(metrics).collect::<Vec<_>>());
        last = run.iterations.len();
    }
    assert_eq!(last, 4, "all flushed iterations are readable before the summary section");
}

#[test]
fn python_checker_flags_a_message_that_breaks_its_schema() {
    let dir = tempdir("invalid");
    let mut log = RunLog::create(&dir, "run").unwrap();
    let topic = <IterationMetrics as deoc::log::messages::LogMessage>::topic();
    log.log(&topic, 0, &json!({"iteration": 0, "global_step": "many"})).unwrap();
    log.finish().unwrap();
    let py = check_with_python(log.path());
    assert_eq!(py["channels"]["/train/iteration"]["invalid"], 1, "{py}");
    let errors = py["errors"].to_string();
    assert!(errors.contains("missing required field wall_time_s"), "{errors}");
    assert!(errors.contains("global_step"), "{errors}");
}

#[test]
fn dropping_an_unfinished_log_finishes_the_file() {
    let dir = tempdir("drop");
    let path = {
        let mut log = RunLog::create(&dir, "dropped").unwrap();
        log.log_message(0, &metrics(0)).unwrap();
        log.path().to_path_buf()
    };
    let run = read_run(&path).unwrap();
    assert!(!run.truncated, "Drop wrote summary and footer");
    assert_eq!(run.iterations, vec![metrics(0)]);
}
