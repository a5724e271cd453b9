//! Four-rooms dynamics: numbering, walls, slip, goal, reset, goal-move cells, step cap.

use std::collections::HashSet;

use deoc::fourrooms::env::{FourRooms, BOTTOM_RIGHT_ROOM, DEFAULT_GOAL, NUM_STATES};
use deoc::fourrooms::error::FourRoomsError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const UP: usize = 0;
const DOWN: usize = 1;
const LEFT: usize = 2;
const RIGHT: usize = 3;

fn env() -> FourRooms {
    FourRooms::new(1.0 / 3.0, 1000).unwrap()
}

#[test]
fn cells_are_numbered_row_major_and_62_is_the_east_hallway() {
    let e = env();
    assert_eq!(e.num_states(), NUM_STATES);
    assert_eq!(e.num_states(), 104);
    assert_eq!(e.cell(62).unwrap(), (7, 9));
    assert_eq!(e.state_at(7, 9), Some(62));
    assert_eq!(e.cell(0).unwrap(), (1, 1));
    assert_eq!(e.cell(5).unwrap(), (1, 7)); // (1,6) is a wall
    assert_eq!(e.cell(103).unwrap(), (11, 11));
    assert_eq!(e.state_at(0, 0), None);
    assert_eq!(e.state_at(7, 8), None);
    assert_eq!(e.state_at(13, 0), None);
    assert_eq!(DEFAULT_GOAL, 62);
    assert_eq!(e.goal(), 62);
    for s in 0..104 {
        let (r, c) = e.cell(s).unwrap();
        assert_eq!(e.state_at(r, c), Some(s));
    }
    assert!(matches!(e.cell(104), Err(FourRoomsError::InvalidState { state: 104, .. })));
}

#[test]
fn goal_move_cells_are_the_bottom_right_room_and_its_west_hallway() {
    let e = env();
    let mut expected: HashSet<usize> =
        (8..=11).flat_map(|r| (7..=11).map(move |c| (r, c))).map(|(r, c)| e.state_at(r, c).unwrap()).collect();
    expected.insert(e.state_at(10, 6).unwrap());
    assert_eq!(e.cell(88).unwrap(), (10, 6));
    let listed: HashSet<usize> = BOTTOM_RIGHT_ROOM.iter().copied().collect();
    assert_eq!(listed.len(), 21);
    assert_eq!(listed, expected);
}

#[test]
fn walls_block_and_never_slip() {
    let mut e = env();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..500 {
        e.set_state(0).unwrap(); // (1,1): walls up and left
        for a in [UP, LEFT] {
            let out = e.step(a, &mut rng).unwrap();
            assert_eq!(out.state, 0);
            assert!(!out.slipped);
            assert_eq!(out.reward, 0.0);
        }
    }
}

#[test]
fn slip_happens_one_third_of_the_time_to_uniform_free_neighbours() {
    let mut e = env();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let start = e.state_at(2, 2).unwrap();
    let intended = e.state_at(2, 3).unwrap();
    let neighbours = e.free_neighbours(intended).unwrap().to_vec();
    assert_eq!(neighbours.len(), 4);
    let trials = 60_000;
    let mut slips = 0usize;
    let mut landed = vec![0usize; NUM_STATES];
    for _ in 0..trials {
        e.set_state(start).unwrap();
        let out = e.step(RIGHT, &mut rng).unwrap();
        landed[out.state] += 1;
        if out.slipped {
            slips += 1;
            assert!(neighbours.contains(&out.state));
        } else {
            assert_eq!(out.state, intended);
        }
    }
    let rate = slips as f64 / trials as f64;
    assert!((rate - 1.0 / 3.0).abs() < 0.01, "slip rate {rate}");
    assert!((landed[intended] as f64 / trials as f64 - 2.0 / 3.0).abs() < 0.01);
    for &n in &neighbours {
        let f = landed[n] as f64 / trials as f64;
        assert!((f - 1.0 / 12.0).abs() < 0.006, "neighbour {n}: {f}");
    }
}

#[test]
fn entering_the_goal_gives_reward_one_and_ends_the_episode() {
    let mut e = FourRooms::new(0.0, 1000).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    e.set_state(e.state_at(6, 9).unwrap()).unwrap();
    let out = e.step(DOWN, &mut rng).unwrap();
    assert_eq!(out.state, 62);
    assert_eq!(out.reward, 1.0);
    assert!(out.done);
    assert!(!out.truncated);
    // With slip, done and reward 1 exactly when the final cell is the goal.
    let mut e = env();
    let (mut done, mut trials) = (0, 0);
    for _ in 0..3000 {
        e.set_state(e.state_at(6, 9).unwrap()).unwrap();
        let out = e.step(DOWN, &mut rng).unwrap();
        assert_eq!(out.done, out.state == 62);
        assert_eq!(out.reward, if out.done { 1.0 } else { 0.0 });
        done += usize::from(out.done);
        trials += 1;
    }
    // Stay in the goal unless the slip moves away (62 has two free neighbours, neither is 62).
    let f = done as f64 / trials as f64;
    assert!((f - 2.0 / 3.0).abs() < 0.03, "{f}");
}

#[test]
fn set_goal_moves_reward_and_reset_avoids_the_goal() {
    let mut e = FourRooms::new(0.0, 1000).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    e.set_goal(100).unwrap();
    assert_eq!(e.goal(), 100);
    e.set_state(e.state_at(7, 9).unwrap()).unwrap();
    let out = e.step(UP, &mut rng).unwrap(); // old goal region no longer rewarding
    assert_eq!(out.reward, 0.0);
    let mut seen = vec![0usize; NUM_STATES];
    for _ in 0..20_600 {
        seen[e.reset(&mut rng)] += 1;
        assert_eq!(e.steps(), 0);
    }
    assert_eq!(seen[100], 0);
    for (s, &n) in seen.iter().enumerate().filter(|&(s, _)| s != 100) {
        assert!((120..=290).contains(&n), "state {s} started {n} times (expected ~200)");
    }
    assert!(matches!(e.set_goal(104), Err(FourRoomsError::InvalidState { .. })));
    assert!(matches!(e.step(4, &mut rng), Err(FourRoomsError::InvalidAction { action: 4 })));
}

#[test]
fn step_cap_truncates() {
    let mut e = FourRooms::new(1.0 / 3.0, 3).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    e.set_state(0).unwrap();
    assert!(!e.step(UP, &mut rng).unwrap().truncated);
    assert!(!e.step(UP, &mut rng).unwrap().truncated);
    let out = e.step(UP, &mut rng).unwrap();
    assert!(out.truncated && !out.done);
    assert!(FourRooms::new(1.5, 10).is_err());
    assert!(FourRooms::new(0.3, 0).is_err());
}
