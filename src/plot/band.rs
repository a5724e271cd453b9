//! The one curve-with-band figure: one or more panels, each with lines and shaded bands (mean ±
//! 0.5 std, IQM with its bootstrap interval, a performance profile with its interval, …),
//! optional vertical markers (e.g. a task switch) and a note under the panels (e.g. smoothing).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::PlotError;
use super::learning::step_label;
use super::render::{draw_err, Figure, FIGURE_SIZE};

/// One line with its band.
#[derive(Debug, Clone, PartialEq)]
pub struct BandCurve {
    /// Legend text.
    pub label: String,
    /// Line and band colour.
    pub colour: RGBColor,
    /// x of each point.
    pub x: Vec<f64>,
    /// The line.
    pub centre: Vec<f64>,
    /// Lower edge of the band.
    pub lo: Vec<f64>,
    /// Upper edge of the band.
    pub hi: Vec<f64>,
}

/// A vertical dashed line with a label (e.g. the task switch).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Where (x).
    pub x: f64,
    /// Text written beside the line.
    pub label: String,
}

/// One panel of a [`BandFigure`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Panel {
    /// Panel caption (empty: none).
    pub title: String,
    /// x-axis description.
    pub x_desc: String,
    /// y-axis description.
    pub y_desc: String,
    /// The curves, in legend order.
    pub curves: Vec<BandCurve>,
    /// Vertical markers.
    pub markers: Vec<Marker>,
    /// x is an environment-step count (labels 250k, 1.5M).
    pub x_is_step: bool,
    /// Fixed y range instead of one fitted to the bands.
    pub y_range: Option<(f64, f64)>,
    /// Legend in the upper right instead of the upper left.
    pub legend_right: bool,
    /// x takes integer values (iterations): labels without decimals.
    pub x_integer: bool,
}

/// A figure of band panels (1 panel: 1000×640; more: two columns, 440 px per row).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BandFigure {
    /// Figure title.
    pub title: String,
    /// Text under the panels (what the band is, smoothing, …); empty: none.
    pub note: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
}

/// Finite (min, max) of `values`, or `None`.
fn finite_range<'a>(values: impl Iterator<Item = &'a f64>) -> Option<(f64, f64)> {
    values.filter(|v| v.is_finite()).fold(None, |acc, &v| match acc {
        None => Some((v, v)),
        Some((a, b)) => Some((a.min(v), b.max(v))),
    })
}

impl Panel {
    /// (x0, x1, y0, y1) covering every band and marker, y padded 5 %.
    fn ranges(&self) -> (f64, f64, f64, f64) {
        let xs = self.curves.iter().flat_map(|c| c.x.iter()).chain(self.markers.iter().map(|m| &m.x));
        let (x0, x1) = finite_range(xs).unwrap_or((0.0, 1.0));
        let ys = self.curves.iter().flat_map(|c| c.lo.iter().chain(&c.hi).chain(&c.centre));
        let (y0, y1) = self
            .y_range
            .or_else(|| {
                finite_range(ys).map(|(a, b)| {
                    let pad = ((b - a) * 0.05).max(1e-9 + a.abs() * 0.05);
                    (a - pad, b + pad)
                })
            })
            .unwrap_or((0.0, 1.0));
        (x0, if x1 > x0 { x1 } else { x0 + 1.0 }, y0, if y1 > y0 { y1 } else { y0 + 1.0 })
    }

    /// Draws the panel onto `area`.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let (x0, x1, y0, y1) = self.ranges();
        let mut builder = ChartBuilder::on(area);
        builder.margin(12).x_label_area_size(44).y_label_area_size(70);
        if !self.title.is_empty() {
            builder.caption(&self.title, ("sans-serif", 20));
        }
        let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(draw_err)?;
        let x_fmt = |x: &f64| {
            if self.x_is_step {
                step_label(*x)
            } else if self.x_integer {
                format!("{x:.0}")
            } else {
                short_number(*x, x1 - x0)
            }
        };
        let y_fmt = |y: &f64| short_number(*y, y1 - y0);
        chart
            .configure_mesh()
            .x_desc(&self.x_desc)
            .y_desc(&self.y_desc)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 16))
            .x_labels(8)
            .light_line_style(RGBColor(246, 246, 246))
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .draw()
            .map_err(draw_err)?;
        for c in &self.curves {
            let keep = |i: &usize| c.lo[*i].is_finite() && c.hi[*i].is_finite();
            let idx: Vec<usize> = (0..c.x.len()).filter(keep).collect();
            if idx.len() > 1 {
                let band: Vec<(f64, f64)> =
                    idx.iter().map(|&i| (c.x[i], c.hi[i])).chain(idx.iter().rev().map(|&i| (c.x[i], c.lo[i]))).collect();
                chart.draw_series(std::iter::once(Polygon::new(band, c.colour.mix(0.18).filled()))).map_err(draw_err)?;
            }
            let col = c.colour;
            let line: Vec<(f64, f64)> = c.x.iter().copied().zip(c.centre.iter().copied()).filter(|p| p.1.is_finite()).collect();
            let series = if line.len() == 1 {
                chart.draw_series(std::iter::once(Circle::new(line[0], 4, col.filled()))).map_err(draw_err)?
            } else {
                chart.draw_series(LineSeries::new(line, col.stroke_width(2))).map_err(draw_err)?
            };
            series.label(&c.label).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(3)));
        }
        for m in &self.markers {
            let grey = RGBColor(60, 60, 60);
            chart.draw_series(DashedLineSeries::new([(m.x, y0), (m.x, y1)], 6, 4, grey.stroke_width(2))).map_err(draw_err)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!(" {}", m.label),
                    (m.x, y1 - (y1 - y0) * 0.02),
                    ("sans-serif", 14).into_font().color(&grey),
                )))
                .map_err(draw_err)?;
        }
        if !self.curves.is_empty() {
            let pos = if self.legend_right { SeriesLabelPosition::UpperRight } else { SeriesLabelPosition::UpperLeft };
            chart
                .configure_series_labels()
                .position(pos)
                .label_font(("sans-serif", 14))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(draw_err)?;
        }
        Ok(())
    }
}

/// Axis label of `v` for an axis spanning `span`: no decimals for wide ranges, more for narrow.
pub fn short_number(v: f64, span: f64) -> String {
    let s = if span.abs() >= 20.0 || span == 0.0 {
        format!("{v:.0}")
    } else if span.abs() >= 2.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    };
    // No "-0.00" for a value that rounds to zero.
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

impl BandFigure {
    /// Panels per row.
    fn columns(&self) -> usize {
        self.panels.len().clamp(1, 2)
    }
}

impl Figure for BandFigure {
    fn size(&self) -> (u32, u32) {
        if self.panels.len() <= 1 {
            FIGURE_SIZE
        } else {
            let rows = self.panels.len().div_ceil(self.columns()) as u32;
            (FIGURE_SIZE.0, 60 + 440 * rows)
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let body = root.titled(&self.title, ("sans-serif", 24)).map_err(draw_err)?;
        let body = if self.note.is_empty() {
            body
        } else {
            let h = body.dim_in_pixel().1;
            let (top, bottom) = body.split_vertically(h.saturating_sub(28));
            bottom.draw_text(&self.note, &("sans-serif", 15).into_font().color(&RGBColor(60, 60, 60)), (16, 4)).map_err(draw_err)?;
            top
        };
        let cols = self.columns();
        let rows = self.panels.len().div_ceil(cols).max(1);
        let cells = body.split_evenly((rows, cols));
        for (panel, cell) in self.panels.iter().zip(cells.iter()) {
            panel.draw(cell)?;
        }
        Ok(())
    }
}
