//! The cameras of the videos: every task's robot is in the picture, the transfer tasks'
//! obstacles come into view when the robot is near them, the TMaze is seen from above with the
//! ball where its position says, and the painted floor checker is fixed to the world.
use deoc::envs::{make, EnvOptions, Task, TASK_NAMES};
use deoc::video::trace::{EpisodeTrace, MujocoScene, Scene};
use deoc::video::view::{MujocoView, StateView};

const W: usize = 240;
const H: usize = 180;

/// One state of `task`'s env after a seeded reset, with x (qpos[0]) shifted by `dx`.
fn state(task: &str, dx: f64) -> EpisodeTrace {
    let mut env = make(task, &EnvOptions::default()).unwrap();
    env.reset(Some(3)).unwrap();
    let mut q = env.physics().unwrap().qpos().to_vec();
    q[0] += dx;
    EpisodeTrace {
        reset_seed: Some(3),
        scene: MujocoScene { model: env.physics().unwrap().model().clone(), qpos: vec![q] }.into(),
        options: vec![0],
        terminated: vec![false],
        rewards: vec![0.0],
        cut: false,
    }
}

fn render(task: &str, e: &EpisodeTrace) -> Vec<u8> {
    let shot = make(task, &EnvOptions::default()).unwrap().shot().expect("a physics task has a camera");
    let mut view = MujocoView::new(shot, W, H);
    let mut rgb = vec![0u8; W * H * 3];
    view.render(e, 0, &mut rgb).unwrap();
    rgb
}

/// Pixels that are neither grey (floor, checker, walls) nor sky-blue.
fn coloured(rgb: &[u8]) -> Vec<(usize, usize)> {
    (0..W * H)
        .filter(|&i| {
            let [r, g, b] = [rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]].map(i32::from);
            let grey = (r - g).abs() < 12 && (g - b).abs() < 12;
            let sky = b > r + 25 && b >= g;
            !grey && !sky
        })
        .map(|i| (i % W, i / W))
        .collect()
}

#[test]
fn every_robot_is_in_the_middle_of_its_picture() {
    for task in TASK_NAMES.iter().filter(|t| **t != "tmaze") {
        let rgb = render(task, &state(task, 0.0));
        let robot = coloured(&rgb);
        assert!(robot.len() > W * H / 150, "{task}: only {} robot pixels", robot.len());
        // The camera looks at the tracked torso: the robot's pixels are centred horizontally.
        let cx = robot.iter().map(|p| p.0 as f64).sum::<f64>() / robot.len() as f64;
        assert!((cx - W as f64 / 2.0).abs() < W as f64 / 8.0, "{task}: robot centred at column {cx:.0} of {W}");
        // … and it stays so 4.3 m further back (away from any obstacle).
        let far = coloured(&render(task, &state(task, -4.3)));
        let cx_far = far.iter().map(|p| p.0 as f64).sum::<f64>() / far.len() as f64;
        assert!((cx_far - cx).abs() < 3.0, "{task}: the tracking camera lost the robot ({cx:.1} -> {cx_far:.1})");
    }
}

/// Pixels of a blue obstacle below the horizon (the sky is above it).
fn obstacle_pixels(rgb: &[u8]) -> usize {
    (W * H / 3..W * H)
        .filter(|&i| {
            let [r, g, b] = [rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]].map(i32::from);
            b > r + 40 && b > g
        })
        .count()
}

#[test]
fn obstacles_come_into_view_near_them() {
    // Hurdle: x 9.85–10.15 m; ice wall: x 2.55–3.05 m (before the switch).
    for (task, near, far) in [("halfcheetah-hurdle", 8.8, 0.0), ("hopper-icewall", 1.6, -1.5)] {
        let seen_near = obstacle_pixels(&render(task, &state(task, near)));
        let seen_far = obstacle_pixels(&render(task, &state(task, far)));
        assert!(seen_near > 200, "{task}: obstacle not in view at x = {near} ({seen_near} pixels)");
        assert_eq!(seen_far, 0, "{task}: obstacle in view at x = {far}");
    }
}

#[test]
fn tmaze_is_seen_from_above_with_the_ball_at_its_position() {
    for (x, y) in [(0.0, -0.1), (0.3, 0.3), (-0.3, 0.32)] {
        let mut e = state("tmaze", 0.0);
        let Scene::Mujoco(scene) = &mut e.scene else { unreachable!("a MuJoCo task") };
        scene.qpos[0] = vec![x, y];
        let rgb = render("tmaze", &e);
        // The ball (0.2, 0.2, 0.9): its centroid.
        let ball: Vec<(usize, usize)> =
            (0..W * H).filter(|&i| rgb[3 * i + 2] > 150 && rgb[3 * i] < 120 && rgb[3 * i + 1] < 120).map(|i| (i % W, i / W)).collect();
        assert!(ball.len() > 20, "ball at ({x}, {y}): {} pixels", ball.len());
        let (cx, cy) = (
            ball.iter().map(|p| p.0 as f64).sum::<f64>() / ball.len() as f64,
            ball.iter().map(|p| p.1 as f64).sum::<f64>() / ball.len() as f64,
        );
        // Pinhole from 1 m above (0, 0.125, 0), fovy 45°: the ball's top (z = 0.06) is 0.94 m away.
        let t = (22.5f64).to_radians().tan();
        let (u, v) = (x / 0.94 / (t * W as f64 / H as f64), (y - 0.125) / 0.94 / t);
        let (ex, ey) = ((1.0 + u) * W as f64 / 2.0, (1.0 - v) * H as f64 / 2.0);
        assert!(
            (cx - ex).abs() < 2.5 && (cy - ey).abs() < 2.5,
            "ball at ({x}, {y}) drawn at ({cx:.1}, {cy:.1}), expected ({ex:.1}, {ey:.1})"
        );
    }
}

#[test]
fn the_floor_checker_is_fixed_to_the_world() {
    let a = render("hopper", &state("hopper", 0.0));
    // One checker period (2 m) later the picture is the same; half a period later the floor's
    // squares have swapped.
    let b = render("hopper", &state("hopper", 2.0));
    let c = render("hopper", &state("hopper", 1.0));
    let differ = |p: &[u8], q: &[u8]| p.chunks(3).zip(q.chunks(3)).filter(|(x, y)| x != y).count() as f64 / (W * H) as f64;
    assert!(differ(&a, &b) < 0.005, "{:.4} of the pixels differ after 2 m", differ(&a, &b));
    assert!(differ(&a, &c) > 0.3, "{:.4} of the pixels differ after 1 m", differ(&a, &c));
}
