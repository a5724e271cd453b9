//! Facts about a real Slurm (22.05, `scripts/slurm-local`) that `sweep slurm` relies on, pinned
//! with plain batch scripts: array tasks and their ids, pre-emption by `scancel -b -s USR1` and
//! self-requeue, an outside `scontrol requeue`, and `--signal=B:USR1@N` reaching an `exec`'d
//! program. The pre-empted program is this test binary itself (the ignored test
//! `preemptible_task`, run by the job with `exec`), so it handles signals the way a Rust binary does.
//! Each test starts its own cluster (own ports and folder), so they run in parallel.

mod slurm_fixture;

use slurm_fixture::{start_or_skip, LocalSlurm, TaskState};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

const LOG_VAR: &str = "DEOC_SLURM_HELPER_LOG";
const SECONDS_VAR: &str = "DEOC_SLURM_HELPER_SECONDS";
const ON_USR1_VAR: &str = "DEOC_SLURM_HELPER_ON_USR1";
/// Exit code of the helper after SIGTERM (128 + 15, what a shell reports).
const EXIT_TERM: i32 = 143;

fn now() -> f64 {
    SystemTime::now().duration_since(UNIX_EPOCH).unwrap().as_secs_f64()
}

/// The program a job `exec`s (only when the job sets `DEOC_SLURM_HELPER_LOG`; otherwise a no-op):
/// appends `<unix time> <event> k=v…` lines to that file. Events: `start` (after the handlers are
/// installed), `cont`, `usr1`, `requeued rc=N|sigN` (after `scontrol requeue <array>_<task>`, when
/// `DEOC_SLURM_HELPER_ON_USR1=requeue`), `exit-on-usr1` (when it is `exit`), `term` (then exit 143),
/// `done` (after `DEOC_SLURM_HELPER_SECONDS` without a stop).
#[test]
#[ignore = "run by the Slurm tests' batch jobs"]
fn preemptible_task() {
    let Some(log_path) = std::env::var_os(LOG_VAR) else { return };
    let seconds: f64 = std::env::var(SECONDS_VAR).ok().and_then(|s| s.parse().ok()).unwrap_or(5.0);
    let on_usr1 = std::env::var(ON_USR1_VAR).unwrap_or_else(|_| "requeue".into());
    let flag = |sig| {
        let f = Arc::new(AtomicBool::new(false));
        signal_hook::flag::register(sig, Arc::clone(&f)).expect("install signal handler");
        f
    };
    let (usr1, term, cont) = (flag(signal_hook::consts::SIGUSR1), flag(signal_hook::consts::SIGTERM), flag(signal_hook::consts::SIGCONT));
    let log = |line: &str| {
        use std::io::Write;
        let mut f = std::fs::OpenOptions::new().create(true).append(true).open(&log_path).expect("open helper log");
        writeln!(f, "{:.3} {line}", now()).expect("write helper log");
        f.sync_all().ok();
    };
    let var = |k: &str| std::env::var(k).unwrap_or_else(|_| "unset".into());
    let start_line = format!(
        "start task={} job={} array={} restart={} node={}",
        var("SLURM_ARRAY_TASK_ID"),
        var("SLURM_JOB_ID"),
        var("SLURM_ARRAY_JOB_ID"),
        var("SLURM_RESTART_COUNT"),
        var("SLURMD_NODENAME")
    );
    println!("stdout: {start_line}");
    log(&start_line);
    let deadline = Instant::now() + Duration::from_secs_f64(seconds);
    loop {
        if cont.swap(false, Ordering::SeqCst) {
            log("cont");
        }
        if usr1.swap(false, Ordering::SeqCst) {
            log("usr1");
            if on_usr1 == "exit" {
                log("exit-on-usr1");
                std::process::exit(0);
            }
            // what `mujoco-train` does: checkpoint (here: nothing), then requeue this array task only
            let target = format!("{}_{}", var("SLURM_ARRAY_JOB_ID"), var("SLURM_ARRAY_TASK_ID"));
            // `rc=sig15`: the requeue's own SIGTERM reached `scontrol` before it exited (Slurm signals every process of the job)
            let rc = match std::process::Command::new("scontrol").args(["requeue", &target]).status() {
                Ok(s) => s
                    .code()
                    .map_or_else(|| format!("sig{}", std::os::unix::process::ExitStatusExt::signal(&s).unwrap_or(-1)), |c| c.to_string()),
                Err(e) => format!("spawn-error:{e}"),
            };
            log(&format!("requeued rc={rc}"));
        }
        if term.load(Ordering::SeqCst) {
            log("term");
            std::process::exit(EXIT_TERM);
        }
        if Instant::now() > deadline {
            log("done");
            std::process::exit(0);
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// One line of the helper's log.
#[derive(Debug, Clone)]
struct Event {
    t: f64,
    name: String,
    fields: HashMap<String, String>,
}

fn events(path: &Path) -> Vec<Event> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.lines()
        .map(|line| {
            let mut parts = line.split_whitespace();
            let t = parts.next().and_then(|t| t.parse().ok()).unwrap_or_else(|| panic!("bad helper line {line:?}"));
            let name = parts.next().unwrap_or_else(|| panic!("bad helper line {line:?}")).to_string();
            let fields = parts.filter_map(|kv| kv.split_once('=')).map(|(k, v)| (k.to_string(), v.to_string())).collect();
            Event { t, name, fields }
        })
        .collect()
}

fn names(events: &[Event]) -> Vec<&str> {
    events.iter().filter(|e| e.name != "cont").map(|e| e.name.as_str()).collect()
}

fn find<'a>(events: &'a [Event], name: &str, nth: usize) -> &'a Event {
    events.iter().filter(|e| e.name == name).nth(nth).unwrap_or_else(|| panic!("no {name} #{nth} in {events:#?}"))
}

/// A batch script that `exec`s this test binary as the helper, logging to `work/<log_stem>_<task>.log`.
fn helper_script(slurm: &LocalSlurm, name: &str, seconds: f64, on_usr1: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let work = slurm.work_dir();
    slurm.write_script(
        name,
        &format!(
            "#!/bin/bash\nexport {LOG_VAR}={}/{name}_${{SLURM_ARRAY_TASK_ID:-plain}}.log\nexport {SECONDS_VAR}={seconds}\nexport {ON_USR1_VAR}={on_usr1}\nexec {} --exact preemptible_task --ignored --nocapture --test-threads=1\n",
            work.display(),
            exe.display()
        ),
    )
}

fn task(tasks: &[TaskState], id: u32) -> &TaskState {
    tasks.iter().find(|t| t.array_task_id == Some(id)).unwrap_or_else(|| panic!("no array task {id} in {tasks:#?}"))
}

/// Waits until the helper's log at `path` has its `nth` (0-based) `start` line: its handlers are installed.
fn wait_started(slurm: &LocalSlurm, job: u64, path: &Path, nth: usize, timeout: Duration) -> Vec<Event> {
    let t0 = Instant::now();
    loop {
        let ev = events(path);
        if ev.iter().filter(|e| e.name == "start").count() > nth {
            return ev;
        }
        assert!(
            t0.elapsed() < timeout,
            "{} has no start #{nth} after {timeout:?}; squeue: {:#?}\n{}",
            path.display(),
            slurm.tasks(job),
            slurm.log_tails()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn array_tasks_run_to_completion_and_see_their_ids() {
    let t0 = Instant::now();
    let Some(slurm) = start_or_skip() else { return };
    let started = t0.elapsed();
    let script = slurm.write_script(
        "env.sh",
        "#!/bin/bash\necho \"task=$SLURM_ARRAY_TASK_ID job=$SLURM_JOB_ID array=$SLURM_ARRAY_JOB_ID count=$SLURM_ARRAY_TASK_COUNT restart=${SLURM_RESTART_COUNT-unset} node=$SLURMD_NODENAME\"\n",
    );
    let job = slurm.sbatch(&script, &["--array=0-3", "--output=%A_%a.out"]);
    let tasks = slurm.wait_done(job, Duration::from_secs(30));
    let done = t0.elapsed();

    assert_eq!(tasks.len(), 4, "{tasks:#?}");
    for (i, t) in tasks.iter().enumerate() {
        assert_eq!(t.array_task_id, Some(i as u32));
        assert_eq!(t.array_job_id, job);
        assert_eq!((t.state.as_str(), t.restarts), ("COMPLETED", 0), "{t:?}");
        let out = std::fs::read_to_string(slurm.work_dir().join(format!("{job}_{i}.out"))).expect("task output file");
        assert_eq!(out.trim(), format!("task={i} job={} array={job} count=4 restart=unset node=localhost", t.job_id));
    }
    // The pitfall behind `scontrol requeue ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}`: the LAST
    // task's SLURM_JOB_ID is the array's id, so `scontrol requeue $SLURM_JOB_ID` there would name the whole array.
    assert_eq!(task(&tasks, 3).job_id, job);
    assert!(tasks[..3].iter().all(|t| t.job_id != job), "{tasks:#?}");
    // sacct -c knows raw ids only: one COMPLETED record per task, under the ids squeue reported.
    let mut records = slurm.jobcomp();
    records.sort_by_key(|r| r.job_id);
    let mut ids: Vec<u64> = tasks.iter().map(|t| t.job_id).collect();
    ids.sort();
    assert_eq!(records.iter().map(|r| r.job_id).collect::<Vec<_>>(), ids, "{records:#?}");
    assert!(records.iter().all(|r| r.state == "COMPLETED" && r.exit_code == "0:0"), "{records:#?}");
    println!("slurm up in {started:.2?}; 4-task array submitted and finished {:.2?} later", done - started);
}

#[test]
fn array_throttle_runs_at_most_p_tasks_at_once() {
    // `sweep slurm --max-parallel 2` maps to `--array=0-3%2`
    let Some(slurm) = start_or_skip() else { return };
    let script = slurm.write_script("sleep.sh", "#!/bin/bash\nsleep 2\n");
    let job = slurm.sbatch(&script, &["--array=0-3%2", "--output=/dev/null"]);
    let most = std::cell::Cell::new(0);
    let tasks = slurm.wait_for(job, Duration::from_secs(40), "finished", |tasks| {
        most.set(most.get().max(tasks.iter().filter(|t| t.state == "RUNNING").count()));
        !tasks.is_empty() && tasks.iter().all(|t| t.state == "COMPLETED")
    });
    assert_eq!(tasks.len(), 4);
    assert_eq!(most.get(), 2, "at most 2 of the 4 tasks may run at once, and 2 should");
}

#[test]
fn usr1_preemption_requeues_only_that_task_which_restarts_with_restart_count_1() {
    let t0 = Instant::now();
    let Some(slurm) = start_or_skip() else { return };
    let script = helper_script(&slurm, "pre", 6.0, "requeue");
    let job = slurm.sbatch(&script, &["--array=0-2", "--requeue", "--output=%A_%a.out"]);
    // and a plain job whose output is opened in append mode, requeued from outside too
    let plain = slurm.sbatch(&script, &["--requeue", "--open-mode=append", "--output=%j.out"]);
    let log = |i: u32| slurm.work_dir().join(format!("pre_{i}.log"));
    let plain_log = slurm.work_dir().join("pre_plain.log");
    for i in 0..3 {
        wait_started(&slurm, job, &log(i), 0, Duration::from_secs(30));
    }
    wait_started(&slurm, plain, &plain_log, 0, Duration::from_secs(30));
    // task 1: pre-empted the way `sweep slurm` expects, USR1 to the batch shell (= the exec'd program)
    let usr1_sent = now();
    slurm.run("scancel", &["-b", "-s", "USR1", &format!("{job}_1")]);
    // task 2: requeued from outside (an admin, a pre-emption without a signal): no USR1, only SIGTERM
    let requeue_sent = now();
    slurm.run("scontrol", &["requeue", &format!("{job}_2")]);
    slurm.run("scontrol", &["requeue", &plain.to_string()]);
    let tasks = slurm.wait_done(job, Duration::from_secs(60));
    let plain_state = slurm.wait_done(plain, Duration::from_secs(30));
    let total = t0.elapsed();

    let (e0, e1, e2) = (events(&log(0)), events(&log(1)), events(&log(2)));
    // task 0 ran once, untouched by its neighbours' requeues
    assert_eq!(names(&e0), ["start", "done"], "{e0:#?}");
    assert_eq!(e0[0].fields["restart"], "unset");
    assert_eq!((task(&tasks, 0).state.as_str(), task(&tasks, 0).restarts), ("COMPLETED", 0));
    // task 1: usr1 -> requeue of itself succeeds -> SIGTERM -> restart with SLURM_RESTART_COUNT=1 -> done
    assert_eq!(names(&e1), ["start", "usr1", "requeued", "term", "start", "done"], "{e1:#?}");
    let requeue_rc = find(&e1, "requeued", 0).fields["rc"].as_str();
    assert!(
        requeue_rc == "0" || requeue_rc == "sig15",
        "scontrol requeue ended with {requeue_rc} (wanted 0, or killed by the requeue's SIGTERM)"
    );
    assert_eq!(find(&e1, "start", 0).fields["restart"], "unset");
    assert_eq!(find(&e1, "start", 1).fields["restart"], "1");
    assert_eq!(find(&e1, "start", 1).fields["job"], find(&e1, "start", 0).fields["job"], "a requeued task keeps its job id");
    let usr1_delay = find(&e1, "usr1", 0).t - usr1_sent;
    let term_after_requeue = find(&e1, "term", 0).t - find(&e1, "requeued", 0).t;
    let restart_wait_1 = find(&e1, "start", 1).t - find(&e1, "term", 0).t;
    assert!(usr1_delay < 3.0, "USR1 took {usr1_delay:.2} s to arrive");
    assert!(term_after_requeue < 3.0, "SIGTERM came {term_after_requeue:.2} s after the requeue");
    // AuthInfo=cred_expire=10: eligible again after 11 s; sched_interval=2 starts it within ≈2 s
    assert!((10.0..20.0).contains(&restart_wait_1), "requeued task restarted {restart_wait_1:.1} s after its SIGTERM");
    // task 2: an outside `scontrol requeue` sends SIGTERM (never USR1), restart count 1 too
    assert_eq!(names(&e2), ["start", "term", "start", "done"], "{e2:#?}");
    assert_eq!(find(&e2, "start", 1).fields["restart"], "1");
    let term_delay_2 = find(&e2, "term", 0).t - requeue_sent;
    let restart_wait_2 = find(&e2, "start", 1).t - find(&e2, "term", 0).t;
    assert!(term_delay_2 < 3.0, "outside requeue: SIGTERM after {term_delay_2:.2} s");
    assert!((10.0..20.0).contains(&restart_wait_2), "outside requeue: restarted {restart_wait_2:.1} s after its SIGTERM");
    for i in [1, 2] {
        let t = task(&tasks, i);
        assert_eq!((t.state.as_str(), t.restarts), ("COMPLETED", 1), "{t:?}");
        // jobcomp: the requeue writes a record (state PENDING), the end another
        let records = slurm.jobcomp_of(t.job_id);
        assert_eq!(records.iter().map(|r| r.state.as_str()).collect::<Vec<_>>(), ["PENDING", "COMPLETED"], "task {i}: {records:#?}");
    }
    assert_eq!(slurm.jobcomp_of(task(&tasks, 0).job_id).len(), 1);
    // The output file of a requeued task is truncated on restart (JobFileAppend=0, the default):
    // only the second run's line is left, so per-run logs must not live only in Slurm's stdout.
    let out1 = std::fs::read_to_string(slurm.work_dir().join(format!("{job}_1.out"))).expect("task 1 output");
    let starts: Vec<&str> = out1.match_indices("stdout: start").map(|(i, _)| out1[i..].lines().next().unwrap()).collect();
    assert_eq!(starts.len(), 1, "{out1}");
    assert!(starts[0].ends_with("restart=1 node=localhost"), "{out1}");
    // With --open-mode=append both runs' output stays, with Slurm's note of the requeue between.
    assert_eq!(names(&events(&plain_log)), ["start", "term", "start", "done"]);
    assert_eq!((plain_state[0].state.as_str(), plain_state[0].restarts, plain_state[0].array_task_id), ("COMPLETED", 1, None));
    let out_plain = std::fs::read_to_string(slurm.work_dir().join(format!("{plain}.out"))).expect("plain job output");
    let first = out_plain.find("restart=unset").unwrap_or_else(|| panic!("first run's output lost:\n{out_plain}"));
    let note = out_plain.find("DUE TO JOB REQUEUE").unwrap_or_else(|| panic!("no requeue note:\n{out_plain}"));
    let second = out_plain.find("restart=1").unwrap_or_else(|| panic!("second run's output missing:\n{out_plain}"));
    assert!(first < note && note < second, "{out_plain}");
    println!(
        "USR1 arrived {:.3} s after scancel; SIGTERM {:.3} s after the self-requeue; restart {restart_wait_1:.1} s after SIGTERM \
         (outside requeue: SIGTERM after {term_delay_2:.3} s, restart {restart_wait_2:.1} s later); test took {total:.1?}",
        usr1_delay, term_after_requeue
    );
}

#[test]
fn usr1_without_a_handler_kills_the_task_and_it_is_not_requeued() {
    // why `mujoco-train` installs its handlers before anything else: USR1's default action ends the process
    let Some(slurm) = start_or_skip() else { return };
    let script = slurm.write_script("nohandler.sh", "#!/bin/bash\necho started\nexec sleep 60\n");
    let job = slurm.sbatch(&script, &["--requeue", "--output=%j.out"]);
    slurm.wait_for(job, Duration::from_secs(30), "running", |t| t.first().is_some_and(|t| t.state == "RUNNING"));
    let out = slurm.work_dir().join(format!("{job}.out"));
    let t0 = Instant::now();
    while std::fs::read_to_string(&out).map(|s| !s.contains("started")).unwrap_or(true) {
        assert!(t0.elapsed() < Duration::from_secs(10), "the job did not start its script");
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(200)); // let `exec sleep` replace the shell
    slurm.run("scancel", &["-b", "-s", "USR1", &job.to_string()]);
    let tasks = slurm.wait_done(job, Duration::from_secs(20));
    assert_eq!((tasks[0].state.as_str(), tasks[0].restarts), ("FAILED", 0), "{tasks:#?}");
    let records = slurm.jobcomp_of(job);
    assert_eq!(records.len(), 1, "{records:#?}");
    assert_eq!((records[0].state.as_str(), records[0].exit_code.as_str()), ("FAILED", "0:10"), "killed by signal 10 (USR1)");
}

#[test]
fn signal_b_usr1_reaches_the_execd_program_before_the_time_limit() {
    let t0 = Instant::now();
    let Some(slurm) = start_or_skip() else { return };
    // --time is in whole minutes (--time=0:20 becomes 1:00); ask for USR1 10 s before the limit
    let script = helper_script(&slurm, "sig", 120.0, "exit");
    let job = slurm.sbatch(&script, &["--time=1", "--signal=B:USR1@10", "--output=%j.out"]);
    let tasks = slurm.wait_done(job, Duration::from_secs(90));
    let total = t0.elapsed();
    let ev = events(&slurm.work_dir().join("sig_plain.log"));
    assert_eq!(names(&ev), ["start", "usr1", "exit-on-usr1"], "{ev:#?}");
    let after_start = find(&ev, "usr1", 0).t - find(&ev, "start", 0).t;
    // Slurm checks time limits every 30 s and sends the signal up to 60 s EARLY (sbatch(1)),
    // never late: it came at least 10 s before the 60 s limit.
    assert!(after_start <= 50.0, "USR1 came {after_start:.1} s after the start of a 60 s job (asked: 10 s before the end)");
    assert_eq!((tasks[0].state.as_str(), tasks[0].restarts), ("COMPLETED", 0), "{tasks:#?}");
    let cont = ev.iter().any(|e| e.name == "cont");
    println!("--time=1 --signal=B:USR1@10: USR1 {after_start:.1} s after the start ({:.1} s before the limit), SIGCONT seen: {cont}; test took {total:.1?}", 60.0 - after_start);
}

#[test]
fn slurm_local_up_down_status_are_idempotent_and_stop_only_their_own_daemons() {
    // Two clusters side by side; `up` twice keeps the daemons; `down` of A leaves B running.
    let Some(b) = start_or_skip() else { return };
    let dir = slurm_fixture::fresh_dir();
    let up = slurm_fixture::slurm_local("up", &dir, &["--cpus", "2"]);
    assert!(up.status.success(), "{}", slurm_fixture::output_text(&up));
    let dir = dir.canonicalize().unwrap();
    let line = format!("export SLURM_CONF={}/etc/slurm.conf\n", dir.display());
    assert_eq!(String::from_utf8_lossy(&up.stdout), line, "stdout must be exactly the line to eval");
    let pids = |d: &Path| -> Vec<u32> {
        ["slurmctld", "slurmd"]
            .iter()
            .map(|n| std::fs::read_to_string(d.join(format!("run/{n}.pid"))).unwrap().trim().parse().unwrap())
            .collect()
    };
    let first = pids(&dir);
    assert!(first.iter().all(|&p| slurm_fixture::pid_alive(p)), "{first:?}");
    for (pid, name) in first.iter().zip(["slurmctld", "slurmd"]) {
        assert_eq!(std::fs::read_to_string(format!("/proc/{pid}/comm")).unwrap().trim(), name);
    }

    let again = slurm_fixture::slurm_local("up", &dir, &["--cpus", "2"]);
    assert!(again.status.success(), "{}", slurm_fixture::output_text(&again));
    assert_eq!(String::from_utf8_lossy(&again.stdout), line);
    assert_eq!(pids(&dir), first, "a second `up` must not restart the daemons");
    let status = slurm_fixture::slurm_local("status", &dir, &[]);
    let text = String::from_utf8_lossy(&status.stdout);
    assert!(
        status.status.success() && text.contains(&format!("slurmctld: running (pid {})", first[0])) && text.contains("node:      idle"),
        "{text}"
    );

    let down = slurm_fixture::slurm_local("down", &dir, &[]);
    assert!(down.status.success(), "{}", slurm_fixture::output_text(&down));
    assert!(first.iter().all(|&p| !slurm_fixture::pid_alive(p)), "daemons {first:?} still alive after down");
    let down_again = slurm_fixture::slurm_local("down", &dir, &[]);
    assert!(down_again.status.success(), "{}", slurm_fixture::output_text(&down_again));
    let status = slurm_fixture::slurm_local("status", &dir, &[]);
    assert_eq!(status.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&status.stdout).contains("slurmctld: not running"));

    // the other cluster was not touched
    let b_pids = [b.daemon_pid("slurmctld").unwrap(), b.daemon_pid("slurmd").unwrap()];
    assert!(b_pids.iter().all(|&p| slurm_fixture::pid_alive(p)), "{b_pids:?}");
    assert_eq!(b.run("sinfo", &["-h", "-o", "%T"]).trim(), "idle");
    std::fs::remove_dir_all(&dir).unwrap();

    // a folder slurm-local did not make is refused, not wiped
    let foreign = slurm_fixture::fresh_dir();
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("precious"), "x").unwrap();
    let refused = slurm_fixture::slurm_local("up", &foreign, &[]);
    assert_eq!(refused.status.code(), Some(2), "{}", slurm_fixture::output_text(&refused));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("not made by slurm-local"));
    assert!(foreign.join("precious").exists());
    std::fs::remove_dir_all(&foreign).unwrap();
}
