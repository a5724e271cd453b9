//! The one list of tasks: each task's name (its training subcommand and its name in experiment
//! files), its help line, its kind and its constructor. A new task is its own module plus one
//! line in [`TASKS`] (and its row of the spec's tables in `algo/presets.rs`, which
//! `tests/envs_registry.rs` checks is there). Callers ask a task's [`TaskKind`], never its name.
use super::miniworld::{task::MiniWorldTask, MiniWorldConfig, MiniWorldEnv, MiniWorldError, MiniWorldTMaze, OneRoom, Sidewalk, TMazeGoal};
use super::transfer::{HURDLE_SWITCH_ITERATIONS, ICE_WALL_SWITCH_ITERATIONS, TMAZE_SWITCH_ITERATIONS};
use super::{ant, halfcheetah, hopper, humanoid, transfer, walker2d, EnvError, EnvOptions, LocomotionEnv, ObstacleTask, TMaze, Task};

/// What kind of task it is: what the learner, video and report ask instead of the name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskKind {
    /// A MuJoCo locomotion task (Gymnasium v4): vector observations, continuous actions.
    Locomotion,
    /// A locomotion task with an obstacle that changes mid-run (transfer-tasks.md).
    Obstacle,
    /// The continuous point-mass TMaze whose goal is removed mid-run (transfer-tasks.md).
    Maze,
    /// A MiniWorld task: 80×60 RGB frames, discrete actions, an episode succeeds at its goal.
    Pixel,
}

impl TaskKind {
    /// True for the pixel tasks (frames in, discrete actions out).
    pub const fn observes_pixels(self) -> bool {
        matches!(self, TaskKind::Pixel)
    }

    /// True if an episode succeeds or fails by reaching a goal (the report shows success
    /// rates): the pixel tasks.
    pub const fn reports_success(self) -> bool {
        matches!(self, TaskKind::Pixel)
    }
}

/// How a task is built.
#[derive(Clone, Copy)]
pub enum Build {
    /// A physics task (MuJoCo dynamics, vector observations) from the task options.
    Physics(fn(&EnvOptions) -> Result<Box<dyn Task>, EnvError>),
    /// A pixel task: its MiniWorld world.
    Pixel(fn() -> Box<dyn MiniWorldTask>),
}

/// What changes mid-run in a transfer task (transfer-tasks.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Switch {
    /// The spec's switch point, in 2048-step iterations.
    pub after_iterations: u64,
    /// The obstacle that changes (`None`: the TMaze, whose switch removes a goal).
    pub obstacle: Option<ObstacleTask>,
}

/// One task of the registry.
#[derive(Clone, Copy)]
pub struct TaskEntry {
    /// Its name (CLI subcommand, experiment files, logs).
    pub name: &'static str,
    /// One line of help (the subcommand's).
    pub about: &'static str,
    /// Its kind.
    pub kind: TaskKind,
    /// True if it has a training subcommand (the fixed-arm MiniWorld TMazes are for tests and videos).
    pub subcommand: bool,
    /// Its mid-run switch (the transfer tasks).
    pub switch: Option<Switch>,
    /// True if it offers contact forces in its observation (`--contact-forces`: Ant).
    pub contact_forces: bool,
    /// Its constructor.
    pub build: Build,
}

impl std::fmt::Debug for TaskEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TaskEntry").field("name", &self.name).field("kind", &self.kind).finish_non_exhaustive()
    }
}

const fn vector(
    name: &'static str,
    about: &'static str,
    kind: TaskKind,
    build: fn(&EnvOptions) -> Result<Box<dyn Task>, EnvError>,
) -> TaskEntry {
    TaskEntry { name, about, kind, subcommand: true, switch: None, contact_forces: false, build: Build::Physics(build) }
}

impl TaskEntry {
    /// The entry with a mid-run switch after `after_iterations` of `obstacle` (or of a goal).
    const fn switching(self, after_iterations: u64, obstacle: Option<ObstacleTask>) -> TaskEntry {
        TaskEntry { switch: Some(Switch { after_iterations, obstacle }), ..self }
    }
    /// The entry with the contact-force option.
    const fn with_contact_forces(self) -> TaskEntry {
        TaskEntry { contact_forces: true, ..self }
    }
}

const fn pixel(name: &'static str, about: &'static str, subcommand: bool, build: fn() -> Box<dyn MiniWorldTask>) -> TaskEntry {
    TaskEntry { name, about, kind: TaskKind::Pixel, subcommand, switch: None, contact_forces: false, build: Build::Pixel(build) }
}

/// Every task: the vector tasks, then the pixel tasks.
pub const TASKS: [TaskEntry; 13] = [
    vector("halfcheetah", "Train on HalfCheetah-v4", TaskKind::Locomotion, |o| {
        Ok(Box::new(LocomotionEnv::new(halfcheetah::HalfCheetah, o.model_path.as_deref())?))
    }),
    vector("hopper", "Train on Hopper-v4", TaskKind::Locomotion, |o| {
        Ok(Box::new(LocomotionEnv::new(hopper::Hopper, o.model_path.as_deref())?))
    }),
    vector("walker2d", "Train on Walker2d-v4", TaskKind::Locomotion, |o| {
        Ok(Box::new(LocomotionEnv::new(walker2d::Walker2d, o.model_path.as_deref())?))
    }),
    vector("ant", "Train on Ant-v4 (27-dim observation; --contact-forces for 111)", TaskKind::Locomotion, |o| {
        Ok(Box::new(LocomotionEnv::new(ant::Ant::new(o.contact_forces), o.model_path.as_deref())?))
    })
    .with_contact_forces(),
    vector("humanoid", "Train on Humanoid-v4", TaskKind::Locomotion, |o| {
        Ok(Box::new(LocomotionEnv::new(humanoid::Humanoid, o.model_path.as_deref())?))
    }),
    vector("halfcheetah-hurdle", "Train on HalfCheetah with a hurdle that is raised mid-run (transfer task)", TaskKind::Obstacle, |o| {
        Ok(Box::new(transfer::make_obstacle_env(ObstacleTask::HalfCheetahHurdle, o)?))
    })
    .switching(HURDLE_SWITCH_ITERATIONS, Some(ObstacleTask::HalfCheetahHurdle)),
    vector("hopper-icewall", "Train on Hopper with an ice wall that moves mid-run (transfer task)", TaskKind::Obstacle, |o| {
        Ok(Box::new(transfer::make_obstacle_env(ObstacleTask::HopperIceWall, o)?))
    })
    .switching(ICE_WALL_SWITCH_ITERATIONS, Some(ObstacleTask::HopperIceWall)),
    vector("tmaze", "Train on the sparse TMaze whose most-visited goal is removed mid-run (transfer task)", TaskKind::Maze, |o| {
        Ok(Box::new(TMaze::from_options(o)?))
    })
    .switching(TMAZE_SWITCH_ITERATIONS, None),
    pixel("oneroom", "Train on MiniWorld-OneRoom from 80×60 pixels (CNN option-critic, discrete actions)", true, || Box::new(OneRoom)),
    pixel("miniworld-tmaze", "Train on MiniWorld-TMaze from 80×60 pixels (the continuous `tmaze` is the other TMaze)", true, || {
        Box::new(MiniWorldTMaze { goal: TMazeGoal::RandomArm })
    }),
    pixel("sidewalk", "Train on MiniWorld-Sidewalk from 80×60 pixels", true, || Box::new(Sidewalk)),
    pixel("miniworld-tmaze-left", "MiniWorld-TMaze with the box in the left arm", false, || {
        Box::new(MiniWorldTMaze { goal: TMazeGoal::Left })
    }),
    pixel("miniworld-tmaze-right", "MiniWorld-TMaze with the box in the right arm", false, || {
        Box::new(MiniWorldTMaze { goal: TMazeGoal::Right })
    }),
];

/// How many tasks observe pixels (`true`) or vectors (`false`).
const fn count(pixels: bool) -> usize {
    let (mut i, mut n) = (0, 0);
    while i < TASKS.len() {
        if TASKS[i].kind.observes_pixels() == pixels {
            n += 1;
        }
        i += 1;
    }
    n
}

/// The names of the tasks that observe pixels (`true`) or vectors (`false`), in registry order.
const fn names<const N: usize>(pixels: bool) -> [&'static str; N] {
    let mut out = [""; N];
    let (mut i, mut j) = (0, 0);
    while i < TASKS.len() {
        if TASKS[i].kind.observes_pixels() == pixels {
            out[j] = TASKS[i].name;
            j += 1;
        }
        i += 1;
    }
    out
}

/// Names of the vector-observation (physics) tasks, as typed on the command line.
pub const TASK_NAMES: [&str; count(false)] = names(false);
/// Names of the pixel tasks, as typed on the command line.
pub const PIXEL_TASK_NAMES: [&str; count(true)] = names(true);
/// Every task's name, in registry order.
pub const ALL_TASK_NAMES: [&str; TASKS.len()] = {
    let mut out = [""; TASKS.len()];
    let mut i = 0;
    while i < TASKS.len() {
        out[i] = TASKS[i].name;
        i += 1;
    }
    out
};

/// The task named `name`.
pub fn find(name: &str) -> Option<&'static TaskEntry> {
    TASKS.iter().find(|t| t.name == name)
}

/// The kind of the task named `name` (`None` for an unknown name).
pub fn kind_of(name: &str) -> Option<TaskKind> {
    find(name).map(|t| t.kind)
}

/// Builds the pixel task `name` with `config`; an unknown name lists the valid ones.
pub fn make_pixel_env(name: &str, config: MiniWorldConfig) -> Result<MiniWorldEnv, MiniWorldError> {
    match find(name).map(|t| t.build) {
        Some(Build::Pixel(world)) => MiniWorldEnv::new(world(), config),
        _ => Err(MiniWorldError::UnknownTask { name: name.to_string(), valid: PIXEL_TASK_NAMES.join(", ") }),
    }
}

/// The MiniWorld settings a pixel task `name` is made with from `options` (its action set;
/// the locomotion options are refused).
pub fn pixel_task_config(name: &str, options: &EnvOptions) -> Result<MiniWorldConfig, EnvError> {
    if options.contact_forces || options.model_path.is_some() || options.transfer.is_some() {
        return Err(EnvError::BadOption {
            task: name.to_string(),
            option: "contact_forces / model / transfer",
            reason: "pixel tasks have none of these options",
        });
    }
    Ok(MiniWorldConfig { actions: options.pixel_actions, ..MiniWorldConfig::default() })
}
