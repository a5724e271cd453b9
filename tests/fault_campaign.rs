//! The short version of `scripts/fault-campaign`: crashes, signals and a damaged latest checkpoint
//! (the faults a run must survive bit for bit; a damaged log loses what was cut, both checkpoints
//! damaged need a hand fix) on a 4-run sweep, finished with `sweep run` alone.
use std::process::Command;

#[test]
fn a_sweep_survives_crashes_signals_and_a_damaged_checkpoint_bit_for_bit() {
    let o = Command::new("python3")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/fault-campaign"))
        .args([
            "--faults",
            "6",
            "--seed",
            "5",
            "--iterations",
            "96",
            "--kinds",
            "crash,sigterm,sigint,sigusr1-run,ckpt-flip,ckpt-trunc",
            "--bin",
            env!("CARGO_BIN_EXE_mujoco-train"),
        ])
        .output()
        .unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "{text}");
    assert!(text.contains("finished with `sweep run` alone: yes; processes left: 0"), "{text}");
    assert!(text.contains("runs whose log equals the fault-free run's: 4 of 4; iterations lost: 0; runs needing a hand fix: 0"), "{text}");
    let injected: u32 = text
        .lines()
        .filter(|l| l.starts_with("| crash |") || l.starts_with("| sig") || l.starts_with("| ckpt-"))
        .filter_map(|l| l.split('|').nth(2)?.trim().parse::<u32>().ok())
        .sum();
    assert!(injected >= 1, "at least one fault was injected: {text}");
}
