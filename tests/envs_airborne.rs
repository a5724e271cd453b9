//! "In the air" (thesis Fig. 4.15): a locomotion task reports whether any geom touches its floor
//! after a step, from MuJoCo's own contact list; the learner counts its termination decisions
//! in the air and on the ground (`airborne_counts`), by hand on a made-up rollout and in a run.
use deoc::algo::option_stats::airborne_counts;
use deoc::algo::rollout::Rollout;
use deoc::envs::{make, EnvOptions, EnvState};
use deoc::log::messages::IterationMetrics;
use deoc::results::localisation::RegionCounts;

#[test]
fn the_hopper_standing_touches_the_floor_and_lifted_one_metre_does_not() {
    let mut env = make("hopper", &EnvOptions::default()).unwrap();
    env.reset(Some(3)).unwrap();
    assert_eq!(env.airborne(), Some(true), "no contacts are computed before the first step");
    // It starts with its foot a little above the floor (Gymnasium's init) and lands at once.
    let first_contact = (1..=100).find(|_| {
        env.step(&[0.0; 3]).unwrap();
        env.airborne() == Some(false)
    });
    assert!(first_contact.is_some_and(|n| n <= 20), "lands within 20 steps: {first_contact:?}");
    let EnvState::Locomotion(mut state) = env.save_state().unwrap() else { panic!("a locomotion state") };
    state.physics.qpos[1] += 1.0;
    env.restore_state(&EnvState::Locomotion(state)).unwrap();
    env.step(&[0.0; 3]).unwrap();
    assert_eq!(env.airborne(), Some(true), "a metre above the floor");
    // Falling back down: it lands within two seconds (250 steps of 8 ms).
    let landed = (0..250).any(|_| {
        env.step(&[0.0; 3]).unwrap();
        env.airborne() == Some(false)
    });
    assert!(landed);
    // Every locomotion model has its floor; the TMaze is not a locomotion task.
    for task in ["halfcheetah", "walker2d", "ant", "humanoid", "halfcheetah-hurdle", "hopper-icewall"] {
        let mut env = make(task, &EnvOptions::default()).unwrap();
        env.reset(Some(3)).unwrap();
        env.step(&vec![0.0; env.spec().act_dim()]).unwrap();
        assert!(env.airborne().is_some(), "{task}");
    }
    assert_eq!(make("tmaze", &EnvOptions::default()).unwrap().airborne(), None);
}

#[test]
fn decisions_in_the_air_and_on_the_ground_by_hand() {
    // Six steps: in the air at 0, 1, 4; step 3 ends the episode (no decision); terminations at 1 and 2.
    let r = Rollout {
        options: vec![0, 0, 1, 1, 0, 0],
        airborne: [true, true, false, true, true, false].map(Some).to_vec(),
        switched: vec![false, true, true, false, false, false],
        terminated: vec![false, false, false, true, false, false],
        truncated: vec![false; 6],
        ..Default::default()
    };
    // In the air: decisions at 0, 1, 4, one termination; on the ground: 2, 5, one termination.
    assert_eq!(airborne_counts(&r, 2), [3, 1, 2, 1]);
    assert!(airborne_counts(&r, 1).is_empty(), "PPO has no terminations");
    let no_floor = Rollout { airborne: vec![None; 6], ..r.clone() };
    assert!(airborne_counts(&no_floor, 2).is_empty());
    // Pooled over the last half of the iterations: (1 + 3) / (3 + 5) terminations per decision
    // in the air, (1 + 0) / (2 + 6) on the ground.
    let it = |c: Vec<u64>| IterationMetrics { airborne_counts: c, ..Default::default() };
    // The first half (the first two of four iterations) is not read.
    let its = [it(vec![100, 100, 1, 1]), it(vec![100, 0, 1, 1]), it(vec![3, 1, 2, 1]), it(vec![5, 3, 6, 0])];
    let c = RegionCounts::airborne(&its).unwrap();
    assert_eq!(c, RegionCounts { decisions_in: 8, terminations_in: 4, decisions_out: 8, terminations_out: 1 });
    assert_eq!(c.enrichment(), Some(4.0));
    assert_eq!(c.base_rate(), Some(0.5));
    // Of three iterations, the last ⌈3/2⌉ = 2 are read.
    assert_eq!(RegionCounts::airborne(&its[1..]), Some(c));
    assert_eq!(RegionCounts::airborne(&[it(Vec::new())]), None);
}
