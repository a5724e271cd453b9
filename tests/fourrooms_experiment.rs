//! Experiment runner: determinism per seed and across thread counts, goal move, summaries.

use std::sync::atomic::{AtomicUsize, Ordering};

use deoc::fourrooms::config::{Algorithm, ExperimentConfig};
use deoc::fourrooms::env::BOTTOM_RIGHT_ROOM;
use deoc::fourrooms::experiment::{run_experiment, run_rng, run_single, AlgorithmResult, ExperimentResult, RunResult};
use deoc::fourrooms::summary::{mean_termination_map, oc_minus_tdeoc, steps_mean_std, window_mean};
use deoc::results::smooth::{moving_average, moving_average_segments};
use rand::RngCore;

fn small(threads: usize, seed: u64) -> ExperimentConfig {
    ExperimentConfig {
        runs: 4,
        episodes: 40,
        goal_move_episode: Some(20),
        snapshot_after_episodes: 20,
        root_seed: seed,
        threads,
        ..ExperimentConfig::default()
    }
}

fn none(_: usize, _: usize) {}

#[test]
fn same_seed_same_result_and_thread_count_does_not_matter() {
    let a = run_experiment(&small(1, 42), &none).unwrap();
    let b = run_experiment(&small(2, 42), &none).unwrap();
    let c = run_experiment(&small(3, 42), &none).unwrap();
    assert_eq!(a.algorithms, b.algorithms);
    assert_eq!(a.algorithms, c.algorithms);
    let d = run_experiment(&small(2, 43), &none).unwrap();
    assert_ne!(a.algorithms[0].runs[0].steps_per_episode, d.algorithms[0].runs[0].steps_per_episode);
    // A run does not depend on which other runs or algorithms are in the experiment.
    let single = run_single(&small(1, 42), Algorithm::Tdeoc, 2).unwrap();
    assert_eq!(single, a.runs(Algorithm::Tdeoc).unwrap()[2]);
    let only_tdeoc = ExperimentConfig { algorithms: vec![Algorithm::Tdeoc], ..small(2, 42) };
    let e = run_experiment(&only_tdeoc, &none).unwrap();
    assert_eq!(e.runs(Algorithm::Tdeoc), a.runs(Algorithm::Tdeoc));
}

#[test]
fn runs_have_distinct_streams_and_sane_contents() {
    let mut r00 = run_rng(5, Algorithm::Oc, 0);
    let mut r01 = run_rng(5, Algorithm::Oc, 1);
    let mut r10 = run_rng(5, Algorithm::Tdeoc, 0);
    let (x, y, z) = (r00.next_u64(), r01.next_u64(), r10.next_u64());
    assert!(x != y && x != z && y != z);
    assert_eq!(run_rng(5, Algorithm::Oc, 0).next_u64(), x);

    let calls = AtomicUsize::new(0);
    let last = AtomicUsize::new(0);
    let progress = |done: usize, total: usize| {
        calls.fetch_add(1, Ordering::SeqCst);
        last.fetch_max(done, Ordering::SeqCst);
        assert_eq!(total, 8);
    };
    let result = run_experiment(&small(2, 1), &progress).unwrap();
    assert_eq!(calls.load(Ordering::SeqCst), 8);
    assert_eq!(last.load(Ordering::SeqCst), 8);
    assert_eq!(result.algorithms.len(), 2);
    let goals: Vec<usize> = result.algorithms.iter().flat_map(|a| a.runs.iter().map(|r| r.moved_goal.unwrap())).collect();
    assert!(goals.iter().all(|g| BOTTOM_RIGHT_ROOM.contains(g)));
    for a in &result.algorithms {
        assert_eq!(a.runs.len(), 4);
        for r in &a.runs {
            assert_eq!(r.steps_per_episode.len(), 40);
            assert!(r.steps_per_episode.iter().all(|&s| (1..=1000).contains(&s)));
            assert_eq!(r.termination_at_snapshot.len(), 4);
            assert_eq!(r.termination_at_snapshot[0].len(), 104);
            assert!(r.termination_final.iter().flatten().all(|b| (0.0..=1.0).contains(b)));
            assert_ne!(r.termination_at_snapshot, r.termination_final);
        }
    }
}

#[test]
fn invalid_configs_are_rejected() {
    let c = ExperimentConfig { snapshot_after_episodes: 50, ..small(1, 0) };
    assert!(run_experiment(&c, &none).is_err());
    let c = ExperimentConfig { episodes: 0, ..small(1, 0) };
    assert!(run_experiment(&c, &none).is_err());
}

#[test]
fn both_learners_learn_to_reach_the_goal() {
    let config =
        ExperimentConfig { runs: 6, episodes: 300, goal_move_episode: None, snapshot_after_episodes: 300, ..ExperimentConfig::default() };
    let result = run_experiment(&config, &none).unwrap();
    for a in &result.algorithms {
        let early = window_mean(&a.runs, 0, 20).unwrap().mean;
        let late = window_mean(&a.runs, 250, 300).unwrap().mean;
        assert!(late < 60.0 && late < early / 2.0, "{}: early {early}, late {late}", a.algorithm);
    }
}

fn run(steps: Vec<u32>) -> RunResult {
    RunResult {
        initial_goal: 62,
        steps_per_episode: steps,
        moved_goal: None,
        termination_at_snapshot: vec![vec![0.2, 0.4]],
        termination_final: vec![vec![1.0, 0.0]],
    }
}

#[test]
fn summaries_match_hand_computation() {
    let runs = vec![run(vec![10, 20, 30, 40]), run(vec![30, 40, 50, 60])];
    let (mean, std) = steps_mean_std(&runs);
    assert_eq!(mean, vec![20.0, 30.0, 40.0, 50.0]);
    assert_eq!(std, vec![10.0; 4]);
    let w = window_mean(&runs, 1, 3).unwrap();
    assert_eq!(w.mean, 35.0); // run means 25 and 45
    assert!((w.std_error - 10.0).abs() < 1e-12); // sample std 14.142 / sqrt 2
    assert!(window_mean(&runs, 4, 6).is_none());
    assert_eq!(moving_average(&[1.0, 2.0, 3.0, 10.0], 1), vec![1.5, 2.0, 5.0, 6.5]);
    assert_eq!(moving_average_segments(&[1.0, 2.0, 3.0, 10.0], 1, &[2]), vec![1.5, 1.5, 6.5, 6.5]);
    let result = ExperimentResult {
        config: ExperimentConfig::default(),
        algorithms: vec![
            AlgorithmResult { algorithm: Algorithm::Oc, runs: runs.clone() },
            AlgorithmResult { algorithm: Algorithm::Tdeoc, runs: vec![run(vec![5, 5, 5, 5])] },
        ],
    };
    assert_eq!(oc_minus_tdeoc(&result, 0, 2), Some(25.0 - 5.0));
    let m = mean_termination_map(&runs, true);
    assert_eq!(m, vec![vec![0.2, 0.4]]);
    assert_eq!(mean_termination_map(&runs, false), vec![vec![1.0, 0.0]]);
}
