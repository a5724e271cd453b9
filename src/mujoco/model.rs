//! `Model`: a compiled MuJoCo model (`mjModel`), loaded from a path or from XML text.
use super::callbacks::{guarded, install};
use super::error::MjError;
use super::ffi;
use std::ffi::{c_char, c_int, CStr, CString};
use std::path::Path;
use std::ptr::NonNull;
use std::sync::Mutex;

/// MuJoCo 2.2's XML loader keeps global parser state ("last XML"), so loads are serialised.
static LOAD_LOCK: Mutex<()> = Mutex::new(());
const ERROR_BUF: usize = 1024;
const VFS_NAME: &str = "model.xml";

/// A compiled, immutable MuJoCo model.
pub struct Model {
    ptr: NonNull<ffi::mjModel>,
    origin: String,
}

// SAFETY: the wrapper never mutates an `mjModel` after loading (all accessors take `&self` and
// read), MuJoCo only reads it in `mj_step`/`mj_forward`, and it owns no thread-affine resources;
// it is therefore safe to move between threads and to share among them.
unsafe impl Send for Model {}
// SAFETY: see `Send`: shared access is read-only.
unsafe impl Sync for Model {}

/// Object kinds for name look-ups (a subset of `mjtObj`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjKind {
    /// A body.
    Body,
    /// A joint.
    Joint,
    /// A geom.
    Geom,
    /// An actuator.
    Actuator,
}

impl ObjKind {
    fn raw(self) -> ffi::mjtObj {
        match self {
            ObjKind::Body => ffi::mjtObj::mjOBJ_BODY,
            ObjKind::Joint => ffi::mjtObj::mjOBJ_JOINT,
            ObjKind::Geom => ffi::mjtObj::mjOBJ_GEOM,
            ObjKind::Actuator => ffi::mjtObj::mjOBJ_ACTUATOR,
        }
    }
    fn name(self) -> &'static str {
        match self {
            ObjKind::Body => "body",
            ObjKind::Joint => "joint",
            ObjKind::Geom => "geom",
            ObjKind::Actuator => "actuator",
        }
    }
}

/// `mj_version()` of the library loaded at run time (e.g. 222).
pub fn library_version() -> i32 {
    install();
    // SAFETY: `mj_version` takes no arguments and only returns a constant.
    unsafe { ffi::mj_version() }
}

/// `mjVERSION_HEADER` of the header the crate was compiled against.
pub fn header_version() -> i32 {
    ffi::mjVERSION_HEADER as i32
}

/// MuJoCo's version as text, e.g. "2.2.2".
pub fn version_string() -> String {
    let v = library_version();
    format!("{}.{}.{}", v / 100, (v / 10) % 10, v % 10)
}

/// Checks the run-time library against the build-time header.
pub fn check_version() -> Result<(), MjError> {
    let (library, header) = (library_version(), header_version());
    if library == header {
        Ok(())
    } else {
        Err(MjError::VersionMismatch { library, header })
    }
}

fn error_text(buf: &[c_char]) -> String {
    // SAFETY: MuJoCo writes a NUL-terminated message into the zero-initialised buffer; the last
    // byte is never written, so a terminator exists.
    let s = unsafe { CStr::from_ptr(buf.as_ptr()) }.to_string_lossy().trim().to_string();
    if s.is_empty() {
        String::from("(MuJoCo gave no message)")
    } else {
        s
    }
}

impl Model {
    /// Loads and compiles an MJCF file.
    pub fn from_xml_path(path: impl AsRef<Path>) -> Result<Model, MjError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| MjError::ModelFile { path: path.to_path_buf(), source })?;
        // Loading through the file system would let MuJoCo resolve relative includes; our models
        // have none, and loading the text keeps the error path identical for both entry points.
        Self::from_xml_str_named(&text, &path.display().to_string())
    }

    /// Compiles MJCF text (the text must be self-contained: no includes or mesh files).
    pub fn from_xml_str(xml: &str) -> Result<Model, MjError> {
        Self::from_xml_str_named(xml, "<string>")
    }

    /// Compiles MJCF text, naming its origin in errors.
    pub fn from_xml_str_named(xml: &str, origin: &str) -> Result<Model, MjError> {
        check_version()?;
        let bad = |reason: &str| MjError::ModelText { origin: origin.to_string(), reason: reason.to_string() };
        if xml.as_bytes().contains(&0) {
            return Err(bad("it contains a NUL byte"));
        }
        let size = c_int::try_from(xml.len() + 1).map_err(|_| bad("it is larger than 2 GiB"))?;
        let name = CString::new(VFS_NAME).expect("constant has no NUL");
        let mut err = vec![0 as c_char; ERROR_BUF];
        let _guard = LOAD_LOCK.lock().unwrap_or_else(|p| p.into_inner());
        // mjVFS is ~2 MB of fixed arrays; it lives on the heap, zero-initialised.
        let mut vfs: Box<std::mem::MaybeUninit<ffi::mjVFS>> = Box::new_zeroed();
        let vfs_ptr = vfs.as_mut_ptr();
        let raw = guarded(
            || format!("loading {origin}"),
            || {
                // SAFETY: `vfs_ptr` points to a writable, properly aligned mjVFS; mj_defaultVFS
                // initialises it. The file slot made by mj_makeEmptyFileVFS holds `size` bytes,
                // we copy len bytes plus a NUL terminator into it. `name` and `err` outlive the
                // calls, `err` has ERROR_BUF bytes as told to mj_loadXML, and mj_deleteVFS frees
                // the slot after compilation (mj_loadXML copies what it needs).
                unsafe {
                    ffi::mj_defaultVFS(vfs_ptr);
                    if ffi::mj_makeEmptyFileVFS(vfs_ptr, name.as_ptr(), size) != 0 {
                        return Err("MuJoCo's virtual file system refused the model text");
                    }
                    let idx = ffi::mj_findFileVFS(vfs_ptr, name.as_ptr());
                    if idx < 0 {
                        ffi::mj_deleteVFS(vfs_ptr);
                        return Err("MuJoCo's virtual file system lost the model text");
                    }
                    let dst = (*vfs_ptr).filedata[idx as usize] as *mut u8;
                    std::ptr::copy_nonoverlapping(xml.as_ptr(), dst, xml.len());
                    *dst.add(xml.len()) = 0;
                    let m = ffi::mj_loadXML(name.as_ptr(), vfs_ptr, err.as_mut_ptr(), ERROR_BUF as c_int);
                    ffi::mj_deleteVFS(vfs_ptr);
                    Ok(m)
                }
            },
        )?
        .map_err(bad)?;
        match NonNull::new(raw) {
            Some(ptr) => Ok(Model { ptr, origin: origin.to_string() }),
            None => Err(MjError::ModelCompile { origin: origin.to_string(), message: error_text(&err) }),
        }
    }

    pub(crate) fn raw(&self) -> *const ffi::mjModel {
        self.ptr.as_ptr()
    }

    fn m(&self) -> &ffi::mjModel {
        // SAFETY: `ptr` is a valid mjModel for the lifetime of `self` (freed only in Drop) and
        // is never mutated, so a shared reference is sound.
        unsafe { self.ptr.as_ref() }
    }

    /// Where the model came from (path or "<string>").
    pub fn origin(&self) -> &str {
        &self.origin
    }
    /// Number of generalised coordinates.
    pub fn nq(&self) -> usize {
        self.m().nq as usize
    }
    /// Number of degrees of freedom.
    pub fn nv(&self) -> usize {
        self.m().nv as usize
    }
    /// Number of actuators (controls).
    pub fn nu(&self) -> usize {
        self.m().nu as usize
    }
    /// Number of actuator activation states.
    pub fn na(&self) -> usize {
        self.m().na as usize
    }
    /// Number of bodies, world included.
    pub fn nbody(&self) -> usize {
        self.m().nbody as usize
    }
    /// Number of joints.
    pub fn njnt(&self) -> usize {
        self.m().njnt as usize
    }
    /// Number of geoms.
    pub fn ngeom(&self) -> usize {
        self.m().ngeom as usize
    }
    /// Simulation timestep (s).
    pub fn timestep(&self) -> f64 {
        self.m().opt.timestep
    }
    /// Reference configuration `qpos0` (nq).
    pub fn qpos0(&self) -> &[f64] {
        self.slice(self.m().qpos0, self.nq())
    }
    /// Body masses (nbody), world body first.
    pub fn body_mass(&self) -> &[f64] {
        self.slice(self.m().body_mass, self.nbody())
    }
    /// Actuator control ranges, flattened (nu × 2: low, high).
    pub fn actuator_ctrlrange(&self) -> &[f64] {
        self.slice(self.m().actuator_ctrlrange, 2 * self.nu())
    }
    /// Whether each actuator's control is clamped to its range.
    pub fn actuator_ctrllimited(&self) -> Vec<bool> {
        let m = self.m();
        // SAFETY: actuator_ctrllimited has nu bytes in a valid model.
        unsafe { std::slice::from_raw_parts(m.actuator_ctrllimited, self.nu()) }.iter().map(|&b| b != 0).collect()
    }
    /// Actuator gear ratios (first component per actuator).
    pub fn actuator_gear0(&self) -> Vec<f64> {
        self.slice(self.m().actuator_gear, 6 * self.nu()).chunks(6).map(|g| g[0]).collect()
    }
    /// Joint id each actuator drives (`actuator_trnid[.., 0]`).
    pub fn actuator_joint(&self) -> Vec<usize> {
        let m = self.m();
        // SAFETY: actuator_trnid has nu × 2 ints in a valid model.
        let t = unsafe { std::slice::from_raw_parts(m.actuator_trnid, 2 * self.nu()) };
        t.chunks(2).map(|c| c[0] as usize).collect()
    }

    fn slice(&self, ptr: *const f64, len: usize) -> &[f64] {
        if len == 0 {
            return &[];
        }
        // SAFETY: callers pass an array field of this valid model with its documented length;
        // the memory lives as long as `self` and is never written.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }

    /// The id of a named object, or an error naming what was not found.
    pub fn id(&self, kind: ObjKind, name: &str) -> Result<usize, MjError> {
        let unknown = || MjError::UnknownName { kind: kind.name(), name: name.to_string() };
        let c = CString::new(name).map_err(|_| unknown())?;
        // SAFETY: valid model pointer and NUL-terminated name; mj_name2id only reads both.
        let id = unsafe { ffi::mj_name2id(self.raw(), kind.raw() as c_int, c.as_ptr()) };
        usize::try_from(id).map_err(|_| unknown())
    }

    /// The name of an object, if it has one.
    pub fn name(&self, kind: ObjKind, id: usize) -> Option<String> {
        let id = c_int::try_from(id).ok()?;
        // SAFETY: valid model pointer; mj_id2name returns NULL for out-of-range ids or unnamed
        // objects and otherwise a pointer into the model's name buffer, valid while `self` lives.
        let p = unsafe { ffi::mj_id2name(self.raw(), kind.raw() as c_int, id) };
        if p.is_null() {
            None
        } else {
            // SAFETY: non-null pointer to a NUL-terminated name inside the model.
            Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
        }
    }
}

impl Drop for Model {
    fn drop(&mut self) {
        // SAFETY: the pointer came from mj_loadXML, is freed exactly once here, and every Data
        // holds an Arc<Model>, so no Data outlives it.
        unsafe { ffi::mj_deleteModel(self.ptr.as_ptr()) }
    }
}

impl std::fmt::Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Model")
            .field("origin", &self.origin)
            .field("nq", &self.nq())
            .field("nv", &self.nv())
            .field("nu", &self.nu())
            .finish()
    }
}
