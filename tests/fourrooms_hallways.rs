//! Where the four-rooms options terminate (`fourrooms::hallways`, claim 4.1): the hallways of
//! the layout, the cells near them, and the β ratio by hand on made-up maps.
use deoc::fourrooms::hallways::{hallway_states, near_and_elsewhere, near_hallway_states};

#[test]
fn the_four_doorways_and_their_neighbours() {
    // Free cells row-major: the doorways at (3, 6), (6, 2), (7, 9) and (10, 6) are states 25,
    // 51, 62 (the thesis's initial goal, "east hallway") and 88 (in the bottom-right room's list).
    assert_eq!(hallway_states(), [25, 51, 62, 88]);
    let near = near_hallway_states();
    assert_eq!(near.len(), 12);
    for s in hallway_states() {
        assert!(near.contains(&s));
    }
    // (3, 5) and (3, 7) beside the top doorway; (5, 2) above the west one and (7, 2) below it.
    assert!(near.contains(&24) && near.contains(&26) && near.contains(&42) && near.contains(&58));
}

#[test]
fn the_ratio_by_hand() {
    let near = near_hallway_states();
    // Option 0: β 0.9 near the hallways, 0.1 elsewhere; option 1: 0.5 everywhere.
    let map =
        |near_value: f64, elsewhere: f64| (0..104).map(|s| if near.contains(&s) { near_value } else { elsewhere }).collect::<Vec<f64>>();
    let (n, e, ratio) = near_and_elsewhere(&[map(0.9, 0.1), map(0.5, 0.5)]).unwrap();
    assert!((n - 0.7).abs() < 1e-12 && (e - 0.3).abs() < 1e-12, "{n} {e}");
    assert!((ratio.unwrap() - 0.7 / 0.3).abs() < 1e-12);
    // Even everywhere: 1. Never terminating elsewhere: no ratio.
    assert_eq!(near_and_elsewhere(&[map(0.25, 0.25)]).unwrap().2, Some(1.0));
    assert_eq!(near_and_elsewhere(&[map(0.5, 0.0)]).unwrap().2, None);
    assert_eq!(near_and_elsewhere(&[]), None);
}
