//! `Data`: the simulation state (`mjData`) of one model, with slices sized from the model.
use super::callbacks::{guarded, take_warning};
use super::error::MjError;
use super::ffi;
use super::model::Model;
use std::ptr::NonNull;
use std::sync::Arc;

/// Names of MuJoCo 2.2's warning kinds, indexed like `mjtWarning`.
const WARNING_NAMES: [&str; 8] = [
    "mjWARN_INERTIA",
    "mjWARN_CONTACTFULL",
    "mjWARN_CNSTRFULL",
    "mjWARN_VGEOMFULL",
    "mjWARN_BADQPOS",
    "mjWARN_BADQVEL",
    "mjWARN_BADQACC",
    "mjWARN_BADCTRL",
];

/// What the next `mj_step` depends on in the models of this crate (no mocap bodies, applied
/// forces or user data): `mj_step` recomputes everything else from these. Saved in checkpoints.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhysicsState {
    /// Simulation time (s).
    pub time: f64,
    /// Generalised positions (nq).
    pub qpos: Vec<f64>,
    /// Generalised velocities (nv).
    pub qvel: Vec<f64>,
    /// Actuator activations (na).
    pub act: Vec<f64>,
    /// Controls (nu).
    pub ctrl: Vec<f64>,
    /// Solver warm start (nv).
    pub qacc_warmstart: Vec<f64>,
}

/// Simulation state of one model. Owns its `mjData` and keeps the model alive.
pub struct Data {
    ptr: NonNull<ffi::mjData>,
    model: Arc<Model>,
    /// Set after an engine error: the state is undefined until `reset`.
    poisoned: Option<String>,
    warnings_seen: [i32; 8],
}

// SAFETY: an mjData is plain memory owned exclusively by this value (all mutation goes through
// `&mut self`), and the model it refers to is Send + Sync; moving it to another thread is sound.
// It is deliberately not Sync.
unsafe impl Send for Data {}

macro_rules! data_slice {
    ($(#[$doc:meta])* $name:ident, $name_mut:ident, $field:ident, $len:expr) => {
        $(#[$doc])*
        pub fn $name(&self) -> &[f64] {
            let len = $len(&*self.model);
            // SAFETY: the field is an array of `len` doubles inside this valid mjData (sizes from
            // the same model), alive as long as `self`; `&self` excludes concurrent writers.
            unsafe { slice_or_empty(self.d().$field, len) }
        }
        /// Mutable view of the same array.
        pub fn $name_mut(&mut self) -> &mut [f64] {
            let len = $len(&*self.model);
            // SAFETY: as above, and `&mut self` makes the access exclusive.
            unsafe { slice_or_empty_mut(self.d().$field, len) }
        }
    };
}

unsafe fn slice_or_empty<'a>(p: *const f64, len: usize) -> &'a [f64] {
    if len == 0 {
        &[]
    } else {
        std::slice::from_raw_parts(p, len)
    }
}
unsafe fn slice_or_empty_mut<'a>(p: *mut f64, len: usize) -> &'a mut [f64] {
    if len == 0 {
        &mut []
    } else {
        std::slice::from_raw_parts_mut(p, len)
    }
}

impl Data {
    /// Allocates data for `model` (`mj_makeData`), in the reset state.
    pub fn new(model: Arc<Model>) -> Result<Data, MjError> {
        let origin = model.origin().to_string();
        // SAFETY: valid model pointer; mj_makeData returns NULL on failure.
        let raw = guarded(|| format!("mj_makeData for {origin}"), || unsafe { ffi::mj_makeData(model.raw()) })?;
        let ptr = NonNull::new(raw).ok_or(MjError::MakeData { model: origin })?;
        let mut d = Data { ptr, model, poisoned: None, warnings_seen: [0; 8] };
        d.sync_warnings();
        Ok(d)
    }

    fn d(&self) -> &ffi::mjData {
        // SAFETY: `ptr` is valid for the lifetime of `self`; exclusive writers need `&mut self`.
        unsafe { self.ptr.as_ref() }
    }

    /// The raw `mjData`, for the renderer (src/mujoco/render/), which passes it to MuJoCo calls
    /// under this exclusive borrow.
    pub(crate) fn raw_mut(&mut self) -> *mut ffi::mjData {
        self.ptr.as_ptr()
    }

    /// The model this data belongs to.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// `mj_resetData`: qpos = qpos0, qvel = 0, ctrl = 0, time = 0; clears the poisoned flag.
    pub fn reset(&mut self) {
        // SAFETY: matching valid model and data pointers.
        unsafe { ffi::mj_resetData(self.model.raw(), self.ptr.as_ptr()) };
        self.poisoned = None;
        take_warning();
        self.sync_warnings();
    }

    /// `mj_step`, with engine errors and physics warnings reported.
    pub fn step(&mut self) -> Result<(), MjError> {
        self.call("mj_step", |m, d| {
            // SAFETY: matching valid pointers; exclusive access through `&mut self`.
            unsafe { ffi::mj_step(m, d) }
        })
    }

    /// `mj_forward`, with engine errors and physics warnings reported.
    pub fn forward(&mut self) -> Result<(), MjError> {
        self.call("mj_forward", |m, d| {
            // SAFETY: matching valid pointers; exclusive access through `&mut self`.
            unsafe { ffi::mj_forward(m, d) }
        })
    }

    /// `mj_rnePostConstraint`: fills `cacc`, `cfrc_int`, `cfrc_ext` (Gym v4 calls it after the
    /// frame-skip loop).
    pub fn rne_post_constraint(&mut self) -> Result<(), MjError> {
        self.call("mj_rnePostConstraint", |m, d| {
            // SAFETY: matching valid pointers; exclusive access through `&mut self`.
            unsafe { ffi::mj_rnePostConstraint(m, d) }
        })
    }

    fn call(&mut self, what: &str, f: impl FnOnce(*const ffi::mjModel, *mut ffi::mjData)) -> Result<(), MjError> {
        if let Some(message) = &self.poisoned {
            return Err(MjError::Poisoned { message: message.clone() });
        }
        let (m, d) = (self.model.raw(), self.ptr.as_ptr());
        let origin = self.model.origin();
        let time = self.time();
        if let Err(e) = guarded(|| format!("{what} on {origin} at t = {time:.4} s"), || f(m, d)) {
            if let MjError::Engine { message, .. } = &e {
                self.poisoned = Some(message.clone());
            }
            return Err(e);
        }
        self.check_warnings(what)
    }

    /// Compares MuJoCo's warning counters with the last check; a new warning is an error.
    fn check_warnings(&mut self, what: &str) -> Result<(), MjError> {
        let mut first = None;
        for (i, stat) in self.d().warning.iter().enumerate().take(WARNING_NAMES.len()) {
            if stat.number != self.warnings_seen[i] && first.is_none() {
                first = Some((i, stat.lastinfo));
            }
        }
        self.sync_warnings();
        match first {
            None => Ok(()),
            Some((i, info)) => Err(MjError::PhysicsWarning {
                context: format!("{what} on {}", self.model.origin()),
                kind: WARNING_NAMES[i],
                info,
                time: self.time(),
                message: take_warning().unwrap_or_default(),
            }),
        }
    }

    fn sync_warnings(&mut self) {
        let counts: Vec<i32> = self.d().warning.iter().map(|w| w.number).collect();
        for (seen, n) in self.warnings_seen.iter_mut().zip(counts) {
            *seen = n;
        }
    }

    /// Simulation time (s).
    pub fn time(&self) -> f64 {
        self.d().time
    }

    /// The state the next `mj_step` depends on (see [`PhysicsState`]).
    pub fn physics_state(&self) -> PhysicsState {
        PhysicsState {
            time: self.time(),
            qpos: self.qpos().to_vec(),
            qvel: self.qvel().to_vec(),
            act: self.act().to_vec(),
            ctrl: self.ctrl().to_vec(),
            qacc_warmstart: self.qacc_warmstart().to_vec(),
        }
    }

    /// `mj_resetData`, then the saved state; quantities derived by the next `mj_step` are not
    /// recomputed (callers keep what they read between steps, e.g. the observation).
    pub fn restore_physics_state(&mut self, s: &PhysicsState) -> Result<(), MjError> {
        self.reset();
        copy_checked("qpos", self.qpos_mut(), &s.qpos)?;
        copy_checked("qvel", self.qvel_mut(), &s.qvel)?;
        copy_checked("act", self.act_mut(), &s.act)?;
        copy_checked("ctrl", self.ctrl_mut(), &s.ctrl)?;
        copy_checked("qacc_warmstart", self.qacc_warmstart_mut(), &s.qacc_warmstart)?;
        // SAFETY: writes one scalar field of this valid mjData; `&mut self` is exclusive.
        unsafe { self.ptr.as_mut().time = s.time };
        Ok(())
    }

    data_slice!(/// Generalised positions (nq).
        qpos, qpos_mut, qpos, |m: &Model| m.nq());
    data_slice!(/// Generalised velocities (nv).
        qvel, qvel_mut, qvel, |m: &Model| m.nv());
    data_slice!(/// Controls (nu); MuJoCo clamps them to ctrlrange internally, the array keeps the raw values.
        ctrl, ctrl_mut, ctrl, |m: &Model| m.nu());
    data_slice!(/// Actuator activations (na).
        act, act_mut, act, |m: &Model| m.na());
    data_slice!(/// The constraint solver's warm start, the accelerations of the last step (nv); part of
        /// the state: it changes the next step's result in the last bits.
        qacc_warmstart, qacc_warmstart_mut, qacc_warmstart, |m: &Model| m.nv());
    data_slice!(/// Body frame positions in the world (nbody × 3).
        xpos, xpos_mut, xpos, |m: &Model| 3 * m.nbody());
    data_slice!(/// Body centre-of-mass positions in the world (nbody × 3).
        xipos, xipos_mut, xipos, |m: &Model| 3 * m.nbody());
    data_slice!(/// Com-based body inertia and mass (nbody × 10).
        cinert, cinert_mut, cinert, |m: &Model| 10 * m.nbody());
    data_slice!(/// Com-based body velocities, [rot; trans] (nbody × 6).
        cvel, cvel_mut, cvel, |m: &Model| 6 * m.nbody());
    data_slice!(/// Actuator forces in joint space (nv).
        qfrc_actuator, qfrc_actuator_mut, qfrc_actuator, |m: &Model| m.nv());
    data_slice!(/// External contact forces per body, [torque; force] (nbody × 6); filled by `rne_post_constraint`.
        cfrc_ext, cfrc_ext_mut, cfrc_ext, |m: &Model| 6 * m.nbody());

    /// The geom pairs of the active contacts (`exclude == 0`) that the last `mj_step` or
    /// `mj_forward` found: those of its state before integration (with a frame skip, of the last
    /// substep). Empty after a reset until the next step.
    pub fn contact_geoms(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let d = self.d();
        let n = usize::try_from(d.ncon).unwrap_or(0);
        let contacts: &[ffi::mjContact] = if n == 0 || d.contact.is_null() {
            &[]
        } else {
            // SAFETY: `contact` holds `nconmax` entries of this valid mjData, of which MuJoCo
            // filled the first `ncon`; the memory lives as long as `self` and is only read here.
            unsafe { std::slice::from_raw_parts(d.contact, n) }
        };
        contacts.iter().filter(|c| c.exclude == 0).map(|c| (c.geom1.max(0) as usize, c.geom2.max(0) as usize))
    }

    /// Body masses (nbody) of the model.
    pub fn body_mass(&self) -> &[f64] {
        self.model.body_mass()
    }

    /// Copies `src` into `ctrl`, checking the length.
    pub fn set_ctrl(&mut self, src: &[f64]) -> Result<(), MjError> {
        copy_checked("ctrl", self.ctrl_mut(), src)
    }
    /// Copies `src` into `qpos`, checking the length.
    pub fn set_qpos(&mut self, src: &[f64]) -> Result<(), MjError> {
        copy_checked("qpos", self.qpos_mut(), src)
    }
    /// Copies `src` into `qvel`, checking the length.
    pub fn set_qvel(&mut self, src: &[f64]) -> Result<(), MjError> {
        copy_checked("qvel", self.qvel_mut(), src)
    }
}

fn copy_checked(name: &'static str, dst: &mut [f64], src: &[f64]) -> Result<(), MjError> {
    if dst.len() != src.len() {
        return Err(MjError::LengthMismatch { name, expected: dst.len(), got: src.len() });
    }
    dst.copy_from_slice(src);
    Ok(())
}

impl Drop for Data {
    fn drop(&mut self) {
        // SAFETY: the pointer came from mj_makeData and is freed exactly once here.
        unsafe { ffi::mj_deleteData(self.ptr.as_ptr()) }
    }
}
