//! Where options terminate: the TMaze's regions and the termination enrichment of a region, on
//! hand-made paths with hand-counted decisions.
use deoc::envs::tmaze::TMazeRegion;
use deoc::log::TrajectoryRecord;
use deoc::results::localisation::{phase, RegionCounts};

/// A path through `points` (s_0 … s_n), terminating after the steps in `terminations`.
fn path(points: &[(f64, f64)], terminations: &[usize], switched: bool) -> TrajectoryRecord {
    let mut p = TrajectoryRecord::start([points[0].0, points[0].1], switched);
    for (t, &(x, y)) in points[1..].iter().enumerate() {
        p.push(0, [x, y], terminations.contains(&t));
    }
    p
}

#[test]
fn the_tmaze_regions_follow_its_walls() {
    assert_eq!(TMazeRegion::of(0.0, -0.1), TMazeRegion::Stem);
    assert_eq!(TMazeRegion::of(0.09, 0.19), TMazeRegion::Stem);
    assert_eq!(TMazeRegion::of(0.0, 0.3), TMazeRegion::Junction);
    assert_eq!(TMazeRegion::of(-0.3, 0.3), TMazeRegion::Arms);
    assert_eq!(TMazeRegion::of(0.11, 0.25), TMazeRegion::Arms);
}

#[test]
fn enrichment_by_hand() {
    // s_1 … s_6: stem, stem, stem, junction, arm, arm (the step into s_6 ends the episode: no
    // decision). Terminations after steps 0 and 1 (stem) and 4 (arm).
    let a = path(&[(0.0, -0.1), (0.0, -0.05), (0.0, 0.0), (0.0, 0.1), (0.0, 0.3), (0.2, 0.3), (0.3, 0.3)], &[0, 1, 4], false);
    // After the switch: four stem decisions, none terminating; one junction decision terminating.
    let b = path(&[(0.0, -0.1), (0.0, -0.09), (0.0, -0.08), (0.0, -0.07), (0.0, -0.06), (0.0, 0.25), (0.0, 0.3)], &[4], true);
    let stem = |x: f64, y: f64| TMazeRegion::of(x, y) == TMazeRegion::Stem;
    let before = RegionCounts::of(phase(&[a.clone(), b.clone()], false), stem);
    assert_eq!(before, RegionCounts { decisions_in: 3, terminations_in: 2, decisions_out: 2, terminations_out: 1 });
    // (2/3) / (1/2) = 4/3; base rate 3/5.
    assert!((before.enrichment().unwrap() - 4.0 / 3.0).abs() < 1e-15);
    assert_eq!(before.base_rate(), Some(0.6));
    let after = RegionCounts::of(phase(&[a.clone(), b.clone()], true), stem);
    assert_eq!(after, RegionCounts { decisions_in: 4, terminations_in: 0, decisions_out: 1, terminations_out: 1 });
    assert_eq!(after.enrichment(), Some(0.0));
    // Both phases: (2/7) / (2/3) = 3/7.
    let both = RegionCounts::of([&a, &b], stem);
    assert!((both.enrichment().unwrap() - 3.0 / 7.0).abs() < 1e-15);
    // No terminations outside, or nothing outside: undefined.
    let only_stem = path(&[(0.0, -0.1), (0.0, -0.05), (0.0, 0.0), (0.0, 0.05)], &[0], false);
    assert_eq!(RegionCounts::of([&only_stem], stem).enrichment(), None);
    assert_eq!(RegionCounts::of(std::iter::empty(), stem).base_rate(), None);
}
