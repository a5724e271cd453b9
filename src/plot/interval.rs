//! Interval-estimate figure (rliable style): one row per label, a dot at the point estimate and
//! a bar over its confidence interval, with an optional reference line (e.g. P = 0.5, score 1).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::band::short_number;
use super::error::PlotError;
use super::render::{draw_err, Figure};

/// One row: label, colour, point and interval.
#[derive(Debug, Clone, PartialEq)]
pub struct IntervalRow {
    /// Row label (left of the axis).
    pub label: String,
    /// Dot and bar colour.
    pub colour: RGBColor,
    /// Point estimate.
    pub point: f64,
    /// Lower end of the interval.
    pub lo: f64,
    /// Upper end of the interval.
    pub hi: f64,
}

/// A figure of interval rows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct IntervalFigure {
    /// Figure title.
    pub title: String,
    /// x-axis description.
    pub x_desc: String,
    /// Rows, top to bottom.
    pub rows: Vec<IntervalRow>,
    /// x of a vertical reference line.
    pub reference: Option<f64>,
    /// Fixed x range instead of one fitted to the intervals.
    pub x_range: Option<(f64, f64)>,
}

impl Figure for IntervalFigure {
    fn size(&self) -> (u32, u32) {
        (1000, 130 + 46 * self.rows.len().max(1) as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let finite = self.rows.iter().flat_map(|r| [r.lo, r.hi, r.point]).chain(self.reference).filter(|v| v.is_finite());
        let (a, b) = finite.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
        let (x0, x1) = self.x_range.unwrap_or(if a <= b {
            let pad = ((b - a) * 0.08).max(1e-6);
            (a - pad, b + pad)
        } else {
            (0.0, 1.0)
        });
        let n = self.rows.len().max(1) as f64;
        let label_width = self.rows.iter().map(|r| r.label.chars().count()).max().unwrap_or(4) as u32 * 9 + 20;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(label_width.min(420))
            .build_cartesian_2d(x0..x1, -0.5..(n - 0.5))
            .map_err(draw_err)?;
        let labels: Vec<String> = self.rows.iter().map(|r| r.label.clone()).collect();
        let y_fmt = |y: &f64| {
            let i = y.round();
            if (y - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                labels[labels.len() - 1 - i as usize].clone()
            } else {
                String::new()
            }
        };
        let x_fmt = |x: &f64| short_number(*x, x1 - x0);
        chart
            .configure_mesh()
            .disable_y_mesh()
            .light_line_style(RGBColor(246, 246, 246))
            .y_labels(self.rows.len().max(1) * 2 + 1)
            .y_label_formatter(&y_fmt)
            .x_label_formatter(&x_fmt)
            .x_desc(&self.x_desc)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(draw_err)?;
        if let Some(r) = self.reference {
            chart
                .draw_series(DashedLineSeries::new([(r, -0.5), (r, n - 0.5)], 6, 4, RGBColor(90, 90, 90).stroke_width(1)))
                .map_err(draw_err)?;
        }
        for (i, row) in self.rows.iter().enumerate() {
            let y = n - 1.0 - i as f64;
            if row.lo.is_finite() && row.hi.is_finite() {
                chart
                    .draw_series(std::iter::once(Rectangle::new([(row.lo, y - 0.18), (row.hi, y + 0.18)], row.colour.mix(0.45).filled())))
                    .map_err(draw_err)?;
            }
            if row.point.is_finite() {
                chart.draw_series(std::iter::once(Circle::new((row.point, y), 6, row.colour.filled()))).map_err(draw_err)?;
            }
        }
        Ok(())
    }
}
