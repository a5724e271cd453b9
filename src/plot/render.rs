//! Writes one figure as both PNG and SVG from a single drawing function.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::PlotError;

/// Figure size in pixels (PNG) / user units (SVG).
pub const FIGURE_SIZE: (u32, u32) = (1000, 640);

/// Maps any plotters error to [`PlotError::Draw`].
pub fn draw_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Something that can draw itself onto any plotters backend.
pub trait Figure {
    /// Draws the whole figure onto `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>;
}

/// Renders `fig` to `<out_dir>/<stem>.png` and `<out_dir>/<stem>.svg`, returning both paths.
pub fn render_png_svg(
    fig: &impl Figure,
    out_dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let png = out_dir.join(format!("{stem}.png"));
    let svg = out_dir.join(format!("{stem}.svg"));
    {
        let root = BitMapBackend::new(&png, FIGURE_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        fig.draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    {
        let root = SVGBackend::new(&svg, FIGURE_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        fig.draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    Ok(vec![png, svg])
}

/// A file-name-safe version of `s` (letters, digits, '-', '_', '.').
pub fn safe_name(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}
