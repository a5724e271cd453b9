//! The continuous sparse-reward TMaze of transfer-tasks.md (thesis §4.3.3, §4.4.1, after
//! Khetarpal et al. 2020): a point mass pushed by two motors; reaching a rewarded goal pays +1
//! and ends the episode. At the first reset at or after the switch point, the goal visited most
//! so far stops paying (and no longer ends the episode).
use super::noise::Noise;
use super::registry::TaskKind;
use super::shot::Shot;
use super::task::{physics_snapshot, planar_position, ObsRef, ObsShape, Snapshot, Task, TaskSpec};
use super::transfer::{STEPS_PER_ITERATION, TMAZE_SWITCH_ITERATIONS};
use super::{EnvError, EnvOptions, EnvState, StepOutcome, TaskSwitch};
use crate::mujoco::{Data, Model, ObjKind, PhysicsState};
use crate::nn::ActionDist;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::sync::Arc;

/// Task name as on the command line.
pub const TMAZE_NAME: &str = "tmaze";
/// Episode cap (truncation).
pub const TMAZE_MAX_EPISODE_STEPS: usize = 500;
/// MuJoCo steps per env step (timestep 0.01 → dt 0.02).
pub const TMAZE_FRAME_SKIP: usize = 2;
/// Goal centres (x, y): index 0 = right (0.3, 0.3), index 1 = left (−0.3, 0.3).
pub const GOALS: [[f64; 2]; 2] = [[0.3, 0.3], [-0.3, 0.3]];
/// Names of the goals, as the model's marker sites.
pub const GOAL_NAMES: [&str; 2] = ["goal_right", "goal_left"];
/// A goal is reached when |x − gx| ≤ this and |y − gy| ≤ this.
pub const GOAL_HALF_WIDTH: f64 = 0.1;
/// Reward for reaching a rewarded goal.
pub const GOAL_REWARD: f64 = 1.0;
/// The camera of its video: straight down at the maze, which spans x ∈ [−0.42, 0.42],
/// y ∈ [−0.22, 0.47] (`mjcf/tmaze.xml`).
pub const TMAZE_SHOT: Shot = Shot::Top { centre: [0.0, 0.125, 0.0], distance: 1.0 };
/// Reset noise U(−0.01, 0.01) on qpos and qvel.
const RESET_NOISE: f64 = 0.01;
/// qpos must equal the ball's world (x, y) to within this at the reference pose.
const POSITION_TOLERANCE: f64 = 1e-9;

/// The maze's walls as segments (from, to) in the ball's plane: the axes of the capsules of
/// `mjcf/tmaze.xml` (radius 0.02), for figures (`tests/envs_tmaze.rs` reads them back from the file).
pub const WALLS: [([f64; 2], [f64; 2]); 8] = [
    ([-0.1, -0.2], [0.1, -0.2]),
    ([0.1, -0.2], [0.1, 0.2]),
    ([-0.1, -0.2], [-0.1, 0.2]),
    ([0.1, 0.2], [0.4, 0.2]),
    ([-0.4, 0.2], [-0.1, 0.2]),
    ([0.4, 0.2], [0.4, 0.45]),
    ([-0.4, 0.2], [-0.4, 0.45]),
    ([-0.4, 0.45], [0.4, 0.45]),
];

/// The stem as a box (lower-left, upper-right corner): the inside of the vertical hallway below
/// the bar, where [`TMazeRegion::of`] says `Stem`.
pub const STEM_BOX: ([f64; 2], [f64; 2]) = ([-0.1, -0.2], [0.1, 0.2]);

/// The parts of the maze the localisation statistics compare (issue 18; thesis Fig. 4.13).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TMazeRegion {
    /// The vertical hallway below the bar: |x| ≤ 0.1, y < 0.2.
    Stem,
    /// Where the stem meets the bar: |x| ≤ 0.1, y ≥ 0.2.
    Junction,
    /// The bar left and right of the junction: |x| > 0.1.
    Arms,
}

impl TMazeRegion {
    /// Every region, in the order the report lists them.
    pub const ALL: [TMazeRegion; 3] = [TMazeRegion::Stem, TMazeRegion::Junction, TMazeRegion::Arms];

    /// The region of the ball's position (x, y) (walls at x = ±0.1 and y = 0.2).
    pub fn of(x: f64, y: f64) -> TMazeRegion {
        if x.abs() > 0.1 {
            TMazeRegion::Arms
        } else if y < 0.2 {
            TMazeRegion::Stem
        } else {
            TMazeRegion::Junction
        }
    }

    /// The region's name in tables and claims.
    pub fn name(self) -> &'static str {
        match self {
            TMazeRegion::Stem => "stem",
            TMazeRegion::Junction => "junction",
            TMazeRegion::Arms => "arms",
        }
    }
}

/// Whether `position` (x, y) lies in the half-width-0.1 box around `goal`.
pub fn goal_reached(position: [f64; 2], goal: [f64; 2]) -> bool {
    (position[0] - goal[0]).abs() <= GOAL_HALF_WIDTH && (position[1] - goal[1]).abs() <= GOAL_HALF_WIDTH
}

/// Index of the goal the switch removes: the most visited; on a tie the right goal (0.3, 0.3)
/// is kept, so the left one (index 1) goes.
pub fn goal_to_remove(visits: [u64; 2]) -> usize {
    if visits[0] > visits[1] {
        0
    } else {
        1
    }
}

/// The TMaze's saved state: physics, observation, counters, the goals' visit counts and which
/// goals pay, and the reset RNG.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TMazeState {
    /// The MuJoCo state.
    pub physics: PhysicsState,
    /// The current observation (x, y).
    pub obs: [f64; 2],
    /// Steps into the current episode.
    pub elapsed: usize,
    /// Successful steps over the env's lifetime.
    pub total_steps: u64,
    /// The episode has ended (or never started).
    pub needs_reset: bool,
    /// Which goals pay.
    pub rewarded: [bool; 2],
    /// Episodes that reached each goal.
    pub visits: [u64; 2],
    /// Goals reached in the current episode.
    pub reached_this_episode: [bool; 2],
    /// The most visited goal has been removed.
    pub switched: bool,
    /// The reset-noise RNG.
    pub rng: ChaCha8Rng,
}

/// The TMaze task.
pub struct TMaze {
    data: Data,
    spec: TaskSpec,
    obs: [f64; 2],
    rng: ChaCha8Rng,
    elapsed: usize,
    needs_reset: bool,
    total_steps: u64,
    switch_after_steps: u64,
    rewarded: [bool; 2],
    visits: [u64; 2],
    reached_this_episode: [bool; 2],
    switched: bool,
    pending: Option<TaskSwitch>,
}

impl TMaze {
    /// Loads the built-in model (or `model`) and sets the switch point.
    pub fn new(switch_after_steps: u64, model: Option<Model>) -> Result<TMaze, EnvError> {
        let model = match model {
            Some(m) => m,
            None => Model::from_xml_str_named(include_str!("../../mjcf/tmaze.xml"), "mjcf/tmaze.xml (built-in)")?,
        };
        let mismatch = |reason: String| EnvError::ModelMismatch { task: TMAZE_NAME, origin: model.origin().to_string(), reason };
        if (model.nq(), model.nv(), model.nu()) != (2, 2, 2) {
            return Err(mismatch(format!("expected nq/nv/nu = 2/2/2, the model has {}/{}/{}", model.nq(), model.nv(), model.nu())));
        }
        let ball = model.id(ObjKind::Body, "ball")?;
        let range = model.actuator_ctrlrange();
        let spec = TaskSpec {
            name: TMAZE_NAME.to_string(),
            kind: TaskKind::Maze,
            obs: ObsShape::Vector(2),
            actions: ActionDist::Gaussian { act_dim: 2 },
            action_low: range.chunks(2).map(|r| r[0]).collect(),
            action_high: range.chunks(2).map(|r| r[1]).collect(),
            max_episode_steps: TMAZE_MAX_EPISODE_STEPS,
            dt: Some(model.timestep() * TMAZE_FRAME_SKIP as f64),
        };
        let mut data = Data::new(Arc::new(model))?;
        data.forward()?;
        let xy = &data.xpos()[3 * ball..3 * ball + 2];
        if (xy[0] - data.qpos()[0]).abs() > POSITION_TOLERANCE || (xy[1] - data.qpos()[1]).abs() > POSITION_TOLERANCE {
            let reason = format!("qpos {:?} is not the ball's world (x, y) {xy:?}", data.qpos());
            return Err(EnvError::ModelMismatch { task: TMAZE_NAME, origin: data.model().origin().to_string(), reason });
        }
        Ok(TMaze {
            data,
            spec,
            obs: [0.0; 2],
            rng: ChaCha8Rng::seed_from_u64(0),
            elapsed: 0,
            needs_reset: true,
            total_steps: 0,
            switch_after_steps,
            rewarded: [true; 2],
            visits: [0; 2],
            reached_this_episode: [false; 2],
            switched: false,
            pending: None,
        })
    }

    /// Builds the task from `make`'s options (`transfer` must not carry an obstacle).
    pub(crate) fn from_options(options: &EnvOptions) -> Result<TMaze, EnvError> {
        let bad = |option: &'static str, reason: &'static str| EnvError::BadOption { task: TMAZE_NAME.to_string(), option, reason };
        let switch_after_steps = match &options.transfer {
            None => TMAZE_SWITCH_ITERATIONS * STEPS_PER_ITERATION,
            Some(s) if s.obstacle.is_some() => return Err(bad("transfer.obstacle", "tmaze has no obstacle (its switch removes a goal)")),
            Some(s) => s.switch_after_steps,
        };
        let model = match &options.model_path {
            Some(p) => Some(Model::from_xml_path(p)?),
            None => None,
        };
        TMaze::new(switch_after_steps, model)
    }

    /// Episodes that reached each goal so far (indexed like [`GOALS`]).
    pub fn goal_visits(&self) -> [u64; 2] {
        self.visits
    }
    /// Which goals pay (indexed like [`GOALS`]).
    pub fn rewarded_goals(&self) -> [bool; 2] {
        self.rewarded
    }
    /// Successful steps over the env's lifetime (the switch point counts these).
    pub fn total_steps(&self) -> u64 {
        self.total_steps
    }

    fn apply_due_switch(&mut self) {
        if self.switched || self.total_steps < self.switch_after_steps {
            return;
        }
        let removed = goal_to_remove(self.visits);
        let kept = 1 - removed;
        self.rewarded[removed] = false;
        self.switched = true;
        let [gx, gy] = GOALS[removed];
        self.pending = Some(TaskSwitch {
            at_env_step: self.total_steps,
            description: format!("goal ({gx}, {gy}) stops paying (visits: right {}, left {})", self.visits[0], self.visits[1]),
            details: json!({
                "task": TMAZE_NAME,
                "switch_after_steps": self.switch_after_steps,
                "removed_goal": GOALS[removed],
                "removed_goal_name": GOAL_NAMES[removed],
                "kept_goal": GOALS[kept],
                "kept_goal_name": GOAL_NAMES[kept],
                "goals": GOALS,
                "visits": self.visits,
            }),
        });
    }

    fn finish_reset(&mut self) -> Result<ObsRef<'_>, EnvError> {
        self.data.forward()?;
        self.observe();
        self.elapsed = 0;
        self.needs_reset = false;
        self.reached_this_episode = [false; 2];
        Ok(ObsRef::Vector(&self.obs))
    }

    fn observe(&mut self) {
        self.obs.copy_from_slice(&self.data.qpos()[..2]);
    }

    fn simulate(&mut self, action: &[f64]) -> Result<(), EnvError> {
        self.data.set_ctrl(action)?;
        for _ in 0..TMAZE_FRAME_SKIP {
            self.data.step()?;
        }
        Ok(())
    }
}

impl Task for TMaze {
    fn spec(&self) -> &TaskSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<ObsRef<'_>, EnvError> {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        self.apply_due_switch();
        self.data.reset();
        Noise::Uniform(RESET_NOISE).apply(self.data.qpos_mut(), &mut self.rng);
        Noise::Uniform(RESET_NOISE).apply(self.data.qvel_mut(), &mut self.rng);
        self.finish_reset()
    }

    fn reset_exact(&mut self) -> Result<ObsRef<'_>, EnvError> {
        self.apply_due_switch();
        self.data.reset();
        self.finish_reset()
    }

    fn step(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError> {
        super::core::check_action(&self.spec, self.needs_reset, action)?;
        if let Err(e) = self.simulate(action) {
            self.needs_reset = true;
            return Err(e);
        }
        self.total_steps += 1;
        self.observe();
        let mut reward = 0.0;
        let mut terminated = false;
        for (i, goal) in GOALS.iter().enumerate() {
            if !goal_reached(self.obs, *goal) {
                continue;
            }
            if !self.reached_this_episode[i] {
                self.reached_this_episode[i] = true;
                self.visits[i] += 1;
            }
            if self.rewarded[i] {
                reward += GOAL_REWARD;
                terminated = true;
            }
        }
        self.elapsed += 1;
        let truncated = self.elapsed >= self.spec.max_episode_steps;
        self.needs_reset = terminated || truncated;
        Ok(StepOutcome { reward, terminated, truncated, terms: vec![("goal", reward)] })
    }

    fn observation(&self) -> ObsRef<'_> {
        ObsRef::Vector(&self.obs)
    }
    fn physics(&self) -> Option<&Data> {
        Some(&self.data)
    }
    fn agent_position(&self) -> [f64; 2] {
        planar_position(&self.data)
    }
    fn snapshot(&self) -> Option<Snapshot> {
        physics_snapshot(&self.data)
    }
    fn shot(&self) -> Option<Shot> {
        Some(TMAZE_SHOT)
    }
    fn take_task_switch(&mut self) -> Option<TaskSwitch> {
        self.pending.take()
    }
    fn save_state(&self) -> Result<EnvState, EnvError> {
        Ok(EnvState::TMaze(TMazeState {
            physics: self.data.physics_state(),
            obs: self.obs,
            elapsed: self.elapsed,
            total_steps: self.total_steps,
            needs_reset: self.needs_reset,
            rewarded: self.rewarded,
            visits: self.visits,
            reached_this_episode: self.reached_this_episode,
            switched: self.switched,
            rng: self.rng.clone(),
        }))
    }
    fn restore_state(&mut self, state: &EnvState) -> Result<(), EnvError> {
        let EnvState::TMaze(s) = state else {
            return Err(EnvError::StateMismatch { task: TMAZE_NAME.to_string(), reason: format!("it is a {} task's state", state.kind()) });
        };
        self.data.restore_physics_state(&s.physics)?;
        self.obs = s.obs;
        self.elapsed = s.elapsed;
        self.total_steps = s.total_steps;
        self.needs_reset = s.needs_reset;
        self.rewarded = s.rewarded;
        self.visits = s.visits;
        self.reached_this_episode = s.reached_this_episode;
        self.switched = s.switched;
        self.pending = None;
        self.rng = s.rng.clone();
        Ok(())
    }
}
