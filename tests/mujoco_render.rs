//! The offscreen renderer on a known scene: a red box in front of the camera, lit from above
//! by a directional light with ambient 0.3 and diffuse 0.7, no headlight, no MSAA.
use deoc::mujoco::render::{CameraPose, RenderError, Renderer};
use deoc::mujoco::{Data, Model};
use std::sync::Arc;

const W: usize = 80;
const H: usize = 60;

/// A unit red box centred 3 m in front of the origin along +x; a grey (0.5) floor 1 m below.
const SCENE: &str = r#"<mujoco>
<visual><global offwidth="80" offheight="60"/><quality offsamples="0"/><headlight active="0"/></visual>
<worldbody>
  <light pos="0 0 5" dir="0 0 -1" directional="true" ambient="0.3 0.3 0.3" diffuse="0.7 0.7 0.7" specular="0 0 0" castshadow="false"/>
  <geom name="floor" type="box" size="20 20 0.01" pos="0 0 -1.01" rgba="0.5 0.5 0.5 1"/>
  <body name="box" pos="3 0 0"><freejoint/><geom type="box" size="0.5 0.5 0.5" rgba="1 0 0 1"/></body>
</worldbody></mujoco>"#;

fn camera(yaw_deg: f64) -> CameraPose {
    let y = yaw_deg.to_radians();
    CameraPose { eye: [0.0, 0.0, 0.0], forward: [y.cos(), y.sin(), 0.0], up: [0.0, 0.0, 1.0], fovy_deg: 60.0, near: 0.04, far: 100.0 }
}

fn pixel(rgb: &[u8], x: usize, y: usize) -> [u8; 3] {
    let i = 3 * (y * W + x);
    [rgb[i], rgb[i + 1], rgb[i + 2]]
}

fn setup() -> (Renderer, Data) {
    let model = Arc::new(Model::from_xml_str(SCENE).unwrap());
    let data = Data::new(model.clone()).unwrap();
    (Renderer::new(model, W, H).unwrap(), data)
}

fn render(r: &mut Renderer, d: &mut Data, yaw: f64) -> Vec<u8> {
    let mut rgb = vec![0u8; W * H * 3];
    r.render(d, &camera(yaw), &mut rgb).unwrap();
    rgb
}

#[test]
fn red_box_is_red_in_the_centre_and_rows_are_top_down() {
    let (mut r, mut d) = setup();
    assert!(r.description().contains("llvmpipe"), "{}", r.description());
    let rgb = render(&mut r, &mut d, 0.0);
    // The box's front face (normal −x) gets no diffuse light from above: ambient 0.3 × red = 76.5.
    let c = pixel(&rgb, W / 2, H / 2);
    assert!((76..=77).contains(&c[0]) && c[1] == 0 && c[2] == 0, "centre {c:?}");
    // Row 0 is the top: above the box is black background, the bottom rows are the lit floor,
    // 0.5 × (0.3 + 0.7) = 0.5 → 127.5.
    assert_eq!(pixel(&rgb, W / 2, 0), [0, 0, 0]);
    let floor = pixel(&rgb, W / 2, H - 1);
    assert!(floor.iter().all(|&v| (127..=128).contains(&v)), "floor {floor:?}");
    // The box subtends ±0.5 m at 2.5 m: half-height atan(0.2) = 11.3° of the 30° half fov,
    // i.e. rows 30 ± 30·tan(11.3°)/tan(30°) = 30 ± 10.4.
    assert_eq!(pixel(&rgb, W / 2, 21)[0], c[0]);
    assert_eq!(pixel(&rgb, W / 2, 38)[0], c[0]);
    assert_eq!(pixel(&rgb, W / 2, 18), [0, 0, 0]);
}

#[test]
fn turning_the_camera_changes_the_image() {
    let (mut r, mut d) = setup();
    let ahead = render(&mut r, &mut d, 0.0);
    let turned = render(&mut r, &mut d, 90.0);
    assert_ne!(ahead, turned);
    // Looking along +y the box (at +x) is out of the 75° horizontal field of view.
    assert!(turned.chunks(3).all(|p| !(p[0] > 50 && p[1] == 0)), "the box is still visible after turning");
    let back = render(&mut r, &mut d, 0.0);
    assert_eq!(ahead, back, "turning back gives the first frame again");
}

#[test]
fn the_same_state_renders_the_same_bytes() {
    let (mut r1, mut d1) = setup();
    let a = render(&mut r1, &mut d1, 10.0);
    let b = render(&mut r1, &mut d1, 10.0);
    assert_eq!(a, b, "two renders of one state differ");
    // A second renderer (its own EGL context) on the same thread gives the same bytes.
    let (mut r2, mut d2) = setup();
    let c = render(&mut r2, &mut d2, 10.0);
    assert_eq!(a, c, "two renderers differ");
    // Moving the box changes the frame; qpos is what is rendered.
    d2.qpos_mut()[1] = 0.4;
    assert_ne!(render(&mut r2, &mut d2, 10.0), c);
}

#[test]
fn errors_are_typed() {
    let model = Arc::new(Model::from_xml_str(SCENE).unwrap());
    let err = Renderer::new(model.clone(), 81, 60).unwrap_err();
    assert!(matches!(err, RenderError::BufferTooSmall { off_width: 80, off_height: 60, .. }), "{err:?}");
    assert!(err.to_string().contains("offwidth=\"81\""), "{err}");
    assert!(matches!(Renderer::new(model.clone(), 0, 60), Err(RenderError::EmptyFrame { .. })));
    let mut r = Renderer::new(model.clone(), W, H).unwrap();
    let mut d = Data::new(model).unwrap();
    let mut short = vec![0u8; W * H * 3 - 1];
    let err = r.render(&mut d, &camera(0.0), &mut short).unwrap_err();
    assert!(matches!(err, RenderError::OutputLength { expected: 14400, got: 14399, .. }), "{err:?}");
    let other = Arc::new(Model::from_xml_str(SCENE).unwrap());
    let mut d_other = Data::new(other).unwrap();
    let mut rgb = vec![0u8; W * H * 3];
    assert!(matches!(r.render(&mut d_other, &camera(0.0), &mut rgb), Err(RenderError::OtherModel { .. })));
}

#[test]
fn flip_rows_reverses_row_order() {
    let mut img: Vec<u8> = (0..12).collect();
    deoc::mujoco::render::flip_rows(&mut img, 4);
    assert_eq!(img, vec![8, 9, 10, 11, 4, 5, 6, 7, 0, 1, 2, 3]);
}
