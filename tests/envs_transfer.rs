//! The obstacle transfer tasks (transfer-tasks.md): halfcheetah-hurdle and hopper-icewall —
//! sizes, the proximity sensor by hand and in the env, equality with the base task when the
//! obstacle is out of reach, the switch at the first reset after the switch point (reported
//! once), the hurdle really blocking the cheetah, and typed option errors.
use deoc::envs::Task;
use deoc::envs::{
    make, proximity, BoxObstacle, EnvError, EnvOptions, ObstacleChange, ObstacleEnv, ObstacleSchedule, ObstacleTask, TransferSwitch,
    SENSOR_RANGE, STEPS_PER_ITERATION, TASK_NAMES,
};
use std::f64::consts::PI;
use std::path::PathBuf;

fn options(switch: TransferSwitch) -> EnvOptions {
    EnvOptions { transfer: Some(switch), ..Default::default() }
}

/// An open-loop sinusoidal gait (2 Hz, phase lag 2 rad along each leg, legs in antiphase) that
/// carries the cheetah ~9 m in 800 steps with seed 0; for the hopper the first 3 components.
fn gait(k: usize) -> [f64; 6] {
    let w = 2.0 * PI * 2.0 * k as f64 * 0.05;
    let lag = 2.0;
    [w.sin(), (w + lag).sin(), (w + 2.0 * lag).sin(), (w + PI).sin(), (w + PI + lag).sin(), (w + PI + 2.0 * lag).sin()]
}

fn far_away(task: ObstacleTask) -> ObstacleEnv {
    let mut b = task.default_schedule().before;
    b.centre[0] = 1000.0;
    ObstacleEnv::new(task, ObstacleSchedule { before: b, after: b, switch_after_steps: u64::MAX }).unwrap()
}

#[test]
fn sizes_and_limits() {
    for (name, obs, act) in [("halfcheetah-hurdle", 18, 6), ("hopper-icewall", 12, 3), ("tmaze", 2, 2)] {
        assert!(TASK_NAMES.contains(&name));
        let mut e = make(name, &EnvOptions::default()).unwrap();
        assert_eq!((e.spec().name.as_str(), e.spec().obs_dim(), e.spec().act_dim()), (name, obs, act));
        assert_eq!(e.reset(Some(0)).unwrap().vector().unwrap().len(), obs);
        let limit = if name == "tmaze" { 500 } else { 1000 };
        assert_eq!(e.spec().max_episode_steps, limit);
    }
    assert!((make("halfcheetah-hurdle", &EnvOptions::default()).unwrap().spec().dt.unwrap() - 0.05).abs() < 1e-15);
    assert!((make("hopper-icewall", &EnvOptions::default()).unwrap().spec().dt.unwrap() - 0.008).abs() < 1e-15);
    let all: Vec<&str> = TASK_NAMES.iter().chain(&deoc::envs::PIXEL_TASK_NAMES).copied().collect();
    assert_eq!(deoc::algo::presets::TASK_NAMES.to_vec(), all, "the env and preset task lists agree (vector tasks, then pixel tasks)");
}

#[test]
fn default_switch_points_follow_the_spec() {
    let steps = |t: &str| TransferSwitch::default_for(t).unwrap().switch_after_steps;
    assert_eq!(steps("halfcheetah-hurdle"), 1000 * 2048);
    assert_eq!(steps("hopper-icewall"), 500 * 2048);
    assert_eq!(steps("tmaze"), 100 * 2048);
    assert_eq!(STEPS_PER_ITERATION, 2048);
    assert!(TransferSwitch::default_for("hopper").is_none());
    let hurdle = ObstacleTask::HalfCheetahHurdle.default_schedule();
    assert_eq!(hurdle.before, BoxObstacle { centre: [10.0, 0.0, 0.09], half_extents: [0.15, 1.0, 0.09] });
    assert!((hurdle.before.near_face_x() - 9.85).abs() < 1e-12 && (hurdle.before.top() - 0.18).abs() < 1e-12);
    assert!((hurdle.after.top() - 0.30).abs() < 1e-12 && hurdle.after.centre[0] == 10.0);
    let wall = ObstacleTask::HopperIceWall.default_schedule();
    assert_eq!(wall.before, BoxObstacle { centre: [2.8, 0.0, 0.06], half_extents: [0.25, 0.4, 0.12] });
    assert_eq!(wall.after.centre, [3.3, 0.0, 0.06]);
    assert!((wall.before.top() - 0.18).abs() < 1e-12 && (wall.before.near_face_x() - 2.55).abs() < 1e-12);
}

#[test]
fn proximity_by_hand() {
    assert_eq!(proximity(9.85, 9.35, 1.0), 0.5);
    assert_eq!(proximity(9.85, 9.85, 1.0), 1.0, "touching the face");
    assert_eq!(proximity(9.85, 8.85, 1.0), 0.0, "exactly one range away");
    assert!((proximity(9.85, 9.1, 1.0) - 0.25).abs() < 1e-12);
    assert_eq!(proximity(9.85, 8.8, 1.0), 0.0, "beyond the range");
    assert_eq!(proximity(9.85, 9.9, 1.0), 0.0, "passed");
    assert!((proximity(3.0, 2.0, 2.0) - 0.5).abs() < 1e-12);
    assert_eq!(proximity(1.0, 0.5, 0.0), 0.0, "empty range");
    assert_eq!(proximity(f64::NAN, 0.5, 1.0), 0.0);
    assert_eq!(SENSOR_RANGE, 1.0);
}

#[test]
fn sensor_is_zero_at_the_start_and_reads_the_obstacle_when_near() {
    let mut hurdle = make("halfcheetah-hurdle", &EnvOptions::default()).unwrap();
    assert_eq!(hurdle.reset(Some(1)).unwrap().vector().unwrap()[17], 0.0);
    let mut wall = make("hopper-icewall", &EnvOptions::default()).unwrap();
    assert_eq!(wall.reset(Some(1)).unwrap().vector().unwrap()[11], 0.0);

    // Wall centred at 0.9 m: near face 0.65 m; the foot capsule's centre is at x = 0.065 at the
    // reference pose, so the sensor reads 1 − (0.65 − 0.065) = 0.415.
    let near = ObstacleChange::IceWallCentreX { before: 0.9, after: 0.9 };
    let mut wall = make("hopper-icewall", &options(TransferSwitch { switch_after_steps: u64::MAX, obstacle: Some(near) })).unwrap();
    let obs = wall.reset_exact().unwrap().vector().unwrap().to_vec();
    assert!((obs[11] - 0.415).abs() < 1e-12, "{}", obs[11]);
    assert_eq!(&obs[..11], make("hopper", &EnvOptions::default()).unwrap().reset_exact().unwrap().vector().unwrap(), "base part unchanged");
    assert!(wall.reset(Some(2)).unwrap().vector().unwrap()[11] > 0.4);
}

#[test]
fn hurdle_sensor_follows_the_torso_during_a_run() {
    let task = ObstacleTask::HalfCheetahHurdle;
    let mut env = ObstacleEnv::new(task, task.default_schedule()).unwrap();
    env.reset(Some(0)).unwrap();
    let torso = env.physics().unwrap().model().id(deoc::mujoco::ObjKind::Body, "torso").unwrap();
    let (mut seen_positive, mut max_x) = (0, f64::MIN);
    for k in 0..1000 {
        env.step(&gait(k)).unwrap();
        let x = env.physics().unwrap().xpos()[3 * torso];
        assert_eq!(env.sensor_reference_x(), x);
        assert_eq!(env.observation().vector().unwrap()[17], proximity(9.85, x, 1.0), "step {k}");
        if env.observation().vector().unwrap()[17] > 0.0 {
            seen_positive += 1;
            assert!((8.85..=9.85).contains(&x), "positive only within 1 m before the face (x = {x})");
        }
        max_x = max_x.max(x);
    }
    assert!(seen_positive > 10 && max_x > 9.0, "the gait brought the torso near the hurdle ({seen_positive} steps, max x {max_x})");
}

/// Strips `<!-- ... -->` comments and blank lines.
fn without_comments(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("<!--") {
        out.push_str(&rest[..start]);
        rest = rest[start..].find("-->").map_or("", |end| &rest[start + end + 3..]);
    }
    out.push_str(rest);
    out.lines().filter(|l| !l.trim().is_empty()).collect::<Vec<_>>().join("\n")
}

#[test]
fn variant_files_are_the_base_files_plus_the_obstacle_line() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("mjcf");
    for (task, base, variant, name) in [
        (ObstacleTask::HalfCheetahHurdle, "half_cheetah.xml", "half_cheetah_hurdle.xml", "name=\"hurdle\""),
        (ObstacleTask::HopperIceWall, "hopper.xml", "hopper_icewall.xml", "name=\"icewall\""),
    ] {
        let base = std::fs::read_to_string(dir.join(base)).unwrap();
        let variant = std::fs::read_to_string(dir.join(variant)).unwrap();
        let stripped: Vec<&str> = variant.lines().filter(|l| !(l.trim_start().starts_with("<geom") && l.contains(name))).collect();
        assert_eq!(stripped.len() + 1, variant.lines().count(), "exactly one obstacle line");
        assert_eq!(without_comments(&stripped.join("\n")), without_comments(&base));
        // Rewriting the obstacle with the default geometry reproduces the file byte for byte.
        assert_eq!(task.mjcf(&task.default_schedule().before).unwrap(), variant);
    }
}

#[test]
fn with_the_obstacle_out_of_reach_the_dynamics_equal_the_base_task() {
    for (task, base_name) in [(ObstacleTask::HalfCheetahHurdle, "halfcheetah"), (ObstacleTask::HopperIceWall, "hopper")] {
        let mut variant = far_away(task);
        let mut base = make(base_name, &EnvOptions::default()).unwrap();
        assert_eq!(
            variant.physics().unwrap().model().body_mass(),
            base.physics().unwrap().model().body_mass(),
            "{base_name}: the box adds no mass"
        );
        let n = base.spec().obs_dim();
        assert_eq!(variant.spec().obs_dim(), n + 1);
        assert_eq!(&variant.reset(Some(11)).unwrap().vector().unwrap()[..n], base.reset(Some(11)).unwrap().vector().unwrap());
        let mut resets = 0;
        for k in 0..100 {
            let a = &gait(k)[..base.spec().act_dim()];
            let (ov, ob) = (variant.step(a).unwrap(), base.step(a).unwrap());
            assert_eq!(variant.physics().unwrap().qpos(), base.physics().unwrap().qpos(), "{base_name} step {k}: qpos");
            assert_eq!(variant.physics().unwrap().qvel(), base.physics().unwrap().qvel(), "{base_name} step {k}: qvel");
            assert_eq!(&variant.observation().vector().unwrap()[..n], base.observation().vector().unwrap(), "{base_name} step {k}: obs");
            assert_eq!(variant.observation().vector().unwrap()[n], 0.0);
            assert_eq!(ov, ob, "{base_name} step {k}: reward, terms, flags");
            if ob.terminated || ob.truncated {
                resets += 1;
                assert_eq!(
                    &variant.reset(None).unwrap().vector().unwrap()[..n],
                    base.reset(None).unwrap().vector().unwrap(),
                    "the noise stream continues identically"
                );
            }
        }
        if base_name == "hopper" {
            assert!(resets > 0, "the hopper episodes ended and were reset in the comparison");
        }
    }
}

#[test]
fn the_switch_is_applied_at_the_first_reset_at_or_after_the_switch_point_and_reported_once() {
    let task = ObstacleTask::HalfCheetahHurdle;
    let schedule = task.schedule(Some(&TransferSwitch { switch_after_steps: 50, obstacle: None })).unwrap();
    let mut env = ObstacleEnv::new(task, schedule).unwrap();
    env.reset(Some(0)).unwrap();
    for _ in 0..49 {
        env.step(&[0.0; 6]).unwrap();
    }
    env.reset(None).unwrap();
    assert!(!env.switched() && env.take_task_switch().is_none(), "49 < 50 steps: no switch");
    for k in 0..30 {
        env.step(&[0.0; 6]).unwrap();
        assert_eq!(env.obstacle().top(), 0.18, "step {k}: never mid-episode (total {})", env.total_steps());
    }
    assert_eq!(env.total_steps(), 79);
    assert!(env.physics().unwrap().model().origin().contains("top 0.18"));
    env.reset(None).unwrap();
    assert!(env.switched());
    assert!((env.obstacle().top() - 0.30).abs() < 1e-12);
    assert!(env.physics().unwrap().model().origin().contains("top 0.3"), "{}", env.physics().unwrap().model().origin());
    let switch = env.take_task_switch().expect("reported after the reset that applied it");
    assert_eq!(switch.at_env_step, 79);
    assert!(switch.description.contains("0.18") && switch.description.contains("0.3"), "{}", switch.description);
    assert_eq!(switch.details["task"], "halfcheetah-hurdle");
    assert_eq!(switch.details["switch_after_steps"], 50);
    assert_eq!(switch.details["before"]["top"], 0.18);
    assert_eq!(switch.details["after"]["half_extents"][2], 0.15);
    assert!(env.take_task_switch().is_none(), "returned once");
    for _ in 0..3 {
        env.step(&[0.0; 6]).unwrap();
        env.reset(None).unwrap();
        assert!(env.take_task_switch().is_none());
    }
    assert!((env.obstacle().top() - 0.30).abs() < 1e-12, "stays switched");

    // Exactly at the switch point, through `make` and `reset_exact`; the sensor then reads the
    // moved wall (near face 1.2 − 0.25 = 0.95; 1 − (0.95 − 0.065) = 0.115).
    let change = ObstacleChange::IceWallCentreX { before: 0.9, after: 1.2 };
    let mut wall = make("hopper-icewall", &options(TransferSwitch { switch_after_steps: 10, obstacle: Some(change) })).unwrap();
    assert!((wall.reset_exact().unwrap().vector().unwrap()[11] - 0.415).abs() < 1e-12);
    for _ in 0..10 {
        assert!(!wall.step(&[0.0; 3]).unwrap().terminated);
    }
    assert!(wall.take_task_switch().is_none(), "nothing before the reset");
    assert!((wall.reset_exact().unwrap().vector().unwrap()[11] - 0.115).abs() < 1e-12);
    let switch = wall.take_task_switch().unwrap();
    assert_eq!((switch.at_env_step, switch.details["after"]["centre"][0].as_f64()), (10, Some(1.2)));
    assert!(wall.take_task_switch().is_none());

    // A switch point of 0 applies at the very first reset; base tasks never report one.
    let mut now = make("halfcheetah-hurdle", &options(TransferSwitch { switch_after_steps: 0, obstacle: None })).unwrap();
    now.reset(Some(0)).unwrap();
    assert_eq!(now.take_task_switch().unwrap().at_env_step, 0);
    let mut base = make("hopper", &EnvOptions::default()).unwrap();
    base.reset(Some(0)).unwrap();
    assert!(base.take_task_switch().is_none());
}

#[test]
fn the_hurdle_blocks_the_cheetah() {
    let task = ObstacleTask::HalfCheetahHurdle;
    let run = |env: &mut ObstacleEnv| {
        env.reset(Some(0)).unwrap();
        (0..1000)
            .map(|k| {
                env.step(&gait(k)).unwrap();
                env.physics().unwrap().qpos()[0]
            })
            .fold(f64::MIN, f64::max)
    };
    let free = run(&mut far_away(task));
    assert!(free > 10.5, "without the hurdle the gait carries the torso past the hurdle's far face (max x {free})");
    for height in [0.18, 0.30] {
        let h = BoxObstacle::hurdle(height);
        let mut env = ObstacleEnv::new(task, ObstacleSchedule { before: h, after: h, switch_after_steps: u64::MAX }).unwrap();
        let blocked = run(&mut env);
        assert!(blocked < 9.85, "hurdle top {height} m: the torso stays before the near face (max x {blocked})");
    }
}

#[test]
fn invalid_options_give_typed_errors() {
    let switch = |obstacle| options(TransferSwitch { switch_after_steps: 10, obstacle });
    let bad_option = |task: &str, opts: &EnvOptions, which: &str| match make(task, opts) {
        Err(EnvError::BadOption { option, .. }) => assert_eq!(option, which, "{task}"),
        other => panic!("{task}: expected BadOption({which}), got {:?}", other.err()),
    };
    bad_option("hopper", &switch(None), "transfer");
    bad_option("ant", &switch(None), "transfer");
    bad_option("halfcheetah-hurdle", &switch(Some(ObstacleChange::IceWallCentreX { before: 3.0, after: 3.5 })), "transfer.obstacle");
    bad_option("hopper-icewall", &switch(Some(ObstacleChange::HurdleHeight { before: 0.2, after: 0.3 })), "transfer.obstacle");
    bad_option("tmaze", &switch(Some(ObstacleChange::HurdleHeight { before: 0.2, after: 0.3 })), "transfer.obstacle");
    bad_option("halfcheetah-hurdle", &EnvOptions { model_path: Some("mjcf/half_cheetah.xml".into()), ..Default::default() }, "model");
    bad_option("hopper-icewall", &EnvOptions { contact_forces: true, ..Default::default() }, "contact_forces");
    for (task, change) in [
        ("halfcheetah-hurdle", ObstacleChange::HurdleHeight { before: f64::NAN, after: 0.3 }),
        ("halfcheetah-hurdle", ObstacleChange::HurdleHeight { before: 0.18, after: -0.1 }),
        ("halfcheetah-hurdle", ObstacleChange::HurdleHeight { before: 0.18, after: 0.0 }),
        ("hopper-icewall", ObstacleChange::IceWallCentreX { before: 0.3, after: 3.3 }),
        ("hopper-icewall", ObstacleChange::IceWallCentreX { before: 2.8, after: f64::INFINITY }),
    ] {
        match make(task, &switch(Some(change))) {
            Err(e @ EnvError::BadOptionValue { .. }) => assert!(e.to_string().contains("transfer.obstacle"), "{e}"),
            other => panic!("{task} {change:?}: expected BadOptionValue, got {:?}", other.err()),
        }
    }
    let bad_box = BoxObstacle { centre: [1.0, 0.0, 0.1], half_extents: [0.1, 0.0, 0.1] };
    let schedule = ObstacleSchedule { before: bad_box, after: bad_box, switch_after_steps: 0 };
    assert!(matches!(ObstacleEnv::new(ObstacleTask::HopperIceWall, schedule), Err(EnvError::BadOption { .. })));
    match make("hopper-icewal", &EnvOptions::default()) {
        Err(e @ EnvError::UnknownTask { .. }) => {
            for name in ["halfcheetah-hurdle", "hopper-icewall", "tmaze"] {
                assert!(e.to_string().contains(name), "{e}");
            }
        }
        other => panic!("expected UnknownTask, got {:?}", other.err()),
    }
    let mut e = make("halfcheetah-hurdle", &EnvOptions::default()).unwrap();
    assert!(matches!(e.step(&[0.0; 6]), Err(EnvError::NeedsReset { .. })));
    e.reset(Some(0)).unwrap();
    assert!(matches!(e.step(&[0.0; 5]), Err(EnvError::ActionLength { expected: 6, got: 5, .. })));
    assert!(matches!(e.step(&[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0]), Err(EnvError::NonFiniteAction { index: 2, .. })));
}

#[test]
fn custom_heights_reach_the_model() {
    let change = ObstacleChange::HurdleHeight { before: 0.25, after: 0.4 };
    let schedule =
        ObstacleTask::HalfCheetahHurdle.schedule(Some(&TransferSwitch { switch_after_steps: 7, obstacle: Some(change) })).unwrap();
    assert_eq!((schedule.before.top(), schedule.after.top(), schedule.switch_after_steps), (0.25, 0.4, 7));
    assert_eq!(schedule.before.centre, [10.0, 0.0, 0.125]);
    let text = ObstacleTask::HalfCheetahHurdle.mjcf(&schedule.after).unwrap();
    assert!(text.contains(r#"name="hurdle" pos="10 0 0.2" priority="1" rgba="0.3 0.3 0.8 1" size="0.15 1 0.2""#), "{text}");
}
