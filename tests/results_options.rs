//! What the options do (`results::options`), on hand-made iteration records with hand-computed
//! values: a scripted pair of options that differ by construction, and one whose options are
//! the same; step-weighted means and pooled standard deviations; the window read.
use deoc::log::messages::IterationMetrics;
use deoc::results::options::{last_iterations, OptionProfile};

fn discrete(option_steps: Vec<u64>, share: Vec<f64>) -> IterationMetrics {
    IterationMetrics {
        option_steps,
        action_share_by_option: share,
        option_duration_quantiles: vec![1.0, 4.0, 9.0, 20.0],
        ..Default::default()
    }
}

#[test]
fn options_that_differ_by_construction_are_specialised_and_the_same_ones_are_not() {
    // Option 0 only turns (left and right alike), option 1 only moves forward.
    let scripted = [discrete(vec![60, 40], vec![0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0])];
    let p = OptionProfile::of(&scripted).unwrap();
    assert_eq!(p.step_share, [0.6, 0.4]);
    assert_eq!(p.specialisation(), Some(1.0));
    assert_eq!(p.turn_share(), [1.0, 0.0]);
    assert_eq!(p.turn_shares_of_top_two(), Some((1.0, 0.0)));
    assert_eq!((p.duration_median, p.duration_p90), (Some(4.0), Some(9.0)));
    // Both options act alike: 30 % left, 30 % right, 40 % forward.
    let same = [discrete(vec![50, 50], vec![0.3, 0.3, 0.4, 0.0, 0.3, 0.3, 0.4, 0.0])];
    let p = OptionProfile::of(&same).unwrap();
    assert_eq!(p.specialisation(), Some(0.0));
    assert_eq!(p.turn_shares_of_top_two(), Some((0.6, 0.6)));
    // Half the mass moved: TV distance ½·(|0.5−0.25| + |0.5−0.25| + |0−0.5|) = 0.5.
    let half = [discrete(vec![50, 50], vec![0.5, 0.5, 0.0, 0.0, 0.25, 0.25, 0.5, 0.0])];
    assert_eq!(OptionProfile::of(&half).unwrap().specialisation(), Some(0.5));
    // One option did all the steps: nothing to compare.
    let one = [discrete(vec![100, 0], vec![0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])];
    assert_eq!(OptionProfile::of(&one).unwrap().specialisation(), None);
}

#[test]
fn continuous_profiles_are_step_weighted_with_pooled_standard_deviations() {
    // One action dimension. Option 0: 10 steps of mean 1, std 0, then 30 of mean 3, std 1;
    // option 1: mean −0.5, std 0.5 both times.
    let it = |steps0: u64, mean0: f64, std0: f64| IterationMetrics {
        option_steps: vec![steps0, 20],
        action_mean_by_option: vec![mean0, -0.5],
        action_std_by_option: vec![std0, 0.5],
        ..Default::default()
    };
    // 20 iterations: the profile reads the last 2 (the first 18 would say otherwise).
    let mut its: Vec<IterationMetrics> = (0..18).map(|_| it(40, 100.0, 0.0)).collect();
    its.extend([it(10, 1.0, 0.0), it(30, 3.0, 1.0)]);
    let p = OptionProfile::of(&its).unwrap();
    assert!(!p.discrete && p.width == 1);
    // Mean (10·1 + 30·3) / 40 = 2.5; variance (10·(0 + 1.5²) + 30·(1 + 0.5²)) / 40 = 1.5.
    assert_eq!(p.action_mean, [2.5, -0.5]);
    assert_eq!(p.action_std, [1.5f64.sqrt(), 0.5]);
    assert_eq!(p.step_share, [40.0 / 80.0, 40.0 / 80.0]);
    // Cohen's d: 3 / √((1.5 + 0.25) / 2).
    assert_eq!(p.specialisation(), Some(3.0 / 0.875f64.sqrt()));
    assert!(p.turn_share().is_empty() && p.turn_shares_of_top_two().is_none());
    // The same means: 0.
    let alike = IterationMetrics {
        option_steps: vec![5, 5],
        action_mean_by_option: vec![0.2, 0.2],
        action_std_by_option: vec![1.0, 1.0],
        ..Default::default()
    };
    assert_eq!(OptionProfile::of(&[alike]).unwrap().specialisation(), Some(0.0));
}

#[test]
fn the_profile_reads_the_last_tenth_of_the_iterations() {
    let its: Vec<IterationMetrics> = (0..25).map(|i| IterationMetrics { iteration: i, ..Default::default() }).collect();
    assert_eq!(last_iterations(&its).iter().map(|m| m.iteration).collect::<Vec<_>>(), [22, 23, 24]);
    assert_eq!(last_iterations(&its[..1]).len(), 1);
    assert!(last_iterations(&[]).is_empty());
    // Early iterations do not count: only the last (option 1 turning) is read of these 5.
    let mut its: Vec<IterationMetrics> = (0..4).map(|_| discrete(vec![50, 50], vec![0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0])).collect();
    its.push(discrete(vec![50, 50], vec![0.0, 0.0, 1.0, 0.0, 0.5, 0.5, 0.0, 0.0]));
    assert_eq!(OptionProfile::of(&its).unwrap().turn_share(), [0.0, 1.0]);
    // A log written before these statistics has no profile.
    assert!(OptionProfile::of(&[IterationMetrics { option_steps: vec![5, 5], ..Default::default() }]).is_none());
}

#[test]
fn a_long_window_reads_every_tenth_iteration_the_same_from_a_record_as_from_the_log() {
    use deoc::log::compact::{keeps_action_stats, ACTION_STATS_STRIDE};
    assert_eq!(ACTION_STATS_STRIDE, 10);
    // Option 0's mean action is the iteration's index; option 1 steps vary with it.
    let it = |i: u64| IterationMetrics {
        iteration: i,
        option_steps: vec![100, i % 7],
        action_mean_by_option: vec![i as f64, -1.0],
        action_std_by_option: vec![1.0, 0.5],
        ..Default::default()
    };
    let log: Vec<IterationMetrics> = (0..300).map(it).collect();
    // What a compact record keeps: all of the first 100 iterations, then every tenth.
    let record: Vec<IterationMetrics> = log
        .iter()
        .map(|m| match keeps_action_stats(m.iteration) {
            true => m.clone(),
            false => IterationMetrics { action_mean_by_option: Vec::new(), action_std_by_option: Vec::new(), ..m.clone() },
        })
        .collect();
    assert_eq!(record.iter().filter(|m| !m.action_mean_by_option.is_empty()).count(), 100 + 20);
    // 300 iterations: the window is 270..299, its action statistics those of 270, 280, 290:
    // option 0's mean (270 + 280 + 290) / 3 = 280 (equal steps), its std pooled
    // √(1 + (10² + 0 + 10²) / 3); the step shares over all 30 iterations.
    let p = OptionProfile::of(&log).unwrap();
    assert_eq!(p.action_mean[0], 280.0);
    assert_eq!(p.action_std[0], (1.0 + 200.0 / 3.0f64).sqrt());
    let steps1: u64 = (270..300).map(|i| i % 7).sum();
    assert_eq!(p.step_share[0], 3000.0 / (3000.0 + steps1 as f64));
    // Any cut of the run (a short window reads all its iterations) gives the same profile.
    for n in [1, 5, 50, 90, 91, 99, 100, 101, 150, 219, 300] {
        assert_eq!(OptionProfile::of(&log[..n]), OptionProfile::of(&record[..n]), "the first {n} iterations");
    }
    // 90 iterations (a window of 9) read all of theirs: 81..89, mean 85.
    assert_eq!(OptionProfile::of(&log[..90]).unwrap().action_mean[0], 85.0);
}
