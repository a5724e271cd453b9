//! Typed errors of the offscreen renderer; each names the Debian package or the MJCF key that fixes it.
use crate::mujoco::MjError;

/// The Debian packages the renderer needs at run time (glvnd's EGL, Mesa's EGL vendor, llvmpipe).
pub const RENDER_PACKAGES: &str = "libegl1 libegl-mesa0 libgl1-mesa-dri";

/// Everything that can go wrong when rendering offscreen.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// `libEGL.so.1` could not be loaded.
    #[error("offscreen rendering needs EGL, but libEGL.so.1 could not be loaded ({reason}); install it with `apt-get install {RENDER_PACKAGES}`")]
    NoEglLibrary {
        /// The loader's message.
        reason: String,
    },
    /// `libEGL.so.1` lacks an EGL 1.5 entry point.
    #[error("libEGL.so.1 has no {symbol} (EGL 1.5 is needed); install glvnd's EGL with `apt-get install {RENDER_PACKAGES}`")]
    MissingSymbol {
        /// The missing function.
        symbol: &'static str,
    },
    /// Mesa's glvnd vendor file is missing, so Mesa's EGL cannot be pinned.
    #[error("Mesa's EGL vendor file was not found (looked for {looked}); install it with `apt-get install {RENDER_PACKAGES}`")]
    NoMesaVendor {
        /// The paths tried.
        looked: String,
    },
    /// The surfaceless EGL display could not be opened.
    #[error("EGL could not open Mesa's surfaceless display: {step} failed (EGL error {code:#06x}); install Mesa's EGL and drivers with `apt-get install {RENDER_PACKAGES}`")]
    NoDisplay {
        /// The EGL call that failed.
        step: &'static str,
        /// `eglGetError()` after it.
        code: i32,
    },
    /// No OpenGL context could be created or made current.
    #[error("EGL could not create an OpenGL context: {step} failed (EGL error {code:#06x}); Mesa's llvmpipe comes with `apt-get install {RENDER_PACKAGES}`")]
    NoContext {
        /// The EGL call that failed.
        step: &'static str,
        /// `eglGetError()` after it.
        code: i32,
    },
    /// The context is not Mesa's llvmpipe, so frames would depend on the machine.
    #[error("the OpenGL renderer is {renderer:?}, not Mesa's llvmpipe; frames are pinned to llvmpipe for reproducibility: unset LIBGL_ALWAYS_SOFTWARE, GALLIUM_DRIVER and __EGL_VENDOR_LIBRARY_FILENAMES if you set them, and install `{RENDER_PACKAGES}`")]
    NotSoftware {
        /// `GL_RENDERER` of the context.
        renderer: String,
    },
    /// The frame is larger than the model's offscreen buffer.
    #[error("a {width}x{height} frame does not fit the offscreen buffer {off_width}x{off_height} of model {model}; set <visual><global offwidth=\"{width}\" offheight=\"{height}\"/> (or larger) in its MJCF")]
    BufferTooSmall {
        /// Requested width.
        width: usize,
        /// Requested height.
        height: usize,
        /// The model's `offwidth`.
        off_width: usize,
        /// The model's `offheight`.
        off_height: usize,
        /// The model's origin.
        model: String,
    },
    /// A frame size of zero.
    #[error("frame size {width}x{height} is empty; both sides must be at least 1 pixel")]
    EmptyFrame {
        /// Requested width.
        width: usize,
        /// Requested height.
        height: usize,
    },
    /// The pixel buffer handed to `render` has the wrong length.
    #[error("the pixel buffer has {got} bytes, but a {width}x{height} RGB frame takes {expected}")]
    OutputLength {
        /// Frame width.
        width: usize,
        /// Frame height.
        height: usize,
        /// width × height × 3.
        expected: usize,
        /// The given length.
        got: usize,
    },
    /// `render` was given data of another model than the renderer's.
    #[error("the data belongs to model {data_model}, but the renderer was made for {renderer_model}")]
    OtherModel {
        /// The data's model origin.
        data_model: String,
        /// The renderer's model origin.
        renderer_model: String,
    },
    /// MuJoCo failed inside a rendering call (e.g. `mjr_makeContext` without the GL features it needs).
    #[error(transparent)]
    Mujoco(#[from] MjError),
}
