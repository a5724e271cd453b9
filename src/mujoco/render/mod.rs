//! Offscreen rendering with MuJoCo 2.2's own renderer (`mjr_*`/`mjv_*`) into a headless EGL
//! context on Mesa's llvmpipe (see [`egl`](self) for the pinning), read back as top-down RGB.
//!
//! Per frame: `mj_kinematics`, `mj_camlight`, `mjv_updateScene` with a user camera, the camera
//! pose written into the scene, `mjr_render`, `mjr_readPixels` (bottom-up rows, flipped here).
//!
//! Decisions left open by the spec:
//! - The camera is a user camera ([`CameraPose`]: eye, forward, up, vertical field of view,
//!   near and far planes), so callers need no camera in the model and can move it freely.
//! - One EGL context per renderer; a thread may own several (each render makes its own current).
//! - The model's `<visual><global offwidth offheight>` must hold the frame: a smaller buffer is
//!   an error, never a silent crop.
//! - Shadows and reflections are off (the pixel tasks have none); the skybox, if the model has
//!   one, is drawn at 0.7 × the far plane, as MuJoCo does.
mod egl;
mod error;

pub use egl::EGL_LIBRARY;
pub use error::{RenderError, RENDER_PACKAGES};

use super::callbacks::guarded;
use super::ffi;
use super::{Data, Model};
use std::marker::PhantomData;
use std::sync::Arc;

/// Number of MuJoCo geom groups (`mjNGROUP`).
pub const GEOM_GROUPS: usize = 6;

/// Where the camera is and what it sees, in MuJoCo's world frame (z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraPose {
    /// Eye position.
    pub eye: [f64; 3],
    /// Viewing direction (need not be normalised).
    pub forward: [f64; 3],
    /// Up direction (need not be normalised or orthogonal to `forward`).
    pub up: [f64; 3],
    /// Vertical field of view (degrees); the horizontal one follows from the frame's aspect.
    pub fovy_deg: f64,
    /// Near clipping distance (m).
    pub near: f64,
    /// Far clipping distance (m).
    pub far: f64,
}

fn normalised(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > 0.0 {
        [v[0] / n, v[1] / n, v[2] / n]
    } else {
        v
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

impl CameraPose {
    /// The OpenGL camera MuJoCo renders from: forward and up orthonormal, a symmetric frustum.
    fn gl_camera(&self) -> ffi::mjvGLCamera {
        let forward = normalised(self.forward);
        // Up made orthogonal to forward (what gluLookAt does).
        let up = normalised(cross(cross(forward, self.up), forward));
        let top = self.near * (0.5 * self.fovy_deg.to_radians()).tan();
        let f = |v: [f64; 3]| [v[0] as f32, v[1] as f32, v[2] as f32];
        ffi::mjvGLCamera {
            pos: f(self.eye),
            forward: f(forward),
            up: f(up),
            frustum_center: 0.0,
            frustum_bottom: -top as f32,
            frustum_top: top as f32,
            frustum_near: self.near as f32,
            frustum_far: self.far as f32,
        }
    }
}

/// A safe offscreen renderer for one model: owns its EGL context, `mjrContext`, `mjvScene`,
/// `mjvOption`, `mjvCamera` and `mjvPerturb`. Bound to the thread that made it (not Send or
/// Sync: its GL context and the GL objects MuJoCo made in it belong to that thread):
///
/// ```compile_fail
/// fn needs_send<T: Send>() {}
/// needs_send::<deoc::mujoco::render::Renderer>();
/// ```
pub struct Renderer {
    model: Arc<Model>,
    width: usize,
    height: usize,
    context: Box<ffi::mjrContext>,
    scene: Box<ffi::mjvScene>,
    option: Box<ffi::mjvOption>,
    camera: Box<ffi::mjvCamera>,
    perturb: Box<ffi::mjvPerturb>,
    /// Dropped after the MuJoCo context (fields drop after `Drop::drop`).
    egl: egl::EglContext,
    _thread_bound: PhantomData<*const ()>,
}

/// A zeroed heap value of a plain C struct.
///
/// # Safety
/// `T` must be a C struct of integers, floats, arrays of them and raw pointers, for which all
/// zero bytes is a valid value.
unsafe fn zeroed_box<T>() -> Box<T> {
    Box::<T>::new_zeroed().assume_init()
}

impl Renderer {
    /// Makes a renderer for `width` × `height` RGB frames of `model`.
    pub fn new(model: Arc<Model>, width: usize, height: usize) -> Result<Renderer, RenderError> {
        if width == 0 || height == 0 {
            return Err(RenderError::EmptyFrame { width, height });
        }
        // SAFETY: `raw` is a valid model for the life of `model`; these fields are plain ints.
        let (off_width, off_height) = unsafe {
            let global = &(*model.raw()).vis.global;
            (global.offwidth.max(0) as usize, global.offheight.max(0) as usize)
        };
        if width > off_width || height > off_height {
            return Err(RenderError::BufferTooSmall { width, height, off_width, off_height, model: model.origin().to_string() });
        }
        let egl = egl::EglContext::new()?;
        // SAFETY: mjrContext, mjvScene, mjvOption, mjvCamera and mjvPerturb are plain C structs
        // (ints, floats, fixed arrays, raw pointers) for which zero is valid; the mjr/mjv
        // default functions then initialise them as MuJoCo expects. Defaulted, they can be
        // freed by `Drop` whether or not the make calls below succeed.
        let mut r = unsafe {
            let mut r = Renderer {
                model,
                width,
                height,
                context: zeroed_box(),
                scene: zeroed_box(),
                option: zeroed_box(),
                camera: zeroed_box(),
                perturb: zeroed_box(),
                egl,
                _thread_bound: PhantomData,
            };
            ffi::mjv_defaultOption(&mut *r.option);
            ffi::mjv_defaultCamera(&mut *r.camera);
            ffi::mjv_defaultPerturb(&mut *r.perturb);
            ffi::mjv_defaultScene(&mut *r.scene);
            ffi::mjr_defaultContext(&mut *r.context);
            r
        };
        let m = r.model.raw();
        let origin = r.model.origin().to_string();
        let (scene, context) = (&mut *r.scene, &mut *r.context);
        guarded(
            || format!("making the offscreen rendering context for {origin}"),
            || {
                // SAFETY: the pointers are to live, exclusively borrowed boxes initialised
                // above; `m` is a valid model. The EGL context was made current on this thread,
                // which mjr_makeContext requires (it creates GL objects in the current context).
                // It raises mju_error (caught by `guarded`) if GL lacks features; `Drop` then
                // frees what was made.
                unsafe {
                    ffi::mjv_makeScene(m, scene, (*m).ngeom.max(1) + 16);
                    ffi::mjr_makeContext(m, context, 100);
                    ffi::mjr_setBuffer(ffi::mjtFramebuffer::mjFB_OFFSCREEN as i32, context);
                }
            },
        )?;
        r.camera.type_ = ffi::mjtCamera::mjCAMERA_USER as i32;
        r.scene.flags[ffi::mjtRndFlag::mjRND_SHADOW as usize] = 0;
        r.scene.flags[ffi::mjtRndFlag::mjRND_REFLECTION as usize] = 0;
        Ok(r)
    }

    /// Frame width (pixels).
    pub fn width(&self) -> usize {
        self.width
    }
    /// Frame height (pixels).
    pub fn height(&self) -> usize {
        self.height
    }
    /// Bytes of one RGB frame (width × height × 3).
    pub fn frame_len(&self) -> usize {
        self.width * self.height * 3
    }
    /// The GL vendor, renderer and version and the EGL version, for provenance records.
    pub fn description(&self) -> &str {
        &self.egl.description
    }
    /// The MSAA samples MuJoCo's offscreen buffer actually got (the driver may lower the
    /// model's `offsamples`).
    pub fn samples(&self) -> usize {
        self.context.offSamples.max(0) as usize
    }

    /// Shows or hides geom group `group` (0–5; groups 0–2 are shown by default, 3–5 hidden).
    pub fn set_geom_group(&mut self, group: usize, visible: bool) {
        if group < GEOM_GROUPS {
            self.option.geomgroup[group] = u8::from(visible);
        }
    }

    /// Draws the model's skybox (on by default) or leaves the background black.
    pub fn set_skybox(&mut self, visible: bool) {
        self.scene.flags[ffi::mjtRndFlag::mjRND_SKYBOX as usize] = u8::from(visible);
    }

    /// Renders `data` (its `qpos`; kinematics are recomputed here) from `camera` into `rgb`:
    /// width × height × 3 bytes, row 0 at the top.
    pub fn render(&mut self, data: &mut Data, camera: &CameraPose, rgb: &mut [u8]) -> Result<(), RenderError> {
        if !Arc::ptr_eq(data.model(), &self.model) {
            return Err(RenderError::OtherModel {
                data_model: data.model().origin().to_string(),
                renderer_model: self.model.origin().to_string(),
            });
        }
        let expected = self.frame_len();
        if rgb.len() != expected {
            return Err(RenderError::OutputLength { width: self.width, height: self.height, expected, got: rgb.len() });
        }
        self.egl.make_current()?;
        let (m, d) = (self.model.raw(), data.raw_mut());
        let gl_camera = camera.gl_camera();
        let viewport = ffi::mjrRect { left: 0, bottom: 0, width: self.width as i32, height: self.height as i32 };
        let (scene, context, option, cam, perturb) = (&mut *self.scene, &*self.context, &*self.option, &mut *self.camera, &*self.perturb);
        let origin = self.model.origin();
        guarded(
            || format!("rendering {origin}"),
            || {
                // SAFETY: `m` and `d` are a matching valid model and data (checked above),
                // exclusively borrowed for the call; scene, option, camera, perturb and context
                // were initialised for this model in `new`; this renderer's GL context is
                // current on this thread; `rgb` holds width × height × 3 bytes, exactly what
                // mjr_readPixels writes for this viewport (which fits the offscreen buffer).
                unsafe {
                    ffi::mj_kinematics(m, d);
                    ffi::mj_camlight(m, d);
                    ffi::mjv_updateScene(m, d, option, perturb, cam, ffi::mjtCatBit::mjCAT_ALL as i32, scene);
                    scene.camera = [gl_camera, gl_camera];
                    ffi::mjr_render(viewport, scene, context);
                    ffi::mjr_readPixels(rgb.as_mut_ptr(), std::ptr::null_mut(), viewport, context);
                }
            },
        )?;
        flip_rows(rgb, self.width * 3);
        Ok(())
    }
}

/// Reverses the order of the rows of an image (`row_len` bytes each), in place.
pub fn flip_rows(image: &mut [u8], row_len: usize) {
    if row_len == 0 {
        return;
    }
    let rows = image.len() / row_len;
    for r in 0..rows / 2 {
        let (top, bottom) = image.split_at_mut((rows - 1 - r) * row_len);
        top[r * row_len..(r + 1) * row_len].swap_with_slice(&mut bottom[..row_len]);
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // GL objects must be freed with their context current; if it cannot be made current
        // the GL objects are left to die with the context (destroyed right after).
        let current = self.egl.make_current().is_ok();
        // SAFETY: the scene and context were defaulted (and possibly made) in `new` and are
        // freed exactly once here; both free functions accept defaulted or partly made structs
        // (they free non-null pointers and non-zero GL names only); mjr_freeContext runs only
        // with the context current (checked above).
        unsafe {
            ffi::mjv_freeScene(&mut *self.scene);
            if current {
                ffi::mjr_freeContext(&mut *self.context);
            }
        }
    }
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer").field("model", &self.model.origin()).field("width", &self.width).field("height", &self.height).finish()
    }
}
