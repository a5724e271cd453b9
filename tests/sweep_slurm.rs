//! `sweep slurm` on a real Slurm (scripts/slurm-local): a small sweep submitted as a job array,
//! one task pre-empted with `scancel -b -s USR1` mid-run. Every run finishes; the pre-empted one
//! checkpointed, requeued itself (`SLURM_RESTART_COUNT` = 1 in the provenance of its second log
//! part), resumed, and its metrics equal those of the same run made without Slurm; the others
//! were not requeued. `sweep status` shows the Slurm states.
mod slurm_fixture;

use deoc::log::{read_run, IterationMetrics, RunRecord};
use serde_json::Value;
use slurm_fixture::start_or_skip;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn deterministic(r: &RunRecord) -> Vec<IterationMetrics> {
    r.iterations.iter().map(|m| IterationMetrics { wall_time_s: 0.0, env_steps_per_s: 0.0, update_s: 0.0, rollout_s: 0.0, ..m.clone() }).collect()
}

fn run_record(run_dir: &Path) -> RunRecord {
    let first = std::fs::read_dir(run_dir).unwrap().map(|e| e.unwrap().path()).find(|p| p.to_string_lossy().ends_with("Z.mcap")).expect("a log");
    read_run(&first).unwrap()
}

fn progress_iteration(run_dir: &Path) -> u64 {
    std::fs::read(run_dir.join("progress.json")).ok().and_then(|b| serde_json::from_slice::<Value>(&b).ok()).and_then(|v| v["iteration"].as_u64()).unwrap_or(0)
}

#[test]
fn a_preempted_array_task_checkpoints_requeues_and_resumes_to_the_same_run() {
    let Some(slurm) = start_or_skip() else { return };
    let dir: PathBuf = slurm.work_dir();
    let file = dir.join("preempt.toml");
    std::fs::write(&file, "name = \"preempt\"\ntasks = [\"hopper\"]\nalgos = [\"ppo\", \"tdeoc\"]\nseeds = [3]\nsteps = 20480\ncheckpoint_every = 4\n[settings]\nsteps_per_iteration = 512\nepochs = 2\n").unwrap();
    let exe = env!("CARGO_BIN_EXE_mujoco-train");
    // The same runs without Slurm.
    let reference = dir.join("reference");
    let o = Command::new(exe).args(["sweep", "run"]).arg(&file).args(["--jobs", "2", "--out"]).arg(&reference).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let out = dir.join("out");
    let job: u64 = slurm.run(exe, &["sweep", "slurm", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--signal-margin", "60"]).trim().parse().expect("prints the job id");
    let victim = out.join("preempt/hopper-tdeoc-s3");
    let start = Instant::now();
    while progress_iteration(&victim) < 6 {
        assert!(start.elapsed() < Duration::from_secs(90), "the array task never got going: {:?}\n{}", slurm.tasks(job), slurm.log_tails());
        std::thread::sleep(Duration::from_millis(20));
    }
    slurm.run("scancel", &["-b", "-s", "USR1", &format!("{job}_1")]);
    let tasks = slurm.wait_done(job, Duration::from_secs(120));
    assert!(tasks.iter().all(|t| t.state == "COMPLETED"), "{tasks:#?}");
    assert_eq!(tasks.iter().map(|t| (t.array_task_id, t.restarts)).collect::<Vec<_>>(), [(Some(0), 0), (Some(1), 1)], "only the pre-empted task was requeued");

    let resumed = run_record(&victim);
    assert_eq!(resumed.parts.len(), 2, "one part per process");
    let second = resumed.parts[1].provenance.as_ref().unwrap();
    assert_eq!(second.slurm["slurm_restart_count"], "1");
    assert_eq!(second.slurm["slurm_array_job_id"], job.to_string());
    assert_eq!(second.slurm["slurm_array_task_id"], "1");
    assert_eq!(resumed.parts[0].provenance.as_ref().unwrap().slurm["slurm_restart_count"], "0");
    assert!(resumed.events.iter().any(|e| e.kind == "interrupted" && e.message.contains("SIGUSR1")), "{:?}", resumed.events);
    let same = run_record(&reference.join("preempt/hopper-tdeoc-s3"));
    assert_eq!(deterministic(&resumed), deterministic(&same), "pre-empted and resumed = uninterrupted");
    assert_eq!(resumed.episodes, same.episodes);
    let untouched = run_record(&out.join("preempt/hopper-ppo-s3"));
    assert_eq!(deterministic(&untouched), deterministic(&run_record(&reference.join("preempt/hopper-ppo-s3"))));

    let status = slurm.run(exe, &["sweep", "status", out.join("preempt").to_str().unwrap(), "--json"]);
    let rows: Vec<Value> = serde_json::from_str::<Value>(&status).unwrap().as_array().unwrap().clone();
    for (row, index) in rows.iter().zip([0, 1]) {
        assert_eq!(row["state"], "done", "{row}");
        assert_eq!(row["slurm"]["job"], format!("{job}_{index}"));
        assert_eq!(row["slurm"]["state"], "COMPLETED");
    }
    assert_eq!(rows[1]["slurm"]["restarts"], 1);
    // Nothing left to submit.
    let o = slurm.command(exe).args(["sweep", "slurm"]).arg(&file).arg("--out").arg(&out).output().unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing to submit"), "{}", String::from_utf8_lossy(&o.stderr));
}
