//! Task sizes, reset noise, time limits and refusal of bad input.
use deoc::envs::{make, EnvError, EnvOptions, TASK_NAMES};
use std::path::PathBuf;

fn env(task: &str) -> Box<dyn deoc::envs::Task> {
    make(task, &EnvOptions::default()).unwrap()
}

#[test]
fn observation_and_action_sizes() {
    let expected = [
        ("halfcheetah", 17, 6, 1.0, 0.05),
        ("hopper", 11, 3, 1.0, 0.008),
        ("walker2d", 17, 6, 1.0, 0.008),
        ("ant", 27, 8, 1.0, 0.05),
        ("humanoid", 376, 17, 0.4, 0.015),
    ];
    for (task, obs, act, bound, dt) in expected {
        let e = env(task);
        let s = e.spec();
        assert_eq!((s.obs_dim(), s.act_dim()), (obs, act), "{task}");
        assert!(s.action_high.iter().all(|&h| h == bound) && s.action_low.iter().all(|&l| l == -bound), "{task}");
        assert!((s.dt.unwrap() - dt).abs() < 1e-12, "{task} dt {:?}", s.dt);
        assert_eq!(s.max_episode_steps, 1000);
    }
    let ant = make("ant", &EnvOptions { contact_forces: true, ..Default::default() }).unwrap();
    assert_eq!(ant.spec().obs_dim(), 111);
}

/// Zero actions from the exact start (locomotion-tasks.md §6, second table): termination step
/// and the return, which also checks the healthy rules and the 1000-step truncation.
#[test]
fn zero_action_rollouts_match_the_spec_table() {
    let table = [
        ("halfcheetah", false, 1000, -0.246373, false),
        ("hopper", false, 141, 133.890021, true),
        ("walker2d", false, 131, 121.942967, true),
        ("ant", false, 1000, 1000.0, false),
        ("ant", true, 1000, 993.173696, false),
        ("humanoid", false, 40, 206.143286, true),
    ];
    for (task, contact_forces, steps, total, terminates) in table {
        let mut e = make(task, &EnvOptions { contact_forces, ..Default::default() }).unwrap();
        e.reset_exact().unwrap();
        let zero = vec![0.0; e.spec().act_dim()];
        let (mut sum, mut n) = (0.0, 0);
        loop {
            let o = e.step(&zero).unwrap();
            sum += o.reward;
            n += 1;
            if o.terminated || o.truncated {
                assert_eq!(o.terminated, terminates, "{task}");
                assert_eq!(o.truncated, n == 1000, "{task}: truncation only at the time limit");
                break;
            }
        }
        assert_eq!(n, steps, "{task} (contact {contact_forces}) ended at step {n}");
        // Hopper standing still is an unstable equilibrium: its fall starts from round-off
        // (|x| ~ 1e-21 after one step), which differs between the PyPI wheel that made the
        // table and Debian's build, and grows exponentially. Its return agrees to ~4e-4 only.
        let tolerance = if task == "hopper" { 1e-3 } else { 2e-6 };
        assert!((sum - total).abs() < tolerance, "{task}: return {sum} vs {total}");
        assert!(matches!(e.step(&zero), Err(EnvError::NeedsReset { .. })), "{task}: step after the end");
    }
}

fn stats(xs: &[f64]) -> (f64, f64) {
    let m = xs.iter().sum::<f64>() / xs.len() as f64;
    let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64;
    (m, v.sqrt())
}

/// Reset noise: ranges and distributions per task (uniform ±s has std s/√3; normal 0.1·N(0,1)).
#[test]
fn reset_noise_ranges_and_distributions() {
    // (task, qpos uniform half-width, qvel: Ok(normal std) or Err(uniform half-width))
    let table: [(&str, f64, Result<f64, f64>); 5] = [
        ("halfcheetah", 0.1, Ok(0.1)),
        ("hopper", 5e-3, Err(5e-3)),
        ("walker2d", 5e-3, Err(5e-3)),
        ("ant", 0.1, Ok(0.1)),
        ("humanoid", 0.01, Err(0.01)),
    ];
    for (task, qpos_scale, qvel_noise) in table {
        let mut e = env(task);
        e.reset_exact().unwrap();
        let qpos0 = e.physics().unwrap().qpos().to_vec();
        let (mut dq, mut dv) = (Vec::new(), Vec::new());
        for i in 0..400 {
            e.reset(if i == 0 { Some(7) } else { None }).unwrap();
            dq.extend(e.physics().unwrap().qpos().iter().zip(&qpos0).map(|(q, q0)| q - q0));
            dv.extend_from_slice(e.physics().unwrap().qvel());
        }
        // Free-joint tasks: mj_forward (Gym's set_state) normalises the noisy quaternion
        // qpos[3..7] in place, so those components are checked for unit norm instead.
        let nq = qpos0.len();
        let quat = if qpos0.len() > 7 && qpos0[3] == 1.0 { 3..7 } else { 0..0 };
        let mut positions = Vec::new();
        for sample in dq.chunks(nq) {
            let q: Vec<f64> = quat.clone().map(|j| sample[j] + qpos0[j]).collect();
            assert!(q.is_empty() || (q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12, "{task}: quaternion not unit");
            positions.extend(sample.iter().enumerate().filter(|(j, _)| !quat.contains(j)).map(|(_, d)| *d));
        }
        let dq = positions;
        assert!(dq.iter().all(|d| d.abs() <= qpos_scale), "{task}: qpos noise out of range");
        let (m, s) = stats(&dq);
        assert!(m.abs() < 0.05 * qpos_scale && (s / (qpos_scale / 3f64.sqrt()) - 1.0).abs() < 0.05, "{task}: qpos noise mean {m} std {s}");
        let (m, s) = stats(&dv);
        match qvel_noise {
            Ok(std) => {
                assert!(m.abs() < 0.05 * std && (s / std - 1.0).abs() < 0.05, "{task}: qvel normal mean {m} std {s}");
                assert!(dv.iter().any(|v| v.abs() > 2.5 * std), "{task}: normal noise has tails");
            }
            Err(half) => {
                assert!(dv.iter().all(|v| v.abs() <= half), "{task}: qvel noise out of range");
                assert!((s / (half / 3f64.sqrt()) - 1.0).abs() < 0.05, "{task}: qvel uniform std {s}");
            }
        }
    }
}

#[test]
fn seeded_resets_are_reproducible() {
    let mut a = env("hopper");
    let mut b = env("hopper");
    let first = a.reset(Some(3)).unwrap().vector().unwrap().to_vec();
    assert_eq!(first, b.reset(Some(3)).unwrap().vector().unwrap());
    assert_eq!(a.reset(None).unwrap(), b.reset(None).unwrap(), "the stream continues identically");
    assert_ne!(first, a.reset(Some(4)).unwrap().vector().unwrap().to_vec());
}

#[test]
fn unknown_task_lists_valid_names() {
    let err = make("hoper", &EnvOptions::default()).err().unwrap();
    let text = err.to_string();
    assert!(matches!(err, EnvError::UnknownTask { .. }));
    for name in TASK_NAMES {
        assert!(text.contains(name), "{text}");
    }
    assert!(make("hopper", &EnvOptions { contact_forces: true, ..Default::default() }).is_err());
}

#[test]
fn wrong_action_length_and_non_finite_actions_are_refused_before_simulating() {
    let mut e = env("hopper");
    e.reset(Some(0)).unwrap();
    let before = e.physics().unwrap().qpos().to_vec();
    assert!(matches!(e.step(&[0.0; 2]), Err(EnvError::ActionLength { expected: 3, got: 2, .. })));
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        match e.step(&[0.0, bad, 0.0]) {
            Err(EnvError::NonFiniteAction { index: 1, .. }) => {}
            other => panic!("expected NonFiniteAction, got {other:?}"),
        }
    }
    assert_eq!(e.physics().unwrap().qpos(), &before[..], "nothing was simulated");
    e.step(&[0.0; 3]).unwrap();
    let mut fresh = env("hopper");
    assert!(matches!(fresh.step(&[0.0; 3]), Err(EnvError::NeedsReset { .. })), "step before the first reset");
}

#[test]
fn model_file_errors_carry_mujocos_message() {
    let missing = EnvOptions { model_path: Some(PathBuf::from("/no/such/model.xml")), ..Default::default() };
    let err = make("hopper", &missing).err().unwrap().to_string();
    assert!(err.contains("/no/such/model.xml"), "{err}");

    let dir = std::env::temp_dir().join(format!("deoc-bad-mjcf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.xml");
    std::fs::write(&bad, "<mujoco><worldbody><geom type='sphere' size='x'/></worldbody></mujoco>").unwrap();
    let err = make("hopper", &EnvOptions { model_path: Some(bad), ..Default::default() }).err().unwrap().to_string();
    assert!(err.contains("MuJoCo could not load") && err.contains("size"), "{err}");

    let walker = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("mjcf/walker2d.xml");
    let err = make("hopper", &EnvOptions { model_path: Some(walker), ..Default::default() }).err().unwrap();
    assert!(matches!(err, EnvError::ModelMismatch { .. }), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
