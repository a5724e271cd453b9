//! The short version of `scripts/fault-campaign`: crashes, signals, a damaged latest checkpoint
//! (the faults a run must survive bit for bit; a damaged log loses what was cut, both checkpoints
//! damaged need a hand fix), two racing sweeps, a stale lock of a dead pid, a lock whose pid a
//! live foreign process has, and a full disk (a real tmpfs, as root) on a 4-run sweep, each kind
//! once, in turn, finished with `sweep run` alone. The Slurm kinds are left to the long campaign
//! (tests/sweep_slurm.rs covers Slurm).
use std::process::Command;

/// The kinds, in the order they hit the sweep.
const KINDS: &str = "crash,race2,sigterm,lock-live,sigint,disk-full,sigusr1-run,lock-dead,ckpt-flip,ckpt-trunc";

#[test]
fn a_sweep_survives_crashes_signals_races_stale_locks_a_full_disk_and_a_damaged_checkpoint_bit_for_bit() {
    let o = Command::new("python3")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/fault-campaign"))
        .args([
            "--faults",
            "10",
            "--seed",
            "5",
            "--iterations",
            "128",
            "--kinds",
            KINDS,
            "--in-turn",
            "--bin",
            env!("CARGO_BIN_EXE_mujoco-train"),
        ])
        .output()
        .unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "{text}");
    assert!(text.contains("finished with `sweep run` alone: yes; processes left: 0"), "{text}");
    assert!(
        text.contains("runs whose log equals the fault-free run's: 4 of 4; iterations lost: 0; runs needing a hand fix: 0; faults not as documented: 0"),
        "{text}"
    );
    // `| kind | injected | survived | as documented |`
    let row = |kind: &str| -> Vec<String> {
        let line = text.lines().find(|l| l.starts_with(&format!("| {kind} |"))).unwrap_or_else(|| panic!("no row for {kind}: {text}"));
        line.split('|').map(|c| c.trim().to_string()).collect()
    };
    for kind in KINDS.split(',') {
        let r = row(kind);
        if kind == "disk-full" && r[2].starts_with("not available") {
            println!("SKIPPED: the disk-full fault ({})", r[2]);
            continue;
        }
        assert_eq!(r[2], "1", "{kind} was injected once: {text}");
        assert_eq!(r[3], "1", "{kind}: the sweep and its runs were gone after it: {text}");
        assert!(r[4] == "1" || r[4] == "-", "{kind} behaved as documented: {text}");
    }
    assert!(text.contains("- lock-live: ok: the lock naming the pid of a live `sleep` named mujoco-train is stale"), "{text}");
}
