//! Option trajectories (thesis Fig. 4.13): the agent's x–y paths coloured by the option acting
//! at each step, terminations marked with a cross, one panel per phase (e.g. before and after
//! the task switch).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::band::short_number;
use super::colours::option_colour;
use super::error::PlotError;
use super::render::{draw_err, Figure};
use crate::log::TrajectoryRecord;

/// One panel: a title and the episodes drawn in it.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryPanel {
    /// Panel caption, e.g. "before the switch (iterations 180–199)".
    pub title: String,
    /// The episodes.
    pub episodes: Vec<TrajectoryRecord>,
}

/// The figure of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryFigure {
    /// Figure title.
    pub title: String,
    /// Panels side by side (same axes).
    pub panels: Vec<TrajectoryPanel>,
    /// Squares to outline in grey (centre, half width), e.g. the TMaze goals.
    pub goals: Vec<([f64; 2], f64)>,
    /// Walls drawn as dark segments (from, to), e.g. the TMaze's.
    pub walls: Vec<([f64; 2], [f64; 2])>,
    /// Regions shaded under the paths (caption, lower-left, upper-right), e.g. the TMaze's stem
    /// the termination statistics use.
    pub regions: Vec<(String, [f64; 2], [f64; 2])>,
}

impl TrajectoryFigure {
    /// (x0, x1, y0, y1) over every position and goal, padded.
    fn ranges(&self) -> (f64, f64, f64, f64) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        let pts = self.panels.iter().flat_map(|p| p.episodes.iter()).flat_map(|t| t.x.iter().copied().zip(t.y.iter().copied()));
        let corners = self.goals.iter().flat_map(|(c, h)| [(c[0] - h, c[1] - h), (c[0] + h, c[1] + h)]);
        let walls = self.walls.iter().flat_map(|(a, b)| [(a[0], a[1]), (b[0], b[1])]);
        for (x, y) in pts.chain(corners).chain(walls).filter(|p| p.0.is_finite() && p.1.is_finite()) {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        if x0 > x1 {
            return (0.0, 1.0, 0.0, 1.0);
        }
        let pad = 0.06 * (x1 - x0).max(y1 - y0).max(1e-3);
        (x0 - pad, x1 + pad, y0 - pad, y1 + pad)
    }

    /// Number of options seen.
    fn options(&self) -> usize {
        self.panels.iter().flat_map(|p| p.episodes.iter()).flat_map(|t| t.option.iter()).map(|&o| o as usize + 1).max().unwrap_or(0)
    }
}

impl Figure for TrajectoryFigure {
    fn size(&self) -> (u32, u32) {
        (1000, 560)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let body = root.titled(&self.title, ("sans-serif", 22)).map_err(draw_err)?;
        let (x0, x1, y0, y1) = self.ranges();
        let cells = body.split_evenly((1, self.panels.len().max(1)));
        for (panel, cell) in self.panels.iter().zip(cells.iter()) {
            let mut chart = ChartBuilder::on(cell)
                .caption(&panel.title, ("sans-serif", 16))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(draw_err)?;
            let fx = |v: &f64| short_number(*v, x1 - x0);
            let fy = |v: &f64| short_number(*v, y1 - y0);
            chart
                .configure_mesh()
                .x_desc("x")
                .y_desc("y")
                .x_labels(6)
                .y_labels(6)
                .light_line_style(RGBColor(246, 246, 246))
                .x_label_formatter(&fx)
                .y_label_formatter(&fy)
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(draw_err)?;
            for (caption, lo, hi) in &self.regions {
                let shade = RGBColor(255, 236, 179); // pale amber: under every path and option colour
                chart.draw_series(std::iter::once(Rectangle::new([(lo[0], lo[1]), (hi[0], hi[1])], shade.filled()))).map_err(draw_err)?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        caption.clone(),
                        (lo[0] + 0.1 * (hi[0] - lo[0]), hi[1] - 0.04 * (hi[1] - lo[1])),
                        ("sans-serif", 13).into_font().color(&RGBColor(150, 110, 0)),
                    )))
                    .map_err(draw_err)?;
            }
            for (a, b) in &self.walls {
                let wall = RGBColor(60, 60, 60);
                chart
                    .draw_series(std::iter::once(PathElement::new(vec![(a[0], a[1]), (b[0], b[1])], wall.stroke_width(4))))
                    .map_err(draw_err)?;
            }
            for (c, h) in &self.goals {
                let goal = RGBColor(130, 130, 130); // grey: distinct from every option colour
                chart
                    .draw_series(std::iter::once(Rectangle::new([(c[0] - h, c[1] - h), (c[0] + h, c[1] + h)], goal.stroke_width(2))))
                    .map_err(draw_err)?;
            }
            for t in &panel.episodes {
                // One polyline per stretch of steps with the same option (s_start..s_end).
                let mut start = 0;
                while start < t.option.len() {
                    let o = t.option[start];
                    let end = (start..t.option.len()).find(|&i| t.option[i] != o).unwrap_or(t.option.len());
                    let path: Vec<(f64, f64)> = (start..=end).map(|i| (t.x[i], t.y[i])).collect();
                    chart
                        .draw_series(std::iter::once(PathElement::new(path, option_colour(o as usize).stroke_width(2))))
                        .map_err(draw_err)?;
                    start = end;
                }
                let ends = t.terminated.iter().enumerate().filter(|(_, &d)| d).map(|(i, _)| (t.x[i + 1], t.y[i + 1]));
                chart.draw_series(ends.map(|p| Cross::new(p, 5, BLACK.stroke_width(2)))).map_err(draw_err)?;
                if let (Some(&x), Some(&y)) = (t.x.first(), t.y.first()) {
                    chart.draw_series(std::iter::once(Circle::new((x, y), 4, BLACK.filled()))).map_err(draw_err)?;
                }
            }
            for o in 0..self.options() {
                let col = option_colour(o);
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                    .map_err(draw_err)?
                    .label(format!("option {o}"))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(3)));
            }
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(draw_err)?
                .label("termination")
                .legend(|(x, y)| Cross::new((x + 9, y), 5, BLACK.stroke_width(2)));
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .label_font(("sans-serif", 13))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(draw_err)?;
        }
        Ok(())
    }
}
