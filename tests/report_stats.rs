//! Hand-computed checks of the report's statistics (`deoc::results::stats`): final score window,
//! IQM with scipy `trim_mean(0.25)` rounding, P(X > Y) with ties, performance profiles,
//! normalisation, quantiles, and the stratified bootstrap (reproducible, stratified, covering).
use deoc::results::stats::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn final_score_is_the_episode_weighted_mean_of_the_last_tenth() {
    assert_eq!(final_window(20), 2);
    assert_eq!(final_window(21), 3, "ceil(2.1)");
    assert_eq!(final_window(5), 1, "at least one iteration");
    assert_eq!(final_window(0), 0);
    let mut its = vec![(Some(1000.0), 5); 18];
    its.push((Some(10.0), 1));
    its.push((Some(20.0), 3));
    assert_eq!(final_score(&its), Some((10.0 + 3.0 * 20.0) / 4.0));
    its.push((None, 0)); // 21 iterations: the window is the last 3, one without episodes
    assert_eq!(final_score(&its), Some(17.5));
    let none = vec![(Some(5.0), 2), (None, 0)];
    assert_eq!(final_score(&none), None, "no episode finished in the window");
    assert_eq!(final_score(&[]), None);
    assert_eq!(episode_weighted_mean(&[(Some(f64::NAN), 2), (Some(4.0), 2)]), Some(4.0));
}

#[test]
fn iqm_rounds_the_trimmed_count_down_like_scipy_trim_mean() {
    assert!(close(iqm(&[4.0, 1.0, 3.0, 2.0]), 2.5), "n=4: drop 1 per end");
    assert!(close(iqm(&[1.0, 2.0, 100.0, 3.0, 4.0]), 3.0), "n=5: floor(1.25)=1 per end, mean(2,3,4)");
    assert!(close(iqm(&[5.0, 1.0, 4.0, 2.0, 3.0, 100.0]), 3.5), "n=6: floor(1.5)=1 per end, mean(2,3,4,5)");
    assert!(close(iqm(&[7.0, -50.0, 2.0, 3.0, 4.0, 5.0, 6.0]), 4.0), "n=7: floor(1.75)=1 per end");
    assert!(close(iqm(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 1000.0]), 4.5), "n=8: 2 per end, mean(3,4,5,6)");
    assert!(close(iqm(&[1.0, 2.0, 10.0]), 13.0 / 3.0), "n=3: floor(0.75)=0, plain mean");
    assert!(close(iqm(&[3.0, 9.0]), 6.0));
    assert_eq!(iqm(&[42.0]), 42.0);
    assert!(iqm(&[]).is_nan());
    assert!(close(trimmed_mean(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0], 0.1), 5.5), "n=10, 10%: one per end");
    assert!(close(aggregate_iqm(&[vec![1.0, 2.0], vec![3.0, 4.0]]), 2.5), "pooled over tasks");
}

#[test]
fn mean_median_std() {
    assert!(close(mean(&[1.0, 2.0, 6.0]), 3.0));
    assert!(close(median(&[5.0, 1.0, 3.0]), 3.0));
    assert!(close(median(&[4.0, 1.0, 3.0, 2.0]), 2.5));
    assert!(close(std_population(&[1.0, 3.0]), 1.0));
    assert!(mean(&[]).is_nan() && median(&[]).is_nan());
}

#[test]
fn probability_of_improvement_counts_ties_as_half() {
    // Pairs: x=1 beats nothing; x=2 ties both 2s (½ + ½); x=3 beats both 2s. U = 3 of 9 pairs.
    let (x, y) = ([1.0, 2.0, 3.0], [2.0, 2.0, 4.0]);
    assert_eq!(mann_whitney_u(&x, &y), 3.0);
    assert!(close(probability_of_improvement(&x, &y), 1.0 / 3.0));
    assert!(close(probability_of_improvement(&y, &x), 2.0 / 3.0), "P(X>Y) + P(Y>X) = 1");
    assert_eq!(probability_of_improvement(&[1.0, 2.0], &[1.0, 2.0]), 0.5, "identical runs");
    assert_eq!(probability_of_improvement(&[5.0, 6.0], &[1.0]), 1.0);
    assert!(probability_of_improvement(&[], &[1.0]).is_nan());
    let avg = average_probability_of_improvement(&[x.to_vec(), vec![5.0], vec![]], &[y.to_vec(), vec![1.0], vec![2.0]]);
    assert!(close(avg, (1.0 / 3.0 + 1.0) / 2.0), "mean over tasks with runs on both sides: {avg}");
}

#[test]
fn performance_profile_and_normalisation() {
    let tasks = [vec![0.5, 1.0, 1.5], vec![2.0]];
    assert_eq!(performance_profile(&tasks, &[0.0, 1.0, 1.9, 2.0]), vec![1.0, 0.5, 0.25, 0.0], "strictly above τ, pooled");
    assert_eq!(normalise(&[2.0, 4.0], &[1.0, 2.0, 3.0, 4.0]), Some(vec![0.8, 1.6]), "baseline IQM 2.5");
    assert_eq!(normalise(&[2.0], &[-1.0, -2.0]), None, "non-positive baseline");
    assert_eq!(normalise(&[2.0], &[]), None);
}

#[test]
fn quantiles_interpolate_like_numpy() {
    let v = [1.0, 2.0, 3.0, 4.0];
    assert!(close(quantile_sorted(&v, 0.25), 1.75));
    assert!(close(quantile_sorted(&v, 0.975), 3.925));
    assert_eq!(quantile_sorted(&v, 0.0), 1.0);
    assert_eq!(quantile_sorted(&v, 1.0), 4.0);
}

#[test]
fn bootstrap_is_reproducible_per_seed_and_key() {
    let runs = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0];
    let b = Bootstrap::default();
    assert_eq!(b.resamples, 2000);
    let e = b.iqm("hopper/tdeoc", &runs);
    assert_eq!(e, b.iqm("hopper/tdeoc", &runs), "same seed and key");
    assert!(close(e.point, iqm(&runs)));
    assert!(e.lo < e.point && e.point < e.hi, "{e:?}");
    assert_ne!(e, Bootstrap { seed: 1, ..b }.iqm("hopper/tdeoc", &runs), "another seed");
    assert_ne!(e, b.iqm("hopper/oc", &runs), "another key draws another stream");
    assert_eq!(stream_id(""), 0xcbf2_9ce4_8422_2325, "FNV-1a offset basis");
    assert_eq!(stream_id("a"), 0xaf63_dc4c_8601_ec8c, "FNV-1a-64 of \"a\"");
    let one = b.iqm("single", &[7.0]);
    assert_eq!((one.lo, one.point, one.hi), (7.0, 7.0, 7.0), "one run: a degenerate interval");
}

#[test]
fn bootstrap_resamples_within_each_task() {
    let tasks = [vec![1.0, 1.0, 1.0], vec![5.0, 7.0]];
    let b = Bootstrap::default();
    // Task 0 always keeps its 3 values (all 1) and task 1 its 2: resampling never mixes tasks.
    let e = b.stratified_vec("strata", &tasks, |t| vec![mean(&t[0]), t[0].len() as f64, t[1].len() as f64, mean(&t[1])]);
    assert_eq!((e[0].lo, e[0].hi), (1.0, 1.0));
    assert_eq!((e[1].lo, e[1].hi, e[2].lo, e[2].hi), (3.0, 3.0, 2.0, 2.0));
    // Task 1's mean takes 5, 6, 7 with probability ¼, ½, ¼: the 95 % interval is [5, 7].
    assert_eq!((e[3].lo, e[3].point, e[3].hi), (5.0, 6.0, 7.0));
    // P(X > Y): X and Y resampled independently; here every resample has X above Y.
    let p = b.probability_of_improvement("p", &[vec![10.0, 11.0]], &[vec![1.0, 2.0, 3.0]]);
    assert_eq!((p.lo, p.point, p.hi), (1.0, 1.0, 1.0));
    let prof = b.performance_profile("prof", &tasks, &[0.0, 6.0, 10.0]);
    assert_eq!(prof.iter().map(|e| e.point).collect::<Vec<_>>(), vec![1.0, 0.2, 0.0]);
    assert_eq!((prof[1].lo, prof[1].hi), (0.0, 0.4), "0, 1 or 2 of 5 runs above 6");
}

/// Percentile bootstrap intervals of the IQM of 20 normal draws cover the true IQM (the mean,
/// by symmetry) at about the nominal 95 %: 400 simulated experiments.
#[test]
fn bootstrap_interval_covers_the_true_iqm_at_about_the_nominal_rate() {
    let normal = Normal::new(10.0, 2.0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let b = Bootstrap { resamples: 2000, confidence: 0.95, seed: 7 };
    let trials = 400;
    let mut covered = 0;
    for t in 0..trials {
        let x: Vec<f64> = (0..20).map(|_| normal.sample(&mut rng)).collect();
        let e = b.iqm(&format!("trial{t}"), &x);
        covered += usize::from(e.lo <= 10.0 && 10.0 <= e.hi);
    }
    let rate = covered as f64 / trials as f64;
    eprintln!("coverage {rate}");
    assert!((0.90..=0.98).contains(&rate), "coverage {rate}");
}

#[test]
fn adaptation_before_after_and_recovery() {
    use deoc::results::transfer::{adaptation, recovery_level};
    // 4 iterations at 100 (one episode each), the switch at index 4, then 20, 40, 95, 95, 95.
    let mut r: Vec<(Option<f64>, u64)> = vec![(Some(100.0), 1); 4];
    r.extend([20.0, 40.0, 95.0, 95.0, 95.0].map(|v| (Some(v), 1)));
    let a = adaptation(&r, 4, 2);
    assert_eq!(a.pre, Some(100.0));
    assert_eq!(a.post, Some(30.0), "mean of 20 and 40");
    // Windows of 2 from the switch: 30, 67.5, 95 → first ≥ 90 at k = 2.
    assert_eq!(a.recovery, Some(2));
    assert_eq!(a.after, 5);
    assert_eq!(recovery_level(100.0), 90.0);
    assert_eq!(recovery_level(-100.0), -110.0, "10 % worse for negative returns");
    // A window wider than the logged iterations after the switch: no recovery can be seen.
    assert_eq!(adaptation(&r, 4, 6).recovery, None);
    // Never drops: recovered at once.
    assert_eq!(adaptation(&[(Some(5.0), 2), (Some(5.0), 2), (Some(6.0), 1)], 1, 1).recovery, Some(0));
    // Episode weighting: (10·1 + 40·3) / 4.
    assert_eq!(adaptation(&[(Some(10.0), 1), (Some(40.0), 3), (Some(0.0), 1)], 2, 2).pre, Some(32.5));
    // Switch before anything was logged: no pre level, no recovery.
    let b = adaptation(&r, 0, 3);
    assert_eq!((b.pre, b.recovery), (None, None));
    // Nothing learned before the switch (a sparse task at 0): nothing to recover, not "recovered in 0".
    let z = adaptation(&[(Some(0.0), 3), (Some(0.0), 2), (Some(0.0), 4), (Some(0.0), 1)], 2, 2);
    assert_eq!((z.pre, z.post, z.recovery, z.nothing_to_recover()), (Some(0.0), Some(0.0), None, true));
    assert!(!a.nothing_to_recover());
}

#[test]
fn pearson_correlation_by_hand() {
    // x = 1,2,3,4; y = 2,1,4,3: means 2.5, 2.5; Sxy = 3, Sxx = Syy = 5 → r = 0.6.
    assert!((pearson(&[1.0, 2.0, 3.0, 4.0], &[2.0, 1.0, 4.0, 3.0]).unwrap() - 0.6).abs() < 1e-15);
    assert_eq!(pearson(&[1.0, 2.0, 3.0], &[-2.0, -4.0, -6.0]), Some(-1.0));
    assert_eq!(pearson(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]), None, "constant x");
    assert_eq!(pearson(&[1.0], &[2.0]), None, "one pair");
    assert_eq!(pearson(&[1.0, 2.0], &[2.0]), None, "unequal lengths");
}
