//! Learning-curve figures: episode return vs global step, one curve per algorithm (mean over
//! seeds, shaded band mean ± 0.5 std, thesis style), drawn as a [`BandFigure`].

use super::band::{BandCurve, BandFigure, Marker, Panel};
use super::colours::ColourMap;
use crate::results::curves::MeanCurve;

/// Half-width of the shaded band in standard deviations.
pub const BAND_STD: f64 = 0.5;

/// "2 seeds", or "1-2 seeds" when some seeds stop early (truncated or shorter runs).
pub fn seeds_label(c: &MeanCurve) -> String {
    let lo = c.count.iter().copied().min().unwrap_or(0);
    let hi = c.count.iter().copied().max().unwrap_or(0);
    if lo == hi {
        format!("{hi} seed{}", if hi == 1 { "" } else { "s" })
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

/// The mean ± [`BAND_STD`] std band of `c`, labelled "`label` (n seeds)" in `label`'s colour.
pub fn mean_std_band(label: &str, c: &MeanCurve, colours: &ColourMap) -> BandCurve {
    BandCurve {
        label: format!("{label} ({})", seeds_label(c)),
        colour: colours.get(label),
        x: c.steps.clone(),
        centre: c.mean.clone(),
        lo: c.mean.iter().zip(&c.std).map(|(m, s)| m - BAND_STD * s).collect(),
        hi: c.mean.iter().zip(&c.std).map(|(m, s)| m + BAND_STD * s).collect(),
    }
}

/// The learning-curve figure of one task: (label, curve) pairs in legend order.
pub fn learning_figure(task: &str, curves: &[(String, MeanCurve)], colours: &ColourMap, markers: Vec<Marker>, note: &str) -> BandFigure {
    BandFigure {
        title: format!("{task}: episode return (mean ± {BAND_STD} std over seeds)"),
        note: note.to_string(),
        panels: vec![Panel {
            x_desc: "global step".into(),
            y_desc: "episode return".into(),
            curves: curves.iter().map(|(label, c)| mean_std_band(label, c, colours)).collect(),
            markers,
            x_is_step: true,
            ..Panel::default()
        }],
    }
}
