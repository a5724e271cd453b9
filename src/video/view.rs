//! Pictures of recorded states: [`StateView`] is what the video and the filmstrip draw from;
//! [`MujocoView`] renders a state of a MuJoCo task with the offscreen renderer from the task's
//! [`Shot`]; [`PixelView`] shows a pixel task's state as the agent's own view (the recorded
//! observation, enlarged) beside the world from above with the agent's path so far.
use super::canvas::{option_rgb, Canvas, INK, PAPER};
use super::error::VideoError;
use super::shot::Shot;
use super::trace::{EpisodeTrace, PixelScene};
use crate::envs::miniworld::{MiniWorldEnv, TopRegion};
use crate::envs::{kind_of, make_pixel_env, pixel_task_config, EnvError, EnvOptions, EnvState, Task, TaskKind};
use crate::mujoco::render::Renderer;
use crate::mujoco::{Data, Model, ObjKind};
use std::sync::Arc;

/// The picture size of a task's video when none is asked for: 480 × 360, or for a pixel task
/// 640 × 240 (the 80 × 60 agent's view enlarged 4 times beside a 320 × 240 view from above).
pub fn default_size(task: &str) -> (usize, usize) {
    if kind_of(task).is_some_and(TaskKind::observes_pixels) {
        (640, 240)
    } else {
        (480, 360)
    }
}

/// The view of `task` (made with `options`) at `width` × `height`, as the task asks: from its
/// [`Shot`], or a pixel task's agent view beside the world from above.
pub fn view_for(task: &dyn Task, options: &EnvOptions, width: usize, height: usize) -> Result<Box<dyn StateView>, VideoError> {
    let spec = task.spec();
    match task.shot() {
        Some(shot) => Ok(Box::new(MujocoView::new(shot, width, height))),
        None if spec.kind.observes_pixels() => Ok(Box::new(PixelView::new(&spec.name, options, width, height)?)),
        None => Err(VideoError::NoShot { task: spec.name.clone() }),
    }
}

/// Renders state t of a recorded episode as a fixed-size RGB picture (rows top-down).
pub trait StateView {
    /// Picture width and height (pixels).
    fn size(&self) -> (usize, usize);
    /// Renders state `t` of `episode` into `rgb` (width × height × 3 bytes).
    fn render(&mut self, episode: &EpisodeTrace, t: usize, rgb: &mut [u8]) -> Result<(), VideoError>;
    /// A short note on the state last rendered, for the caption (e.g. the tracked body's x).
    fn note(&self) -> String;
}

/// The renderer, a scratch `Data` for the states and the tracked body, for one model.
struct Bound {
    renderer: Renderer,
    data: Data,
    body: Option<usize>,
}

/// A MuJoCo task filmed from its [`Shot`]: the state's `qpos` is put into a scratch `Data` of
/// the episode's model (positions are all a picture needs), forwarded, and rendered.
pub struct MujocoView {
    shot: Shot,
    width: usize,
    height: usize,
    bound: Option<Bound>,
    /// The tracked body's position (top shot: qpos[0..2]) in the state last rendered.
    body_pos: [f64; 3],
}

impl MujocoView {
    /// The view from `shot` ([`Task::shot`]) at `width` × `height`; the renderer is made for
    /// the first model drawn.
    pub fn new(shot: Shot, width: usize, height: usize) -> MujocoView {
        MujocoView { shot, width, height, bound: None, body_pos: [0.0; 3] }
    }

    fn bind(&mut self, model: &Arc<Model>) -> Result<&mut Bound, VideoError> {
        let stale = self.bound.as_ref().is_none_or(|b| !Arc::ptr_eq(b.data.model(), model));
        if stale {
            // Drop the old renderer (and its GL context) before making the next.
            self.bound = None;
            let body = match self.shot.body() {
                Some(name) => {
                    Some(model.id(ObjKind::Body, name).map_err(|_| VideoError::NoBody { body: name, model: model.origin().to_string() })?)
                }
                None => None,
            };
            let renderer = Renderer::new(model.clone(), self.width, self.height)?;
            self.bound = Some(Bound { renderer, data: Data::new(model.clone())?, body });
        }
        Ok(self.bound.as_mut().expect("bound above"))
    }
}

impl StateView for MujocoView {
    fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    fn render(&mut self, episode: &EpisodeTrace, t: usize, rgb: &mut [u8]) -> Result<(), VideoError> {
        let shot = self.shot;
        let scene = episode.scene.mujoco()?;
        let b = self.bind(&scene.model)?;
        b.data.set_qpos(&scene.qpos[t])?;
        b.data.forward()?;
        let body_pos = match b.body {
            Some(i) => {
                let x = b.data.xpos();
                [x[3 * i], x[3 * i + 1], x[3 * i + 2]]
            }
            // A top shot notes the generalised position (the TMaze's qpos is the ball's x, y).
            None => {
                let q = &scene.qpos[t];
                [q.first().copied().unwrap_or(0.0), q.get(1).copied().unwrap_or(0.0), 0.0]
            }
        };
        let camera = shot.camera(body_pos);
        b.renderer.render(&mut b.data, &camera, rgb)?;
        if let Shot::Tracking { .. } = shot {
            super::ground::paint(rgb, self.width, self.height, &camera);
        }
        self.body_pos = body_pos;
        Ok(())
    }

    fn note(&self) -> String {
        match self.shot {
            Shot::Tracking { body, .. } => format!("{body} x {:.2} m", self.body_pos[0]),
            Shot::Top { .. } => format!("position ({:.2}, {:.2})", self.body_pos[0], self.body_pos[1]),
        }
    }
}

/// The widest span of floor (m) the view from above shows; a larger world (Sidewalk's street)
/// is shown in a window of this size around the agent.
pub const MAX_TOP_SPAN: f64 = 24.0;
/// Width of the agent's path in the view from above (pixels; a white edge of 1 pixel around it).
pub const TRAIL_WIDTH: usize = 3;
/// Length of the heading tick drawn from the agent in the view from above (m).
pub const HEADING_TICK_M: f64 = 0.8;
/// The caption of the view from above.
pub const TOP_LABEL: &str = "from above: path in option colours";

/// The floor the view from above shows of a world with `bounds` (x0, x1, z0, z1) when the
/// agent is at `pos`: the whole world ± 1 m, or in a direction where that is wider than
/// [`MAX_TOP_SPAN`] a window of that span around the agent, inside it.
pub fn top_region(bounds: (f64, f64, f64, f64), pos: [f64; 2]) -> TopRegion {
    let window = |[lo, hi]: [f64; 2], at: f64| {
        if hi - lo <= MAX_TOP_SPAN {
            [lo, hi]
        } else {
            let start = (at - MAX_TOP_SPAN / 2.0).clamp(lo, hi - MAX_TOP_SPAN);
            [start, start + MAX_TOP_SPAN]
        }
    };
    let world = TopRegion::of_world(bounds);
    TopRegion { x: window(world.x, pos[0]), z: window(world.z, pos[1]) }
}

/// A pixel task's state: on the left the observation the policy got there, enlarged by the
/// largest whole factor that fits (nearest neighbour, so each network input pixel is a square
/// block), centred on black; on the right the world from above (MiniWorld's top view: the
/// agent as a red triangle pointing where it looks, the goal box, walls) with the agent's
/// path up to the state, each step in the colour of the option that took it.
pub struct PixelView {
    /// Renders the view from above (a task instance of its own, sized for it).
    env: MiniWorldEnv,
    width: usize,
    height: usize,
    note: String,
}

impl PixelView {
    /// The view of pixel task `task` at `width` × `height`: the left half for the agent's view,
    /// the right half for the view from above.
    pub fn new(task: &str, options: &EnvOptions, width: usize, height: usize) -> Result<PixelView, VideoError> {
        let top = (width - Self::split(width), height);
        let config = crate::envs::miniworld::MiniWorldConfig { top_view_size: top, ..pixel_task_config(task, options)? };
        let env = make_pixel_env(task, config).map_err(EnvError::from)?;
        Ok(PixelView { env, width, height, note: String::new() })
    }

    /// Width of the agent's view panel of a `width`-wide picture.
    pub fn split(width: usize) -> usize {
        width / 2
    }

    /// The enlargement of a `w` × `h` observation in a picture of `width` × `height`, and the
    /// observation's top-left corner there.
    pub fn agent_panel(width: usize, height: usize, w: usize, h: usize) -> (usize, [usize; 2]) {
        let panel = Self::split(width);
        let scale = (panel / w.max(1)).min(height / h.max(1)).max(1);
        (scale, [panel.saturating_sub(scale * w) / 2, height.saturating_sub(scale * h) / 2])
    }

    /// The view from above of state `t` with the path up to it.
    fn top(&mut self, e: &EpisodeTrace, scene: &PixelScene, t: usize) -> Result<Canvas, VideoError> {
        let state = &scene.states[t];
        self.env.restore_state(&EnvState::MiniWorld(state.clone()))?;
        let region = top_region(self.env.world().bounds(), state.agent.pos);
        let (rgb, shown) = self.env.top_view_of(region).map_err(EnvError::from)?;
        let (w, h) = (self.width - Self::split(self.width), self.height);
        let mut c = Canvas { width: w, height: h, rgb };
        let at = |s: usize| shown.pixel(scene.states[s].agent.pos, w, h);
        // Where the agent looks: a tick from its position along its forward direction.
        let (pos, forward) = (state.agent.pos, state.agent.forward());
        let tip = shown.pixel([pos[0] + HEADING_TICK_M * forward[0], pos[1] + HEADING_TICK_M * forward[1]], w, h);
        // Each step from s − 1 to s (the tick last), all white edges first so that none covers a
        // colour.
        let segments: Vec<([f64; 2], [f64; 2], [u8; 3])> =
            (1..=t).map(|s| (at(s - 1), at(s), option_rgb(e.options[s - 1]))).chain([(at(t), tip, INK)]).collect();
        for &(a, b, _) in &segments {
            c.line(a, b, TRAIL_WIDTH + 2, PAPER);
        }
        for &(a, b, colour) in &segments {
            c.line(a, b, TRAIL_WIDTH, colour);
        }
        // Below the thick border of a switch.
        c.text(10, 8, 12, PAPER, TOP_LABEL)?;
        Ok(c)
    }
}

impl StateView for PixelView {
    fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    fn render(&mut self, episode: &EpisodeTrace, t: usize, rgb: &mut [u8]) -> Result<(), VideoError> {
        let scene = episode.scene.pixels()?;
        let (ow, oh) = scene.size;
        let mut c = Canvas::new(self.width, self.height, [0, 0, 0]);
        let (scale, [x, y]) = Self::agent_panel(self.width, self.height, ow, oh);
        c.paste_scaled(x, y, ow, oh, &scene.obs[t], scale);
        let top = self.top(episode, scene, t)?;
        c.paste(Self::split(self.width), 0, top.width, top.height, &top.rgb);
        // A thin line between the two views.
        c.fill(Self::split(self.width), 0, 1, self.height, INK);
        rgb.copy_from_slice(&c.rgb);
        let [x, z] = scene.states[t].agent.pos;
        let goal = self.env.goal_pos();
        self.note = format!("at ({x:.1}, {z:.1})   goal {:.1} m away", (goal[0] - x).hypot(goal[1] - z));
        Ok(())
    }

    fn note(&self) -> String {
        self.note.clone()
    }
}
