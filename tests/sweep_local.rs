//! Local sweeps end to end with the real binary: every run made once (a second `sweep run`
//! skips them), a sweep stopped by SIGTERM resumes to exactly the uninterrupted runs, run
//! locks (a live holder is refused, a stale one taken over), failed runs reported with their
//! error, `sweep status --json`, and the Slurm array script of `sweep slurm --dry-run`.
mod sweep_fixture;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;
use sweep_fixture::{assert_same_run, bin, progress_iteration, run_record, status_json, sweep, text, wait_until, write_stale_lock};

fn tmp(name: &str) -> PathBuf {
    sweep_fixture::tmp(&format!("sweep_local_{name}"))
}

/// Two algorithms × two seeds of 24 short iterations on Hopper.
fn experiment(dir: &Path, name: &str, extra: &str) -> PathBuf {
    sweep_fixture::experiment(dir, name, "1, 2", 12288, extra)
}

const RUNS: [&str; 4] = ["hopper-ppo-s1", "hopper-ppo-s2", "hopper-tdeoc-s1", "hopper-tdeoc-s2"];

#[test]
fn a_sweep_runs_everything_once_and_a_stopped_sweep_resumes_exactly() {
    let dir = tmp("resume");
    let file = experiment(&dir, "resume", "");
    let reference = dir.join("reference");
    let o = sweep(&["run", "--jobs", "2"], &file, &reference);
    assert!(o.status.success(), "{}", text(&o));
    let log = text(&o);
    for run in RUNS {
        assert!(log.contains(&format!("{run} done in")), "one line per finished run: {log}");
    }
    assert!(log.contains("[4/4]") && log.contains("ETA"), "{log}");
    let rows = status_json(&file, &reference);
    assert_eq!(rows.len(), 4);
    for (row, run) in rows.iter().zip(RUNS) {
        assert_eq!(row["run"], run);
        assert_eq!(row["state"], "done");
        assert_eq!(row["steps"], 12288);
        assert_eq!(row["task"], "hopper");
        assert!(row["seed"].is_u64() && row["algo"].is_string() && row["last_return"].is_f64(), "{row}");
    }
    // Again: nothing to do.
    let again = sweep(&["run", "--jobs", "2"], &file, &reference);
    assert!(again.status.success());
    assert!(text(&again).contains("4 done, 0 running elsewhere, 0 failed") && text(&again).contains("0 to run"), "{}", text(&again));
    // The sweep folder's status works from the folder too; the table counts the states.
    let table = bin().args(["sweep", "status"]).arg(reference.join("resume")).output().unwrap();
    assert!(
        String::from_utf8_lossy(&table.stdout).contains("4 runs: 4 done, 0 running, 0 resumable, 0 failed, 0 pending"),
        "{}",
        text(&table)
    );
    // The run's MCAP knows its sweep.
    let r = run_record(&reference.join("resume").join("hopper-tdeoc-s2"));
    assert_eq!(r.metadata["sweep"]["run"], "hopper-tdeoc-s2");
    assert_eq!(r.metadata["sweep"]["experiment"], "resume");
    assert_eq!(r.metadata["sweep"]["overrides"], "{}");

    // Stopped by SIGTERM while the first two runs are under way: each checkpoints, the sweep exits 75.
    let out = dir.join("stopped");
    let child = bin()
        .args(["sweep", "run"])
        .arg(&file)
        .args(["--jobs", "2", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let first = out.join("resume").join(RUNS[0]);
    wait_until(Duration::from_secs(60), "the sweep never got going", || progress_iteration(&first) >= 5);
    Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(75), "{}", text(&o));
    assert!(text(&o).contains("sweep stopped by SIGTERM") && text(&o).contains("(resumable)"), "{}", text(&o));
    let states: Vec<String> = status_json(&file, &out).iter().map(|r| r["state"].as_str().unwrap().to_string()).collect();
    assert!(states.iter().any(|s| s == "resumable"), "{states:?}");
    assert!(states.iter().any(|s| s == "pending"), "{states:?}");
    let o = sweep(&["run", "--jobs", "2"], &file, &out);
    assert!(o.status.success(), "{}", text(&o));
    for run in RUNS {
        // Metrics and episodes after resume.
        assert_same_run(&reference.join("resume").join(run), &out.join("resume").join(run));
    }
    assert!(run_record(&out.join("resume").join(RUNS[0])).parts.len() >= 2, "the stopped run was resumed");
}

#[test]
fn a_run_held_by_a_live_process_is_refused_and_a_stale_lock_taken_over() {
    let dir = tmp("locks");
    let file = experiment(&dir, "locks", "");
    let out = dir.join("out");
    let mut holder = bin()
        .args(["sweep", "exec"])
        .arg(&file)
        .args(["--run", "hopper-ppo-s1", "--progress", "quiet", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let lock = out.join("locks/hopper-ppo-s1/run.lock");
    wait_until(Duration::from_secs(20), "the holder never took the lock", || lock.exists());
    let o = sweep(&["exec", "--run", "hopper-ppo-s1"], &file, &out);
    assert!(!o.status.success() && text(&o).contains("already running (pid"), "{}", text(&o));
    let rows = status_json(&file, &out);
    if holder.try_wait().unwrap().is_none() {
        assert_eq!(rows[0]["state"], "running", "{:?}", rows[0]);
    }
    assert!(holder.wait().unwrap().success());
    assert!(!lock.exists(), "released at the end");
    // A stale lock (its pid is gone) is taken over.
    write_stale_lock(&out.join("locks/hopper-ppo-s2"));
    assert_eq!(status_json(&file, &out)[1]["state"], "pending", "a stale lock does not count as running");
    let o = sweep(&["exec", "--run", "hopper-ppo-s2"], &file, &out);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(status_json(&file, &out)[1]["state"], "done");
    let o = sweep(&["exec", "--run", "hopper-ppo-s9"], &file, &out);
    assert!(text(&o).contains("has no run \"hopper-ppo-s9\""), "{}", text(&o));
}

#[test]
fn a_failed_run_is_reported_with_its_error_and_retried_on_request() {
    let dir = tmp("failed");
    // lr = 1e12 makes the policy's outputs non-finite within a few iterations.
    let file = experiment(&dir, "failed", "[algo.ppo]\nlr = 1e12\n");
    let out = dir.join("out");
    let o = sweep(&["run", "--jobs", "2"], &file, &out);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("hopper-ppo-s1 FAILED") && text(&o).contains("2 runs failed"), "{}", text(&o));
    let rows = status_json(&file, &out);
    assert_eq!(rows[0]["state"], "failed");
    assert!(rows[0]["error"].as_str().unwrap().contains("non-finite"), "{}", rows[0]);
    assert_eq!(rows[2]["state"], "done");
    let o = sweep(&["run"], &file, &out);
    assert!(text(&o).contains("2 failed (skipped; --retry-failed to retry), 0 to run"), "{}", text(&o));
    let o = sweep(&["run", "--retry-failed"], &file, &out);
    assert!(text(&o).contains("2 to run"), "{}", text(&o));
}

#[test]
fn the_slurm_array_script_has_one_task_per_unfinished_run() {
    let dir = tmp("dry");
    let file = experiment(&dir, "dry", "");
    let out = dir.join("out");
    let o = sweep(&["exec", "--run", "hopper-ppo-s2"], &file, &out);
    assert!(o.status.success(), "{}", text(&o));
    let o = sweep(&["slurm", "--dry-run", "--time", "01:00:00", "--max-parallel", "2", "--partition", "cpu"], &file, &out);
    assert!(o.status.success(), "{}", text(&o));
    let script = String::from_utf8_lossy(&o.stdout).to_string();
    assert_eq!(script, std::fs::read_to_string(out.join("dry/slurm/array.sbatch")).unwrap());
    for line in [
        "#SBATCH --array=0-2%2",
        "#SBATCH --time=01:00:00",
        "#SBATCH --partition=cpu",
        "#SBATCH --signal=B:USR1@120",
        "#SBATCH --requeue",
        "#SBATCH --open-mode=append",
        "#SBATCH --cpus-per-task=1",
        "RUN=${RUNS[$SLURM_ARRAY_TASK_ID]}",
    ] {
        assert!(script.contains(line), "{line} missing:\n{script}");
    }
    let runs: Vec<&str> = script.lines().skip_while(|l| *l != "RUNS=(").skip(1).take_while(|l| *l != ")").map(str::trim).collect();
    assert_eq!(runs, ["hopper-ppo-s1", "hopper-tdeoc-s1", "hopper-tdeoc-s2"], "the finished run is left out");
    let exec = script.lines().find(|l| l.starts_with("exec ")).unwrap();
    assert!(exec.contains("sweep exec") && exec.contains("dry/experiment.toml") && exec.contains("--run \"$RUN\""), "{exec}");
    let o = sweep(&["slurm", "--dry-run", "--time", "1 hour"], &file, &out);
    assert!(!o.status.success() && text(&o).contains("\"1 hour\" is not a valid value"), "{}", text(&o));
    // The experiment file's errors come before anything is written.
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"bad\"\ntasks = [\"hopper\"]\nalgos = [\"ppo\"]\nseeds = [1]\nsteps = 10\n[settings]\ntau = 0.3\n")
        .unwrap();
    let o = sweep(&["run"], &bad, &out);
    assert!(text(&o).contains("run hopper-ppo-s1") && text(&o).contains("line 7"), "{}", text(&o));
    assert!(!out.join("bad").exists(), "nothing made for a bad file");
}
