//! Fig. 4.1/4.2 are written as valid PNG and SVG files.

use std::path::PathBuf;

use deoc::plot::font::ensure_font;
use deoc::plot::fourrooms::{write_steps_figure, write_termination_figure, StepsCurve, StepsFigure, TerminationFigure};

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("deoc_fourrooms_plot_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn check_png_svg(png: &PathBuf, svg: &PathBuf) {
    let bytes = std::fs::read(png).unwrap();
    assert!(bytes.len() > 1000, "png too small: {}", bytes.len());
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let text = std::fs::read_to_string(svg).unwrap();
    assert!(text.contains("<svg") && text.trim_end().ends_with("</svg>"));
    assert!(text.contains("<text"), "svg has no text");
}

#[test]
fn steps_figure_is_written() {
    ensure_font().unwrap();
    ensure_font().unwrap(); // idempotent
    let dir = out_dir("steps");
    let mean: Vec<f64> = (0..200).map(|e| 400.0 * (-(e % 100) as f64 / 20.0).exp() + 20.0).collect();
    let fig = StepsFigure {
        title: "test".into(),
        curves: vec![
            StepsCurve { label: "OC".into(), mean: mean.clone(), std: vec![30.0; 200] },
            StepsCurve { label: "TDEOC".into(), mean: mean.iter().map(|m| m * 0.8).collect(), std: vec![20.0; 200] },
        ],
        goal_move_episode: Some(100),
        y_max: 500.0,
        band_std: 0.5,
        x_caption: "episode".into(),
    };
    let (png, svg) = (dir.join("steps.png"), dir.join("steps.svg"));
    write_steps_figure(&fig, &png, &svg).unwrap();
    check_png_svg(&png, &svg);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("TDEOC"));
}

#[test]
fn termination_figure_is_written() {
    let dir = out_dir("term");
    let beta: Vec<Vec<f64>> = (0..4).map(|o| (0..104).map(|s| ((s + o) % 10) as f64 / 10.0).collect()).collect();
    let fig = TerminationFigure { title: "maps".into(), beta, normalise_per_panel: true, goal: Some(62) };
    let (png, svg) = (dir.join("sub/maps.png"), dir.join("sub/maps.svg"));
    write_termination_figure(&fig, &png, &svg).unwrap();
    check_png_svg(&png, &svg);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("option 4"));
    assert!(text.lines().any(|l| l.trim() == "G"), "goal marker missing");
}
