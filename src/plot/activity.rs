//! Option-activity figure of one run (thesis Fig. 4.7): steps per iteration of the dominant
//! option (most steps over the whole run) against all other options together.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::colours::{DOMINANT_OPTION, OTHER_OPTIONS};
use super::error::PlotError;
use super::render::{draw_err, Figure};
use crate::results::curves::OptionActivity;

/// Data of one option-activity figure.
pub struct ActivityFigure {
    /// Run name (figure title).
    pub run: String,
    /// The activity series.
    pub activity: OptionActivity,
}

impl Figure for ActivityFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let a = &self.activity;
        let x1 = a.iteration.iter().copied().fold(1.0, f64::max);
        let y1 = a.dominant_steps.iter().chain(&a.other_steps).copied().fold(1.0, f64::max) * 1.25; // head room for the legend
        let mut chart = ChartBuilder::on(root)
            .caption(format!("{}: option activity", self.run), ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..x1, 0.0..y1)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc("iteration")
            .y_desc("steps active in iteration")
            .x_labels((x1 as usize + 1).min(10))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .draw()
            .map_err(draw_err)?;
        let series = [
            (format!("dominant option (o = {})", a.dominant), &a.dominant_steps, DOMINANT_OPTION),
            ("other options".to_string(), &a.other_steps, OTHER_OPTIONS),
        ];
        for (label, ys, col) in series {
            let points = a.iteration.iter().copied().zip(ys.iter().copied());
            chart
                .draw_series(LineSeries::new(points, col.stroke_width(2)))
                .map_err(draw_err)?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(3)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 16))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(draw_err)
    }
}
