//! The MJCF of a MiniWorld world, generated as text: every room polygon as a mesh with
//! MiniWorld's texture coordinates and normals, the goal box, the static meshes (OBJ files),
//! MiniWorld's light, a sky-coloured skybox, and a top-view marker for the agent.
//!
//! Frames: MiniWorld's (x, y, z) with y up maps to MuJoCo's (x, −z, y) (right-handed; a yaw
//! d about +y becomes +d about +z). Decisions the spec left open:
//! - A polygon is a thin closed slab (1 cm, behind its face), because MuJoCo 2.2 refuses
//!   meshes without volume; the face keeps MiniWorld's four vertices, so lighting (per vertex,
//!   fixed-function in both) and texture coordinates match. Back faces are culled in both.
//! - Texture v is negated: MuJoCo puts the PNG's top row at t = 0, MiniWorld its bottom row.
//! - MiniWorld's light is directional, not positional as its parameters suggest: it sets
//!   `GL_POSITION` to `(GLfloat*4)(*light_pos + [1])`, which numpy evaluates as
//!   `light_pos + 1` = (1, 3.5, 1) with w = 0 (both 2020 and 2.1.0). So here: one directional
//!   light shining along −(1, 3.5, 1), no specular, ambient 0.45 + OpenGL's default global
//!   ambient 0.2 = 0.65 (MuJoCo sets the global ambient to 0 when a model has lights);
//!   MuJoCo's headlight is off.
//! - The background is a flat skybox of the sky colour. MuJoCo draws it at 0.7 × the far plane,
//!   so the far plane is 100 / 0.7 m and the sky sits where MiniWorld's far plane (100 m) is.
//! - Entities that MiniWorld moves or re-orients per episode (box, meshes, agent marker) are
//!   bodies with free joints, in that order, so body k's pose is qpos[7k..7k+7].
//! - Geom groups: 0 floors, walls, entities; 1 ceilings (hidden in the top view); 3 the agent
//!   marker (shown only in the top view).
//! - No shadow map (`shadowsize="0"`): MiniWorld has no shadows, and MuJoCo's default 4096²
//!   depth texture would cost 64 MB and time per renderer.
use super::assets::Assets;
use super::error::MiniWorldError;
use super::room::{Point3, Polygon, Room};
use super::world::{AGENT_RADIUS, BOX_SIZE};
use std::collections::BTreeMap;
use std::fmt::Write;

/// Thickness of the slab behind each polygon (m).
pub const SLAB_THICKNESS: f64 = 0.01;
/// MiniWorld's near plane (m).
pub const NEAR: f64 = 0.04;
/// MiniWorld's far plane (m); the skybox sits here.
pub const FAR: f64 = 100.0;
/// MuJoCo draws the skybox at this fraction of the far plane.
pub const SKYBOX_FRACTION: f64 = 0.7;
/// Geom group of ceilings.
pub const CEILING_GROUP: usize = 1;
/// Geom group of the agent marker.
pub const AGENT_GROUP: usize = 3;
/// MiniWorld's default sky colour.
pub const SKY_COLOR: [f64; 3] = [0.25, 0.82, 1.0];
/// MiniWorld's default `light_pos` (its frame).
pub const LIGHT_POS: Point3 = [0.0, 2.5, 0.0];
/// Where MiniWorld's light actually comes from (its frame): the direction `light_pos + 1`
/// (w = 0), see the module notes.
pub fn light_direction(light_pos: Point3) -> Point3 {
    [light_pos[0] + 1.0, light_pos[1] + 1.0, light_pos[2] + 1.0]
}
/// MiniWorld's light ambient 0.45 plus OpenGL's default global ambient 0.2.
pub const LIGHT_AMBIENT: f64 = 0.45 + 0.2;
/// MiniWorld's light colour (diffuse).
pub const LIGHT_DIFFUSE: f64 = 0.7;
/// Height of the agent marker (MiniWorld draws its top-view triangle at the agent's height).
pub const AGENT_HEIGHT: f64 = 1.6;

/// MiniWorld (x, y, z) → MuJoCo (x, −z, y).
pub fn to_mujoco(p: Point3) -> Point3 {
    [p[0], -p[2], p[1]]
}

/// A static mesh entity drawn from an OBJ file (MiniWorld's `MeshEnt`).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshModel {
    /// Mesh name (file stem under `meshes/`).
    pub name: &'static str,
    /// MiniWorld's scale: height / the mesh's height.
    pub scale: f64,
    /// MiniWorld's re-centring shift (mesh units), subtracted from the vertices.
    pub shift: [f64; 3],
}

/// Everything the MJCF of one task holds.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldModelSpec<'a> {
    /// Model name.
    pub name: &'a str,
    /// Rooms, joined.
    pub rooms: &'a [Room],
    /// The static meshes, one body each, after the box.
    pub meshes: &'a [MeshModel],
    /// Offscreen buffer size (pixels).
    pub offscreen: (usize, usize),
    /// MSAA samples.
    pub samples: usize,
}

fn fmt3(p: [f64; 3]) -> String {
    format!("{} {} {}", p[0], p[1], p[2])
}

/// A closed triangle mesh in MuJoCo's frame, with per-vertex normals and texture coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct SlabMesh {
    /// Vertex positions.
    pub vertices: Vec<Point3>,
    /// Per-vertex normals.
    pub normals: Vec<Point3>,
    /// Per-vertex texture coordinates (s, t).
    pub texcoords: Vec<[f64; 2]>,
    /// Triangles, counter-clockwise seen from outside.
    pub faces: Vec<[usize; 3]>,
}

/// The slab behind `poly`, in MuJoCo's frame: the face (MiniWorld's vertices, normal and
/// texture coordinates with v negated), a copy `SLAB_THICKNESS` behind it, and the sides.
pub fn slab_mesh(poly: &Polygon) -> SlabMesh {
    let n = poly.vertices.len();
    let normal = to_mujoco(poly.normal);
    let front: Vec<Point3> = poly.vertices.iter().map(|&v| to_mujoco(v)).collect();
    let back: Vec<Point3> = front
        .iter()
        .map(|v| [v[0] - SLAB_THICKNESS * normal[0], v[1] - SLAB_THICKNESS * normal[1], v[2] - SLAB_THICKNESS * normal[2]])
        .collect();
    let vertices = [front, back].concat();
    let normals = (0..2 * n).map(|i| if i < n { normal } else { [-normal[0], -normal[1], -normal[2]] }).collect();
    let uv: Vec<[f64; 2]> = poly.texcoords.iter().map(|t| [t[0], -t[1]]).collect();
    let texcoords = [uv.clone(), uv].concat();
    let mut faces = Vec::new();
    for i in 1..n - 1 {
        faces.push([0, i, i + 1]);
        faces.push([n, n + i + 1, n + i]);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        faces.push([i, n + i, n + j]);
        faces.push([i, n + j, j]);
    }
    SlabMesh { vertices, normals, texcoords, faces }
}

fn join<T>(items: &[T], f: impl Fn(&T) -> String) -> String {
    items.iter().map(f).collect::<Vec<_>>().join(" ")
}

/// The model's MJCF text. Texture sizes are read from the PNG headers.
pub fn world_xml(spec: &WorldModelSpec<'_>, assets: &Assets) -> Result<String, MiniWorldError> {
    let mut sizes: BTreeMap<&'static str, (u32, u32)> = BTreeMap::new();
    for room in spec.rooms {
        for name in [Some(room.textures.floor), Some(room.textures.wall), room.textures.ceiling].into_iter().flatten() {
            if !sizes.contains_key(name) {
                sizes.insert(name, Assets::png_size(&assets.texture_path(name))?);
            }
        }
    }
    let polygons: Vec<Polygon> = spec.rooms.iter().flat_map(|r| r.polygons(&|t| sizes[t])).collect();
    let dir = assets.dir().display().to_string();
    let mut x = String::new();
    let sky = fmt3(SKY_COLOR);
    let (ow, oh) = spec.offscreen;
    // Writing into a String cannot fail.
    let _ = write!(
        x,
        r#"<mujoco model="{name}">
  <compiler angle="radian" texturedir="{dir}" meshdir="{dir}"/>
  <option gravity="0 0 0"/>
  <visual>
    <global offwidth="{ow}" offheight="{oh}" fovy="60"/>
    <quality offsamples="{samples}" shadowsize="0"/>
    <headlight active="0" ambient="0 0 0" diffuse="0 0 0" specular="0 0 0"/>
  </visual>
  <default><geom contype="0" conaffinity="0"/></default>
  <asset>
    <texture name="sky" type="skybox" builtin="flat" rgb1="{sky}" rgb2="{sky}" width="8" height="8"/>
    <material name="goal_box" rgba="1 0 0 1" specular="0" shininess="0"/>
    <material name="agent_marker" rgba="1 0 0 1" specular="0" shininess="0" emission="1"/>
"#,
        name = spec.name,
        samples = spec.samples,
    );
    for name in sizes.keys() {
        let _ = writeln!(x, r#"    <texture name="{name}" type="2d" file="textures/{name}_1.png"/>"#);
        let _ = writeln!(x, r#"    <material name="{name}" texture="{name}" specular="0" shininess="0"/>"#);
    }
    let mut declared = std::collections::BTreeSet::new();
    for mesh in spec.meshes {
        let (name, s) = (mesh.name, mesh.scale);
        if declared.insert(name) {
            let _ = writeln!(x, r#"    <mesh name="{name}" file="meshes/{name}.obj" scale="{s} {s} {s}"/>"#);
            let _ = writeln!(x, r#"    <texture name="mesh_{name}" type="2d" file="meshes/{name}.png"/>"#);
            let _ = writeln!(x, r#"    <material name="mesh_{name}" texture="mesh_{name}" specular="0" shininess="0"/>"#);
        }
    }
    for (i, poly) in polygons.iter().enumerate() {
        let m = slab_mesh(poly);
        let _ = writeln!(
            x,
            r#"    <mesh name="poly{i}" vertex="{}" normal="{}" texcoord="{}" face="{}"/>"#,
            join(&m.vertices, |p| fmt3(*p)),
            join(&m.normals, |p| fmt3(*p)),
            join(&m.texcoords, |p| format!("{} {}", p[0], p[1])),
            join(&m.faces, |p| format!("{} {} {}", p[0], p[1], p[2])),
        );
    }
    // The agent's top-view triangle (MiniWorld's Agent.render): tip at +radius forward, the
    // other two corners at 0.75·(±right − forward)·radius; forward is +x in the body frame.
    // In MiniWorld's frame at dir = 0: forward +x, right +z; listed counter-clockwise about +y.
    let r = AGENT_RADIUS;
    let tri = vec![[r, 0.0, 0.0], [-0.75 * r, 0.0, -0.75 * r], [-0.75 * r, 0.0, 0.75 * r]];
    let marker = Polygon { texture: "", vertices: tri, texcoords: vec![[0.0, 0.0]; 3], normal: [0.0, 1.0, 0.0], ceiling: false };
    let m = slab_mesh(&marker);
    let _ = writeln!(
        x,
        r#"    <mesh name="agent_marker" vertex="{}" normal="{}" face="{}"/>"#,
        join(&m.vertices, |p| fmt3(*p)),
        join(&m.normals, |p| fmt3(*p)),
        join(&m.faces, |p| format!("{} {} {}", p[0], p[1], p[2]))
    );
    let toward = to_mujoco(light_direction(LIGHT_POS));
    let shine = fmt3([-toward[0], -toward[1], -toward[2]]);
    let (a, d) = (LIGHT_AMBIENT, LIGHT_DIFFUSE);
    let _ = write!(
        x,
        r#"  </asset>
  <worldbody>
    <light name="light" pos="0 0 10" dir="{shine}" directional="true" castshadow="false" ambient="{a} {a} {a}" diffuse="{d} {d} {d}" specular="0 0 0"/>
"#
    );
    for (i, poly) in polygons.iter().enumerate() {
        let group = if poly.ceiling { CEILING_GROUP } else { 0 };
        let _ = writeln!(x, r#"    <geom name="poly{i}" type="mesh" mesh="poly{i}" material="{}" group="{group}"/>"#, poly.texture);
    }
    let h = BOX_SIZE / 2.0;
    let _ = writeln!(
        x,
        r#"    <body name="goal_box"><freejoint/><geom type="box" size="{h} {h} {h}" pos="0 0 {h}" material="goal_box"/></body>"#
    );
    // Rx(+90°) turns the OBJ's y-up into MuJoCo's z-up; the shift is MiniWorld's re-centring.
    let q = std::f64::consts::FRAC_1_SQRT_2;
    for (i, mesh) in spec.meshes.iter().enumerate() {
        let shift = to_mujoco([-mesh.shift[0] * mesh.scale, -mesh.shift[1] * mesh.scale, -mesh.shift[2] * mesh.scale]);
        let _ = writeln!(
            x,
            r#"    <body name="mesh{i}"><freejoint/><geom type="mesh" mesh="{}" material="mesh_{}" pos="{}" quat="{q} {q} 0 0"/></body>"#,
            mesh.name,
            mesh.name,
            fmt3(shift)
        );
    }
    let _ = write!(
        x,
        r#"    <body name="agent"><freejoint/><geom type="mesh" mesh="agent_marker" material="agent_marker" pos="0 0 {AGENT_HEIGHT}" group="{AGENT_GROUP}"/></body>
  </worldbody>
</mujoco>
"#
    );
    Ok(x)
}
