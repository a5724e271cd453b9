//! A headless OpenGL context: EGL loaded at run time (`libEGL.so.1`, glvnd) on Mesa's
//! surfaceless platform with the llvmpipe software rasteriser, pinned so that a machine with a
//! GPU renders the same frames as one without.
//!
//! Pinning, done once per process before libEGL is loaded, each only when the variable is unset
//! (a user's own setting wins, and the renderer check below then reports it):
//! - `__EGL_VENDOR_LIBRARY_FILENAMES` = Mesa's glvnd vendor file, so no other vendor (e.g. a GPU
//!   driver's EGL) answers;
//! - `LIBGL_ALWAYS_SOFTWARE=1` and `GALLIUM_DRIVER=llvmpipe`, so Mesa's surfaceless platform does
//!   not open a GPU render node;
//! - `LP_NUM_THREADS=1`, so llvmpipe does not spawn rasteriser threads that compete with training.
//!
//! After the context is made current, `GL_RENDERER` must name llvmpipe, else [`RenderError::NotSoftware`].
use super::error::RenderError;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr};
use std::sync::Mutex;

type EglDisplay = *mut c_void;
type EglConfig = *mut c_void;
type EglContextHandle = *mut c_void;
type EglBoolean = c_uint;

const EGL_PLATFORM_SURFACELESS_MESA: c_uint = 0x31DD;
const EGL_NONE: c_int = 0x3038;
const EGL_SURFACE_TYPE: c_int = 0x3033;
const EGL_PBUFFER_BIT: c_int = 0x0001;
const EGL_RENDERABLE_TYPE: c_int = 0x3040;
const EGL_OPENGL_BIT: c_int = 0x0008;
const EGL_RED_SIZE: c_int = 0x3024;
const EGL_GREEN_SIZE: c_int = 0x3023;
const EGL_BLUE_SIZE: c_int = 0x3022;
const EGL_ALPHA_SIZE: c_int = 0x3021;
const EGL_DEPTH_SIZE: c_int = 0x3025;
const EGL_OPENGL_API: c_uint = 0x30A2;
const EGL_VENDOR: c_int = 0x3053;
const EGL_VERSION: c_int = 0x3054;
const GL_VENDOR: c_uint = 0x1F00;
const GL_RENDERER: c_uint = 0x1F01;
const GL_VERSION: c_uint = 0x1F02;

/// The shared-library name of glvnd's EGL (Debian package `libegl1`).
pub const EGL_LIBRARY: &str = "libEGL.so.1";
/// Where Debian's `libegl-mesa0` puts Mesa's glvnd vendor file.
const MESA_VENDOR_FILES: [&str; 2] = ["/usr/share/glvnd/egl_vendor.d/50_mesa.json", "/etc/glvnd/egl_vendor.d/50_mesa.json"];

/// The EGL entry points used here, resolved once from `libEGL.so.1`.
struct Egl {
    /// Kept loaded for the life of the process: MuJoCo's GL loader holds pointers into it.
    _library: libloading::os::unix::Library,
    get_platform_display: unsafe extern "C" fn(c_uint, *mut c_void, *const isize) -> EglDisplay,
    initialize: unsafe extern "C" fn(EglDisplay, *mut c_int, *mut c_int) -> EglBoolean,
    query_string: unsafe extern "C" fn(EglDisplay, c_int) -> *const c_char,
    choose_config: unsafe extern "C" fn(EglDisplay, *const c_int, *mut EglConfig, c_int, *mut c_int) -> EglBoolean,
    bind_api: unsafe extern "C" fn(c_uint) -> EglBoolean,
    create_context: unsafe extern "C" fn(EglDisplay, EglConfig, EglContextHandle, *const c_int) -> EglContextHandle,
    make_current: unsafe extern "C" fn(EglDisplay, *mut c_void, *mut c_void, EglContextHandle) -> EglBoolean,
    get_current_context: unsafe extern "C" fn() -> EglContextHandle,
    destroy_context: unsafe extern "C" fn(EglDisplay, EglContextHandle) -> EglBoolean,
    get_error: unsafe extern "C" fn() -> c_int,
    get_proc_address: unsafe extern "C" fn(*const c_char) -> *mut c_void,
    /// The surfaceless display, initialised once and never terminated (EGL displays are
    /// process-wide; terminating one would pull it from under other threads' renderers).
    display: EglDisplay,
    /// `EGL_VENDOR` and `EGL_VERSION` of the display.
    description: String,
}

// SAFETY: `Egl` holds function pointers into a library that is never unloaded and an EGL display
// handle; EGL 1.4+ requires its entry points and display handles to be usable from any thread.
// Contexts, which are thread-affine, live in `EglContext`, which is neither Send nor Sync.
unsafe impl Send for Egl {}
// SAFETY: see `Send`; `Egl` is never mutated after initialisation.
unsafe impl Sync for Egl {}

static EGL: Mutex<Option<&'static Egl>> = Mutex::new(None);

/// Sets `name` to `value` unless the user has set it.
fn pin_env(name: &str, value: &str) {
    if std::env::var_os(name).is_none() {
        // Edition 2021: `set_var` is a safe function, but it races with C code reading the
        // environment on other threads. It runs once, under the EGL mutex, before libEGL is
        // loaded; nothing in this crate reads these variables from C on other threads.
        std::env::set_var(name, value);
    }
}

fn pin_mesa_software() -> Result<(), RenderError> {
    if std::env::var_os("__EGL_VENDOR_LIBRARY_FILENAMES").is_none() {
        let file = MESA_VENDOR_FILES
            .iter()
            .find(|f| std::path::Path::new(f).exists())
            .ok_or_else(|| RenderError::NoMesaVendor { looked: MESA_VENDOR_FILES.join(", ") })?;
        pin_env("__EGL_VENDOR_LIBRARY_FILENAMES", file);
    }
    pin_env("LIBGL_ALWAYS_SOFTWARE", "1");
    pin_env("GALLIUM_DRIVER", "llvmpipe");
    pin_env("LP_NUM_THREADS", "1");
    Ok(())
}

/// Copies a symbol out of `library` as a plain function pointer.
///
/// # Safety
/// `T` must be the C signature of `name`, and `library` must stay loaded while the pointer is used.
unsafe fn symbol<T: Copy>(library: &libloading::os::unix::Library, name: &'static str) -> Result<T, RenderError> {
    let bytes = format!("{name}\0");
    library.get::<T>(bytes.as_bytes()).map(|s| *s).map_err(|_| RenderError::MissingSymbol { symbol: name })
}

fn c_text(p: *const c_char) -> String {
    if p.is_null() {
        return String::from("?");
    }
    // SAFETY: EGL and GL return NUL-terminated static strings (or NULL, handled above).
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

impl Egl {
    fn load() -> Result<Egl, RenderError> {
        pin_mesa_software()?;
        // SAFETY: loading glvnd's libEGL runs its initialisers, which only set up dispatch
        // tables. RTLD_GLOBAL makes `eglGetProcAddress` visible to MuJoCo's GL loader, which
        // looks it up in the process's global symbol table before trying anything else.
        let library = unsafe {
            libloading::os::unix::Library::open(Some(EGL_LIBRARY), libloading::os::unix::RTLD_NOW | libloading::os::unix::RTLD_GLOBAL)
        }
        .map_err(|e| RenderError::NoEglLibrary { reason: e.to_string() })?;
        // SAFETY: each type below is the EGL 1.5 C signature of the named function; the
        // library is stored in the returned value, which is leaked (never unloaded).
        let egl = unsafe {
            Egl {
                get_platform_display: symbol(&library, "eglGetPlatformDisplay")?,
                initialize: symbol(&library, "eglInitialize")?,
                query_string: symbol(&library, "eglQueryString")?,
                choose_config: symbol(&library, "eglChooseConfig")?,
                bind_api: symbol(&library, "eglBindAPI")?,
                create_context: symbol(&library, "eglCreateContext")?,
                make_current: symbol(&library, "eglMakeCurrent")?,
                get_current_context: symbol(&library, "eglGetCurrentContext")?,
                destroy_context: symbol(&library, "eglDestroyContext")?,
                get_error: symbol(&library, "eglGetError")?,
                get_proc_address: symbol(&library, "eglGetProcAddress")?,
                _library: library,
                display: std::ptr::null_mut(),
                description: String::new(),
            }
        };
        egl.open_display()
    }

    fn open_display(mut self) -> Result<Egl, RenderError> {
        let attribs = [EGL_NONE as isize];
        // SAFETY: the surfaceless platform takes EGL_DEFAULT_DISPLAY (NULL) as its native
        // display; the attribute list is EGL_NONE-terminated and outlives the call.
        let display = unsafe { (self.get_platform_display)(EGL_PLATFORM_SURFACELESS_MESA, std::ptr::null_mut(), attribs.as_ptr()) };
        if display.is_null() {
            return Err(RenderError::NoDisplay { step: "eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA)", code: self.error() });
        }
        let (mut major, mut minor) = (0, 0);
        // SAFETY: valid display handle; the out-pointers are live locals.
        if unsafe { (self.initialize)(display, &mut major, &mut minor) } == 0 {
            return Err(RenderError::NoDisplay { step: "eglInitialize", code: self.error() });
        }
        // SAFETY: initialised display; EGL_VENDOR/EGL_VERSION are valid queries.
        let (vendor, version) =
            unsafe { (c_text((self.query_string)(display, EGL_VENDOR)), c_text((self.query_string)(display, EGL_VERSION))) };
        self.display = display;
        self.description = format!("EGL {version} ({vendor}, surfaceless)");
        Ok(self)
    }

    fn error(&self) -> i32 {
        // SAFETY: eglGetError takes no arguments and only reads thread-local EGL state.
        unsafe { (self.get_error)() }
    }

    /// The process's EGL, loaded and initialised on first use.
    fn get() -> Result<&'static Egl, RenderError> {
        let mut slot = EGL.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(egl) = *slot {
            return Ok(egl);
        }
        let egl: &'static Egl = Box::leak(Box::new(Egl::load()?));
        *slot = Some(egl);
        Ok(egl)
    }
}

/// An OpenGL (compatibility profile) context on the surfaceless display, current on the thread
/// that made it. Neither Send nor Sync: a GL context and the objects in it belong to one thread.
pub(super) struct EglContext {
    egl: &'static Egl,
    context: EglContextHandle,
    /// `GL_VENDOR`, `GL_RENDERER`, `GL_VERSION` and the EGL description.
    pub(super) description: String,
}

impl EglContext {
    /// Creates a context and makes it current on this thread.
    pub(super) fn new() -> Result<EglContext, RenderError> {
        let egl = Egl::get()?;
        let config_attribs = [
            EGL_SURFACE_TYPE,
            EGL_PBUFFER_BIT,
            EGL_RENDERABLE_TYPE,
            EGL_OPENGL_BIT,
            EGL_RED_SIZE,
            8,
            EGL_GREEN_SIZE,
            8,
            EGL_BLUE_SIZE,
            8,
            EGL_ALPHA_SIZE,
            8,
            EGL_DEPTH_SIZE,
            24,
            EGL_NONE,
        ];
        let mut config: EglConfig = std::ptr::null_mut();
        let mut count = 0;
        // SAFETY: initialised display, EGL_NONE-terminated attributes, room for one config.
        let ok = unsafe { (egl.choose_config)(egl.display, config_attribs.as_ptr(), &mut config, 1, &mut count) };
        if ok == 0 || count < 1 {
            return Err(RenderError::NoContext { step: "eglChooseConfig (RGBA8, depth 24, OpenGL)", code: egl.error() });
        }
        // SAFETY: plain call; selects desktop OpenGL for this thread's later EGL context calls.
        if unsafe { (egl.bind_api)(EGL_OPENGL_API) } == 0 {
            return Err(RenderError::NoContext { step: "eglBindAPI(EGL_OPENGL_API)", code: egl.error() });
        }
        let context_attribs = [EGL_NONE];
        // SAFETY: display and config are valid; no share context; attributes EGL_NONE-terminated.
        // With no version requested, Mesa gives its highest compatibility-profile context,
        // which MuJoCo 2.2's fixed-function renderer needs.
        let context = unsafe { (egl.create_context)(egl.display, config, std::ptr::null_mut(), context_attribs.as_ptr()) };
        if context.is_null() {
            return Err(RenderError::NoContext { step: "eglCreateContext", code: egl.error() });
        }
        let mut made = EglContext { egl, context, description: String::new() };
        made.make_current()?;
        made.description = format!(
            "{} {} (OpenGL {}), {}",
            made.gl_string(GL_VENDOR),
            made.gl_string(GL_RENDERER),
            made.gl_string(GL_VERSION),
            egl.description
        );
        let renderer = made.gl_string(GL_RENDERER);
        if !renderer.contains("llvmpipe") {
            return Err(RenderError::NotSoftware { renderer });
        }
        Ok(made)
    }

    /// Makes this context current on the calling thread, if it is not already.
    pub(super) fn make_current(&self) -> Result<(), RenderError> {
        // SAFETY: plain query of this thread's current context.
        if unsafe { (self.egl.get_current_context)() } == self.context {
            return Ok(());
        }
        // SAFETY: valid display and context; no surfaces (EGL_KHR_surfaceless_context, which
        // Mesa's surfaceless platform always offers). The context is only ever current on the
        // thread that owns this value, since the value cannot leave it.
        let ok = unsafe { (self.egl.make_current)(self.egl.display, std::ptr::null_mut(), std::ptr::null_mut(), self.context) };
        if ok == 0 {
            return Err(RenderError::NoContext { step: "eglMakeCurrent (no surface)", code: self.egl.error() });
        }
        Ok(())
    }

    fn gl_string(&self, name: c_uint) -> String {
        // SAFETY: "glGetString" has this C signature; the context is current on this thread
        // (checked by the callers' make_current), which glGetString requires.
        unsafe {
            let f = (self.egl.get_proc_address)(c"glGetString".as_ptr());
            if f.is_null() {
                return String::from("?");
            }
            let get: unsafe extern "C" fn(c_uint) -> *const u8 = std::mem::transmute(f);
            c_text(get(name).cast())
        }
    }
}

impl Drop for EglContext {
    fn drop(&mut self) {
        // SAFETY: valid display and context. Releasing it from this thread first (if current)
        // lets eglDestroyContext free it at once; failures here cannot be reported from drop
        // and leave at worst a leaked context.
        unsafe {
            if (self.egl.get_current_context)() == self.context {
                (self.egl.make_current)(self.egl.display, std::ptr::null_mut(), std::ptr::null_mut(), std::ptr::null_mut());
            }
            (self.egl.destroy_context)(self.egl.display, self.context);
        }
    }
}
