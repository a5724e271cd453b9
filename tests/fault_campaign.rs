//! The short version of `scripts/fault-campaign` on a 4-run sweep, finished with `sweep run`
//! alone: two racing sweeps, a lock whose pid a live foreign process has, a full disk (a real
//! tmpfs, as root) and a stale lock of a dead pid, once each and first, then crashes, signals and
//! a damaged latest checkpoint while the sweep lasts (the faults a run must survive bit for bit;
//! a damaged log loses what was cut, both checkpoints damaged need a hand fix). The Slurm kinds
//! are left to the long campaign (tests/sweep_slurm.rs covers Slurm).
use std::process::Command;

/// The kinds, in the order they hit the sweep: those with an expected behaviour of their own
/// first (they must all be injected), then the rest of the faults the sweep lasts for.
const KINDS: &str = "race2,lock-live,disk-full,lock-dead,crash,sigterm,sigint,sigusr1-run,ckpt-flip,ckpt-trunc";
const CHECKED: [&str; 4] = ["race2", "lock-live", "disk-full", "lock-dead"];

#[test]
fn a_sweep_survives_crashes_signals_races_stale_locks_a_full_disk_and_a_damaged_checkpoint_bit_for_bit() {
    let o = Command::new("python3")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/fault-campaign"))
        .args([
            "--faults",
            "10",
            "--seed",
            "5",
            // Long enough for the four checked kinds and a crash or signal on an unloaded machine
            // (192 iterations lasted 4 faults there); the faults wait 1-6 s of wall time each.
            "--iterations",
            "480",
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
    for kind in CHECKED {
        let r = row(kind);
        if kind == "disk-full" && r[2].starts_with("not available") {
            println!("SKIPPED: the disk-full fault ({})", r[2]);
            continue;
        }
        assert_eq!(r[2..5], ["1", "1", "1"], "{kind} injected once, the sweep gone after it, as documented: {text}");
    }
    let others: u32 = KINDS.split(',').filter(|k| !CHECKED.contains(k)).filter_map(|k| row(k)[2].parse::<u32>().ok()).sum();
    assert!(others >= 1, "at least one crash or signal was injected: {text}");
    assert!(text.contains("- lock-live: ok: the lock naming the pid of a live `sleep` named mujoco-train is stale"), "{text}");
}
