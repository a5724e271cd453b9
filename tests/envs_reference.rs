//! Each task against every step of Gymnasium v4's reference rollout on MuJoCo 2.2.2
//! (tests/reference/, copied from shared/reference): qpos/qvel within 1e-9, observation within
//! 1e-8, reward within 1e-6 relative, the same termination step.
use deoc::envs::{make, EnvOptions};
use deoc::replay::read_actions_csv;
use serde_json::Value;
use std::path::PathBuf;

fn reference_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/reference")
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(|x| x.as_f64().expect("number")).collect()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "length differs");
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn check(file: &str, task: &str, contact_forces: bool, expected_obs_dim: usize) {
    let json: Value = serde_json::from_str(&std::fs::read_to_string(reference_dir().join(format!("{file}.json"))).unwrap()).unwrap();
    let steps = json["steps"].as_array().unwrap();
    let mut env = make(task, &EnvOptions { contact_forces, ..Default::default() }).unwrap();
    assert_eq!(env.spec().obs_dim, expected_obs_dim);
    let actions = read_actions_csv(&reference_dir().join(format!("{file}.csv")), env.spec().act_dim).unwrap();
    assert_eq!(actions.len(), steps.len() - 1, "one action per reference step");

    env.reset_exact().unwrap();
    assert!(max_diff(env.qpos(), &vec_of(&steps[0]["qpos"])) <= 1e-12);
    assert!(max_diff(env.qvel(), &vec_of(&steps[0]["qvel"])) <= 1e-12);
    assert!(max_diff(env.obs(), &vec_of(&steps[0]["obs"])) <= 1e-12, "{task}: start observation");

    let (mut worst_q, mut worst_obs, mut worst_r) = (0.0f64, 0.0f64, 0.0f64);
    for (k, (a, reference)) in actions.iter().zip(&steps[1..]).enumerate() {
        let out = env.step(a).unwrap();
        let dq = max_diff(env.qpos(), &vec_of(&reference["qpos"])).max(max_diff(env.qvel(), &vec_of(&reference["qvel"])));
        let dobs = max_diff(env.obs(), &vec_of(&reference["obs"]));
        let r = reference["reward"].as_f64().unwrap();
        let dr = (out.reward - r).abs() / r.abs().max(1.0);
        assert!(dq <= 1e-9, "{task} step {}: state differs by {dq:e}", k + 1);
        assert!(dobs <= 1e-8, "{task} step {}: observation differs by {dobs:e}", k + 1);
        assert!(dr <= 1e-6, "{task} step {}: reward {} vs {r} (rel {dr:e})", k + 1, out.reward);
        assert_eq!(out.terminated, reference["terminated"].as_bool().unwrap(), "{task} step {}: terminated", k + 1);
        assert!(!out.truncated);
        worst_q = worst_q.max(dq);
        worst_obs = worst_obs.max(dobs);
        worst_r = worst_r.max(dr);
    }
    let last_terminated = steps.last().unwrap()["terminated"].as_bool().unwrap();
    eprintln!("{file}: {} steps, max |Δstate| {worst_q:e}, max |Δobs| {worst_obs:e}, max rel Δreward {worst_r:e}, terminated at end: {last_terminated}", actions.len());
}

#[test]
fn halfcheetah_matches_reference() {
    check("halfcheetah-sin", "halfcheetah", false, 17);
}
#[test]
fn hopper_matches_reference() {
    check("hopper-sin", "hopper", false, 11);
}
#[test]
fn walker2d_matches_reference() {
    check("walker2d-sin", "walker2d", false, 17);
}
#[test]
fn ant_matches_reference() {
    check("ant-sin", "ant", false, 27);
}
#[test]
fn ant_with_contact_forces_matches_reference() {
    check("ant-contact-sin", "ant", true, 111);
}
#[test]
fn humanoid_matches_reference() {
    check("humanoid-sin", "humanoid", false, 376);
}
