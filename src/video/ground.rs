//! Makes the plain floor readable: the models carry no textures (their materials are dropped in
//! `mjcf/`), so the floor renders as one flat colour and the background black. Here the floor's
//! pixels (exactly the floor's colour, where the pixel's ray meets the plane z = 0) get a
//! world-fixed checker of [`CHECKER_M`] squares, and the black background a sky gradient; every
//! other pixel (robot, obstacle, anti-aliased edges) is left as rendered. The checker is computed
//! from the same pinhole camera MuJoCo rendered with (symmetric frustum, aspect from the frame).
use crate::mujoco::render::CameraPose;
use nalgebra::Vector3;
use std::collections::HashMap;

/// Side of a checker square (m).
pub const CHECKER_M: f64 = 1.0;
/// Brightness of the dark squares relative to the floor's colour.
const DARK: f64 = 0.86;
/// Sky colour at the top of the picture and at the horizon.
const SKY: ([f64; 3], [f64; 3]) = ([120.0, 150.0, 185.0], [200.0, 215.0, 230.0]);

/// For each pixel, where its ray meets the plane z = 0 (`None`: it does not, looking up).
fn floor_hits(camera: &CameraPose, width: usize, height: usize) -> Vec<Option<(f64, f64)>> {
    let f = Vector3::from(camera.forward).normalize();
    let up = f.cross(&Vector3::from(camera.up)).cross(&f).normalize();
    let right = f.cross(&up);
    let tan_y = (0.5 * camera.fovy_deg.to_radians()).tan();
    let tan_x = tan_y * width as f64 / height as f64;
    let eye = Vector3::from(camera.eye);
    let mut hits = Vec::with_capacity(width * height);
    for py in 0..height {
        let v = (1.0 - 2.0 * (py as f64 + 0.5) / height as f64) * tan_y;
        for px in 0..width {
            let u = (2.0 * (px as f64 + 0.5) / width as f64 - 1.0) * tan_x;
            let d = f + right * u + up * v;
            hits.push((d.z < -1e-9 && eye.z > 0.0).then(|| {
                let s = -eye.z / d.z;
                (eye.x + s * d.x, eye.y + s * d.y)
            }));
        }
    }
    hits
}

/// Paints the checker on the floor's pixels and the sky on the black background of `rgb`
/// (width × height, rendered from `camera`).
pub fn paint(rgb: &mut [u8], width: usize, height: usize, camera: &CameraPose) {
    let hits = floor_hits(camera, width, height);
    // The floor's colour: the most common colour among pixels whose ray meets the plane.
    let mut counts: HashMap<[u8; 3], usize> = HashMap::new();
    for (i, h) in hits.iter().enumerate() {
        if h.is_some() {
            *counts.entry([rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]]).or_default() += 1;
        }
    }
    let floor = counts.into_iter().filter(|(c, _)| *c != [0, 0, 0]).max_by_key(|&(c, n)| (n, c)).map(|(c, _)| c);
    let dark = floor.map(|c| c.map(|v| (f64::from(v) * DARK).round() as u8));
    for (i, h) in hits.iter().enumerate() {
        let px = &mut rgb[3 * i..3 * i + 3];
        match (h, floor, dark) {
            (Some((x, y)), Some(fc), Some(dc)) if px[..] == fc[..] => {
                let odd = ((x / CHECKER_M).floor() as i64 + (y / CHECKER_M).floor() as i64).rem_euclid(2) == 1;
                if odd {
                    px.copy_from_slice(&dc);
                }
            }
            _ if px[..] == [0, 0, 0] => {
                let s = (i / width) as f64 / height as f64;
                for (k, v) in px.iter_mut().enumerate() {
                    *v = (SKY.0[k] + (SKY.1[k] - SKY.0[k]) * s).round() as u8;
                }
            }
            _ => {}
        }
    }
}
