//! MiniWorld's textures and meshes (Apache-2.0, shipped unchanged in `mjcf/miniworld/`, see its
//! NOTICE.md): where they are, texture sizes (for texture coordinates) and mesh extents (for
//! MiniWorld's mesh scaling and collision radius).
use super::error::MiniWorldError;
use std::path::{Path, PathBuf};

/// Environment variable that overrides the asset directory.
pub const ASSETS_ENV: &str = "DEOC_MINIWORLD_ASSETS";

/// The asset directory: holds `textures/NAME_1.png`, `meshes/NAME.obj` and `meshes/NAME.png`.
#[derive(Debug, Clone, PartialEq)]
pub struct Assets {
    dir: PathBuf,
}

/// A mesh's extents after MiniWorld's re-centring (base at y = 0, centred in x and z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshExtents {
    /// The shift MiniWorld subtracts from every vertex: (mean x, min y, mean z).
    pub shift: [f64; 3],
    /// Maximum coordinates after the shift (MiniWorld's `max_coords`).
    pub max: [f64; 3],
}

impl MeshExtents {
    /// MiniWorld's `MeshEnt` scale for a mesh drawn `height` tall: height / max y.
    pub fn scale_for_height(&self, height: f64) -> f64 {
        height / self.max[1]
    }
    /// MiniWorld's `MeshEnt` collision radius at `scale`: √(max_x² + max_z²)·scale.
    pub fn radius(&self, scale: f64) -> f64 {
        self.max[0].hypot(self.max[2]) * scale
    }
}

fn asset_error(path: &Path, reason: impl std::fmt::Display) -> MiniWorldError {
    MiniWorldError::Asset { path: path.to_path_buf(), reason: reason.to_string() }
}

impl Assets {
    /// `dir` if given, else `$DEOC_MINIWORLD_ASSETS`, else the crate's `mjcf/miniworld/`.
    pub fn locate(dir: Option<&Path>) -> Assets {
        let dir = dir
            .map(Path::to_path_buf)
            .or_else(|| std::env::var_os(ASSETS_ENV).map(PathBuf::from))
            .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("mjcf").join("miniworld"));
        Assets { dir }
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The PNG of texture `name` (MiniWorld's first variant, `NAME_1.png`).
    pub fn texture_path(&self, name: &str) -> PathBuf {
        self.dir.join("textures").join(format!("{name}_1.png"))
    }

    /// The OBJ file of mesh `name`.
    pub fn mesh_path(&self, name: &str) -> PathBuf {
        self.dir.join("meshes").join(format!("{name}.obj"))
    }

    /// The texture of mesh `name` (MiniWorld uses the PNG of the OBJ's stem; the .mtl is not shipped).
    pub fn mesh_texture_path(&self, name: &str) -> PathBuf {
        self.dir.join("meshes").join(format!("{name}.png"))
    }

    /// (width, height) in pixels of the PNG at `path`, from its header.
    pub fn png_size(path: &Path) -> Result<(u32, u32), MiniWorldError> {
        let file = std::fs::File::open(path).map_err(|e| asset_error(path, e))?;
        let reader = png::Decoder::new(std::io::BufReader::new(file)).read_info().map_err(|e| asset_error(path, e))?;
        let info = reader.info();
        Ok((info.width, info.height))
    }

    /// The extents of mesh `name` as MiniWorld's `ObjMesh` computes them, quirk included: the
    /// "max" used for centring is, per axis, the smallest over a face's three vertex slots of
    /// the largest coordinate in that slot.
    pub fn mesh_extents(&self, name: &str) -> Result<MeshExtents, MiniWorldError> {
        let path = self.mesh_path(name);
        let text = std::fs::read_to_string(&path).map_err(|e| asset_error(&path, e))?;
        obj_extents(&text).map_err(|reason| asset_error(&path, reason))
    }
}

/// [`Assets::mesh_extents`] on OBJ text (triangles only, as MiniWorld's loader requires).
pub fn obj_extents(text: &str) -> Result<MeshExtents, String> {
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[usize; 3]> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let mut tokens = line.split_whitespace();
        match tokens.next() {
            Some("v") => {
                let v: Vec<f64> =
                    tokens.take(3).map(str::parse).collect::<Result<_, _>>().map_err(|e| format!("line {}: bad vertex ({e})", n + 1))?;
                let v: [f64; 3] = v.try_into().map_err(|_| format!("line {}: a vertex needs 3 coordinates", n + 1))?;
                vertices.push(v);
            }
            Some("f") => {
                let idx: Vec<usize> = tokens
                    .map(|t| t.split('/').next().unwrap_or("").parse::<usize>())
                    .collect::<Result<_, _>>()
                    .map_err(|e| format!("line {}: bad face ({e})", n + 1))?;
                let idx: [usize; 3] = idx.try_into().map_err(|_| format!("line {}: only triangle faces are supported", n + 1))?;
                if idx.iter().any(|&i| i == 0 || i > vertices.len()) {
                    return Err(format!("line {}: face refers to a vertex that does not exist", n + 1));
                }
                faces.push(idx);
            }
            _ => {}
        }
    }
    if faces.is_empty() {
        return Err("the mesh has no faces".into());
    }
    let corner = |f: &[usize; 3], slot: usize, axis: usize| vertices[f[slot] - 1][axis];
    let mut min = [f64::INFINITY; 3];
    let mut quirk_max = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for axis in 0..3 {
        for slot in 0..3 {
            let slot_max = faces.iter().map(|f| corner(f, slot, axis)).fold(f64::NEG_INFINITY, f64::max);
            quirk_max[axis] = quirk_max[axis].min(slot_max);
            max[axis] = max[axis].max(slot_max);
            min[axis] = min[axis].min(faces.iter().map(|f| corner(f, slot, axis)).fold(f64::INFINITY, f64::min));
        }
    }
    let shift = [(min[0] + quirk_max[0]) / 2.0, min[1], (min[2] + quirk_max[2]) / 2.0];
    Ok(MeshExtents { shift, max: [max[0] - shift[0], max[1] - shift[1], max[2] - shift[2]] })
}
