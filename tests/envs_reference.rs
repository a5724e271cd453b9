//! Each task against every step of Gymnasium 1.4.0's own v4 rollouts on the `mujoco` 2.2.2 wheel
//! (tests/reference/, made by scripts/exactness/gym_reference.py from qpos0 on freshly reset
//! data; the action rows are float32, parsed as float32).
//!
//! What is compared, per step, and how:
//! - qpos, qvel and the observation: exact (`==` on every double; tolerance 0), every task.
//! - terminated: the same flag at every step, so the rollouts end at the same step.
//! - reward: Gymnasium's formula evaluated with OUR forward and healthy terms and Gymnasium's own
//!   cost terms, `(forward + healthy) − costs`, equals Gymnasium's reward exactly. So the forward
//!   velocity and the healthy reward are exact.
//! - the control cost: Gymnasium computes `weight · Σ a²` in float32 for a float32 action (numpy 2
//!   keeps `python float × float32` in float32); the harness computes it in f64 from the same
//!   action values: within float32 rounding (relative 2⁻²²). Humanoid reads the f64 `data.ctrl`
//!   and numpy sums it pairwise, the harness sequentially: within 1e-15 relative. Zero actions:
//!   exact. Hence the total reward: exact for the zero-action rollouts, within these bounds on
//!   the control cost elsewhere.
//! - Ant's contact cost (111-dim variant): Gymnasium sums the squared clipped forces with numpy's
//!   pairwise summation, the harness sequentially: within 1e-15 relative.
//!
//! | file | task | actions | steps (end) | total reward |
//! |---|---|---|---|---|
//! | halfcheetah-sin | HalfCheetah-v4 | sin | 200 | float32 ctrl cost |
//! | hopper-sin | Hopper-v4 | sin | 19 (terminated) | float32 ctrl cost |
//! | hopper-zero | Hopper-v4 | zero (the unstable standing pose) | 141 (terminated) | exact |
//! | walker2d-sin | Walker2d-v4 | sin | 18 (terminated) | float32 ctrl cost |
//! | walker2d-zero | Walker2d-v4 | zero | 131 (terminated) | exact |
//! | ant-sin | Ant-v4 | sin | 49 (terminated) | float32 ctrl cost |
//! | ant-random7 | Ant-v4 | uniform, RandomState(7) (contacts from step ~8) | 200 | float32 ctrl cost |
//! | ant-contact-sin | Ant-v4, use_contact_forces | sin | 49 (terminated) | float32 ctrl cost, pairwise contact sum |
//! | humanoid-sin | Humanoid-v4 | sin | 21 (terminated) | f64 ctrl cost, pairwise sum |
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

/// Index and both values of the first element that differs (`None` = exactly equal).
fn first_difference(ours: &[f64], reference: &[f64]) -> Option<(usize, f64, f64)> {
    assert_eq!(ours.len(), reference.len(), "length differs");
    ours.iter().zip(reference).enumerate().find(|(_, (a, b))| a != b).map(|(i, (a, b))| (i, *a, *b))
}

/// How the harness's control cost relates to Gymnasium's for a task.
#[derive(Clone, Copy, PartialEq)]
enum CtrlCost {
    /// Zero actions: both are 0.
    Exact,
    /// Both compute it in f64 (Humanoid reads data.ctrl), numpy summing pairwise.
    PairwiseSum,
    /// Gymnasium computes it in float32.
    Float32,
}

fn term(terms: &[(&'static str, f64)], name: &str) -> f64 {
    terms.iter().find(|t| t.0 == name).map_or(0.0, |t| t.1)
}

fn check(file: &str, task: &str, contact_forces: bool, expected_obs_dim: usize, ctrl: CtrlCost, expected_steps: usize) {
    let json: Value = serde_json::from_str(&std::fs::read_to_string(reference_dir().join(format!("{file}.json"))).unwrap()).unwrap();
    let steps = json["steps"].as_array().unwrap();
    let mut env = make(task, &EnvOptions { contact_forces, ..Default::default() }).unwrap();
    assert_eq!(env.spec().obs_dim(), expected_obs_dim);
    let actions = read_actions_csv(&reference_dir().join(format!("{file}.csv")), env.spec().act_dim()).unwrap();
    assert_eq!(actions.len(), steps.len() - 1, "one action per reference step");
    assert_eq!(actions.len(), expected_steps, "{file}: reference length");

    env.reset_exact().unwrap();
    for key in ["qpos", "qvel", "obs"] {
        let ours = match key {
            "qpos" => env.physics().unwrap().qpos().to_vec(),
            "qvel" => env.physics().unwrap().qvel().to_vec(),
            _ => env.observation().vector().unwrap().to_vec(),
        };
        assert_eq!(first_difference(&ours, &vec_of(&steps[0][key])), None, "{file}: start {key}");
    }

    let mut worst_ctrl = 0.0f64;
    for (k, (a, reference)) in actions.iter().zip(&steps[1..]).enumerate() {
        let step = k + 1;
        let out = env.step(a).unwrap();
        for (key, ours) in
            [("qpos", env.physics().unwrap().qpos()), ("qvel", env.physics().unwrap().qvel()), ("obs", env.observation().vector().unwrap())]
        {
            if let Some((i, x, y)) = first_difference(ours, &vec_of(&reference[key])) {
                panic!("{file} step {step}: {key}[{i}] = {x:e}, Gymnasium {y:e} (differ by {:e})", x - y);
            }
        }
        assert_eq!(out.terminated, reference["terminated"].as_bool().unwrap(), "{file} step {step}: terminated");
        assert!(!out.truncated);

        let ctrl_ref = reference["ctrl_cost"].as_f64().unwrap();
        let contact_ref = reference.get("contact_cost").and_then(Value::as_f64);
        let reward_ref = reference["reward"].as_f64().unwrap();
        let costs_ref = ctrl_ref + contact_ref.unwrap_or(0.0);
        let gym_formula = (term(&out.terms, "forward") + term(&out.terms, "healthy")) - costs_ref;
        assert_eq!(gym_formula, reward_ref, "{file} step {step}: (forward + healthy) − Gymnasium's costs ≠ Gymnasium's reward");

        let ctrl_ours = term(&out.terms, "ctrl_cost");
        let rel = (ctrl_ours - ctrl_ref).abs() / ctrl_ref.abs().max(f64::MIN_POSITIVE);
        match ctrl {
            CtrlCost::Exact => {
                assert_eq!(ctrl_ours, ctrl_ref, "{file} step {step}: ctrl cost");
                assert_eq!(out.reward, reward_ref, "{file} step {step}: reward");
            }
            CtrlCost::PairwiseSum | CtrlCost::Float32 => {
                let bound = if ctrl == CtrlCost::Float32 { 2f64.powi(-22) } else { 1e-15 };
                assert!(rel <= bound, "{file} step {step}: ctrl cost {ctrl_ours} vs Gymnasium's {ctrl_ref} (rel {rel:e})");
                assert!(
                    (out.reward - reward_ref).abs() <= bound * ctrl_ref.abs() + 4.0 * f64::EPSILON * reward_ref.abs(),
                    "{file} step {step}: reward"
                );
            }
        }
        worst_ctrl = worst_ctrl.max(rel);
        if let Some(c) = contact_ref {
            let ours = term(&out.terms, "contact_cost");
            assert!((ours - c).abs() <= 1e-15 * c.abs(), "{file} step {step}: contact cost {ours} vs {c}");
        }
    }
    let last_terminated = steps.last().unwrap()["terminated"].as_bool().unwrap();
    eprintln!(
        "{file}: {} steps, state and observation identical, max rel Δctrl_cost {worst_ctrl:e}, terminated at end: {last_terminated}",
        actions.len()
    );
}

#[test]
fn halfcheetah_matches_reference() {
    check("halfcheetah-sin", "halfcheetah", false, 17, CtrlCost::Float32, 200);
}
#[test]
fn hopper_matches_reference() {
    check("hopper-sin", "hopper", false, 11, CtrlCost::Float32, 19);
}
#[test]
fn hopper_standing_still_matches_reference() {
    // The zero-action rollout leaves the unstable standing pose: a last-bit model difference
    // grew to 6e-6 in qpos by step 12 and to order 1 later.
    check("hopper-zero", "hopper", false, 11, CtrlCost::Exact, 141);
}
#[test]
fn walker2d_matches_reference() {
    check("walker2d-sin", "walker2d", false, 17, CtrlCost::Float32, 18);
}
#[test]
fn walker2d_standing_still_matches_reference() {
    check("walker2d-zero", "walker2d", false, 17, CtrlCost::Exact, 131);
}
#[test]
fn ant_matches_reference() {
    check("ant-sin", "ant", false, 27, CtrlCost::Float32, 49);
}
#[test]
fn ant_random_actions_with_contacts_match_reference() {
    // Contact-rich: any first-step difference used to diverge after ~70 steps.
    check("ant-random7", "ant", false, 27, CtrlCost::Float32, 200);
}
#[test]
fn ant_with_contact_forces_matches_reference() {
    check("ant-contact-sin", "ant", true, 111, CtrlCost::Float32, 49);
}
#[test]
fn humanoid_matches_reference() {
    check("humanoid-sin", "humanoid", false, 376, CtrlCost::PairwiseSum, 21);
}
