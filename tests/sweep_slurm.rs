//! `sweep slurm` on a real Slurm (scripts/slurm-local): a small sweep submitted as a job array,
//! one task pre-empted with `scancel -b -s USR1` mid-run. Every run finishes; the pre-empted one
//! checkpointed, requeued itself (`SLURM_RESTART_COUNT` = 1 in the provenance of its second log
//! part), resumed, and its metrics equal those of the same run made without Slurm; the others
//! were not requeued. `sweep status` shows the Slurm states.
mod slurm_fixture;
mod sweep_fixture;

use serde_json::Value;
use slurm_fixture::start_or_skip;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use sweep_fixture::{assert_same_run, deterministic, progress_iteration, run_record, sweep, text};

#[test]
fn a_preempted_array_task_checkpoints_requeues_and_resumes_to_the_same_run() {
    let Some(slurm) = start_or_skip() else { return };
    let dir: PathBuf = slurm.work_dir();
    // Hopper, ppo and tdeoc, seed 3, 40 iterations of 512 steps.
    let file = sweep_fixture::experiment(&dir, "preempt", "3", 20480, "");
    let exe = env!("CARGO_BIN_EXE_mujoco-train");
    // The same runs without Slurm.
    let reference = dir.join("reference");
    let o = sweep(&["run", "--jobs", "2"], &file, &reference);
    assert!(o.status.success(), "{}", text(&o));

    let out = dir.join("out");
    let job: u64 = slurm
        .run(exe, &["sweep", "slurm", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--signal-margin", "60"])
        .trim()
        .parse()
        .expect("prints the job id");
    let victim = out.join("preempt/hopper-tdeoc-s3");
    let start = Instant::now();
    while progress_iteration(&victim) < 6 {
        assert!(start.elapsed() < Duration::from_secs(90), "the array task never got going: {:?}\n{}", slurm.tasks(job), slurm.log_tails());
        std::thread::sleep(Duration::from_millis(20));
    }
    slurm.run("scancel", &["-b", "-s", "USR1", &format!("{job}_1")]);
    let tasks = slurm.wait_done(job, Duration::from_secs(120));
    assert!(tasks.iter().all(|t| t.state == "COMPLETED"), "{tasks:#?}");
    assert_eq!(
        tasks.iter().map(|t| (t.array_task_id, t.restarts)).collect::<Vec<_>>(),
        [(Some(0), 0), (Some(1), 1)],
        "only the pre-empted task was requeued"
    );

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
    // The task that was not pre-empted: metrics (and episodes) as without Slurm.
    assert_same_run(&reference.join("preempt/hopper-ppo-s3"), &out.join("preempt/hopper-ppo-s3"));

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
