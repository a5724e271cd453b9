//! Our MuJoCo-rendered observations against MiniWorld's own frames for the same poses
//! (tests/reference/miniworld/, made by its generate.py with miniworld 2.1.0 on Mesa llvmpipe).
use deoc::envs::make_pixel_env;
use deoc::envs::miniworld::MiniWorldConfig;
use deoc::envs::Task;
use std::path::Path;

fn read_png(path: &Path) -> (usize, usize, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    buf.truncate(info.buffer_size());
    (info.width as usize, info.height as usize, buf)
}

fn our_name(gym_id: &str) -> &'static str {
    match gym_id {
        "MiniWorld-OneRoom-v0" => "oneroom",
        "MiniWorld-TMaze-v0" => "miniworld-tmaze",
        "MiniWorld-Sidewalk-v0" => "sidewalk",
        other => panic!("no task for {other}"),
    }
}

#[test]
fn frames_match_miniworld_for_the_same_poses() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/miniworld");
    let poses: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("poses.json")).unwrap()).unwrap();
    let (mut report, mut failures) = (String::new(), String::new());
    for case in poses["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let mut env = make_pixel_env(our_name(case["task"].as_str().unwrap()), MiniWorldConfig::default()).unwrap();
        env.reset(Some(0)).unwrap();
        let a: Vec<f64> = case["agent"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let entities: Vec<([f64; 2], f64)> = case["entities"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                let p: Vec<f64> = p.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
                ([p[0], p[1]], p[2])
            })
            .collect();
        let ours = env.set_poses([a[0], a[1]], a[2], &entities).unwrap().to_vec();
        let (w, h, theirs) = read_png(&dir.join(format!("{name}.png")));
        assert_eq!((w, h), (80, 60));
        let diffs: Vec<i32> = ours.iter().zip(&theirs).map(|(&x, &y)| (x as i32 - y as i32).abs()).collect();
        let mean = diffs.iter().sum::<i32>() as f64 / diffs.len() as f64;
        let far = diffs.chunks(3).filter(|p| p.iter().any(|&d| d > 24)).count() as f64 / (w * h) as f64;
        report += &format!("{name}: mean |diff| {mean:.2}, pixels off by > 24: {:.2} %\n", 100.0 * far);
        // Rooms and the box match to rounding; Sidewalk's cones differ a little (MiniWorld lights
        // its scaled meshes with GL_NORMALIZE off; measured 0.22 and 0.32 mean, 0.3 and 0.5 %).
        let (max_mean, max_far) = if name.starts_with("sidewalk") { (0.5, 0.01) } else { (0.05, 0.001) };
        failures += &if mean > max_mean || far > max_far {
            format!("{name}: mean {mean:.3} (limit {max_mean}), far {far:.4} (limit {max_far})\n")
        } else {
            String::new()
        };
    }
    eprint!("{report}");
    assert!(failures.is_empty(), "frames differ from MiniWorld's:\n{failures}");
}
