//! `mujoco-train <task>` end to end: a short run, clear errors for bad flags, and a clean
//! end of the log on SIGTERM.
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mujoco-train"))
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_train_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn short_run_prints_progress_and_the_log_path() {
    let dir = tmp("short");
    let out = bin()
        .args(["hopper", "--steps", "1024", "--steps-per-iteration", "512", "--epochs", "1", "--progress", "lines", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("training tdeoc on hopper with K = 2, seed 10"), "{stderr}");
    assert_eq!(stderr.lines().filter(|l| l.starts_with("iter ")).count(), 2, "one line per iteration: {stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let log = stdout.lines().find_map(|l| l.strip_prefix("log: ")).expect("prints the log path");
    assert!(Path::new(log).exists() && log.contains("hopper-tdeoc-s10-"), "{log}");
    let run = deoc::log::read_run(Path::new(log)).unwrap();
    assert_eq!(run.iterations.len(), 2);
}

fn fails_with(args: &[&str], needle: &str) {
    let out = bin().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(err.contains(needle), "{args:?}: stderr was {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
}

#[test]
fn bad_flags_give_clear_errors() {
    fails_with(&["hoper"], "unrecognized subcommand 'hoper'");
    fails_with(&["hopper", "--algo", "sac"], "unknown variant `sac`, expected one of `ppo`, `oc`, `deoc`, `tdeoc`");
    fails_with(&["hopper", "--algo", "ppo", "--options", "2"], "1");
    fails_with(&["hopper", "--algo", "tdeoc", "--options", "1"], "2");
    fails_with(&["hopper", "--lr=-1"], "lr");
    fails_with(&["hopper", "--tau", "1.5"], "tau");
    fails_with(&["hopper", "--steps", "many"], "invalid value 'many'");
    fails_with(&["hopper", "--diversity", "kl"], "softmax-ce");
    fails_with(&["hopper", "--contact-forces"], "only Ant");
    fails_with(&["hopper", "--model", "/no/such.xml", "--out", tmp("model").to_str().unwrap()], "/no/such.xml");
    let dir = tmp("file");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("f"), b"x").unwrap();
    fails_with(&["hopper", "--out", dir.join("f").join("runs").to_str().unwrap()], "f/runs");
}

#[test]
fn sigterm_ends_the_log_cleanly_and_exits_75() {
    let dir = tmp("sigterm");
    let mut child = bin()
        .args([
            "hopper",
            "--algo",
            "ppo",
            "--steps",
            "10000000",
            "--steps-per-iteration",
            "512",
            "--epochs",
            "1",
            "--progress",
            "lines",
            "--out",
        ])
        .arg(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    // Wait for two iterations, then ask it to stop.
    let mut iterations = 0;
    while iterations < 2 {
        let line = lines.next().expect("the run reports progress").unwrap();
        iterations += line.starts_with("iter ") as usize;
    }
    let status = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let rest: Vec<String> = lines.map_while(Result::ok).collect();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(75), "interrupted runs exit with 75 (resumable): {rest:?}");
    assert!(rest.iter().any(|l| l.contains("stopped by SIGTERM") && l.contains("--resume")), "{rest:?}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let log = stdout.lines().find_map(|l| l.strip_prefix("log: ")).expect("prints the log path");
    let run = deoc::log::read_run(Path::new(log)).unwrap();
    assert!(!run.truncated, "the file was finished cleanly");
    assert!(run.iterations.len() >= 2);
    assert_eq!(run.events.last().unwrap().kind, "interrupted");
}
