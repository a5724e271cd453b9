//! The MiniWorld engine around a task: reset (placement, camera), step (movement, collision,
//! rules, reward) and the first-person observation rendered by MuJoCo (pixel-tasks.md §2 "Step
//! order", "Goal test", "Observation"); [`MiniWorldEnv`] is the pixel tasks' [`Task`].
use super::agent::{Action, Agent, AgentCamera};
use super::assets::Assets;
use super::config::MiniWorldConfig;
use super::error::MiniWorldError;
use super::mjcf::{to_mujoco, world_xml, MeshModel, WorldModelSpec, AGENT_GROUP, CEILING_GROUP, FAR, NEAR, SKYBOX_FRACTION};
use super::task::{MiniWorldTask, Placer};
use super::world::{EntityKind, World, AGENT_RADIUS};
use super::EpisodeState;
use crate::envs::task::{ObsRef, ObsShape, Snapshot, Task, TaskSpec};
use crate::envs::{EnvError, EnvState, StepOutcome, TaskKind};
use crate::mujoco::render::{CameraPose, Renderer};
use crate::mujoco::{Data, Model};
use crate::nn::{ActionDist, ImageShape};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// Success reward: 1 − 0.2 · step_count / max_episode_steps (MiniWorld's `_reward`).
pub fn success_reward(step_count: u32, max_episode_steps: u32) -> f64 {
    1.0 - 0.2 * f64::from(step_count) / f64::from(max_episode_steps)
}

/// Height of the top-view camera above the floor (m): far enough that its perspective is
/// nearly MiniWorld's orthographic top view (a 2.74 m wall top appears 0.3 % larger).
const TOP_VIEW_HEIGHT: f64 = 1000.0;

/// A MiniWorld task's saved state (checkpoints): the episode's entities and agent, the RNG
/// stream and the step count. The observation is rendered again on restore (the same state
/// renders the same bytes).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MiniWorldState {
    /// Task name (checked on restore).
    pub task: String,
    /// Entities in placement order.
    pub entities: Vec<super::world::Entity>,
    /// The agent (pose and the episode's camera).
    pub agent: Agent,
    /// The task's RNG.
    pub rng: ChaCha8Rng,
    /// Steps into the episode.
    pub step_count: u32,
    /// The episode has ended (or never started).
    pub needs_reset: bool,
}

/// A MiniWorld task with its world, agent, RNG and renderer.
pub struct MiniWorldEnv {
    task: Box<dyn MiniWorldTask>,
    config: MiniWorldConfig,
    spec: TaskSpec,
    /// The name, the number of actions and the episode length limit, as the step reads them.
    name: &'static str,
    n_actions: usize,
    max_steps: u32,
    empty_world: World,
    world: World,
    mesh_radii: Vec<f64>,
    agent: Agent,
    rng: ChaCha8Rng,
    step_count: u32,
    needs_reset: bool,
    data: Data,
    renderer: Renderer,
    top_renderer: Option<Renderer>,
    obs: Vec<u8>,
}

/// Writes a free joint's pose: MiniWorld (x, z) and yaw → MuJoCo position (x, −z, 0) and the
/// quaternion of a rotation by `yaw` about +z.
fn write_pose(qpos: &mut [f64], body: usize, pos: [f64; 2], yaw: f64) {
    let q = &mut qpos[7 * body..7 * body + 7];
    let p = to_mujoco([pos[0], 0.0, pos[1]]);
    q[..3].copy_from_slice(&p);
    q[3..].copy_from_slice(&[(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()]);
}

impl MiniWorldEnv {
    /// Builds the task's world and model and makes the renderer (on this thread).
    pub fn new(task: Box<dyn MiniWorldTask>, config: MiniWorldConfig) -> Result<MiniWorldEnv, MiniWorldError> {
        if config.obs_width == 0 || config.obs_height == 0 {
            return Err(MiniWorldError::BadSetting {
                setting: "obs_width x obs_height",
                value: format!("{}x{}", config.obs_width, config.obs_height),
                expected: "both at least 1",
            });
        }
        let assets = Assets::locate(config.assets_dir.as_deref());
        let rooms = task.rooms()?;
        let mut meshes = Vec::new();
        let mut mesh_radii = Vec::new();
        for m in task.meshes() {
            let extents = assets.mesh_extents(m.name)?;
            // Read its texture's header too, so a missing PNG is named here, not by MuJoCo's compiler.
            Assets::png_size(&assets.mesh_texture_path(m.name))?;
            let scale = extents.scale_for_height(m.height);
            meshes.push(MeshModel { name: m.name, scale, shift: extents.shift });
            mesh_radii.push(extents.radius(scale));
        }
        let offscreen = (config.obs_width.max(config.top_view_size.0), config.obs_height.max(config.top_view_size.1));
        let xml = world_xml(
            &WorldModelSpec { name: task.name(), rooms: &rooms, meshes: &meshes, offscreen, samples: config.msaa_samples },
            &assets,
        )?;
        let model = Arc::new(Model::from_xml_str_named(&xml, &format!("generated MJCF of {}", task.name()))?);
        let data = Data::new(model.clone())?;
        let renderer = Renderer::new(model, config.obs_width, config.obs_height)?;
        let spec = TaskSpec {
            name: task.name().to_string(),
            kind: TaskKind::Pixel,
            obs: ObsShape::Pixels(ImageShape { height: config.obs_height, width: config.obs_width, channels: 3 }),
            actions: ActionDist::Categorical { n_actions: config.actions.len() },
            action_low: Vec::new(),
            action_high: Vec::new(),
            max_episode_steps: task.max_episode_steps() as usize,
            dt: None,
        };
        let (name, n_actions, max_steps) = (task.name(), config.actions.len(), task.max_episode_steps());
        let empty_world = World::new(rooms);
        let p = &config.params;
        let camera = AgentCamera {
            height: p.cam_height.default,
            fwd_disp: p.cam_fwd_disp.default,
            pitch_deg: p.cam_pitch.default,
            fov_y_deg: p.cam_fov_y.default,
        };
        Ok(MiniWorldEnv {
            obs: vec![0; renderer.frame_len()],
            world: empty_world.clone(),
            empty_world,
            task,
            spec,
            name,
            n_actions,
            max_steps,
            mesh_radii,
            agent: Agent { pos: [0.0, 0.0], dir: 0.0, camera },
            rng: ChaCha8Rng::seed_from_u64(0),
            step_count: 0,
            needs_reset: true,
            data,
            renderer,
            top_renderer: None,
            config,
        })
    }

    /// The world of the current episode (rooms, wall segments, entities).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The agent.
    pub fn agent(&self) -> &Agent {
        &self.agent
    }

    /// The settings.
    pub fn config(&self) -> &MiniWorldConfig {
        &self.config
    }

    /// GL vendor, renderer and version, for provenance.
    pub fn renderer_description(&self) -> &str {
        self.renderer.description()
    }

    /// The goal box's position (x, z) (MiniWorld's `info["goal_pos"]` in TMaze).
    pub fn goal_pos(&self) -> [f64; 2] {
        self.world.entities.iter().find(|e| e.kind == EntityKind::GoalBox).map_or([f64::NAN; 2], |e| e.pos)
    }

    /// MiniWorld's `near(box)`: distance to the box < box radius + agent radius + 1.1 · max_forward_step.
    pub fn near_goal(&self) -> bool {
        let threshold = |r: f64| r + AGENT_RADIUS + 1.1 * self.config.params.max_forward_step();
        self.world
            .entities
            .iter()
            .filter(|e| e.kind == EntityKind::GoalBox)
            .any(|e| (e.pos[0] - self.agent.pos[0]).hypot(e.pos[1] - self.agent.pos[1]) < threshold(e.radius))
    }

    /// Where the agent and the goal are in the current episode.
    pub fn state(&self) -> EpisodeState {
        EpisodeState { agent_pos: self.agent.pos, agent_dir: self.agent.dir, goal_pos: self.goal_pos(), step_count: self.step_count }
    }

    /// The world's state to save (see [`MiniWorldState`]).
    fn save_world(&self) -> MiniWorldState {
        MiniWorldState {
            task: self.name.to_string(),
            entities: self.world.entities.clone(),
            agent: self.agent,
            rng: self.rng.clone(),
            step_count: self.step_count,
            needs_reset: self.needs_reset,
        }
    }

    /// Continues from a world state saved by the same task; renders its observation.
    fn restore_world(&mut self, s: &MiniWorldState) -> Result<(), MiniWorldError> {
        if s.task != self.name {
            return Err(MiniWorldError::BadSetting { setting: "saved state's task", value: s.task.clone(), expected: self.name });
        }
        let meshes = s.entities.iter().filter(|e| matches!(e.kind, EntityKind::Mesh(_))).count();
        if s.entities.iter().any(|e| matches!(e.kind, EntityKind::Mesh(i) if i >= self.mesh_radii.len()))
            || (!s.entities.is_empty() && meshes != self.mesh_radii.len())
        {
            return Err(MiniWorldError::BadSetting {
                setting: "saved state's entities",
                value: s.entities.len().to_string(),
                expected: "the entities of this task's world",
            });
        }
        self.world = self.empty_world.clone();
        self.world.entities = s.entities.clone();
        self.agent = s.agent;
        self.rng = s.rng.clone();
        self.step_count = s.step_count;
        self.needs_reset = s.needs_reset;
        self.render_obs()?;
        Ok(())
    }

    /// Renders the observation of the current state again (rendering alone, for benchmarks).
    pub fn rerender(&mut self) -> Result<&[u8], MiniWorldError> {
        self.render_obs()?;
        Ok(&self.obs)
    }

    /// Puts the agent at `agent_pos` with yaw `agent_dir` and the entities at `entity_poses`
    /// ((x, z), yaw), in placement order, without collision checks, and renders the observation
    /// (for reference comparisons and tests; the step count is kept).
    pub fn set_poses(&mut self, agent_pos: [f64; 2], agent_dir: f64, entity_poses: &[([f64; 2], f64)]) -> Result<&[u8], MiniWorldError> {
        if entity_poses.len() != self.world.entities.len() {
            return Err(MiniWorldError::BadSetting {
                setting: "entity poses",
                value: entity_poses.len().to_string(),
                expected: "one pose per entity of the episode (call reset first)",
            });
        }
        for (e, &(pos, dir)) in self.world.entities.iter_mut().zip(entity_poses) {
            e.pos = pos;
            e.dir = dir;
        }
        self.agent.pos = agent_pos;
        self.agent.dir = agent_dir;
        self.render_obs()?;
        Ok(&self.obs)
    }

    /// Body index of an entity in the generated model: the box is body 0 of the free bodies,
    /// meshes follow, the agent marker is last.
    fn body_of(&self, kind: EntityKind) -> usize {
        match kind {
            EntityKind::GoalBox => 0,
            EntityKind::Mesh(i) => 1 + i,
        }
    }

    fn write_poses(&mut self) {
        let agent_body = 1 + self.mesh_radii.len();
        let poses: Vec<(usize, [f64; 2], f64)> = self.world.entities.iter().map(|e| (self.body_of(e.kind), e.pos, e.dir)).collect();
        let qpos = self.data.qpos_mut();
        for (body, pos, dir) in poses {
            write_pose(qpos, body, pos, dir);
        }
        write_pose(qpos, agent_body, self.agent.pos, self.agent.dir);
    }

    /// The first-person camera: eye and look direction from the agent, up +y, MiniWorld's fov.
    fn agent_camera(&self) -> CameraPose {
        CameraPose {
            eye: to_mujoco(self.agent.eye()),
            forward: to_mujoco(self.agent.look()),
            up: [0.0, 0.0, 1.0],
            fovy_deg: self.agent.camera.fov_y_deg,
            near: NEAR,
            far: FAR / SKYBOX_FRACTION,
        }
    }

    fn render_obs(&mut self) -> Result<(), MiniWorldError> {
        self.write_poses();
        let camera = self.agent_camera();
        self.renderer.render(&mut self.data, &camera, &mut self.obs)?;
        Ok(())
    }

    /// The top-down view at `config.top_view_size`: MiniWorld's `render_top_view` (the floor plan
    /// ± 1 m, widened to the frame's aspect, north up, ceilings hidden, the agent as a red
    /// triangle), from a camera 1 km up with a narrow field of view instead of an orthographic one.
    pub fn top_view(&mut self) -> Result<Vec<u8>, MiniWorldError> {
        self.top_view_of(TopRegion::of_world(self.world.bounds())).map(|(rgb, _)| rgb)
    }

    /// The top-down view of `region` (widened to the frame's aspect about its centre), as
    /// [`MiniWorldEnv::top_view`]; returns the picture and the region it shows.
    pub fn top_view_of(&mut self, region: TopRegion) -> Result<(Vec<u8>, TopRegion), MiniWorldError> {
        let (w, h) = self.config.top_view_size;
        if w == 0 || h == 0 {
            return Err(MiniWorldError::BadSetting {
                setting: "top_view_size",
                value: format!("{w}x{h}"),
                expected: "a size of at least 1x1, set before the task is made (it sizes the offscreen buffer)",
            });
        }
        if self.top_renderer.is_none() {
            let mut r = Renderer::new(self.data.model().clone(), w, h)?;
            r.set_geom_group(CEILING_GROUP, false);
            r.set_geom_group(AGENT_GROUP, true);
            r.set_skybox(false);
            self.top_renderer = Some(r);
        }
        let shown = region.fit(w, h);
        let ([x0, x1], [z0, z1]) = (shown.x, shown.z);
        let centre = to_mujoco([(x0 + x1) / 2.0, 0.0, (z0 + z1) / 2.0]);
        let half_height = (z1 - z0) / 2.0;
        let camera = CameraPose {
            eye: [centre[0], centre[1], TOP_VIEW_HEIGHT],
            forward: [0.0, 0.0, -1.0],
            // North (−z in MiniWorld, +y in MuJoCo) at the top of the image.
            up: [0.0, 1.0, 0.0],
            fovy_deg: 2.0 * (half_height / TOP_VIEW_HEIGHT).atan().to_degrees(),
            // The building is 30 m tall; nothing is higher.
            near: TOP_VIEW_HEIGHT - 50.0,
            far: TOP_VIEW_HEIGHT + 10.0,
        };
        self.write_poses();
        let r = self.top_renderer.as_mut().expect("made above");
        let mut rgb = vec![0; r.frame_len()];
        r.render(&mut self.data, &camera, &mut rgb)?;
        Ok((rgb, shown))
    }
}

/// A rectangle of the floor plan seen from above: x from `x[0]` (left) to `x[1]` (right), z
/// from `z[0]` (top: north, −z, is up) to `z[1]` (bottom), in MiniWorld's frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopRegion {
    /// Left and right edges.
    pub x: [f64; 2],
    /// Top and bottom edges.
    pub z: [f64; 2],
}

impl TopRegion {
    /// The whole floor plan of a world with `bounds` (x0, x1, z0, z1) and 1 m around it.
    pub fn of_world(bounds: (f64, f64, f64, f64)) -> TopRegion {
        let (x0, x1, z0, z1) = bounds;
        TopRegion { x: [x0 - 1.0, x1 + 1.0], z: [z0 - 1.0, z1 + 1.0] }
    }

    /// The region widened about its centre to the aspect of a `w` × `h` picture.
    pub fn fit(self, w: usize, h: usize) -> TopRegion {
        let ([mut x0, mut x1], [mut z0, mut z1]) = (self.x, self.z);
        let (width, height) = (x1 - x0, z1 - z0);
        let fb_aspect = w as f64 / h as f64;
        if width / height > fb_aspect {
            let extra = width / fb_aspect - height;
            z0 -= extra / 2.0;
            z1 += extra / 2.0;
        } else {
            let extra = height * fb_aspect - width;
            x0 -= extra / 2.0;
            x1 += extra / 2.0;
        }
        TopRegion { x: [x0, x1], z: [z0, z1] }
    }

    /// Where the floor point (x, z) is in a `w` × `h` picture of this region (pixels, from the
    /// top-left corner; exact at floor height).
    pub fn pixel(&self, p: [f64; 2], w: usize, h: usize) -> [f64; 2] {
        [(p[0] - self.x[0]) / (self.x[1] - self.x[0]) * w as f64, (p[1] - self.z[0]) / (self.z[1] - self.z[0]) * h as f64]
    }
}

impl MiniWorldEnv {
    /// Seeds the RNG if `seed` is given, places everything in MiniWorld's order, draws the
    /// camera parameters (randomisation only) and renders the first observation.
    fn reset_world(&mut self, seed: Option<u64>) -> Result<(), MiniWorldError> {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        self.world = self.empty_world.clone();
        let mut placer =
            Placer { world: &mut self.world, rng: &mut self.rng, version: self.config.placement, mesh_radii: &self.mesh_radii };
        let (pos, dir) = self.task.place(&mut placer)?;
        let p = self.config.params;
        let mut rng = self.config.domain_rand.then_some(&mut self.rng);
        let camera = AgentCamera {
            height: p.cam_height.sample(rng.as_mut()),
            fwd_disp: p.cam_fwd_disp.sample(rng.as_mut()),
            pitch_deg: p.cam_pitch.sample(rng.as_mut()),
            fov_y_deg: p.cam_fov_y.sample(rng.as_mut()),
        };
        self.agent = Agent { pos, dir, camera };
        self.step_count = 0;
        self.render_obs()?;
        self.needs_reset = false;
        Ok(())
    }

    /// MiniWorld's step: count, sample the movement parameters, act, render, then truncation at
    /// the limit (reward 0), the task's rule (reward 0, terminated), the goal test (reward +=
    /// 1 − 0.2·t/T, terminated). Both flags can be true on the last step.
    fn step_index(&mut self, action: usize) -> Result<StepOutcome, MiniWorldError> {
        if self.needs_reset {
            return Err(MiniWorldError::NeedsReset { task: self.name });
        }
        let act = Action::from_index(action).filter(|_| action < self.n_actions).ok_or(MiniWorldError::BadAction {
            task: self.name,
            action,
            n: self.n_actions,
        })?;
        self.step_count += 1;
        let p = self.config.params;
        let mut rng = self.config.domain_rand.then_some(&mut self.rng);
        let forward = p.forward_step.sample(rng.as_mut());
        let drift = p.forward_drift.sample(rng.as_mut());
        let turn = p.turn_step.sample(rng.as_mut());
        match act {
            Action::MoveForward => {
                self.agent.try_move(&self.world, forward, drift);
            }
            Action::MoveBack => {
                self.agent.try_move(&self.world, -forward, drift);
            }
            Action::TurnLeft => self.agent.turn(turn),
            Action::TurnRight => self.agent.turn(-turn),
        }
        self.render_obs()?;
        let truncated = self.step_count >= self.max_steps;
        let mut reward = 0.0;
        let mut terminated = false;
        if self.task.fails(&self.world, self.agent.pos) {
            terminated = true;
        }
        let mut terms = Vec::new();
        if self.near_goal() {
            let r = success_reward(self.step_count, self.max_steps);
            reward += r;
            terms.push(("goal", r));
            terminated = true;
        }
        self.needs_reset = terminated || truncated;
        Ok(StepOutcome { reward, terminated, truncated, terms })
    }
}

impl Task for MiniWorldEnv {
    fn spec(&self) -> &TaskSpec {
        &self.spec
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<ObsRef<'_>, EnvError> {
        self.reset_world(seed)?;
        Ok(ObsRef::Pixels(&self.obs))
    }
    /// The action is one value, the index into the action set.
    fn step(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError> {
        let value = action.first().copied().unwrap_or(f64::NAN);
        let index = crate::nn::dist::action_index(value, self.n_actions).ok_or_else(|| EnvError::BadDiscreteAction {
            task: self.name.to_string(),
            value,
            n_actions: self.n_actions,
        })?;
        Ok(self.step_index(index)?)
    }
    fn observation(&self) -> ObsRef<'_> {
        ObsRef::Pixels(&self.obs)
    }
    fn agent_position(&self) -> [f64; 2] {
        self.agent.pos
    }
    fn save_state(&self) -> Result<EnvState, EnvError> {
        Ok(EnvState::MiniWorld(self.save_world()))
    }
    fn restore_state(&mut self, state: &EnvState) -> Result<(), EnvError> {
        match state {
            EnvState::MiniWorld(s) => Ok(self.restore_world(s)?),
            other => Err(EnvError::StateMismatch {
                task: self.name.to_string(),
                reason: format!("a {} state cannot be restored into a pixel task", other.kind()),
            }),
        }
    }
    fn snapshot(&self) -> Option<Snapshot> {
        let size = (self.config.obs_width, self.config.obs_height);
        Some(Snapshot::World { size, obs: self.obs.clone(), state: Box::new(self.save_world()) })
    }
}
