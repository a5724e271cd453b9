//! `mujoco-train replay` end to end: JSON Lines on stdout and clear errors.
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mujoco-train"))
}
const REF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/reference");

#[test]
fn replay_prints_one_line_per_step_matching_the_reference() {
    let out = bin().args(["replay", "hopper", "--actions", &format!("{REF}/hopper-sin.csv"), "--exact-start"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let reference: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(format!("{REF}/hopper-sin.json")).unwrap()).unwrap();
    let steps = reference["steps"].as_array().unwrap();
    assert_eq!(lines.len(), steps.len(), "start line + one per step, stopping at termination");
    assert_eq!(lines[0]["step"], 0);
    assert!(lines[0].get("reward").is_none());
    for (line, r) in lines.iter().zip(steps).skip(1) {
        assert_eq!(line["step"], r["step"]);
        for key in ["qpos", "qvel", "obs"] {
            let a: Vec<f64> = serde_json::from_value(line[key].clone()).unwrap();
            let b: Vec<f64> = serde_json::from_value(r[key].clone()).unwrap();
            assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-9), "{key} at step {}", line["step"]);
        }
        assert_eq!(line["terminated"], r["terminated"]);
        assert_eq!(line["truncated"], false);
    }
    assert_eq!(lines.last().unwrap()["terminated"], true);
}

#[test]
fn replay_with_seed_applies_reset_noise() {
    let run = |seed: &str| {
        let out = bin().args(["replay", "hopper", "--actions", &format!("{REF}/hopper-sin.csv"), "--seed", seed]).output().unwrap();
        assert!(out.status.success());
        let first: serde_json::Value = serde_json::from_str(String::from_utf8(out.stdout).unwrap().lines().next().unwrap()).unwrap();
        first["qpos"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect::<Vec<_>>()
    };
    let (a, b) = (run("1"), run("1"));
    assert_eq!(a, b);
    assert_ne!(a, run("2"));
    assert!(a[1] != 1.25 && (a[1] - 1.25).abs() <= 5e-3, "noisy start height {}", a[1]);
}

fn fails_with(args: &[&str], needle: &str) {
    let out = bin().args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(needle), "{args:?}: stderr was {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
}

#[test]
fn replay_bad_input_gives_clear_errors() {
    let dir = std::env::temp_dir().join(format!("deoc-cli-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ragged = dir.join("ragged.csv");
    std::fs::write(&ragged, "0.1,0.2,0.3\n0.1,0.2\n").unwrap();
    let text = dir.join("text.csv");
    std::fs::write(&text, "0.1,abc,0.3\n").unwrap();
    let nan = dir.join("nan.csv");
    std::fs::write(&nan, "0.1,0.2,0.3\nnan,0,0\n").unwrap();
    let hopper = format!("{REF}/hopper-sin.csv");
    fails_with(&["replay", "hoper", "--actions", &hopper], "valid tasks: halfcheetah, hopper");
    fails_with(&["replay", "hopper", "--actions", "/no/such.csv"], "cannot read actions file /no/such.csv");
    fails_with(&["replay", "hopper", "--actions", ragged.to_str().unwrap()], "ragged.csv:2: 2 values");
    fails_with(&["replay", "hopper", "--actions", text.to_str().unwrap()], "\"abc\" is not a number");
    fails_with(&["replay", "hopper", "--actions", nan.to_str().unwrap()], "is not finite");
    fails_with(&["replay", "hopper", "--actions", &hopper, "--exact-start", "--seed", "3"], "cannot be used with");
    fails_with(&["replay", "hopper", "--actions", &hopper, "--model", "/no/model.xml"], "/no/model.xml");
    std::fs::remove_dir_all(&dir).ok();
}
