//! The task registry (`envs::registry`) is the one list of tasks: every entry builds, has its
//! row of the spec's tables, is a training subcommand when it says so, and its kind is what
//! callers see (pixels or vectors, success rates or not).
use clap::Parser;
use deoc::algo::config::{Algo, TrainConfig};
use deoc::cli::Cli;
use deoc::envs::{kind_of, make, EnvOptions, ObsShape, Snapshot, TaskKind, ALL_TASK_NAMES, PIXEL_TASK_NAMES, TASKS, TASK_NAMES};
use deoc::results::success::is_goal_task;

#[test]
fn the_name_lists_come_from_the_registry() {
    let names: Vec<&str> = TASKS.iter().map(|t| t.name).collect();
    assert_eq!(names, ALL_TASK_NAMES);
    let mut unique = names.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), names.len(), "task names are unique");
    let vector: Vec<&str> = TASKS.iter().filter(|t| t.kind != TaskKind::Pixel).map(|t| t.name).collect();
    let pixel: Vec<&str> = TASKS.iter().filter(|t| t.kind == TaskKind::Pixel).map(|t| t.name).collect();
    assert_eq!(TASK_NAMES.to_vec(), vector);
    assert_eq!(PIXEL_TASK_NAMES.to_vec(), pixel);
    assert_eq!(pixel, ["oneroom", "miniworld-tmaze", "sidewalk", "miniworld-tmaze-left", "miniworld-tmaze-right"]);
    assert_eq!(deoc::algo::presets::TASK_NAMES, ALL_TASK_NAMES);
}

#[test]
fn every_task_has_presets_for_every_algorithm() {
    for t in &TASKS {
        for algo in Algo::ALL {
            let cfg = TrainConfig::for_task(t.name, algo).unwrap_or_else(|e| panic!("{} {algo}: {e}", t.name));
            cfg.validate().unwrap_or_else(|e| panic!("{} {algo}: {e}", t.name));
        }
    }
}

#[test]
fn every_task_builds_with_the_observations_its_kind_says() {
    for t in &TASKS {
        let task = make(t.name, &EnvOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", t.name));
        let spec = task.spec();
        assert_eq!((spec.name.as_str(), spec.kind), (t.name, t.kind), "the task says what its entry says");
        let pixels = matches!(spec.obs, ObsShape::Pixels(_));
        assert_eq!(pixels, t.kind.observes_pixels(), "{}", t.name);
        assert_eq!(kind_of(t.name), Some(t.kind), "{}", t.name);
        assert_eq!(is_goal_task(t.name), t.kind == TaskKind::Pixel, "{}", t.name);
        // What a video films, asked of the task: a camera and qpos, or the world and its frames.
        assert_eq!(task.shot().is_none(), pixels, "{}", t.name);
        assert_eq!(matches!(task.snapshot(), Some(Snapshot::World { .. })), pixels, "{}", t.name);
        assert_eq!(task.physics().is_none(), pixels, "{}", t.name);
        assert_eq!(spec.dt.is_none(), pixels, "{}", t.name);
        // The transfer tasks, and only they, switch mid-run.
        assert_eq!(t.switch.is_some(), matches!(t.kind, TaskKind::Obstacle | TaskKind::Maze), "{}", t.name);
    }
    assert!(kind_of("hoper").is_none() && !is_goal_task("hoper"));
    let err = make("hoper", &EnvOptions::default()).err().expect("unknown").to_string();
    assert!(err.contains("unknown task \"hoper\"") && err.contains("hopper"), "{err}");
}

#[test]
fn the_training_subcommands_are_the_registry_entries_that_ask_for_one() {
    for t in &TASKS {
        let parsed = Cli::try_parse_from(["mujoco-train", t.name, "--seed", "3"]);
        match (t.subcommand, parsed) {
            (true, Ok(cli)) => {
                let (task, args) = cli.command.training().expect("a training subcommand");
                assert_eq!(task, t.name);
                assert_eq!(args.settings.given, [("seed", serde_json::json!(3))]);
            }
            (false, Err(e)) => assert!(e.to_string().contains("unrecognized subcommand"), "{}: {e}", t.name),
            (want, got) => panic!("{}: subcommand {want}, parsed {got:?}", t.name),
        }
    }
    let help = Cli::try_parse_from(["mujoco-train", "--help"]).unwrap_err().to_string();
    for t in TASKS.iter().filter(|t| t.subcommand) {
        assert!(help.contains(&format!("  {:<19} {}", t.name, t.about)), "{}: {help}", t.name);
    }
}
