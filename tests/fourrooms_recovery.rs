//! The four-rooms recovery statistics (algorithms.md §9 note): peak per-episode mean in the 30
//! episodes after the move and the 1000–1010 / –1030 / –1100 window means, per algorithm and for
//! OC − TDEOC, each with a 95 % bootstrap CI over runs; checked on hand-built results.
use deoc::fourrooms::config::{Algorithm, ExperimentConfig};
use deoc::fourrooms::experiment::{AlgorithmResult, ExperimentResult, RunResult};
use deoc::fourrooms::recovery::{recovery_stats, recovery_table, RecoveryStats};

fn run(steps: &[u32]) -> RunResult {
    RunResult {
        initial_goal: 62,
        steps_per_episode: steps.to_vec(),
        moved_goal: Some(70),
        termination_at_snapshot: vec![],
        termination_final: vec![],
    }
}

fn result(oc: &[&[u32]], tdeoc: &[&[u32]], move_at: Option<usize>, seed: u64) -> ExperimentResult {
    let config = ExperimentConfig {
        runs: oc.len(),
        episodes: oc[0].len(),
        goal_move_episode: move_at,
        root_seed: seed,
        ..ExperimentConfig::default()
    };
    ExperimentResult {
        config,
        algorithms: vec![
            AlgorithmResult { algorithm: Algorithm::Oc, runs: oc.iter().map(|s| run(s)).collect() },
            AlgorithmResult { algorithm: Algorithm::Tdeoc, runs: tdeoc.iter().map(|s| run(s)).collect() },
        ],
    }
}

fn stats(r: &ExperimentResult) -> RecoveryStats {
    recovery_stats(r).expect("a goal move with episodes after it")
}

#[test]
fn identical_runs_give_hand_computed_values_and_degenerate_intervals() {
    // Move at episode 2 of 6: the peak searches episodes 2..6 (fewer than 30 exist), windows
    // [2, 6) (cut at the end) for all three lengths.
    let oc: &[u32] = &[10, 10, 50, 90, 30, 20];
    let td: &[u32] = &[10, 10, 40, 20, 10, 10];
    let s = stats(&result(&[oc, oc, oc], &[td, td, td], Some(2), 0));
    assert_eq!((s.move_episode, s.peak_episodes, s.resamples), (2, 4, 10_000));
    let (o, t, g) = (&s.algorithms[0].recovery, &s.algorithms[1].recovery, s.gap.as_ref().unwrap());
    assert_eq!((o.peak.episode, o.peak.steps.point), (3, 90.0));
    assert_eq!((t.peak.episode, t.peak.steps.point), (2, 40.0));
    // Gap curve 10, 70, 20, 10: peak 70 at episode 3.
    assert_eq!((g.peak.episode, g.peak.steps.point), (3, 70.0));
    for w in &o.windows {
        assert_eq!((w.start, w.end, w.mean.point), (2, 6, 47.5));
    }
    assert_eq!(t.windows[0].mean.point, 20.0);
    assert_eq!(g.windows[2].mean.point, 27.5);
    // Every resample of identical runs is the same: the intervals collapse onto the value.
    for r in [o, t, g] {
        assert_eq!((r.peak.steps.lo, r.peak.steps.hi), (r.peak.steps.point, r.peak.steps.point));
        for w in &r.windows {
            assert_eq!((w.mean.lo, w.mean.hi), (w.mean.point, w.mean.point));
        }
    }
}

#[test]
fn two_runs_give_the_two_extremes_as_the_95_percent_interval() {
    // With runs a and b the resampled mean is a, (a+b)/2 or b with probabilities ¼, ½, ¼, so the
    // 2.5 % and 97.5 % quantiles of 10 000 resamples are a and b.
    let a: &[u32] = &[5, 100, 100, 100];
    let b: &[u32] = &[5, 300, 300, 300];
    let s = stats(&result(&[a, b], &[a, a], Some(1), 7));
    let o = &s.algorithms[0].recovery;
    assert_eq!(o.windows[0].mean.point, 200.0);
    assert_eq!((o.windows[0].mean.lo, o.windows[0].mean.hi), (100.0, 300.0));
    assert_eq!((o.peak.steps.point, o.peak.steps.lo, o.peak.steps.hi), (200.0, 100.0, 300.0));
    // The gap: TDEOC is constant 100, so the gap interval is OC's shifted by −100.
    let g = s.gap.as_ref().unwrap();
    assert_eq!((g.windows[1].mean.point, g.windows[1].mean.lo, g.windows[1].mean.hi), (100.0, 0.0, 200.0));
}

#[test]
fn intervals_are_reproducible_and_follow_the_root_seed() {
    let runs: Vec<Vec<u32>> = (0..12u32).map(|r| (0..40).map(|e| 20 + (r * 37 + e * 11) % 90).collect()).collect();
    let refs: Vec<&[u32]> = runs.iter().map(|r| r.as_slice()).collect();
    let a = stats(&result(&refs[..6], &refs[6..], Some(5), 3));
    assert_eq!(a, stats(&result(&refs[..6], &refs[6..], Some(5), 3)));
    let b = stats(&result(&refs[..6], &refs[6..], Some(5), 4));
    assert_eq!(a.algorithms[0].recovery.windows[0].mean.point, b.algorithms[0].recovery.windows[0].mean.point);
    assert_ne!(a.algorithms[0].recovery.windows[0].mean.lo, b.algorithms[0].recovery.windows[0].mean.lo);
    for r in a.algorithms.iter().map(|x| &x.recovery).chain(a.gap.as_ref()) {
        assert!(r.peak.steps.lo <= r.peak.steps.hi);
        for w in &r.windows {
            assert!(w.mean.lo <= w.mean.point && w.mean.point <= w.mean.hi, "{w:?}");
        }
    }
    // Windows: [5, 15), [5, 35), [5, 40) (cut at 40 episodes); the peak over 30 episodes.
    let w: Vec<(usize, usize)> = a.algorithms[0].recovery.windows.iter().map(|w| (w.start, w.end)).collect();
    assert_eq!(w, vec![(5, 15), (5, 35), (5, 40)]);
    assert_eq!(a.peak_episodes, 30);
    let table = recovery_table(&a);
    assert!(
        table.contains("| peak per-episode mean, 5–35 |") && table.contains("| mean, 5–15 |") && table.contains("OC − TDEOC"),
        "{table}"
    );
}

#[test]
fn no_goal_move_no_statistics() {
    let r: &[u32] = &[10, 20, 30];
    assert!(recovery_stats(&result(&[r], &[r], None, 0)).is_none());
    assert!(recovery_stats(&result(&[r], &[r], Some(3), 0)).is_none(), "no episode after the move");
    // One algorithm only: per-algorithm statistics, no gap.
    let mut one = result(&[r], &[r], Some(1), 0);
    one.algorithms.pop();
    let s = recovery_stats(&one).unwrap();
    assert_eq!(s.algorithms.len(), 1);
    assert!(s.gap.is_none());
}
