//! Learning-curve figure of one task: episode return vs global step, one curve per algorithm
//! (mean over seeds, shaded band mean ± 0.5 std).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::curves::MeanCurve;
use super::error::PlotError;
use super::render::{draw_err, Figure};

/// Half-width of the shaded band in standard deviations.
pub const BAND_STD: f64 = 0.5;

/// Data of one learning-curve figure.
pub struct LearningFigure {
    /// Task name (figure title).
    pub task: String,
    /// (algorithm, curve), in legend order.
    pub curves: Vec<(String, MeanCurve)>,
}

/// Color of the i-th algorithm.
fn color(i: usize) -> RGBColor {
    const COLORS: [RGBColor; 6] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
    ];
    COLORS[i % COLORS.len()]
}

/// "2 seeds", or "1-2 seeds" when some seeds stop early (truncated or shorter runs).
pub fn seeds_label(c: &MeanCurve) -> String {
    let lo = c.count.iter().copied().min().unwrap_or(0);
    let hi = c.count.iter().copied().max().unwrap_or(0);
    if lo == hi {
        format!("{hi} seeds")
    } else {
        format!("{lo}-{hi} seeds")
    }
}

/// Short step label: 1.5M, 250k, 800.
pub fn step_label(x: f64) -> String {
    let trim = |s: String| s.trim_end_matches('0').trim_end_matches('.').to_string();
    if x.abs() >= 1e6 {
        format!("{}M", trim(format!("{:.2}", x / 1e6)))
    } else if x.abs() >= 1e3 {
        format!("{}k", trim(format!("{:.1}", x / 1e3)))
    } else {
        format!("{x:.0}")
    }
}

/// Axis ranges covering every band, padded 5%.
fn ranges(curves: &[(String, MeanCurve)]) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, c) in curves {
        for i in 0..c.steps.len() {
            x0 = x0.min(c.steps[i]);
            x1 = x1.max(c.steps[i]);
            y0 = y0.min(c.mean[i] - BAND_STD * c.std[i]);
            y1 = y1.max(c.mean[i] + BAND_STD * c.std[i]);
        }
    }
    if x0 > x1 {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = ((y1 - y0) * 0.05).max(1e-9);
    (x0, x1.max(x0 + 1.0), y0 - pad, y1 + pad)
}

impl Figure for LearningFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let (x0, x1, y0, y1) = ranges(&self.curves);
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "{}: episode return (mean ± {BAND_STD} std over seeds)",
                    self.task
                ),
                ("sans-serif", 26),
            )
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc("global step")
            .y_desc("episode return")
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .x_label_formatter(&|x| step_label(*x))
            .draw()
            .map_err(draw_err)?;
        for (i, (algo, c)) in self.curves.iter().enumerate() {
            let col = color(i);
            let upper = c
                .steps
                .iter()
                .zip(&c.mean)
                .zip(&c.std)
                .map(|((x, m), s)| (*x, m + BAND_STD * s));
            let lower = c
                .steps
                .iter()
                .zip(&c.mean)
                .zip(&c.std)
                .map(|((x, m), s)| (*x, m - BAND_STD * s));
            let band: Vec<(f64, f64)> = upper.chain(lower.rev()).collect();
            chart
                .draw_series(std::iter::once(Polygon::new(band, col.mix(0.2).filled())))
                .map_err(draw_err)?;
            let line = c.steps.iter().copied().zip(c.mean.iter().copied());
            chart
                .draw_series(LineSeries::new(line, col.stroke_width(2)))
                .map_err(draw_err)?
                .label(format!("{algo} ({})", seeds_label(c)))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 16))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(draw_err)
    }
}
