//! Hand-computed checks of the curve maths behind the figures (`deoc::results::curves`).

use deoc::log::IterationMetrics;
use deoc::plot::csv::metric_values;
use deoc::results::curves::{dominant_option, interpolate, mean_curve, option_activity, return_points};

/// An iteration with a return and option steps.
fn it(i: u64, step: u64, ret: Option<f64>, option_steps: Vec<u64>) -> IterationMetrics {
    IterationMetrics { iteration: i, global_step: step, episode_return_mean: ret, option_steps, ..Default::default() }
}

#[test]
fn interpolation_inside_and_outside_the_range() {
    let pts = [(0.0, 0.0), (10.0, 20.0), (20.0, 0.0)];
    assert_eq!(interpolate(&pts, 5.0), Some(10.0));
    assert_eq!(interpolate(&pts, 10.0), Some(20.0));
    assert_eq!(interpolate(&pts, 15.0), Some(10.0));
    assert_eq!(interpolate(&pts, 0.0), Some(0.0));
    assert_eq!(interpolate(&pts, 20.0), Some(0.0));
    assert_eq!(interpolate(&pts, 20.5), None);
    assert_eq!(interpolate(&pts, -1.0), None);
}

#[test]
fn mean_and_std_over_seeds_on_the_grid() {
    // A: y = x on [0, 100]; B: y = 10 + 0.2x on [0, 100]; C: only up to 50 (truncated), y = 50.
    let a = vec![(0.0, 0.0), (100.0, 100.0)];
    let b = vec![(0.0, 10.0), (100.0, 30.0)];
    let c = vec![(0.0, 50.0), (50.0, 50.0)];
    let curve = mean_curve(&[a.clone(), b.clone()], 3);
    assert_eq!(curve.steps, vec![0.0, 50.0, 100.0]);
    // x=50: A=50, B=20 -> mean 35, population std 15.
    assert_eq!(curve.mean, vec![5.0, 35.0, 65.0]);
    assert_eq!(curve.std, vec![5.0, 15.0, 35.0]);
    let with_c = mean_curve(&[a, b, c], 3);
    assert_eq!(with_c.count, vec![3, 3, 2]);
    // x=50: (50 + 20 + 50)/3 = 40.
    assert!((with_c.mean[1] - 40.0).abs() < 1e-12);
    assert_eq!(with_c.mean[2], 65.0);
}

#[test]
fn return_points_skip_iterations_without_episodes() {
    let iters = [it(0, 100, None, vec![]), it(1, 200, Some(3.0), vec![]), it(2, 300, Some(f64::NAN), vec![])];
    assert_eq!(return_points(&iters), vec![(200.0, 3.0)]);
}

#[test]
fn dominant_option_is_the_one_with_most_steps_over_the_run() {
    // Option 1 leads early, option 2 overall (10+0+90 = 100 > 60+30+5 = 95).
    let iters = [it(0, 1, None, vec![5, 60, 10]), it(1, 2, None, vec![0, 30, 0]), it(2, 3, None, vec![5, 5, 90])];
    assert_eq!(dominant_option(&iters), Some(2));
    let act = option_activity(&iters).unwrap();
    assert_eq!(act.dominant_steps, vec![10.0, 0.0, 90.0]);
    assert_eq!(act.other_steps, vec![65.0, 30.0, 10.0]);
    assert_eq!(act.iteration, vec![0.0, 1.0, 2.0]);
    // Ties go to the lowest index; a single option (PPO) has no activity figure.
    assert_eq!(dominant_option(&[it(0, 1, None, vec![4, 4])]), Some(0));
    assert!(option_activity(&[it(0, 1, None, vec![7])]).is_none());
}

#[test]
fn csv_metrics_flatten_arrays_and_drop_nulls() {
    let m = IterationMetrics {
        iteration: 2,
        global_step: 99,
        option_steps: vec![3, 4],
        log_std_mean: vec![-0.5],
        policy_loss: 0.125,
        ..Default::default()
    };
    let v = metric_values(&serde_json::to_value(&m).unwrap());
    let get = |k: &str| v.iter().find(|(name, _)| name == k).map(|(_, x)| x.as_str());
    assert_eq!(get("option_steps[1]"), Some("4"));
    assert_eq!(get("log_std_mean[0]"), Some("-0.5"));
    assert_eq!(get("policy_loss"), Some("0.125"));
    assert_eq!(get("iteration"), Some("2"));
    assert_eq!(get("global_step"), None, "global_step is a column, not a metric");
    assert_eq!(get("episode_return_mean"), None, "null (undefined) values are left out");
}

#[test]
fn step_labels_are_short() {
    use deoc::plot::learning::step_label;
    assert_eq!(step_label(1_500_000.0), "1.5M");
    assert_eq!(step_label(2_000_000.0), "2M");
    assert_eq!(step_label(250_000.0), "250k");
    assert_eq!(step_label(7_500.0), "7.5k");
    assert_eq!(step_label(800.0), "800");
    assert_eq!(step_label(0.0), "0");
}
