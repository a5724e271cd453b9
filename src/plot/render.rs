//! Writes one figure as both PNG and SVG from a single drawing function.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::PlotError;

/// Default figure size in pixels (PNG) / user units (SVG).
pub const FIGURE_SIZE: (u32, u32) = (1000, 640);

/// Maps any plotters error to [`PlotError::Draw`].
pub fn draw_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Something that can draw itself onto any plotters backend.
pub trait Figure {
    /// Size in pixels; [`FIGURE_SIZE`] unless the figure needs another.
    fn size(&self) -> (u32, u32) {
        FIGURE_SIZE
    }
    /// Draws the whole figure onto `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>;
}

/// The figure as SVG text (white background, `viewBox` set, so it scales when inlined).
pub fn render_svg_string(fig: &impl Figure) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, fig.size()).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        fig.draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// Renders `fig` to `<out_dir>/<stem>.png` and `<out_dir>/<stem>.svg`; returns both paths and
/// the SVG text.
pub fn render_files(fig: &impl Figure, out_dir: &Path, stem: &str) -> Result<(Vec<PathBuf>, String), PlotError> {
    let png = out_dir.join(format!("{stem}.png"));
    let svg_path = out_dir.join(format!("{stem}.svg"));
    {
        let root = BitMapBackend::new(&png, fig.size()).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        fig.draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    let svg = render_svg_string(fig)?;
    std::fs::write(&svg_path, &svg).map_err(|source| PlotError::Io { path: svg_path.clone(), source })?;
    Ok((vec![png, svg_path], svg))
}

/// Renders `fig` to `<out_dir>/<stem>.png` and `<out_dir>/<stem>.svg`, returning both paths.
pub fn render_png_svg(fig: &impl Figure, out_dir: &Path, stem: &str) -> Result<Vec<PathBuf>, PlotError> {
    render_files(fig, out_dir, stem).map(|(paths, _)| paths)
}

/// A file-name-safe version of `s` (letters, digits, '-', '_', '.').
pub fn safe_name(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect()
}
