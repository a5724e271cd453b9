//! A local sweep under faults, with the real binary and real processes: a sweep killed with
//! SIGKILL takes its runs down with it (each checkpoints and exits 75) and they resume
//! bit-identically; three sweeps racing on one folder (over stale locks) run every run once and
//! none says "failed"; a lock whose pid a live foreign process has now (one named
//! `mujoco-train` too) is stale and taken over; a full disk (a real 1 MiB tmpfs) stops runs resumably without stray
//! temporary files, and after space is freed they end bit-identical; hostile grid values and
//! description text stay in their own folders and out of the HTML report and the Slurm script.
//! The tests run one at a time: they time processes on a shared 2-core machine.
mod sweep_fixture;

use deoc::checkpoint;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Mutex, MutexGuard, OnceLock};
use std::time::Duration;
use sweep_fixture::{
    assert_same_run, bin, files_ending, progress_iteration, run_record, status_json, sweep, text, tmp, wait_until, write_stale_lock,
};

const RUNS: [&str; 2] = ["hopper-ppo-s1", "hopper-tdeoc-s1"];
/// Iterations of every run (512 steps each): long enough to be killed mid-run.
const ITERATIONS: u64 = 48;

fn serial() -> MutexGuard<'static, ()> {
    static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

/// The experiment every fault test runs (the same file in each test's folder).
fn faults_experiment(dir: &Path) -> PathBuf {
    sweep_fixture::experiment(dir, "faults", "1", ITERATIONS * 512, "")
}

/// A fault test's experiment file and `--out` folder, in a fresh `<tmp>/sweep_faults_<name>`.
fn case(name: &str) -> (PathBuf, PathBuf) {
    let dir = tmp(&format!("sweep_faults_{name}"));
    (faults_experiment(&dir), dir.join("out"))
}

/// `sweep run FILE --jobs 2 --out OUT`, started, its stdout and stderr to `output()`.
fn spawn_sweep(file: &Path, out: &Path, output: impl Fn() -> Stdio) -> Child {
    bin().args(["sweep", "run"]).arg(file).args(["--jobs", "2", "--out"]).arg(out).stdout(output()).stderr(output()).spawn().unwrap()
}

/// The sweep folder of the same runs made without faults (made once).
fn reference() -> &'static Path {
    static REFERENCE: OnceLock<PathBuf> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let dir = tmp("sweep_faults_reference");
        let o = sweep(&["run", "--jobs", "2"], &faults_experiment(&dir), &dir.join("out"));
        assert!(o.status.success(), "{}", text(&o));
        dir.join("out/faults")
    })
}

/// Whether `pid` is a live (non-zombie) process.
fn alive(pid: u64) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .is_ok_and(|s| s.rsplit_once(')').and_then(|(_, rest)| rest.split_whitespace().next()).is_some_and(|st| st != "Z" && st != "X"))
}

fn json_file(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

#[test]
fn a_sweep_killed_with_sigkill_stops_its_runs_and_they_resume_bit_identically() {
    let _one = serial();
    let reference = reference();
    let (file, out) = case("orphans");
    let mut sweep_process = spawn_sweep(&file, &out, Stdio::null);
    let run_dirs: Vec<PathBuf> = RUNS.iter().map(|r| out.join("faults").join(r)).collect();
    wait_until(Duration::from_secs(90), "both runs at iteration 3", || run_dirs.iter().all(|d| progress_iteration(d) >= 3));
    let pids: Vec<u64> = run_dirs.iter().map(|d| json_file(&d.join("run.lock"))["pid"].as_u64().unwrap()).collect();
    sweep_process.kill().unwrap(); // SIGKILL: no chance to pass anything on
    sweep_process.wait().unwrap();
    let took = wait_until(Duration::from_secs(10), "the orphaned runs stop", || pids.iter().all(|&p| !alive(p)));
    assert!(took < Duration::from_secs(5), "the runs took {took:?} to stop");
    for d in &run_dirs {
        let status = json_file(&d.join("status.json"));
        assert_eq!((status["state"].as_str(), status["exit_code"].as_i64()), (Some("interrupted"), Some(75)), "{status}");
        assert!(status["message"].as_str().unwrap().contains("death of its sweep"), "{status}");
        let iterations = status["iterations"].as_u64().unwrap();
        assert!((3..ITERATIONS).contains(&iterations), "stopped mid-run: {status}");
        let header = checkpoint::read_header_file(&checkpoint::checkpoint_path(d, &checkpoint::find_run_stem(d).unwrap())).unwrap();
        assert_eq!(header.iteration, iterations, "the checkpoint is of the last iteration done");
        assert!(!d.join("run.lock").exists(), "the lock is released");
        let events = run_record(d).events;
        assert!(events.iter().any(|e| e.kind == "interrupted" && e.message.contains("death of its sweep")), "{events:?}");
    }
    assert!(status_json(&file, &out).iter().all(|r| r["state"] == "resumable"), "not 'running elsewhere'");
    let o = sweep(&["run", "--jobs", "2"], &file, &out);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("0 running elsewhere") && text(&o).contains("2 to run"), "{}", text(&o));
    for (d, run) in run_dirs.iter().zip(RUNS) {
        assert_eq!(run_record(d).parts.len(), 2, "{run}: resumed once");
        assert_same_run(&reference.join(run), d);
    }
}

/// `F finished now, D done before, R running elsewhere, X failed` of a sweep's last line.
fn summary_counts(output: &str) -> [u64; 4] {
    let line = output.lines().rev().find_map(|l| l.strip_prefix("sweep faults: ")).unwrap_or_else(|| panic!("no summary line: {output}"));
    let n = |label: &str| {
        line.split(", ")
            .find_map(|part| part.strip_suffix(label))
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("{label} in {line}"))
    };
    [n(" finished now"), n(" done before"), n(" running elsewhere"), n(" failed")]
}

#[test]
fn racing_sweeps_run_every_run_once_and_none_says_failed() {
    let _one = serial();
    let reference = reference();
    let (file, out) = case("race");
    // Each run starts with a stale lock (a dead pid of this host), which the racers take over.
    for run in RUNS {
        write_stale_lock(&out.join("faults").join(run));
    }
    let racers: Vec<_> = (0..3).map(|_| spawn_sweep(&file, &out, Stdio::piped)).collect();
    let outputs: Vec<_> = racers.into_iter().map(|c| c.wait_with_output().unwrap()).collect();
    let mut finished = 0;
    let mut elsewhere = 0;
    for o in &outputs {
        let t = text(o);
        assert!(o.status.success(), "exit {:?}: {t}", o.status.code());
        assert!(!t.contains("FAILED") && !t.contains("runs failed"), "{t}");
        let [f, d, r, x] = summary_counts(&t);
        assert_eq!((f + d + r, x), (2, 0), "every run is finished, done or running elsewhere: {t}");
        finished += f;
        elsewhere += r;
    }
    assert!(finished >= 2 && elsewhere >= 1, "finished {finished}, running elsewhere {elsewhere}");
    for run in RUNS {
        let d = out.join("faults").join(run);
        assert_eq!(run_record(&d).parts.len(), 1, "{run} ran once (one log part)");
        assert_same_run(&reference.join(run), &d);
    }
    assert!(status_json(&file, &out).iter().all(|r| r["state"] == "done"));
}

/// Field 22 of `/proc/<pid>/stat`: the process's start in clock ticks after boot.
fn start_ticks(pid: u32) -> u64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    stat.rsplit_once(')').unwrap().1.split_whitespace().nth(19).unwrap().parse().unwrap()
}

#[test]
fn a_lock_whose_pid_another_live_process_has_now_is_stale_even_if_that_process_is_mujoco_train() {
    use std::os::unix::process::CommandExt;
    let _one = serial();
    let reference = reference();
    let (file, out) = case("reused_pid");
    // A live foreign process that looks like the harness: what a run of another sweep is when,
    // after a restart, it gets the pid a lock names.
    let mut foreign = Command::new("sleep").arg0("mujoco-train").arg("600").spawn().unwrap();
    let pid = foreign.id();
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap().trim().to_string();
    let boot = std::fs::read_to_string("/proc/sys/kernel/random/boot_id").unwrap().trim().to_string();
    let lock = |run: &str, identity: &str| {
        let dir = out.join("faults").join(run);
        std::fs::create_dir_all(&dir).unwrap();
        let text = format!(r#"{{"pid": {pid}, "host": "{host}", "started_utc": "2026-01-01T00:00:00Z", "slurm_job_id": null{identity}}}"#);
        std::fs::write(dir.join("run.lock"), text).unwrap();
    };
    let states = || status_json(&file, &out).iter().map(|r| r["state"].as_str().unwrap().to_string()).collect::<Vec<_>>();
    // A lock of this very process (its boot and start) is live: the check is not merely "stale".
    lock(RUNS[0], &format!(r#", "boot_id": "{boot}", "start_ticks": {}"#, start_ticks(pid)));
    assert_eq!(states()[0], "running");
    // The pid is the same, the process is not: started later than the lock's writer (a reused
    // pid), or a lock of an older version naming a pid that runs no `sweep exec … --run` of it.
    lock(RUNS[0], &format!(r#", "boot_id": "{boot}", "start_ticks": {}"#, start_ticks(pid) - 1));
    lock(RUNS[1], "");
    assert_eq!(states(), ["pending", "pending"], "neither lock is live");
    let o = sweep(&["run", "--jobs", "2"], &file, &out);
    let t = text(&o);
    let _ = foreign.kill();
    let _ = foreign.wait();
    assert!(o.status.success(), "{t}");
    assert!(t.contains("0 running elsewhere") && t.contains("2 to run"), "{t}");
    for run in RUNS {
        assert_same_run(&reference.join(run), &out.join("faults").join(run));
    }
    assert!(status_json(&file, &out).iter().all(|r| r["state"] == "done"));
}

/// A tmpfs mounted on a folder, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    /// Mounts a tmpfs of `size` on `dir`; `None` (after printing `SKIPPED: …`) when this process
    /// may not, not being root. As root the mount must work.
    fn mount(dir: &Path, size: &str) -> Option<Tmpfs> {
        let status = std::fs::read_to_string("/proc/self/status").unwrap();
        let euid = status.lines().find_map(|l| l.strip_prefix("Uid:")).and_then(|ids| ids.split_whitespace().nth(1)).unwrap();
        if euid != "0" {
            println!("SKIPPED: mounting a tmpfs (a small full disk) needs root");
            return None;
        }
        let _ = Command::new("umount").arg(dir).stderr(Stdio::null()).status(); // left by an aborted run
        std::fs::create_dir_all(dir).unwrap();
        let mounted = Command::new("mount").args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"]).arg(dir).status().unwrap();
        assert!(mounted.success(), "mount -t tmpfs on {}: {mounted}", dir.display());
        Some(Tmpfs(dir.to_path_buf()))
    }
    fn resize(&self, size: &str) {
        assert!(Command::new("mount").args(["-o", &format!("remount,size={size}")]).arg(&self.0).status().unwrap().success());
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_full_disk_stops_runs_resumably_and_they_end_bit_identical_once_space_is_free() {
    let _one = serial();
    let reference = reference();
    let (file, out) = case("full");
    // 1 MiB: the runs' first checkpoints (≈ 0.12 and 0.25 MB, two kept each) do not all fit.
    let Some(disk) = Tmpfs::mount(&out, "1m") else { return };
    let o = sweep(&["run", "--jobs", "2"], &file, &out);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(75), "resumable, not failed: {t}");
    assert!(
        t.contains("the disk is full")
            && t.contains("No space left on device")
            && t.contains("they are resumable")
            && t.contains("partial files of the writes that failed are already removed")
            && t.contains("Free space, then run the same command again"),
        "{t}"
    );
    assert!(!t.contains("FAILED") && !t.contains("runs failed"), "{t}");
    assert_eq!(files_ending(&out, ".tmp"), Vec::<PathBuf>::new(), "no stray temporary files");
    let rows = status_json(&file, &out);
    assert!(rows.iter().all(|r| r["state"] == "resumable" || r["state"] == "done"), "{rows:?}");
    let stopped: Vec<&Value> = rows.iter().filter(|r| r["state"] == "resumable").collect();
    assert!(!stopped.is_empty() && stopped.iter().all(|r| r["error"].as_str().unwrap().contains("No space left on device")), "{rows:?}");
    for r in &stopped {
        let status = json_file(&out.join("faults").join(r["run"].as_str().unwrap()).join("status.json"));
        assert_eq!((status["state"].as_str(), status["exit_code"].as_i64()), (Some("no_space"), Some(74)), "{status}");
    }
    disk.resize("32m");
    let o = sweep(&["run", "--jobs", "2"], &file, &out);
    assert!(o.status.success(), "{}", text(&o));
    for run in RUNS {
        assert_same_run(&reference.join(run), &out.join("faults").join(run));
    }
}

#[test]
fn a_checkpoint_that_does_not_fit_leaves_no_temporary_file_and_the_last_checkpoint_whole() {
    let _one = serial();
    let run = reference().join(RUNS[1]);
    let stem = checkpoint::find_run_stem(&run).unwrap();
    let latest = checkpoint::checkpoint_path(&run, &stem);
    let loaded = checkpoint::load_latest(&run, &stem).unwrap();
    let bytes = std::fs::metadata(&latest).unwrap().len();
    let dir = tmp("sweep_faults_checkpoint").join("disk");
    // Room for one and a half checkpoints: the first save fits, the second's temporary file does not.
    let Some(_disk) = Tmpfs::mount(&dir, &(bytes * 3 / 2).to_string()) else { return };
    let first = checkpoint::save(&dir, &stem, &loaded.checkpoint).unwrap();
    let before = std::fs::read(&first).unwrap();
    assert_eq!(before.len() as u64, bytes, "as large as the run's own checkpoint");
    match checkpoint::save(&dir, &stem, &loaded.checkpoint) {
        Err(checkpoint::CheckpointError::Io { path, source }) => {
            assert_eq!(path, dir.join(format!("{stem}.ckpt.tmp")), "the error names the file that did not fit");
            assert_eq!(source.kind(), std::io::ErrorKind::StorageFull, "{source}");
        }
        other => panic!("expected a full disk: {other:?}"),
    }
    let left: Vec<String> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(left, [format!("{stem}.ckpt")], "the partial temporary file is gone at once");
    assert_eq!(std::fs::read(&first).unwrap(), before, "the last checkpoint is untouched");
    assert_eq!(checkpoint::load_latest(&dir, &stem).unwrap().fell_back, None, "and loads");
}

#[test]
fn hostile_names_and_text_stay_in_their_folders_and_out_of_html_and_shell() {
    let _one = serial();
    let dir = tmp("sweep_faults_hostile");
    let hopper = Path::new(env!("CARGO_MANIFEST_DIR")).join("mjcf/hopper.xml");
    std::fs::create_dir_all(dir.join("m")).unwrap();
    let models = ["m/hopper.xml", "m_hopper.xml", "<img src=x onerror=alert(1)>.xml", "$(touch PWNED) `touch PWNED`'\".xml"];
    for m in models {
        std::fs::copy(&hopper, dir.join(m)).unwrap();
    }
    let grid: Vec<String> = models.iter().map(|m| serde_json::to_string(m).unwrap()).collect();
    let description = "<script>alert(\"d\")</script> & $(touch PWNED)";
    std::fs::write(
        dir.join("hostile.toml"),
        format!(
            "name = \"hostile\"\ndescription = {}\ntasks = [\"hopper\"]\nalgos = [\"ppo\"]\nseeds = [1]\nsteps = 2048\n[settings]\nsteps_per_iteration = 512\nepochs = 1\n[grid]\nmodel = [{}]\n",
            serde_json::to_string(description).unwrap(),
            grid.join(", ")
        ),
    )
    .unwrap();
    // Relative model paths: every command runs in `dir`.
    let in_dir = |args: &[&str]| bin().current_dir(&dir).args(args).output().unwrap();
    let o = in_dir(&["sweep", "run", "hostile.toml", "--jobs", "2", "--out", "out"]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    // ETAs are sane (the collision once printed ETA 2275555555:33:19).
    for eta in t.split("ETA ").skip(1) {
        let hours: u64 = eta.split(':').next().unwrap().parse().unwrap_or_else(|_| panic!("ETA {eta}"));
        assert!(hours < 10, "ETA {eta}");
    }
    let sweep_dir = dir.join("out/hostile");
    let o = in_dir(&["sweep", "status", "hostile.toml", "--out", "out", "--json"]);
    assert!(o.status.success(), "{}", text(&o));
    let rows: Vec<Value> = serde_json::from_slice::<Value>(&o.stdout).unwrap().as_array().unwrap().clone();
    let names: Vec<String> = rows.iter().map(|r| r["run"].as_str().unwrap().to_string()).collect();
    assert_eq!(names.len(), 4);
    for (row, model) in rows.iter().zip(models) {
        let name = row["run"].as_str().unwrap();
        assert_eq!(row["state"], "done", "{row}");
        let folder = sweep_dir.join(name);
        assert_eq!(folder.parent(), Some(sweep_dir.as_path()), "{name}: a folder right under the sweep folder");
        assert_eq!(run_record(&folder).metadata["task"]["model"], model, "{name} ran its own model");
    }
    let folders = std::fs::read_dir(&sweep_dir).unwrap().filter(|e| e.as_ref().unwrap().path().is_dir()).count();
    assert_eq!(folders, 4, "one folder per run, nothing else");

    // The Slurm script: bash reads back exactly the run names, and runs nothing of them.
    let o = in_dir(&["sweep", "slurm", "hostile.toml", "--out", "out2", "--dry-run"]);
    assert!(o.status.success(), "{}", text(&o));
    let script = String::from_utf8_lossy(&o.stdout).to_string();
    let runs_array: String =
        script.lines().skip_while(|l| *l != "RUNS=(").take_while(|l| *l != ")").chain([")"]).collect::<Vec<_>>().join("\n");
    let read_back =
        Command::new("bash").current_dir(&dir).arg("-c").arg(format!("{runs_array}\nprintf '%s\\n' \"${{RUNS[@]}}\"")).output().unwrap();
    assert_eq!(String::from_utf8_lossy(&read_back.stdout).lines().collect::<Vec<_>>(), names);

    // The report shows the description, escaped; no tag from a file gets into the page.
    let o = bin().arg("report").arg(&sweep_dir).output().unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let html = std::fs::read_to_string(sweep_dir.join("report/report.html")).unwrap();
    assert!(html.contains("hostile: &lt;script&gt;alert(&quot;d&quot;)&lt;/script&gt; &amp; $(touch PWNED)"), "the description, escaped");
    let lower = html.to_lowercase();
    assert!(!lower.contains("<script") && !lower.contains("<img"), "a tag from the inputs is in the page");
    assert!(lower.contains("&lt;img src=x onerror=alert(1)&gt;.xml"), "the model path is shown, escaped");
    assert!(!dir.join("PWNED").exists() && !dir.join("out").join("PWNED").exists(), "nothing was run");
}
