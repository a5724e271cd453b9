//! Read-only views of every physics-relevant array of a compiled model, by its `mjmodel.h` name,
//! for comparing two compilations bit for bit (tests/model_identity.rs against the dump that
//! scripts/exactness/dump_models.py makes from Gymnasium's files on the `mujoco` 2.2.2 wheel).
//!
//! The list is the one of `mjxmacro.h` (MJMODEL_INTS, MJMODEL_POINTERS, MJOPTION_*), restricted
//! to what shapes the dynamics: the sizes, `qpos0`/`qpos_spring`, the body, jnt, dof, geom,
//! site, actuator, tendon, wrap, pair, exclude, eq and sensor arrays without the purely visual
//! ones (rgba, matid, tendon width), every `opt` field and the `stat` fields (`meaninertia`
//! scales the constraint solver's tolerances). Shapes are (rows, cols) of the C array; scalars
//! and `opt`/`stat` vectors are (n, 1).
use super::ffi;
use super::model::Model;
use std::slice::from_ref;

// Array widths of mjmodel.h (MuJoCo 2.2; bindgen's allowlist leaves these macros out). The
// shape check of tests/model_identity.rs against the Python dump catches a wrong value.
const MJ_NREF: i32 = 2;
const MJ_NIMP: i32 = 5;
const MJ_NFLUID: i32 = 12;
const MJ_NEQDATA: i32 = 11;
const MJ_NDYN: i32 = 10;
const MJ_NGAIN: i32 = 10;
const MJ_NBIAS: i32 = 10;

/// The values of one model array, typed as MuJoCo stores them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArrayValues<'a> {
    /// `mjtNum` (double).
    Num(&'a [f64]),
    /// `int`.
    Int(&'a [i32]),
    /// `mjtByte` (unsigned char).
    Byte(&'a [u8]),
}

impl ArrayValues<'_> {
    /// The type code the dump uses: `f8`, `i4` or `u1`.
    pub fn dtype(&self) -> &'static str {
        match self {
            ArrayValues::Num(_) => "f8",
            ArrayValues::Int(_) => "i4",
            ArrayValues::Byte(_) => "u1",
        }
    }
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            ArrayValues::Num(v) => v.len(),
            ArrayValues::Int(v) => v.len(),
            ArrayValues::Byte(v) => v.len(),
        }
    }
    /// True if the array holds no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One named array of a model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelArray<'a> {
    /// Name as in `mjmodel.h` (`opt.` / `stat.` prefixes for the option and statistic fields).
    pub name: &'static str,
    /// Rows (objects) of the C array.
    pub rows: usize,
    /// Columns (values per object).
    pub cols: usize,
    /// The values, rows × cols, row-major.
    pub values: ArrayValues<'a>,
}

/// A view of `rows × cols` elements at `ptr`, empty without touching `ptr` when there are none.
///
/// # Safety
/// `ptr` must point to at least `rows × cols` initialised elements that stay alive and unwritten
/// for `'a` (an array field of a live, immutable `mjModel` with its documented size).
unsafe fn view<'a, T>(ptr: *const T, rows: i32, cols: i32) -> &'a [T] {
    let len = rows.max(0) as usize * cols.max(0) as usize;
    if len == 0 {
        &[]
    } else {
        std::slice::from_raw_parts(ptr, len)
    }
}

macro_rules! pointer_arrays {
    ($m:ident; $($kind:ident $field:ident [$rows:ident, $cols:expr]),* $(,)?) => {
        vec![$(ModelArray {
            name: stringify!($field),
            rows: $m.$rows.max(0) as usize,
            cols: ($cols).max(0) as usize,
            // SAFETY: `$field` is an mjModel array of `$rows × $cols` elements (the sizes of
            // mjxmacro.h's MJMODEL_POINTERS) inside the model `$m`, which lives as long as the
            // returned views (they borrow `&self`) and is never written after loading.
            values: ArrayValues::$kind(unsafe { view($m.$field, $m.$rows, $cols) }),
        }),*]
    };
}

macro_rules! scalar_fields {
    ($prefix:literal, $s:expr; $($kind:ident $field:ident),* $(,)?) => {
        [$(ModelArray { name: concat!($prefix, stringify!($field)), rows: 1, cols: 1, values: ArrayValues::$kind(from_ref(&$s.$field)) }),*]
    };
}

macro_rules! vector_fields {
    ($prefix:literal, $s:expr; $($field:ident),* $(,)?) => {
        [$(ModelArray { name: concat!($prefix, stringify!($field)), rows: $s.$field.len(), cols: 1, values: ArrayValues::Num(&$s.$field[..]) }),*]
    };
}

impl Model {
    /// Every physics-relevant array of the compiled model (see the module doc for the list).
    pub fn physics_arrays(&self) -> Vec<ModelArray<'_>> {
        // SAFETY: the pointer is valid for the lifetime of `self` (freed only in Drop) and the
        // model is never mutated after loading, so a shared reference is sound.
        let m: &ffi::mjModel = unsafe { &*self.raw() };
        let (nuser_body, nuser_jnt, nuser_geom, nuser_site) = (m.nuser_body, m.nuser_jnt, m.nuser_geom, m.nuser_site);
        let (nuser_tendon, nuser_actuator, nuser_sensor) = (m.nuser_tendon, m.nuser_actuator, m.nuser_sensor);
        let (nref, nimp) = (MJ_NREF, MJ_NIMP);
        let mut out: Vec<ModelArray<'_>> = scalar_fields!("", m;
            Int nq, Int nv, Int nu, Int na, Int nbody, Int njnt, Int ngeom, Int nsite, Int npair, Int nexclude, Int neq,
            Int ntendon, Int nwrap, Int nsensor, Int nmocap, Int nM, Int nD, Int nemax, Int njmax, Int nconmax, Int nstack,
            Int nuserdata, Int nsensordata, Int nuser_body, Int nuser_jnt, Int nuser_geom, Int nuser_site, Int nuser_tendon,
            Int nuser_actuator, Int nuser_sensor)
        .to_vec();
        out.extend(pointer_arrays!(m;
            Num qpos0[nq, 1], Num qpos_spring[nq, 1],
            Int body_parentid[nbody, 1], Int body_rootid[nbody, 1], Int body_weldid[nbody, 1], Int body_mocapid[nbody, 1],
            Int body_jntnum[nbody, 1], Int body_jntadr[nbody, 1], Int body_dofnum[nbody, 1], Int body_dofadr[nbody, 1],
            Int body_geomnum[nbody, 1], Int body_geomadr[nbody, 1], Byte body_simple[nbody, 1], Byte body_sameframe[nbody, 1],
            Num body_pos[nbody, 3], Num body_quat[nbody, 4], Num body_ipos[nbody, 3], Num body_iquat[nbody, 4],
            Num body_mass[nbody, 1], Num body_subtreemass[nbody, 1], Num body_inertia[nbody, 3], Num body_invweight0[nbody, 2],
            Num body_user[nbody, nuser_body],
            Int jnt_type[njnt, 1], Int jnt_qposadr[njnt, 1], Int jnt_dofadr[njnt, 1], Int jnt_bodyid[njnt, 1], Int jnt_group[njnt, 1],
            Byte jnt_limited[njnt, 1], Num jnt_solref[njnt, nref], Num jnt_solimp[njnt, nimp], Num jnt_pos[njnt, 3],
            Num jnt_axis[njnt, 3], Num jnt_stiffness[njnt, 1], Num jnt_range[njnt, 2], Num jnt_margin[njnt, 1],
            Num jnt_user[njnt, nuser_jnt],
            Int dof_bodyid[nv, 1], Int dof_jntid[nv, 1], Int dof_parentid[nv, 1], Int dof_Madr[nv, 1], Int dof_simplenum[nv, 1],
            Num dof_solref[nv, nref], Num dof_solimp[nv, nimp], Num dof_frictionloss[nv, 1], Num dof_armature[nv, 1],
            Num dof_damping[nv, 1], Num dof_invweight0[nv, 1], Num dof_M0[nv, 1],
            Int geom_type[ngeom, 1], Int geom_contype[ngeom, 1], Int geom_conaffinity[ngeom, 1], Int geom_condim[ngeom, 1],
            Int geom_bodyid[ngeom, 1], Int geom_dataid[ngeom, 1], Int geom_group[ngeom, 1], Int geom_priority[ngeom, 1],
            Byte geom_sameframe[ngeom, 1], Num geom_solmix[ngeom, 1], Num geom_solref[ngeom, nref], Num geom_solimp[ngeom, nimp],
            Num geom_size[ngeom, 3], Num geom_rbound[ngeom, 1], Num geom_pos[ngeom, 3], Num geom_quat[ngeom, 4],
            Num geom_friction[ngeom, 3], Num geom_margin[ngeom, 1], Num geom_gap[ngeom, 1], Num geom_fluid[ngeom, MJ_NFLUID],
            Num geom_user[ngeom, nuser_geom],
            Int site_type[nsite, 1], Int site_bodyid[nsite, 1], Int site_group[nsite, 1], Byte site_sameframe[nsite, 1],
            Num site_size[nsite, 3], Num site_pos[nsite, 3], Num site_quat[nsite, 4], Num site_user[nsite, nuser_site],
            Int pair_dim[npair, 1], Int pair_geom1[npair, 1], Int pair_geom2[npair, 1], Int pair_signature[npair, 1],
            Num pair_solref[npair, nref], Num pair_solimp[npair, nimp], Num pair_margin[npair, 1], Num pair_gap[npair, 1],
            Num pair_friction[npair, 5],
            Int exclude_signature[nexclude, 1],
            Int eq_type[neq, 1], Int eq_obj1id[neq, 1], Int eq_obj2id[neq, 1], Byte eq_active[neq, 1], Num eq_solref[neq, nref],
            Num eq_solimp[neq, nimp], Num eq_data[neq, MJ_NEQDATA],
            Int tendon_adr[ntendon, 1], Int tendon_num[ntendon, 1], Int tendon_group[ntendon, 1], Byte tendon_limited[ntendon, 1],
            Num tendon_solref_lim[ntendon, nref], Num tendon_solimp_lim[ntendon, nimp], Num tendon_solref_fri[ntendon, nref],
            Num tendon_solimp_fri[ntendon, nimp], Num tendon_range[ntendon, 2], Num tendon_margin[ntendon, 1],
            Num tendon_stiffness[ntendon, 1], Num tendon_damping[ntendon, 1], Num tendon_frictionloss[ntendon, 1],
            Num tendon_lengthspring[ntendon, 1], Num tendon_length0[ntendon, 1], Num tendon_invweight0[ntendon, 1],
            Num tendon_user[ntendon, nuser_tendon],
            Int wrap_type[nwrap, 1], Int wrap_objid[nwrap, 1], Num wrap_prm[nwrap, 1],
            Int actuator_trntype[nu, 1], Int actuator_dyntype[nu, 1], Int actuator_gaintype[nu, 1], Int actuator_biastype[nu, 1],
            Int actuator_trnid[nu, 2], Int actuator_group[nu, 1], Byte actuator_ctrllimited[nu, 1],
            Byte actuator_forcelimited[nu, 1], Byte actuator_actlimited[nu, 1], Num actuator_dynprm[nu, MJ_NDYN],
            Num actuator_gainprm[nu, MJ_NGAIN], Num actuator_biasprm[nu, MJ_NBIAS], Num actuator_ctrlrange[nu, 2],
            Num actuator_forcerange[nu, 2], Num actuator_actrange[nu, 2], Num actuator_gear[nu, 6],
            Num actuator_cranklength[nu, 1], Num actuator_acc0[nu, 1], Num actuator_length0[nu, 1],
            Num actuator_lengthrange[nu, 2], Num actuator_user[nu, nuser_actuator],
            Int sensor_type[nsensor, 1], Int sensor_datatype[nsensor, 1], Int sensor_needstage[nsensor, 1],
            Int sensor_objtype[nsensor, 1], Int sensor_objid[nsensor, 1], Int sensor_reftype[nsensor, 1],
            Int sensor_refid[nsensor, 1], Int sensor_dim[nsensor, 1], Int sensor_adr[nsensor, 1], Num sensor_cutoff[nsensor, 1],
            Num sensor_noise[nsensor, 1], Num sensor_user[nsensor, nuser_sensor],
        ));
        let o = &m.opt;
        out.extend(scalar_fields!("opt.", o;
            Num timestep, Num apirate, Num impratio, Num tolerance, Num noslip_tolerance, Num mpr_tolerance, Num density,
            Num viscosity, Num o_margin, Int integrator, Int collision, Int cone, Int jacobian, Int solver, Int iterations,
            Int noslip_iterations, Int mpr_iterations, Int disableflags, Int enableflags));
        out.extend(vector_fields!("opt.", o; gravity, wind, magnetic, o_solref, o_solimp));
        let s = &m.stat;
        out.extend(scalar_fields!("stat.", s; Num meaninertia, Num meanmass, Num meansize, Num extent));
        out.extend(vector_fields!("stat.", s; center));
        out
    }
}
