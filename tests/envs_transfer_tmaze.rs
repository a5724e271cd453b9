//! The continuous TMaze (transfer-tasks.md): reaching a goal pays +1 and ends the episode, the
//! walls stop the ball, the 500-step cap, reset noise, and the switch that removes the most
//! visited goal (ties keep (0.3, 0.3)).
use deoc::envs::Task;
use deoc::envs::{
    goal_reached, goal_to_remove, make, EnvError, EnvOptions, StepOutcome, TMaze, TransferSwitch, GOALS, TMAZE_MAX_EPISODE_STEPS,
};

const RIGHT: usize = 0;
const LEFT: usize = 1;
/// Ball radius + wall radius: the closest the ball's centre gets to a wall's axis.
const CLEARANCE: f64 = 0.05;
/// Contacts are soft: allowed penetration (m).
const PENETRATION: f64 = 0.005;

/// Whether a coordinate rests at `stop` (the wall's axis ∓ CLEARANCE), up to soft-contact penetration.
fn stopped_at(v: f64, stop: f64) -> bool {
    (v - stop).abs() <= PENETRATION
}

/// Feedback controller: up the stem (kept centred), then sideways into the goal's box.
fn action_towards(obs: &[f64], goal: [f64; 2]) -> [f64; 2] {
    let (x, y) = (obs[0], obs[1]);
    if y < goal[1] - 0.02 && x.abs() < 0.1 {
        [(-10.0 * x).clamp(-1.0, 1.0), 1.0]
    } else {
        [(10.0 * (goal[0] - x)).clamp(-1.0, 1.0), (10.0 * (goal[1] - y)).clamp(-1.0, 1.0)]
    }
}

/// Drives to `goal` until the episode ends or the ball is inside the goal for `hold` steps;
/// returns every outcome.
fn drive(env: &mut dyn Task, goal: [f64; 2], hold: usize) -> Vec<StepOutcome> {
    let mut out = Vec::new();
    let mut inside = 0;
    while out.len() < TMAZE_MAX_EPISODE_STEPS {
        let a = action_towards(env.observation().vector().unwrap(), goal);
        let o = env.step(&a).unwrap();
        let done = o.terminated || o.truncated;
        out.push(o);
        if goal_reached([env.observation().vector().unwrap()[0], env.observation().vector().unwrap()[1]], goal) {
            inside += 1;
        }
        if done || inside >= hold {
            break;
        }
    }
    out
}

#[test]
fn goal_box_and_tie_rule_by_hand() {
    assert!(goal_reached([0.3, 0.3], GOALS[RIGHT]));
    assert!(goal_reached([0.39, 0.21], GOALS[RIGHT]));
    assert!(goal_reached([0.3999, 0.2001], GOALS[RIGHT]));
    assert!(!goal_reached([0.4001, 0.3], GOALS[RIGHT]));
    assert!(!goal_reached([0.19, 0.3], GOALS[RIGHT]));
    assert!(!goal_reached([0.3, 0.41], GOALS[RIGHT]));
    assert!(goal_reached([-0.25, 0.35], GOALS[LEFT]) && !goal_reached([-0.25, 0.35], GOALS[RIGHT]));
    assert_eq!(GOALS, [[0.3, 0.3], [-0.3, 0.3]]);
    assert_eq!(goal_to_remove([3, 1]), RIGHT);
    assert_eq!(goal_to_remove([1, 3]), LEFT);
    assert_eq!(goal_to_remove([2, 2]), LEFT, "tie: (0.3, 0.3) is kept");
    assert_eq!(goal_to_remove([0, 0]), LEFT);
}

#[test]
fn reset_noise_and_observation() {
    let mut e = make("tmaze", &EnvOptions::default()).unwrap();
    assert_eq!(e.reset_exact().unwrap().vector().unwrap(), &[0.0, -0.1]);
    assert_eq!(e.physics().unwrap().qvel(), &[0.0, 0.0]);
    let first = e.reset(Some(5)).unwrap().vector().unwrap().to_vec();
    assert!(first != [0.0, -0.1] && first[0].abs() <= 0.01 && (first[1] + 0.1).abs() <= 0.01, "{first:?}");
    assert!(e.physics().unwrap().qvel().iter().all(|v| v.abs() <= 0.01 && *v != 0.0), "{:?}", e.physics().unwrap().qvel());
    assert_eq!(first, e.physics().unwrap().qpos(), "obs = ball (x, y) = qpos");
    let mut f = make("tmaze", &EnvOptions::default()).unwrap();
    assert_eq!(f.reset(Some(5)).unwrap().vector().unwrap(), &first[..]);
    assert!((e.spec().dt.unwrap() - 0.02).abs() < 1e-15);
    assert_eq!((e.spec().action_low.clone(), e.spec().action_high.clone()), (vec![-1.0; 2], vec![1.0; 2]));
}

#[test]
fn reaching_a_goal_pays_one_and_ends_the_episode() {
    for (goal, seed) in [(GOALS[RIGHT], 1), (GOALS[LEFT], 2)] {
        let mut e = make("tmaze", &EnvOptions::default()).unwrap();
        e.reset(Some(seed)).unwrap();
        let out = drive(e.as_mut(), goal, usize::MAX);
        let last = out.last().unwrap();
        assert!(last.terminated && !last.truncated && last.reward == 1.0, "{goal:?}: {last:?} after {} steps", out.len());
        assert!(out.len() < 100, "{} steps", out.len());
        assert!(out[..out.len() - 1].iter().all(|o| o.reward == 0.0 && !o.terminated), "no time penalty, no other reward");
        assert_eq!(last.terms, vec![("goal", 1.0)]);
        assert!(goal_reached([e.observation().vector().unwrap()[0], e.observation().vector().unwrap()[1]], goal));
        assert!(matches!(e.step(&[0.0, 0.0]), Err(EnvError::NeedsReset { .. })));
    }
}

#[test]
fn walls_stop_the_ball() {
    // Switch at step 0 with no visits: the left goal stops paying, so the ball can be pushed
    // around the left bar without the episode ending.
    let mut e = TMaze::new(0, None).unwrap();
    let push = |e: &mut TMaze, a: [f64; 2], steps: usize| {
        for _ in 0..steps {
            let o = e.step(&a).unwrap();
            assert!(!o.terminated && o.reward == 0.0);
        }
        [e.observation().vector().unwrap()[0], e.observation().vector().unwrap()[1]]
    };
    e.reset_exact().unwrap();
    let [x, _] = push(&mut e, [1.0, 0.0], 100);
    assert!(stopped_at(x, 0.1 - CLEARANCE), "right stem wall: x = {x}");
    e.reset_exact().unwrap();
    let [x, _] = push(&mut e, [-1.0, 0.0], 100);
    assert!(stopped_at(x, -0.1 + CLEARANCE), "left stem wall: x = {x}");
    e.reset_exact().unwrap();
    let [_, y] = push(&mut e, [0.0, -1.0], 100);
    assert!(stopped_at(y, -0.2 + CLEARANCE), "bottom wall: y = {y}");
    e.reset_exact().unwrap();
    let [x, y] = push(&mut e, [0.0, 1.0], 150);
    assert!(stopped_at(y, 0.45 - CLEARANCE) && x.abs() < 0.01, "top wall: ({x}, {y})");
    assert_eq!(e.rewarded_goals(), [true, false]);
    let [x, y] = push(&mut e, [-1.0, 0.0], 100);
    assert!(stopped_at(x, -0.4 + CLEARANCE), "left bar end: ({x}, {y})");
    let [x, y] = push(&mut e, [0.0, -1.0], 100);
    assert!(stopped_at(y, 0.2 + CLEARANCE), "left bar floor: ({x}, {y})");
    assert!(goal_reached([x, y], GOALS[LEFT]), "inside the removed goal, and the episode goes on");
}

#[test]
fn episodes_are_capped_at_500_steps() {
    let mut e = make("tmaze", &EnvOptions::default()).unwrap();
    e.reset(Some(3)).unwrap();
    for k in 1..=TMAZE_MAX_EPISODE_STEPS {
        let o = e.step(&[0.0, 0.0]).unwrap();
        assert!(!o.terminated);
        assert_eq!(o.truncated, k == 500, "step {k}");
    }
    assert!(matches!(e.step(&[0.0, 0.0]), Err(EnvError::NeedsReset { .. })));
}

/// Visits the goals in `order` (one episode each, seeds 0, 1, ...); returns the total steps.
fn visit(e: &mut TMaze, order: &[usize]) -> u64 {
    for (seed, &g) in order.iter().enumerate() {
        e.reset(Some(seed as u64)).unwrap();
        assert!(e.take_task_switch().is_none(), "no switch before the switch point");
        let last = drive(e, GOALS[g], usize::MAX).pop().unwrap();
        assert!(last.terminated && last.reward == 1.0);
    }
    e.total_steps()
}

#[test]
fn the_switch_removes_the_most_visited_goal() {
    let order = [RIGHT, LEFT, RIGHT];
    // Measure the deterministic length of the three episodes, then switch exactly after them.
    let steps = visit(&mut TMaze::new(u64::MAX, None).unwrap(), &order);
    let mut e = TMaze::new(steps, None).unwrap();
    assert_eq!(visit(&mut e, &order), steps);
    assert_eq!(e.goal_visits(), [2, 1]);
    assert_eq!(e.rewarded_goals(), [true, true]);
    e.reset(Some(9)).unwrap();
    assert_eq!(e.rewarded_goals(), [false, true], "(0.3, 0.3) was visited most");
    let switch = e.take_task_switch().unwrap();
    assert_eq!(switch.at_env_step, steps);
    assert_eq!(switch.details["removed_goal"], serde_json::json!([0.3, 0.3]));
    assert_eq!(switch.details["kept_goal"], serde_json::json!([-0.3, 0.3]));
    assert_eq!(switch.details["visits"], serde_json::json!([2, 1]));
    assert!(e.take_task_switch().is_none(), "reported once");

    // The removed goal neither pays nor ends the episode (the ball stays inside for 20 steps);
    // the visit still counts. The other goal pays as before.
    let out = drive(&mut e, GOALS[RIGHT], 20);
    assert!(out.iter().all(|o| o.reward == 0.0 && !o.terminated && !o.truncated));
    assert!(goal_reached([e.observation().vector().unwrap()[0], e.observation().vector().unwrap()[1]], GOALS[RIGHT]));
    assert_eq!(e.goal_visits(), [3, 1]);
    let last = drive(&mut e, GOALS[LEFT], usize::MAX).pop().unwrap();
    assert!(last.terminated && last.reward == 1.0, "{last:?}");
    assert_eq!(e.goal_visits(), [3, 2]);
    e.reset(None).unwrap();
    assert!(e.take_task_switch().is_none());
    assert_eq!(e.rewarded_goals(), [false, true], "removed for the rest of the run");
}

#[test]
fn ties_keep_the_right_goal_and_make_reports_the_switch() {
    let mut e =
        make("tmaze", &EnvOptions { transfer: Some(TransferSwitch { switch_after_steps: 0, obstacle: None }), ..Default::default() })
            .unwrap();
    e.reset(Some(0)).unwrap();
    let switch = e.take_task_switch().unwrap();
    assert_eq!((switch.at_env_step, &switch.details["removed_goal"]), (0, &serde_json::json!([-0.3, 0.3])));
    let out = drive(e.as_mut(), GOALS[LEFT], 10);
    assert!(out.iter().all(|o| o.reward == 0.0 && !o.terminated), "the left goal was removed");
    let last = drive(e.as_mut(), GOALS[RIGHT], usize::MAX).pop().unwrap();
    assert!(last.terminated && last.reward == 1.0);

    let mut one_each = TMaze::new(u64::MAX, None).unwrap();
    let steps = visit(&mut one_each, &[LEFT, RIGHT]);
    let mut tie = TMaze::new(steps, None).unwrap();
    visit(&mut tie, &[LEFT, RIGHT]);
    tie.reset(None).unwrap();
    assert_eq!((tie.goal_visits(), tie.rewarded_goals()), ([1, 1], [true, false]));
}

#[test]
fn model_files_are_checked() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("mjcf");
    let same = EnvOptions { model_path: Some(dir.join("tmaze.xml")), ..Default::default() };
    let mut from_file = make("tmaze", &same).unwrap();
    let mut built_in = make("tmaze", &EnvOptions::default()).unwrap();
    assert_eq!(from_file.reset(Some(4)).unwrap(), built_in.reset(Some(4)).unwrap());
    let hopper = EnvOptions { model_path: Some(dir.join("hopper.xml")), ..Default::default() };
    assert!(matches!(make("tmaze", &hopper), Err(EnvError::ModelMismatch { .. })));
}

#[test]
fn the_walls_figures_draw_are_the_model_files_capsules() {
    // Every capsule's fromto in mjcf/tmaze.xml, as (x0, y0) – (x1, y1) in the ball's plane.
    let xml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/mjcf/tmaze.xml")).unwrap();
    let capsules: Vec<([f64; 2], [f64; 2])> = xml
        .lines()
        .filter(|l| l.contains("type=\"capsule\""))
        .map(|l| {
            let v: Vec<f64> =
                l.split("fromto=\"").nth(1).unwrap().split('"').next().unwrap().split(' ').map(|x| x.parse().unwrap()).collect();
            ([v[0], v[1]], [v[3], v[4]])
        })
        .collect();
    assert_eq!(capsules, deoc::envs::tmaze::WALLS.to_vec());
    // The stem box is where the region test says "stem".
    let (lo, hi) = deoc::envs::tmaze::STEM_BOX;
    use deoc::envs::tmaze::TMazeRegion;
    assert_eq!(TMazeRegion::of((lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0), TMazeRegion::Stem);
    assert_eq!(TMazeRegion::of(hi[0] + 0.01, 0.0), TMazeRegion::Arms);
    assert_eq!(TMazeRegion::of(0.0, hi[1]), TMazeRegion::Junction);
}
