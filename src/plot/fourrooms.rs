//! Four-rooms figures: Fig. 4.2 (steps per episode, mean ± 0.5 std over runs, goal move marked)
//! and Fig. 4.1 (per-option termination-probability heat maps). Each is written as PNG and SVG.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::colours::ColourMap;
use super::error::PlotError;
use super::font::ensure_font;
use super::render::draw_err;
use crate::fourrooms::env::{GRID_SIZE, LAYOUT};

/// One curve of Fig. 4.2.
#[derive(Debug, Clone, PartialEq)]
pub struct StepsCurve {
    /// Legend label.
    pub label: String,
    /// Mean steps per episode.
    pub mean: Vec<f64>,
    /// Standard deviation over runs per episode.
    pub std: Vec<f64>,
}

/// Fig. 4.2: steps per episode of several algorithms.
#[derive(Debug, Clone, PartialEq)]
pub struct StepsFigure {
    /// Figure title.
    pub title: String,
    /// Curves (already smoothed if desired; say so in `caption`).
    pub curves: Vec<StepsCurve>,
    /// Episode at which the goal moved (drawn as a vertical line).
    pub goal_move_episode: Option<usize>,
    /// Upper end of the y-axis (thesis: 500).
    pub y_max: f64,
    /// Half-width of the shaded band in standard deviations (thesis: 0.5).
    pub band_std: f64,
    /// Axis caption, e.g. the smoothing used.
    pub x_caption: String,
}

/// Fig. 4.1: termination maps of one agent, one panel per option.
#[derive(Debug, Clone, PartialEq)]
pub struct TerminationFigure {
    /// Figure title.
    pub title: String,
    /// β as `[option][state]` over the 104 free cells (row-major numbering).
    pub beta: Vec<Vec<f64>>,
    /// Min–max normalise each panel (the original's rendering) instead of a fixed [0, 1] scale.
    pub normalise_per_panel: bool,
    /// Goal cell to mark (gold with a "G"); its β is left out of the panel's range because the
    /// options are never trained there.
    pub goal: Option<usize>,
}

const WALL: RGBColor = RGBColor(120, 120, 120);
const GOAL: RGBColor = RGBColor(240, 190, 40);

fn ensure_parent(path: &Path) -> Result<(), PlotError> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => {
            std::fs::create_dir_all(dir).map_err(|source| PlotError::Io { path: dir.to_path_buf(), source })
        }
        _ => Ok(()),
    }
}

/// Writes Fig. 4.2 to `png` and `svg` (1000×600 pixels).
pub fn write_steps_figure(fig: &StepsFigure, png: &Path, svg: &Path) -> Result<(), PlotError> {
    ensure_font()?;
    ensure_parent(png)?;
    ensure_parent(svg)?;
    let size = (1000, 600);
    draw_steps(BitMapBackend::new(png, size).into_drawing_area(), fig)?;
    draw_steps(SVGBackend::new(svg, size).into_drawing_area(), fig)
}

fn draw_steps<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &StepsFigure) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(draw_err)?;
    let episodes = fig.curves.iter().map(|c| c.mean.len()).max().unwrap_or(1).max(1);
    let mut chart = ChartBuilder::on(&root)
        .caption(&fig.title, ("sans-serif", 26))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..episodes as f64, 0f64..fig.y_max)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(fig.x_caption.as_str())
        .y_desc("steps per episode")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(draw_err)?;
    let clamp = |y: f64| y.clamp(0.0, fig.y_max);
    let colours = ColourMap::new(fig.curves.iter().map(|c| c.label.to_lowercase()));
    for curve in &fig.curves {
        let color = colours.get(&curve.label.to_lowercase());
        let upper = curve.mean.iter().zip(&curve.std).enumerate().map(|(e, (m, s))| (e as f64, clamp(m + fig.band_std * s)));
        let lower: Vec<(f64, f64)> =
            curve.mean.iter().zip(&curve.std).enumerate().map(|(e, (m, s))| (e as f64, clamp(m - fig.band_std * s))).collect();
        let band: Vec<(f64, f64)> = upper.chain(lower.into_iter().rev()).collect();
        chart.draw_series(std::iter::once(Polygon::new(band, color.mix(0.2)))).map_err(draw_err)?;
    }
    for curve in &fig.curves {
        let color = colours.get(&curve.label.to_lowercase());
        chart
            .draw_series(LineSeries::new(curve.mean.iter().enumerate().map(|(e, &m)| (e as f64, clamp(m))), color.stroke_width(2)))
            .map_err(draw_err)?
            .label(curve.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
    }
    if let Some(e) = fig.goal_move_episode {
        let x = e as f64;
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(x, 0.0), (x, fig.y_max)], BLACK.stroke_width(1))))
            .map_err(draw_err)?
            .label("goal moves")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()
        .map_err(draw_err)?;
    root.present().map_err(draw_err)
}

/// Writes Fig. 4.1 for one agent to `png` and `svg` (one 13×13 panel per option).
pub fn write_termination_figure(fig: &TerminationFigure, png: &Path, svg: &Path) -> Result<(), PlotError> {
    ensure_font()?;
    ensure_parent(png)?;
    ensure_parent(svg)?;
    let panels = fig.beta.len().max(1) as u32;
    let size = (300 * panels, 360);
    draw_terminations(BitMapBackend::new(png, size).into_drawing_area(), fig)?;
    draw_terminations(SVGBackend::new(svg, size).into_drawing_area(), fig)
}

/// White → dark blue (YlGnBu's dark end) for a value in [0, 1]: darker = more likely to terminate.
fn heat(v: f64) -> RGBColor {
    let v = if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 };
    let lerp = |a: f64, b: f64| (a + (b - a) * v).round() as u8;
    RGBColor(lerp(255.0, 8.0), lerp(255.0, 29.0), lerp(255.0, 88.0))
}

fn draw_terminations<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &TerminationFigure) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(draw_err)?;
    let root = root.titled(&fig.title, ("sans-serif", 22)).map_err(draw_err)?;
    let panels = root.split_evenly((1, fig.beta.len().max(1)));
    for (o, (panel, beta)) in panels.iter().zip(&fig.beta).enumerate() {
        let (lo, hi) = beta
            .iter()
            .enumerate()
            .filter(|&(s, _)| Some(s) != fig.goal)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (_, &b)| (l.min(b), h.max(b)));
        let scale = |b: f64| {
            if !fig.normalise_per_panel {
                b
            } else if hi > lo {
                (b - lo) / (hi - lo)
            } else {
                0.0
            }
        };
        let caption = format!("option {}  (β {:.2}–{:.2})", o + 1, lo, hi);
        let mut chart = ChartBuilder::on(panel)
            .caption(caption, ("sans-serif", 16))
            .margin(8)
            .build_cartesian_2d(0.0..GRID_SIZE as f64, 0.0..GRID_SIZE as f64)
            .map_err(draw_err)?;
        let mut state = 0usize;
        let mut goal_at = None;
        let mut cells = Vec::with_capacity(GRID_SIZE * GRID_SIZE);
        for (r, line) in LAYOUT.iter().enumerate() {
            for (c, ch) in line.chars().enumerate() {
                let (x, y) = (c as f64, (GRID_SIZE - 1 - r) as f64);
                let color = if ch == 'w' {
                    WALL
                } else if Some(state) == fig.goal {
                    state += 1;
                    goal_at = Some((x + 0.5, y + 0.5));
                    GOAL
                } else {
                    let b = beta.get(state).copied().unwrap_or(0.0);
                    state += 1;
                    heat(scale(b))
                };
                cells.push(Rectangle::new([(x, y), (x + 1.0, y + 1.0)], color.filled()));
            }
        }
        chart.draw_series(cells).map_err(draw_err)?;
        if let Some((x, y)) = goal_at {
            let style = ("sans-serif", 14).into_font().color(&BLACK).pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ));
            let label = Text::new("G", (x, y), style);
            chart.draw_series(std::iter::once(label)).map_err(draw_err)?;
        }
    }
    root.present().map_err(draw_err)
}
