//! Start and goal placement of the three tasks against the ranges of pixel-tasks.md §3–§5, in
//! both placement versions (no rendering: the tasks' placement code on their rooms), plus the
//! worlds' wall segments and mesh sizes.
use deoc::envs::miniworld::assets::Assets;
use deoc::envs::miniworld::task::{MiniWorldTask, Placer};
use deoc::envs::miniworld::world::{EntityKind, World, BOX_RADIUS};
use deoc::envs::miniworld::{MiniWorldTMaze, OneRoom, PlacementVersion, Sidewalk, TMazeGoal};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_4, PI};

const EPISODES: usize = 4000;

/// Per episode: (box position, box yaw, agent position, agent yaw, cone yaws).
type Sample = ([f64; 2], f64, [f64; 2], f64, Vec<f64>);

fn sample(task: &dyn MiniWorldTask, version: PlacementVersion, seed: u64) -> Vec<Sample> {
    let assets = Assets::locate(None);
    let radii: Vec<f64> = task
        .meshes()
        .iter()
        .map(|m| {
            let e = assets.mesh_extents(m.name).unwrap();
            e.radius(e.scale_for_height(m.height))
        })
        .collect();
    let empty = World::new(task.rooms().unwrap());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..EPISODES)
        .map(|_| {
            let mut world = empty.clone();
            let (apos, adir) = task.place(&mut Placer { world: &mut world, rng: &mut rng, version, mesh_radii: &radii }).unwrap();
            let b = world.entities.iter().find(|e| e.kind == EntityKind::GoalBox).unwrap();
            let cones = world.entities.iter().filter(|e| matches!(e.kind, EntityKind::Mesh(i) if i > 0)).map(|e| e.dir).collect();
            (b.pos, b.dir, apos, adir, cones)
        })
        .collect()
}

/// Every value in [lo, hi] (hi exclusive when `open`), and the observed extremes within 3 % of
/// the width from the bounds (so a too narrow region fails too).
fn fills(name: &str, values: impl Iterator<Item = f64>, lo: f64, hi: f64, open: bool) {
    let v: Vec<f64> = values.collect();
    let (min, max) = (v.iter().cloned().fold(f64::INFINITY, f64::min), v.iter().cloned().fold(f64::NEG_INFINITY, f64::max));
    let slack = 1e-9;
    assert!(min >= lo - slack && (if open { max < hi } else { max <= hi + slack }), "{name}: [{min}, {max}] outside [{lo}, {hi}]");
    let tol = 0.03 * (hi - lo);
    assert!(min - lo < tol && hi - max < tol, "{name}: [{min}, {max}] does not fill [{lo}, {hi}]");
}

fn yaws(name: &str, s: &[Sample], lo: f64, hi: f64, agent: bool) {
    fills(name, s.iter().map(|x| if agent { x.3 } else { x.1 }), lo, hi, true);
}

#[test]
fn oneroom_placement() {
    for version in [PlacementVersion::Miniworld2020, PlacementVersion::Miniworld2_1] {
        let s = sample(&OneRoom, version, 1);
        for axis in 0..2 {
            fills("box", s.iter().map(|x| x.0[axis]), 0.565685, 9.434315, false);
            fills("agent", s.iter().map(|x| x.2[axis]), 0.4, 9.6, false);
        }
        let min_gap = s.iter().map(|x| (x.0[0] - x.2[0]).hypot(x.0[1] - x.2[1])).fold(f64::INFINITY, f64::min);
        assert!((0.965685..1.05).contains(&min_gap), "{min_gap}");
        yaws("box yaw", &s, -PI, PI, false);
        yaws("agent yaw", &s, -PI, PI, true);
        // The agent can start within goal range (distance < 1.152685).
        assert!(s.iter().any(|x| (x.0[0] - x.2[0]).hypot(x.0[1] - x.2[1]) < 1.152685));
    }
}

#[test]
fn tmaze_placement() {
    for (version, z_lo, x_hi, x_open) in
        [(PlacementVersion::Miniworld2020, 6.565685, 7.6, false), (PlacementVersion::Miniworld2_1, 5.434315, 8.0, true)]
    {
        let s = sample(&MiniWorldTMaze { goal: TMazeGoal::RandomArm }, version, 2);
        fills("box x", s.iter().map(|x| x.0[0]), 8.565685, 11.434315, false);
        fills("box |z|", s.iter().map(|x| x.0[1].abs()), z_lo, 7.434315, false);
        let minus = s.iter().filter(|x| x.0[1] < 0.0).count() as f64 / EPISODES as f64;
        assert!((minus - 0.5).abs() < 0.03, "arm 0 (−z) chosen {minus}");
        fills("agent x", s.iter().map(|x| x.2[0]), -0.6, x_hi, x_open);
        fills("agent z", s.iter().map(|x| x.2[1]), -1.6, 1.6, false);
        yaws("agent yaw", &s, -FRAC_PI_4, FRAC_PI_4, true);
        yaws("box yaw", &s, -PI, PI, false);
    }
}

#[test]
fn tmaze_left_and_right_land_within_the_box_radius_of_the_target() {
    for (goal, z) in [(TMazeGoal::Left, -6.0), (TMazeGoal::Right, 6.0)] {
        for version in [PlacementVersion::Miniworld2020, PlacementVersion::Miniworld2_1] {
            let s = sample(&MiniWorldTMaze { goal }, version, 3);
            fills("box x", s.iter().map(|x| x.0[0]), 10.0 - BOX_RADIUS, 10.0 + BOX_RADIUS, false);
            fills("box z", s.iter().map(|x| x.0[1]), z - BOX_RADIUS, z + BOX_RADIUS, false);
        }
    }
}

#[test]
fn sidewalk_placement() {
    for (version, bx_hi, bz, ax_hi, az_hi, open) in [
        (PlacementVersion::Miniworld2020, -0.565685, (10.565685, 11.434315), -0.4, 1.1, false),
        (PlacementVersion::Miniworld2_1, 0.0, (9.434315, 11.434315), 0.0, 1.9, true),
    ] {
        let s = sample(&Sidewalk, version, 4);
        fills("box x", s.iter().map(|x| x.0[0]), -2.434315, bx_hi, open);
        fills("box z", s.iter().map(|x| x.0[1]), bz.0, bz.1, false);
        fills("agent x", s.iter().map(|x| x.2[0]), -2.6, ax_hi, open);
        fills("agent z", s.iter().map(|x| x.2[1]), 0.4, az_hi, false);
        assert!(s.iter().all(|x| x.4.len() == 5));
        fills("cone yaw", s.iter().flat_map(|x| x.4.clone()), -PI, PI, true);
    }
}

#[test]
fn seeded_placement_repeats_and_seeds_differ() {
    let a = sample(&Sidewalk, PlacementVersion::Miniworld2020, 7);
    assert_eq!(a, sample(&Sidewalk, PlacementVersion::Miniworld2020, 7));
    assert_ne!(a, sample(&Sidewalk, PlacementVersion::Miniworld2020, 8));
}

#[test]
fn wall_segments_are_the_specs() {
    let round = |w: &World| {
        let mut v: Vec<[i64; 4]> = w
            .segments()
            .iter()
            .map(|s| {
                let (a, b) = if s[0] <= s[1] { (s[0], s[1]) } else { (s[1], s[0]) };
                [a[0], a[1], b[0], b[1]].map(|c| (c * 1000.0).round() as i64)
            })
            .collect();
        v.sort();
        v
    };
    let k = |c: [f64; 4]| c.map(|x| (x * 1000.0).round() as i64);
    let expect = |list: Vec<[f64; 4]>| {
        let mut v: Vec<[i64; 4]> = list.into_iter().map(k).collect();
        v.sort();
        v
    };
    assert_eq!(
        round(&World::new(OneRoom.rooms().unwrap())),
        expect(vec![[0.0, 0.0, 0.0, 10.0], [0.0, 0.0, 10.0, 0.0], [0.0, 10.0, 10.0, 10.0], [10.0, 0.0, 10.0, 10.0]])
    );
    // TMaze: z = ±2 (x −1..8), x = −1, x = 12 (z −8..8), z = ±8 (x 8..12), x = 8 over z −8..−2 and 2..8.
    assert_eq!(
        round(&World::new(MiniWorldTMaze::default().rooms().unwrap())),
        expect(vec![
            [-1.0, -2.0, 8.0, -2.0],
            [-1.0, 2.0, 8.0, 2.0],
            [-1.0, -2.0, -1.0, 2.0],
            [12.0, -8.0, 12.0, 8.0],
            [8.0, -8.0, 12.0, -8.0],
            [8.0, 8.0, 12.0, 8.0],
            [8.0, -8.0, 8.0, -2.0],
            [8.0, 2.0, 8.0, 8.0],
        ])
    );
    // Sidewalk: z = 0 and 12 (x −3..0), x = −3; street x = 6, z = ±80, x = 0 over z −80..0 and 12..80.
    assert_eq!(
        round(&World::new(Sidewalk.rooms().unwrap())),
        expect(vec![
            [-3.0, 0.0, 0.0, 0.0],
            [-3.0, 12.0, 0.0, 12.0],
            [-3.0, 0.0, -3.0, 12.0],
            [6.0, -80.0, 6.0, 80.0],
            [0.0, -80.0, 6.0, -80.0],
            [0.0, 80.0, 6.0, 80.0],
            [0.0, -80.0, 0.0, 0.0],
            [0.0, 12.0, 0.0, 80.0],
        ])
    );
}

#[test]
fn mesh_scale_and_radius_are_miniworlds() {
    let assets = Assets::locate(None);
    for (name, height, scale, radius) in [("building", 30.0, 8.69565, 19.1975), ("cone", 0.75, 0.0237922, 0.336473)] {
        let e = assets.mesh_extents(name).unwrap();
        let s = e.scale_for_height(height);
        assert!((s / scale - 1.0).abs() < 1e-5, "{name} scale {s}");
        assert!((e.radius(s) / radius - 1.0).abs() < 1e-5, "{name} radius {}", e.radius(s));
        assert!(e.shift.iter().all(|c| c.abs() < 1e-9), "{name} needs no shift: {:?}", e.shift);
    }
    // MiniWorld's centring quirk: the "max" is the smallest per-slot maximum.
    let obj = "v 0 0 0\nv 4 0 0\nv 0 2 0\nv 0 0 1\nf 1 2 3\nf 2 3 4\n";
    let e = deoc::envs::miniworld::assets::obj_extents(obj).unwrap();
    // Slot maxima of x: max(0, 4) = 4, max(4, 0) = 4, max(0, 0) = 0 → quirk max 0, mean 0.
    assert_eq!(e.shift, [0.0, 0.0, 0.0]);
    assert_eq!(e.max, [4.0, 2.0, 1.0]);
    assert!(deoc::envs::miniworld::assets::obj_extents("v 0 0 0\nf 1 1 1 1\n").unwrap_err().contains("triangle"));
}
