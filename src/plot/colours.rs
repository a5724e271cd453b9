//! The one colour map of every figure: a fixed colour per known algorithm, the next free palette
//! colour for any other label (e.g. an algorithm with sweep overrides), and the colours of the
//! option roles and option indices.

use std::collections::BTreeMap;

use plotters::style::RGBColor;

use crate::results::group::ALGORITHM_ORDER;

/// Colours of the known algorithms, one per entry of [`ALGORITHM_ORDER`] (tab10: PPO blue, OC
/// orange, DEOC green, TDEOC red).
pub const ALGORITHM_COLOURS: [RGBColor; ALGORITHM_ORDER.len()] =
    [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44), RGBColor(214, 39, 40)];

/// The colour of a known algorithm ([`ALGORITHM_ORDER`]), `None` for any other label.
pub fn algorithm_colour(label: &str) -> Option<RGBColor> {
    ALGORITHM_ORDER.iter().position(|a| *a == label).map(|i| ALGORITHM_COLOURS[i])
}

/// Colours handed out, in order, to labels that are not a known algorithm.
pub const EXTRA_COLOURS: [RGBColor; 6] = [
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
];

/// The dominant option in option-activity figures (thesis Fig. 4.7): near-black, so that no
/// algorithm's colour means something else here.
pub const DOMINANT_OPTION: RGBColor = RGBColor(40, 40, 40);
/// All other options together in option-activity figures (a neutral grey).
pub const OTHER_OPTIONS: RGBColor = RGBColor(150, 150, 150);

/// Colours of option indices 0, 1, 2, … in trajectory figures (cycled).
pub const OPTION_COLOURS: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(213, 94, 0),
];

/// Colour of option `o` in trajectory figures.
pub fn option_colour(o: usize) -> RGBColor {
    OPTION_COLOURS[o % OPTION_COLOURS.len()]
}

/// A label → colour map fixed for a whole set of figures, so a label has one colour everywhere.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ColourMap {
    colours: BTreeMap<String, RGBColor>,
}

impl ColourMap {
    /// Known algorithms get their [`ALGORITHM_COLOURS`]; the other labels, in sorted order, the
    /// [`EXTRA_COLOURS`] in turn (cycling when there are more labels than colours).
    pub fn new<S: AsRef<str>>(labels: impl IntoIterator<Item = S>) -> ColourMap {
        let mut labels: Vec<String> = labels.into_iter().map(|s| s.as_ref().to_string()).collect();
        labels.sort();
        labels.dedup();
        let mut colours = BTreeMap::new();
        let mut next = 0;
        for label in labels {
            let c = match algorithm_colour(&label) {
                Some(c) => c,
                None => {
                    next += 1;
                    EXTRA_COLOURS[(next - 1) % EXTRA_COLOURS.len()]
                }
            };
            colours.insert(label, c);
        }
        ColourMap { colours }
    }

    /// The colour of `label` (grey for a label the map was not built with).
    pub fn get(&self, label: &str) -> RGBColor {
        self.colours.get(label).copied().unwrap_or(RGBColor(90, 90, 90))
    }

    /// The colour of `label` as CSS hex text, e.g. `#1f77b4`.
    pub fn css(&self, label: &str) -> String {
        let RGBColor(r, g, b) = self.get(label);
        format!("#{r:02x}{g:02x}{b:02x}")
    }
}
