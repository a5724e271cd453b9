//! A real SIGKILL: a child process (this test binary, running the ignored `child_writer`) logs
//! and flushes 3 iterations, signals readiness, then hangs; the parent kills it with SIGKILL and
//! reads the file it left behind.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use deoc::log::{read_run, IterationMetrics, RunLog};

/// Directory shared by parent and child.
fn dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("log_sigkill")
}

#[test]
#[ignore = "child process entry point of killed_run_leaves_readable_prefix"]
fn child_writer() {
    let mut log = RunLog::create(&dir(), "killed").unwrap();
    log.write_config(&serde_json::json!({"task": "walker", "algo": "tdeoc", "seed": 9})).unwrap();
    for i in 0..3 {
        log.log_message(i, &IterationMetrics { iteration: i, global_step: 10 * i, ..Default::default() }).unwrap();
        log.flush().unwrap();
    }
    // An unflushed message, then wait to be killed.
    log.log_message(3, &IterationMetrics { iteration: 3, ..Default::default() }).unwrap();
    std::fs::write(dir().join("ready"), b"1").unwrap();
    std::thread::sleep(Duration::from_secs(60));
}

#[test]
fn killed_run_leaves_readable_prefix() {
    let _ = std::fs::remove_dir_all(dir());
    std::fs::create_dir_all(dir()).unwrap();
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["child_writer", "--exact", "--ignored", "--test-threads=1"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !dir().join("ready").exists() {
        assert!(start.elapsed() < Duration::from_secs(30), "child never became ready");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL on Unix: no destructor, no finish()
    let status = child.wait().unwrap();
    assert!(!status.success());
    let run = read_run(&dir().join("killed.mcap")).unwrap();
    assert!(run.truncated);
    assert_eq!(run.iterations.iter().map(|m| m.iteration).collect::<Vec<_>>(), vec![0, 1, 2]);
    assert_eq!(run.config["algo"], "tdeoc");
}
