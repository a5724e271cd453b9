//! Pictures of recorded states: [`StateView`] is what the video and the filmstrip draw from;
//! [`MujocoView`] renders a state of a MuJoCo task with the offscreen renderer from the task's
//! [`Shot`]. A pixel task adds its own view (the agent's camera beside the top view) here.
use super::error::VideoError;
use super::shot::{shot_for, Shot};
use super::trace::EpisodeTrace;
use crate::mujoco::render::Renderer;
use crate::mujoco::{Data, Model, ObjKind};
use std::sync::Arc;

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
    /// The view of `task` at `width` × `height`; the renderer is made for the first model drawn.
    pub fn new(task: &str, width: usize, height: usize) -> Result<MujocoView, VideoError> {
        let shot = shot_for(task).ok_or_else(|| VideoError::NoShot { task: task.to_string() })?;
        Ok(MujocoView { shot, width, height, bound: None, body_pos: [0.0; 3] })
    }

    fn bind(&mut self, model: &Arc<Model>) -> Result<&mut Bound, VideoError> {
        let stale = self.bound.as_ref().is_none_or(|b| !Arc::ptr_eq(b.data.model(), model));
        if stale {
            // Drop the old renderer (and its GL context) before making the next.
            self.bound = None;
            let body = match self.shot.body() {
                Some(name) => Some(model.id(ObjKind::Body, name).map_err(|_| VideoError::NoBody { body: name, model: model.origin().to_string() })?),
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
        let b = self.bind(&episode.model)?;
        b.data.set_qpos(&episode.qpos[t])?;
        b.data.forward()?;
        let body_pos = match b.body {
            Some(i) => {
                let x = b.data.xpos();
                [x[3 * i], x[3 * i + 1], x[3 * i + 2]]
            }
            // A top shot notes the generalised position (the TMaze's qpos is the ball's x, y).
            None => {
                let q = &episode.qpos[t];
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
