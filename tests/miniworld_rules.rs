//! MiniWorld's movement, collision, goal, reward and episode rules, checked against the numbers
//! of pixel-tasks.md §2–§5 through the pixel-task interface.
use deoc::envs::miniworld::world::{AGENT_RADIUS, BOX_RADIUS};
use deoc::envs::miniworld::{success_reward, ActionSet, MiniWorldConfig, MiniWorldEnv, MiniWorldError};
use deoc::envs::{make_pixel_env, EnvError, Task};
use std::f64::consts::PI;

// The thesis's 4 actions, as the one-value actions `Task::step` takes.
const LEFT: &[f64] = &[0.0];
const RIGHT: &[f64] = &[1.0];
const FORWARD: &[f64] = &[2.0];
const BACK: &[f64] = &[3.0];

fn env(task: &str) -> MiniWorldEnv {
    let mut e = make_pixel_env(task, MiniWorldConfig::default()).unwrap();
    e.reset(Some(0)).unwrap();
    e
}

/// OneRoom with the agent at `pos`, yaw `dir`, and the box at `box_pos`.
fn oneroom_at(pos: [f64; 2], dir: f64, box_pos: [f64; 2]) -> MiniWorldEnv {
    let mut e = env("oneroom");
    e.set_poses(pos, dir, &[(box_pos, 0.0)]).unwrap();
    e
}

fn close(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12
}

#[test]
fn goal_constants_are_the_specs() {
    assert!((BOX_RADIUS - 0.565685).abs() < 1e-6);
    assert_eq!(AGENT_RADIUS, 0.4);
    let threshold = BOX_RADIUS + AGENT_RADIUS + 1.1 * MiniWorldConfig::default().params.max_forward_step();
    assert!((threshold - 1.152685).abs() < 1e-6, "{threshold}");
    assert_eq!(success_reward(1, 180), 1.0 - 0.2 / 180.0);
    assert_eq!(success_reward(180, 180), 0.8);
}

#[test]
fn forward_back_and_turns_move_by_the_default_steps() {
    let mut e = oneroom_at([5.0, 5.0], 0.3, [9.0, 9.0]);
    e.step(FORWARD).unwrap();
    let expected = [5.0 + 0.15 * 0.3f64.cos(), 5.0 - 0.15 * 0.3f64.sin()];
    assert!(close(e.state().agent_pos, expected), "{:?} vs {expected:?}", e.state().agent_pos);
    e.step(BACK).unwrap();
    assert!(close(e.state().agent_pos, [5.0, 5.0]), "{:?}", e.state().agent_pos);
    e.step(LEFT).unwrap();
    assert!((e.state().agent_dir - (0.3 + 15f64.to_radians())).abs() < 1e-12);
    e.step(RIGHT).unwrap();
    e.step(RIGHT).unwrap();
    assert!((e.state().agent_dir - (0.3 - 15f64.to_radians())).abs() < 1e-12);
    // dir is not wrapped: 24 more left turns add 2π.
    for _ in 0..24 {
        e.step(LEFT).unwrap();
    }
    assert!((e.state().agent_dir - (0.3 - 15f64.to_radians() + 2.0 * PI)).abs() < 1e-9, "{}", e.state().agent_dir);
}

#[test]
fn a_move_into_a_wall_is_cancelled_whole() {
    // Facing the west wall (x = 0) from x = 0.55: one step reaches x = 0.40 (distance 0.4 is not
    // < 0.4, so allowed); the next would reach 0.25 and is cancelled.
    let mut e = oneroom_at([0.55, 5.0], PI, [9.0, 9.0]);
    e.step(FORWARD).unwrap();
    let p = e.state().agent_pos;
    assert!((p[0] - 0.40).abs() < 1e-12 && (p[1] - 5.0).abs() < 1e-12, "{p:?}");
    e.step(FORWARD).unwrap();
    assert_eq!(e.state().agent_pos, p, "blocked move changed the position");
    // No sliding: a diagonal move into the wall is cancelled too, not projected along it.
    let mut e = oneroom_at([0.45, 5.0], PI - 0.5, [9.0, 9.0]);
    e.step(FORWARD).unwrap();
    assert_eq!(e.state().agent_pos, [0.45, 5.0]);
    // Backing into a wall is blocked the same way.
    let mut e = oneroom_at([0.45, 5.0], 0.0, [9.0, 9.0]);
    e.step(BACK).unwrap();
    assert_eq!(e.state().agent_pos, [0.45, 5.0]);
    // Turning is never blocked.
    e.step(LEFT).unwrap();
    assert!((e.state().agent_dir - 15f64.to_radians()).abs() < 1e-12);
}

#[test]
fn the_box_blocks_at_its_radius_plus_the_agents() {
    // Box at (5, 5): moves that end closer than 0.4 + 0.565685 = 0.965685 are cancelled.
    let start = 5.0 - 0.965685 - 0.15 - 0.001;
    let mut e = oneroom_at([start, 5.0], 0.0, [5.0, 5.0]);
    let out = e.step(FORWARD).unwrap();
    let x = e.state().agent_pos[0];
    assert!((x - (start + 0.15)).abs() < 1e-12, "first step should pass: {x}");
    // Now 0.966685 from the box: within 1.152685, so the goal test succeeded at step 1.
    assert!(out.terminated && !out.truncated, "{out:?}");
    assert_eq!(out.reward, 1.0 - 0.2 / 180.0);
    // From the same spot another step (to 0.816685) would collide.
    let mut e = oneroom_at([x, 5.0], 0.0, [5.0, 5.0]);
    e.step(FORWARD).unwrap();
    assert_eq!(e.state().agent_pos[0], x);
}

#[test]
fn reward_decays_with_the_step_count_and_ends_the_episode() {
    // Start 1.31 m from the box, facing it: one step leaves 1.16 (not < 1.152685), two 1.01.
    let mut e = oneroom_at([5.0 - 1.31, 5.0], 0.0, [5.0, 5.0]);
    for _ in 0..10 {
        let o = e.step(LEFT).unwrap();
        assert_eq!((o.reward, o.terminated, o.truncated), (0.0, false, false));
    }
    for _ in 0..24 - 10 {
        e.step(LEFT).unwrap();
    }
    // 24 turns of 15° face +x again.
    let o = e.step(FORWARD).unwrap();
    assert!(!o.terminated && o.reward == 0.0, "1.16 m is not near yet: {o:?}");
    let o = e.step(FORWARD).unwrap();
    assert!(o.terminated && !o.truncated);
    assert!((o.reward - (1.0 - 0.2 * 26.0 / 180.0)).abs() < 1e-15, "{}", o.reward);
    assert_eq!(o.terms, vec![("goal", o.reward)]);
    let err = e.step(LEFT).unwrap_err();
    assert!(matches!(&err, EnvError::MiniWorld(e) if matches!(**e, MiniWorldError::NeedsReset { .. })), "{err:?}");
}

#[test]
fn starting_in_range_succeeds_on_step_one() {
    let mut e = oneroom_at([5.0 - 1.0, 5.0], 0.0, [5.0, 5.0]);
    let o = e.step(RIGHT).unwrap();
    assert!(o.terminated);
    assert_eq!(o.reward, success_reward(1, 180));
}

#[test]
fn episodes_truncate_at_the_limit_with_reward_zero() {
    for (task, limit) in [("oneroom", 180), ("miniworld-tmaze", 280), ("sidewalk", 150)] {
        let mut e = make_pixel_env(task, MiniWorldConfig::default()).unwrap();
        e.reset(Some(1)).unwrap();
        // The agent spins in place far from the box (and off the street).
        let (agent, goal) = match task {
            "oneroom" => ([2.0, 2.0], [9.0, 9.0]),
            "miniworld-tmaze" => ([1.0, 0.0], [10.0, 7.5]),
            _ => ([-1.5, 1.0], [-1.5, 11.0]),
        };
        let poses: Vec<([f64; 2], f64)> =
            e.world().entities.iter().map(|x| if x.radius == BOX_RADIUS { (goal, 0.0) } else { (x.pos, x.dir) }).collect();
        e.set_poses(agent, 0.0, &poses).unwrap();
        for t in 1..=limit {
            let o = e.step(LEFT).unwrap();
            assert_eq!(o.reward, 0.0);
            assert!(!o.terminated, "{task} step {t}");
            assert_eq!(o.truncated, t == limit, "{task} step {t}");
        }
        assert_eq!(e.spec().max_episode_steps, limit);
    }
}

#[test]
fn sidewalk_ends_with_zero_reward_when_the_centre_enters_the_street() {
    let mut e = env("sidewalk");
    let poses: Vec<([f64; 2], f64)> = e.world().entities.iter().map(|x| (x.pos, x.dir)).collect();
    // x = −0.1 facing +x: one step to x = 0.05, strictly inside the street (0 < x < 6).
    e.set_poses([-0.1, 5.0], 0.0, &poses).unwrap();
    let o = e.step(FORWARD).unwrap();
    assert!((e.state().agent_pos[0] - 0.05).abs() < 1e-12);
    assert!(o.terminated && !o.truncated && o.reward == 0.0, "{o:?}");
    // On the line x = 0 the centre is not strictly inside: the episode goes on.
    let mut e = env("sidewalk");
    e.set_poses([-0.15, 5.0], 0.0, &poses).unwrap();
    let o = e.step(FORWARD).unwrap();
    assert!(e.state().agent_pos[0].abs() < 1e-12);
    assert!(!o.terminated, "{o:?}");
}

#[test]
fn tmaze_junction_is_open_and_its_walls_block() {
    // Walking +x along the stem's axis passes x = 8 into the crossbar and stops 0.4 before x = 12.
    let mut e = env("miniworld-tmaze");
    let far_box = vec![([10.0, 7.5], 0.0)];
    e.set_poses([6.0, 0.0], 0.0, &far_box).unwrap();
    for _ in 0..60 {
        e.step(FORWARD).unwrap();
    }
    let x = e.state().agent_pos[0];
    assert!(x > 11.45 && x < 11.6 + 1e-9, "{x}");
    // Across the stem, the walls at z = ±2 stop the agent at |z| ≥ 1.6.
    e.set_poses([4.0, 0.0], -PI / 2.0, &far_box).unwrap();
    for _ in 0..30 {
        e.step(FORWARD).unwrap();
    }
    let z = e.state().agent_pos[1];
    assert!(z > 1.45 && z <= 1.6 + 1e-9, "{z}");
}

#[test]
fn actions_outside_the_set_are_refused() {
    let mut e = env("oneroom");
    assert!(matches!(e.step(&[4.0]), Err(EnvError::BadDiscreteAction { n_actions: 4, .. })));
    let mut three = make_pixel_env("oneroom", MiniWorldConfig { actions: ActionSet::Miniworld3, ..Default::default() }).unwrap();
    three.reset(Some(0)).unwrap();
    assert_eq!(three.spec().n_actions().unwrap(), 3);
    let err = three.step(BACK).unwrap_err();
    assert!(err.to_string().contains("index below 3, got 3"), "{err}");
    three.step(FORWARD).unwrap();
    assert!(matches!(make_pixel_env("nope", MiniWorldConfig::default()), Err(MiniWorldError::UnknownTask { .. })));
}

#[test]
fn a_step_before_reset_is_refused() {
    let mut e = make_pixel_env("oneroom", MiniWorldConfig::default()).unwrap();
    let err = e.step(LEFT).unwrap_err();
    assert!(matches!(&err, EnvError::MiniWorld(e) if matches!(**e, MiniWorldError::NeedsReset { .. })), "{err:?}");
}

#[test]
fn domain_randomisation_draws_movement_within_the_ranges() {
    let cfg = MiniWorldConfig { domain_rand: true, ..Default::default() };
    let mut e = make_pixel_env("oneroom", cfg).unwrap();
    e.reset(Some(5)).unwrap();
    let (mut steps, mut turns) = (Vec::new(), Vec::new());
    // 80 × 2 steps stay inside the 180-step episode.
    for _ in 0..80 {
        e.set_poses([5.0, 5.0], 0.0, &[([9.5, 9.5], 0.0)]).unwrap();
        e.step(FORWARD).unwrap();
        let p = e.state().agent_pos;
        // forward = (1, 0), right = (0, 1): the step is the x move, the drift the z move.
        steps.push((p[0] - 5.0, p[1] - 5.0));
        e.step(LEFT).unwrap();
        turns.push(e.state().agent_dir.to_degrees());
    }
    assert!(
        steps.iter().all(|&(f, d)| (0.12..=0.17).contains(&f) && (-0.05..=0.05).contains(&d)),
        "{:?}",
        steps.iter().find(|&&(f, d)| !((0.12..=0.17).contains(&f) && (-0.05..=0.05).contains(&d)))
    );
    assert!(turns.iter().all(|t| (10.0..=20.0).contains(t)), "{turns:?}");
    let spread = |v: Vec<f64>| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - v.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread(steps.iter().map(|s| s.0).collect()) > 0.04, "forward steps are not randomised");
    assert!(spread(turns) > 8.0, "turns are not randomised");
}

#[test]
fn missing_assets_are_named_with_the_fix() {
    let dir = std::env::temp_dir().join(format!("deoc-no-assets-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = MiniWorldConfig { assets_dir: Some(dir.clone()), ..Default::default() };
    let err = make_pixel_env("sidewalk", cfg).err().expect("no assets, yet the task was built");
    let text = err.to_string();
    assert!(matches!(err, MiniWorldError::Asset { .. }), "{err:?}");
    assert!(text.contains("meshes/building.obj") && text.contains("DEOC_MINIWORLD_ASSETS"), "{text}");
    let cfg = MiniWorldConfig { assets_dir: Some(dir.clone()), ..Default::default() };
    let text = make_pixel_env("oneroom", cfg).err().expect("no textures").to_string();
    assert!(text.contains("textures/"), "{text}");
    std::fs::remove_dir_all(dir).unwrap();
}
