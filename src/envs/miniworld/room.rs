//! Rooms as MiniWorld builds them (pixel-tasks.md §2 "Rooms"): an outline in the x–z plane, walls
//! with openings where rooms join, floor and ceiling polygons with MiniWorld's texture
//! coordinates, and the floor-level wall segments used for collisions.
//!
//! Coordinates here are MiniWorld's: y up, positions (x, z), yaw `dir` with forward
//! (cos dir, 0, −sin dir). [`super::mjcf`] maps them to MuJoCo's (x, −z, y).
use super::error::MiniWorldError;

/// MiniWorld's wall height (m); the ceiling is at this height too.
pub const WALL_HEIGHT: f64 = 2.74;
/// Texture density: texels per metre (a W-pixel texture repeats every W/512 m).
pub const TEX_DENSITY: f64 = 512.0;

/// A point in MiniWorld's world, (x, y, z) with y up.
pub type Point3 = [f64; 3];

/// The textures of a room's surfaces (MiniWorld's texture names, without the `_1` suffix).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RoomTextures {
    /// Floor texture.
    pub floor: &'static str,
    /// Wall texture.
    pub wall: &'static str,
    /// Ceiling texture, or `None` for a room without a ceiling.
    pub ceiling: Option<&'static str>,
}

impl Default for RoomTextures {
    /// MiniWorld's defaults: `floor_tiles_bw`, `concrete`, `concrete_tiles`.
    fn default() -> Self {
        RoomTextures { floor: "floor_tiles_bw", wall: "concrete", ceiling: Some("concrete_tiles") }
    }
}

/// A full-height opening in one wall, as distances along the edge from its start corner.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Portal {
    start: f64,
    end: f64,
}

/// One flat polygon to draw, with per-vertex texture coordinates in MiniWorld's convention
/// (u along the surface, v up; the PNG's bottom row at v = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    /// Which texture it shows.
    pub texture: &'static str,
    /// Vertices, counter-clockwise seen from the side the polygon faces.
    pub vertices: Vec<Point3>,
    /// Texture coordinates (u, v), one per vertex.
    pub texcoords: Vec<[f64; 2]>,
    /// The unit normal MiniWorld gives the polygon.
    pub normal: Point3,
    /// Whether it is a ceiling (hidden in the top view).
    pub ceiling: bool,
}

/// A floor-level wall segment for collisions, (x, z) end points.
pub type WallSegment = [[f64; 2]; 2];

/// A room: its outline (x, z), counter-clockwise seen from above, and its openings.
#[derive(Debug, Clone, PartialEq)]
pub struct Room {
    outline: Vec<[f64; 2]>,
    portals: Vec<Vec<Portal>>,
    /// The room's textures.
    pub textures: RoomTextures,
}

impl Room {
    /// A rectangular room; its edges run from (max_x, max_z) to (max_x, min_z), then (min_x, min_z),
    /// then (min_x, max_z), as `add_rect_room` lists them.
    pub fn rect(min_x: f64, max_x: f64, min_z: f64, max_z: f64, textures: RoomTextures) -> Room {
        let outline = vec![[max_x, max_z], [max_x, min_z], [min_x, min_z], [min_x, max_z]];
        Room { portals: vec![Vec::new(); outline.len()], outline, textures }
    }

    /// The outline corners (x, z).
    pub fn outline(&self) -> &[[f64; 2]] {
        &self.outline
    }

    /// (min_x, max_x, min_z, max_z) of the outline.
    pub fn bounds(&self) -> (f64, f64, f64, f64) {
        let xs = self.outline.iter().map(|p| p[0]);
        let zs = self.outline.iter().map(|p| p[1]);
        (
            xs.clone().fold(f64::INFINITY, f64::min),
            xs.fold(f64::NEG_INFINITY, f64::max),
            zs.clone().fold(f64::INFINITY, f64::min),
            zs.fold(f64::NEG_INFINITY, f64::max),
        )
    }

    /// Bounding-box area (MiniWorld's "approximate surface area", which weights room choice).
    pub fn area(&self) -> f64 {
        let (x0, x1, z0, z1) = self.bounds();
        (x1 - x0) * (z1 - z0)
    }

    fn edge(&self, i: usize) -> ([f64; 2], [f64; 2]) {
        (self.outline[i], self.outline[(i + 1) % self.outline.len()])
    }

    /// The inward unit normal of edge `i` (MiniWorld's `edge_norms`).
    fn edge_normal(&self, i: usize) -> [f64; 2] {
        let (p0, p1) = self.edge(i);
        let (dx, dz) = (p1[0] - p0[0], p1[1] - p0[1]);
        let len = dx.hypot(dz);
        // −(dir × Y) with dir = (dx, 0, dz): (dz, 0, −dx) / len.
        [dz / len, -dx / len]
    }

    /// Whether (x, z) is strictly inside the outline (every inward edge test > 0).
    pub fn point_inside(&self, p: [f64; 2]) -> bool {
        (0..self.outline.len()).all(|i| {
            let n = self.edge_normal(i);
            let a = self.outline[i];
            n[0] * (p[0] - a[0]) + n[1] * (p[1] - a[1]) > 0.0
        })
    }

    /// Opens edge `edge` between distances `start` and `end` from its start corner.
    fn add_portal(&mut self, edge: usize, start: f64, end: f64) {
        let list = &mut self.portals[edge];
        list.push(Portal { start, end });
        list.sort_by(|a, b| a.start.total_cmp(&b.start));
    }

    /// The wall pieces of every edge: (edge start, unit direction, from, to) distances, the
    /// openings cut out.
    fn wall_pieces(&self) -> Vec<([f64; 2], [f64; 2], f64, f64)> {
        let mut pieces = Vec::new();
        for i in 0..self.outline.len() {
            let (p0, p1) = self.edge(i);
            let len = (p1[0] - p0[0]).hypot(p1[1] - p0[1]);
            let dir = [(p1[0] - p0[0]) / len, (p1[1] - p0[1]) / len];
            let mut from = 0.0;
            for portal in &self.portals[i] {
                pieces.push((p0, dir, from, portal.start));
                from = portal.end;
            }
            pieces.push((p0, dir, from, len));
        }
        pieces.retain(|&(_, _, a, b)| b > a);
        pieces
    }

    /// Floor-level wall segments, stored end-to-start as MiniWorld does.
    pub fn wall_segments(&self) -> Vec<WallSegment> {
        self.wall_pieces()
            .into_iter()
            .map(|(p0, d, a, b)| [[p0[0] + b * d[0], p0[1] + b * d[1]], [p0[0] + a * d[0], p0[1] + a * d[1]]])
            .collect()
    }

    /// The polygons to draw: floor, ceiling (if any), then the wall pieces; `size_of` gives a
    /// texture's pixel size (width, height) for the texture coordinates.
    pub fn polygons(&self, size_of: &dyn Fn(&str) -> (u32, u32)) -> Vec<Polygon> {
        let h = WALL_HEIGHT;
        let flat = |texture: &'static str, vertices: Vec<Point3>, normal: Point3, ceiling: bool| {
            let (w, ht) = size_of(texture);
            let texcoords = vertices.iter().map(|v| [v[0] * TEX_DENSITY / f64::from(w), v[2] * TEX_DENSITY / f64::from(ht)]).collect();
            Polygon { texture, vertices, texcoords, normal, ceiling }
        };
        let mut out = vec![flat(self.textures.floor, self.outline.iter().map(|p| [p[0], 0.0, p[1]]).collect(), [0.0, 1.0, 0.0], false)];
        if let Some(ceiling) = self.textures.ceiling {
            // Reversed outline, so the ceiling faces down.
            out.push(flat(ceiling, self.outline.iter().rev().map(|p| [p[0], h, p[1]]).collect(), [0.0, -1.0, 0.0], true));
        }
        let (w, ht) = size_of(self.textures.wall);
        let (uc, vc) = (TEX_DENSITY / f64::from(w), TEX_DENSITY / f64::from(ht));
        for (p0, d, a, b) in self.wall_pieces() {
            let s0 = [p0[0] + a * d[0], p0[1] + a * d[1]];
            let s1 = [p0[0] + b * d[0], p0[1] + b * d[1]];
            out.push(Polygon {
                texture: self.textures.wall,
                vertices: vec![[s0[0], 0.0, s0[1]], [s0[0], h, s0[1]], [s1[0], h, s1[1]], [s1[0], 0.0, s1[1]]],
                texcoords: vec![[a * uc, 0.0], [a * uc, h * vc], [b * uc, h * vc], [b * uc, 0.0]],
                // −((s1 − s0) × Y) normalised: (dz, 0, −dx).
                normal: [d[1], 0.0, -d[0]],
                ceiling: false,
            });
        }
        out
    }
}

/// Along which axis two rooms are joined, and over which range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Span {
    /// The opening spans z ∈ [min, max] (rooms side by side along x).
    Z(f64, f64),
    /// The opening spans x ∈ [min, max] (rooms side by side along z).
    X(f64, f64),
}

/// Joins two rooms whose edges touch, with an opening over `span` in both (MiniWorld's
/// `connect_rooms` when the portals meet directly; every join in these tasks is of that kind).
pub fn connect_rooms(a: &mut Room, b: &mut Room, span: Span) -> Result<(), MiniWorldError> {
    let facing = (0..a.outline.len()).find_map(|ia| {
        let na = a.edge_normal(ia);
        (0..b.outline.len())
            .find(|&ib| {
                let nb = b.edge_normal(ib);
                let d = [b.outline[ib][0] - a.outline[ia][0], b.outline[ib][1] - a.outline[ia][1]];
                na[0] * nb[0] + na[1] * nb[1] <= -0.9 && na[0] * d[0] + na[1] * d[1] <= 0.05
            })
            .map(|ib| (ia, ib))
    });
    let (ia, ib) = facing.ok_or(MiniWorldError::RoomsNotAdjacent)?;
    let range = |room: &Room, edge: usize| -> Result<(f64, f64), MiniWorldError> {
        let (p0, p1) = room.edge(edge);
        let len = (p1[0] - p0[0]).hypot(p1[1] - p0[1]);
        let (lo, hi, origin, delta) = match span {
            Span::Z(lo, hi) => (lo, hi, p0[1], (p1[1] - p0[1]) / len),
            Span::X(lo, hi) => (lo, hi, p0[0], (p1[0] - p0[0]) / len),
        };
        if delta == 0.0 {
            return Err(MiniWorldError::RoomsNotAdjacent);
        }
        let (m0, m1) = ((lo - origin) / delta, (hi - origin) / delta);
        let (start, end) = if m1 < m0 { (m1, m0) } else { (m0, m1) };
        if start < 0.0 || end > len || end <= start {
            return Err(MiniWorldError::RoomsNotAdjacent);
        }
        Ok((start, end))
    };
    let (sa, ea) = range(a, ia)?;
    let (sb, eb) = range(b, ib)?;
    // The openings must meet directly (MiniWorld would otherwise build a corridor room).
    let at = |room: &Room, edge: usize, s: f64| {
        let (p0, p1) = room.edge(edge);
        let len = (p1[0] - p0[0]).hypot(p1[1] - p0[1]);
        [p0[0] + s * (p1[0] - p0[0]) / len, p0[1] + s * (p1[1] - p0[1]) / len]
    };
    let (pa, pd) = (at(a, ia, sa), at(b, ib, eb));
    if (pa[0] - pd[0]).hypot(pa[1] - pd[1]) >= 1e-3 {
        return Err(MiniWorldError::RoomsNotAdjacent);
    }
    a.add_portal(ia, sa, ea);
    b.add_portal(ib, sb, eb);
    Ok(())
}

/// Distance from `p` to the segment `seg` (MiniWorld's `intersect_circle_segs` before the `<` test).
pub fn distance_to_segment(p: [f64; 2], seg: &WallSegment) -> f64 {
    let (a, b) = (seg[0], seg[1]);
    let ab = [b[0] - a[0], b[1] - a[1]];
    let ap = [p[0] - a[0], p[1] - a[1]];
    let t = ((ap[0] * ab[0] + ap[1] * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1])).clamp(0.0, 1.0);
    let c = [a[0] + t * ab[0], a[1] + t * ab[1]];
    (p[0] - c[0]).hypot(p[1] - c[1])
}
