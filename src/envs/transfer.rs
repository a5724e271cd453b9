//! The obstacle transfer tasks of transfer-tasks.md (thesis §4.3): HalfCheetah hurdle and Hopper
//! ice wall. Each is its base task (same reward, termination, reset noise, 1000-step limit, frame
//! skip) on the base MJCF plus one world-fixed box, with an obstacle sensor appended to the
//! observation. The box changes once per run, at the first reset at or after the switch point.
//!
//! A compiled model is immutable, so both models (before and after the switch) are compiled at
//! construction from the built-in MJCF text with the box element rewritten, and the simulation
//! data is re-made on the second model at the reset that applies the switch.
use super::core::{LocomotionEnv, TaskRules};
use super::halfcheetah::HalfCheetah;
use super::hopper::Hopper;
use super::registry::TaskKind;
use super::shot::Shot;
use super::task::{ObsRef, Snapshot, Task, TaskSpec};
use super::{EnvError, EnvOptions, EnvState, StepOutcome, TaskSwitch};
use crate::mujoco::{Data, Model, ObjKind};
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::sync::Arc;

/// Env steps per training iteration (2048-step rollouts); the spec's switch points count these.
pub const STEPS_PER_ITERATION: u64 = 2048;
/// Iterations before the hurdle is raised (transfer-tasks.md).
pub const HURDLE_SWITCH_ITERATIONS: u64 = 1000;
/// Iterations before the ice wall moves.
pub const ICE_WALL_SWITCH_ITERATIONS: u64 = 500;
/// Iterations before the TMaze's most-visited goal is removed.
pub const TMAZE_SWITCH_ITERATIONS: u64 = 100;

/// Range of the obstacle sensor (m): it reads 1 − d/range for 0 ≤ d ≤ range, else 0.
pub const SENSOR_RANGE: f64 = 1.0;

/// Hurdle box centre x (m); its near face is at 10.0 − 0.15.
pub const HURDLE_CENTRE_X: f64 = 10.0;
/// Hurdle half-extent along x (m).
pub const HURDLE_HALF_X: f64 = 0.15;
/// Hurdle half-extent along y (m).
pub const HURDLE_HALF_Y: f64 = 1.0;
/// Hurdle top height above the floor before the switch (m).
pub const HURDLE_HEIGHT_BEFORE: f64 = 0.18;
/// Hurdle top height above the floor after the switch (m).
pub const HURDLE_HEIGHT_AFTER: f64 = 0.30;

/// Ice-wall block centre x before the switch (m).
pub const ICE_WALL_CENTRE_X_BEFORE: f64 = 2.8;
/// Ice-wall block centre x after the switch (m): 0.5 m further away.
pub const ICE_WALL_CENTRE_X_AFTER: f64 = 3.3;
/// Ice-wall block centre z (m); with half-height 0.12 its top is at 0.18 m.
pub const ICE_WALL_CENTRE_Z: f64 = 0.06;
/// Ice-wall block half-extents (x, y, z) (m).
pub const ICE_WALL_HALF_EXTENTS: [f64; 3] = [0.25, 0.4, 0.12];
/// The ice wall's near face must be at least this far ahead (m): the hopper's foot capsule
/// reaches x = 0.32 at its reference pose, so a nearer block would start inside it.
pub const ICE_WALL_MIN_NEAR_FACE_X: f64 = 0.5;

/// Proximity sensor: `1 − d/range` where `d = near_face_x − reference_x` when `0 ≤ d ≤ range`,
/// else 0 (also once passed, and for a non-positive range or non-finite inputs).
pub fn proximity(near_face_x: f64, reference_x: f64, range: f64) -> f64 {
    let d = near_face_x - reference_x;
    if range > 0.0 && (0.0..=range).contains(&d) {
        1.0 - d / range
    } else {
        0.0
    }
}

/// An axis-aligned box fixed to the world (MJCF `pos` = `centre`, `size` = `half_extents`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoxObstacle {
    /// Centre (x, y, z) in the world (m).
    pub centre: [f64; 3],
    /// Half-extents along x, y, z (m).
    pub half_extents: [f64; 3],
}

impl BoxObstacle {
    /// The spec's hurdle with its top `top_height` above the floor (the box stands on the floor).
    pub fn hurdle(top_height: f64) -> BoxObstacle {
        let half_z = top_height / 2.0;
        BoxObstacle { centre: [HURDLE_CENTRE_X, 0.0, half_z], half_extents: [HURDLE_HALF_X, HURDLE_HALF_Y, half_z] }
    }

    /// The spec's ice-wall block with its centre at `centre_x`.
    pub fn ice_wall(centre_x: f64) -> BoxObstacle {
        BoxObstacle { centre: [centre_x, 0.0, ICE_WALL_CENTRE_Z], half_extents: ICE_WALL_HALF_EXTENTS }
    }

    /// x of the face the robot meets first (centre x − half-extent x).
    pub fn near_face_x(&self) -> f64 {
        self.centre[0] - self.half_extents[0]
    }

    /// Height of the top face above z = 0 (m).
    pub fn top(&self) -> f64 {
        self.centre[2] + self.half_extents[2]
    }

    fn is_valid(&self) -> bool {
        self.centre.iter().all(|c| c.is_finite()) && self.half_extents.iter().all(|h| h.is_finite() && *h > 0.0)
    }

    /// The MJCF element of this box as it appears in the task's XML file (one line).
    fn mjcf_element(&self, name: &str, rgba: &str) -> String {
        let [x, y, z] = self.centre;
        let [hx, hy, hz] = self.half_extents;
        format!(
            r#"<geom conaffinity="1" condim="1" contype="1" name="{name}" pos="{x} {y} {z}" priority="1" rgba="{rgba}" size="{hx} {hy} {hz}" type="box"/>"#
        )
    }

    fn to_json(self) -> serde_json::Value {
        json!({ "centre": self.centre, "half_extents": self.half_extents, "near_face_x": self.near_face_x(), "top": self.top() })
    }
}

/// What a transfer task's switch changes, in the spec's terms.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ObstacleChange {
    /// `halfcheetah-hurdle`: the hurdle's top height above the floor (m), before and after.
    HurdleHeight {
        /// Before the switch (spec default 0.18).
        before: f64,
        /// After the switch (spec default 0.30).
        after: f64,
    },
    /// `hopper-icewall`: the ice wall's centre x (m), before and after.
    IceWallCentreX {
        /// Before the switch (spec default 2.8).
        before: f64,
        /// After the switch (spec default 3.3).
        after: f64,
    },
}

/// When a transfer task switches and (optionally) to what; `EnvOptions::transfer`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferSwitch {
    /// The change is applied at the first reset at or after this many steps of the env's own.
    pub switch_after_steps: u64,
    /// The obstacle before/after (`None`: the spec's; must be `None` for `tmaze`).
    pub obstacle: Option<ObstacleChange>,
}

impl TransferSwitch {
    /// The switch asked for by an iteration count and/or obstacle values before and after (the
    /// CLI's `--switch-after-iterations`, `--obstacle-before/--obstacle-after`; an experiment's
    /// `switch_after_iterations`, `obstacle_before`, `obstacle_after`); `None` if neither is
    /// given (the task's own switch). Refused for tasks that do not switch or have no obstacle.
    pub fn requested(
        task: &str,
        steps_per_iteration: usize,
        after_iterations: Option<u64>,
        obstacle: Option<(f64, f64)>,
    ) -> Result<Option<TransferSwitch>, EnvError> {
        if after_iterations.is_none() && obstacle.is_none() {
            return Ok(None);
        }
        let entry = super::registry::find(task);
        let Some(mut switch) = TransferSwitch::default_for(task) else {
            return Err(bad_option(
                task,
                "switch_after_iterations",
                "the switch settings apply to the transfer tasks only (halfcheetah-hurdle, hopper-icewall, tmaze)",
            ));
        };
        if let Some(n) = after_iterations {
            switch.switch_after_steps = n * steps_per_iteration as u64;
        }
        if let Some((before, after)) = obstacle {
            switch.obstacle = Some(match entry.and_then(|e| e.switch?.obstacle) {
                Some(ObstacleTask::HalfCheetahHurdle) => ObstacleChange::HurdleHeight { before, after },
                Some(ObstacleTask::HopperIceWall) => ObstacleChange::IceWallCentreX { before, after },
                None => return Err(bad_option(task, "obstacle_before", "only halfcheetah-hurdle and hopper-icewall have an obstacle")),
            });
        }
        Ok(Some(switch))
    }

    /// The spec's switch of a transfer task, as its registry entry says (`None` if `task` is
    /// not one).
    pub fn default_for(task: &str) -> Option<TransferSwitch> {
        let iterations = super::registry::find(task)?.switch?.after_iterations;
        Some(TransferSwitch { switch_after_steps: iterations * STEPS_PER_ITERATION, obstacle: None })
    }
}

/// The obstacle before and after the switch, and when the switch happens.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleSchedule {
    /// The box until the switch.
    pub before: BoxObstacle,
    /// The box from the switch on.
    pub after: BoxObstacle,
    /// Applied at the first reset at or after this many env steps.
    pub switch_after_steps: u64,
}

/// Which obstacle task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObstacleTask {
    /// HalfCheetah with a hurdle; sensor measured from the torso.
    HalfCheetahHurdle,
    /// Hopper with an ice wall; sensor measured from the foot.
    HopperIceWall,
}

impl ObstacleTask {
    /// Task name as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ObstacleTask::HalfCheetahHurdle => "halfcheetah-hurdle",
            ObstacleTask::HopperIceWall => "hopper-icewall",
        }
    }

    /// The spec's obstacles and switch point.
    pub fn default_schedule(self) -> ObstacleSchedule {
        match self {
            ObstacleTask::HalfCheetahHurdle => ObstacleSchedule {
                before: BoxObstacle::hurdle(HURDLE_HEIGHT_BEFORE),
                after: BoxObstacle::hurdle(HURDLE_HEIGHT_AFTER),
                switch_after_steps: HURDLE_SWITCH_ITERATIONS * STEPS_PER_ITERATION,
            },
            ObstacleTask::HopperIceWall => ObstacleSchedule {
                before: BoxObstacle::ice_wall(ICE_WALL_CENTRE_X_BEFORE),
                after: BoxObstacle::ice_wall(ICE_WALL_CENTRE_X_AFTER),
                switch_after_steps: ICE_WALL_SWITCH_ITERATIONS * STEPS_PER_ITERATION,
            },
        }
    }

    /// The schedule `EnvOptions::transfer` asks for (checked; `None` = the spec's).
    pub fn schedule(self, switch: Option<&TransferSwitch>) -> Result<ObstacleSchedule, EnvError> {
        let mut schedule = self.default_schedule();
        let Some(switch) = switch else { return Ok(schedule) };
        schedule.switch_after_steps = switch.switch_after_steps;
        let bad_value = |value: f64, expected: &'static str| EnvError::BadOptionValue {
            task: self.name().to_string(),
            option: "transfer.obstacle",
            value,
            expected,
        };
        match (self, switch.obstacle) {
            (_, None) => {}
            (ObstacleTask::HalfCheetahHurdle, Some(ObstacleChange::HurdleHeight { before, after })) => {
                for h in [before, after] {
                    if !(h.is_finite() && h > 0.0) {
                        return Err(bad_value(h, "a finite hurdle top height > 0 m"));
                    }
                }
                schedule.before = BoxObstacle::hurdle(before);
                schedule.after = BoxObstacle::hurdle(after);
            }
            (ObstacleTask::HopperIceWall, Some(ObstacleChange::IceWallCentreX { before, after })) => {
                for x in [before, after] {
                    let near_face = x - ICE_WALL_HALF_EXTENTS[0];
                    if !(x.is_finite() && near_face >= ICE_WALL_MIN_NEAR_FACE_X) {
                        return Err(bad_value(x, "a finite ice-wall centre x ≥ 0.75 m (near face ≥ 0.5 m, ahead of the hopper's foot)"));
                    }
                }
                schedule.before = BoxObstacle::ice_wall(before);
                schedule.after = BoxObstacle::ice_wall(after);
            }
            (ObstacleTask::HalfCheetahHurdle, Some(_)) => {
                return Err(bad_option(self.name(), "transfer.obstacle", "halfcheetah-hurdle takes ObstacleChange::HurdleHeight"));
            }
            (ObstacleTask::HopperIceWall, Some(_)) => {
                return Err(bad_option(self.name(), "transfer.obstacle", "hopper-icewall takes ObstacleChange::IceWallCentreX"));
            }
        }
        Ok(schedule)
    }

    fn xml(self) -> &'static str {
        match self {
            ObstacleTask::HalfCheetahHurdle => include_str!("../../mjcf/half_cheetah_hurdle.xml"),
            ObstacleTask::HopperIceWall => include_str!("../../mjcf/hopper_icewall.xml"),
        }
    }

    fn file(self) -> &'static str {
        match self {
            ObstacleTask::HalfCheetahHurdle => "mjcf/half_cheetah_hurdle.xml",
            ObstacleTask::HopperIceWall => "mjcf/hopper_icewall.xml",
        }
    }

    fn geom_name(self) -> &'static str {
        match self {
            ObstacleTask::HalfCheetahHurdle => "hurdle",
            ObstacleTask::HopperIceWall => "icewall",
        }
    }

    fn rgba(self) -> &'static str {
        match self {
            ObstacleTask::HalfCheetahHurdle => "0.3 0.3 0.8 1",
            ObstacleTask::HopperIceWall => "0.6 0.8 1 1",
        }
    }

    fn rules(self) -> Box<dyn TaskRules> {
        match self {
            ObstacleTask::HalfCheetahHurdle => Box::new(HalfCheetah),
            ObstacleTask::HopperIceWall => Box::new(Hopper),
        }
    }

    /// The body the sensor measures from, and whether its centre of mass (`xipos`) is used
    /// instead of its frame origin (`xpos`). Hopper: the foot's COM = the foot capsule's centre
    /// (its frame origin sits 0.065 m ahead of it, an artefact of the XML rewrite).
    fn sensor_body(self) -> (&'static str, bool) {
        match self {
            ObstacleTask::HalfCheetahHurdle => ("torso", false),
            ObstacleTask::HopperIceWall => ("foot", true),
        }
    }

    /// The built-in MJCF text with the obstacle element (the one `<geom .../>` line named
    /// "hurdle" / "icewall") replaced by one for `obstacle`.
    pub fn mjcf(self, obstacle: &BoxObstacle) -> Result<String, EnvError> {
        let text = self.xml();
        let marker = format!(r#"name="{}""#, self.geom_name());
        let is_obstacle = |line: &&str| line.trim_start().starts_with("<geom") && line.contains(&marker) && line.trim_end().ends_with("/>");
        let lines: Vec<&str> = text.lines().filter(is_obstacle).collect();
        let [line] = lines[..] else {
            let reason = format!("expected one single-line <geom {marker} .../> element, found {}", lines.len());
            return Err(EnvError::ModelMismatch { task: self.name(), origin: self.file().to_string(), reason });
        };
        let indent = &line[..line.len() - line.trim_start().len()];
        let element = format!("{indent}{}", obstacle.mjcf_element(self.geom_name(), self.rgba()));
        Ok(text.replacen(line, &element, 1))
    }

    fn model(self, obstacle: &BoxObstacle) -> Result<Arc<Model>, EnvError> {
        let [x, _, _] = obstacle.centre;
        let origin = format!("{} (built-in, obstacle at x = {x} m, top {} m)", self.file(), obstacle.top());
        Ok(Arc::new(Model::from_xml_str_named(&self.mjcf(obstacle)?, &origin)?))
    }
}

fn bad_option(task: &str, option: &'static str, reason: &'static str) -> EnvError {
    EnvError::BadOption { task: task.to_string(), option, reason }
}

/// Builds `halfcheetah-hurdle` or `hopper-icewall` from `make`'s options.
pub(crate) fn make_obstacle_env(task: ObstacleTask, options: &EnvOptions) -> Result<ObstacleEnv, EnvError> {
    if options.model_path.is_some() {
        return Err(bad_option(task.name(), "model", "the obstacle tasks compile their two models from the built-in MJCF"));
    }
    ObstacleEnv::new(task, task.schedule(options.transfer.as_ref())?)
}

/// A base task's rules plus the obstacle sensor appended to its observation.
pub struct ObstacleRules {
    task: ObstacleTask,
    base: Box<dyn TaskRules>,
    base_obs_dim: usize,
    sensor_body: usize,
    sensor_uses_com: bool,
    /// x of the current obstacle's near face (changes at the switch).
    near_face_x: f64,
}

impl ObstacleRules {
    /// x of the point the sensor measures from (cheetah torso frame; hopper foot COM), read from
    /// the data as the last `mj_step` left it, like every other observed quantity.
    pub fn sensor_reference_x(&self, data: &Data) -> f64 {
        let positions = if self.sensor_uses_com { data.xipos() } else { data.xpos() };
        positions[3 * self.sensor_body]
    }
}

impl TaskRules for ObstacleRules {
    fn name(&self) -> &'static str {
        self.task.name()
    }
    fn builtin_xml(&self) -> &'static str {
        self.task.xml()
    }
    fn frame_skip(&self) -> usize {
        self.base.frame_skip()
    }
    fn obs_dim(&self, model: &Model) -> usize {
        self.base.obs_dim(model) + 1
    }
    fn bind(&mut self, model: &Model) -> Result<(), EnvError> {
        self.base.bind(model)?;
        self.base_obs_dim = self.base.obs_dim(model);
        self.sensor_body = model.id(ObjKind::Body, self.task.sensor_body().0)?;
        Ok(())
    }
    fn forward_position(&self, data: &Data) -> f64 {
        self.base.forward_position(data)
    }
    /// The base observation, then the obstacle sensor.
    fn observe(&self, data: &Data, out: &mut [f64]) {
        self.base.observe(data, &mut out[..self.base_obs_dim]);
        out[self.base_obs_dim] = proximity(self.near_face_x, self.sensor_reference_x(data), SENSOR_RANGE);
    }
    fn reward(&self, velocity: f64, action: &[f64], data: &Data, terms: &mut Vec<super::RewardTerm>) -> f64 {
        self.base.reward(velocity, action, data, terms)
    }
    fn terminated(&self, data: &Data) -> bool {
        self.base.terminated(data)
    }
    fn reset_noise(&self) -> (super::Noise, super::Noise) {
        self.base.reset_noise()
    }
    fn shot(&self) -> Shot {
        self.base.shot()
    }
}

/// A locomotion task with a world-fixed box whose geometry changes once, between episodes.
pub struct ObstacleEnv {
    task: ObstacleTask,
    schedule: ObstacleSchedule,
    before_model: Arc<Model>,
    after_model: Arc<Model>,
    inner: LocomotionEnv<ObstacleRules>,
    switched: bool,
    pending: Option<TaskSwitch>,
}

impl ObstacleEnv {
    /// Compiles both models (before and after the switch) and allocates data on the first.
    pub fn new(task: ObstacleTask, schedule: ObstacleSchedule) -> Result<ObstacleEnv, EnvError> {
        for b in [&schedule.before, &schedule.after] {
            if !b.is_valid() {
                return Err(bad_option(task.name(), "obstacle", "centre must be finite and half-extents finite and > 0"));
            }
        }
        let rules = ObstacleRules {
            task,
            base: task.rules(),
            base_obs_dim: 0,
            sensor_body: 0,
            sensor_uses_com: task.sensor_body().1,
            near_face_x: schedule.before.near_face_x(),
        };
        let after_model = task.model(&schedule.after)?;
        let before_model = task.model(&schedule.before)?;
        let mut inner = LocomotionEnv::with_model(rules, before_model.clone())?;
        inner.set_kind(TaskKind::Obstacle);
        Ok(ObstacleEnv { task, schedule, before_model, after_model, inner, switched: false, pending: None })
    }

    /// The obstacle currently in the model.
    pub fn obstacle(&self) -> &BoxObstacle {
        if self.switched {
            &self.schedule.after
        } else {
            &self.schedule.before
        }
    }
    /// The simulation (on the model before or after the switch).
    fn data(&self) -> &Data {
        self.inner.physics().expect("a locomotion task has a simulation")
    }
    /// Whether the switch has been applied.
    pub fn switched(&self) -> bool {
        self.switched
    }
    /// Successful steps over the env's lifetime (the switch point counts these).
    pub fn total_steps(&self) -> u64 {
        self.inner.total_steps()
    }
    /// x of the point the sensor measures from.
    pub fn sensor_reference_x(&self) -> f64 {
        self.inner.rules().sensor_reference_x(self.data())
    }

    /// Puts the model (and the sensor's obstacle) before or after the switch.
    fn set_switched(&mut self, switched: bool) -> Result<(), EnvError> {
        let (model, obstacle) =
            if switched { (&self.after_model, &self.schedule.after) } else { (&self.before_model, &self.schedule.before) };
        self.inner.replace_model(model.clone())?;
        self.inner.rules_mut().near_face_x = obstacle.near_face_x();
        self.switched = switched;
        Ok(())
    }

    /// Applies the switch if it is due (called at every reset, before the state is reset).
    fn apply_due_switch(&mut self) -> Result<(), EnvError> {
        let at = self.inner.total_steps();
        if self.switched || at < self.schedule.switch_after_steps {
            return Ok(());
        }
        self.set_switched(true)?;
        let (before, after) = (self.schedule.before, self.schedule.after);
        let description = match self.task {
            ObstacleTask::HalfCheetahHurdle => format!("hurdle top {} m -> {} m", before.top(), after.top()),
            ObstacleTask::HopperIceWall => format!("ice wall centre x {} m -> {} m", before.centre[0], after.centre[0]),
        };
        self.pending = Some(TaskSwitch {
            at_env_step: at,
            description,
            details: json!({
                "task": self.task.name(),
                "switch_after_steps": self.schedule.switch_after_steps,
                "before": before.to_json(),
                "after": after.to_json(),
            }),
        });
        Ok(())
    }
}

impl Task for ObstacleEnv {
    fn spec(&self) -> &TaskSpec {
        self.inner.spec()
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<ObsRef<'_>, EnvError> {
        self.apply_due_switch()?;
        self.inner.reset(seed)
    }
    fn reset_exact(&mut self) -> Result<ObsRef<'_>, EnvError> {
        self.apply_due_switch()?;
        self.inner.reset_exact()
    }
    fn step(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError> {
        self.inner.step(action)
    }
    fn observation(&self) -> ObsRef<'_> {
        self.inner.observation()
    }
    fn physics(&self) -> Option<&Data> {
        self.inner.physics()
    }
    fn agent_position(&self) -> [f64; 2] {
        self.inner.agent_position()
    }
    fn snapshot(&self) -> Option<Snapshot> {
        self.inner.snapshot()
    }
    fn shot(&self) -> Option<Shot> {
        self.inner.shot()
    }
    fn airborne(&self) -> Option<bool> {
        self.inner.airborne()
    }
    fn take_task_switch(&mut self) -> Option<TaskSwitch> {
        self.pending.take()
    }
    fn save_state(&self) -> Result<EnvState, EnvError> {
        Ok(EnvState::Obstacle { base: self.inner.save(), switched: self.switched })
    }
    fn restore_state(&mut self, state: &EnvState) -> Result<(), EnvError> {
        let EnvState::Obstacle { base, switched } = state else {
            return Err(EnvError::StateMismatch {
                task: self.task.name().to_string(),
                reason: format!("it is a {} task's state", state.kind()),
            });
        };
        if *switched != self.switched {
            self.set_switched(*switched)?;
        }
        self.pending = None;
        self.inner.restore(base)
    }
}
