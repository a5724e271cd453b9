//! A filmstrip: chosen states of one episode side by side (a grid), each captioned with its
//! step, time and option; states at which the option switched are framed in [`HIGHLIGHT`] (thick)
//! and captioned with the switch, those where it terminated and was picked again framed thin
//! (thesis Fig. 4.15). A title and a legend of the option colours on top.
use super::canvas::{option_rgb, Canvas, HIGHLIGHT, INK, PAPER};
use super::error::VideoError;
use super::trace::{EpisodeTrace, Mark};
use super::view::StateView;
use std::path::Path;

/// Height of a panel's caption.
pub const CAPTION_HEIGHT: usize = 42;
/// Height of the title and legend band.
pub const TITLE_HEIGHT: usize = 58;
/// Space between panels and around the grid.
pub const GAP: usize = 8;
/// Width of the frame around a panel's picture at a switch.
pub const PANEL_BORDER: usize = 6;
/// Width of the frame at a termination that picked the same option again.
pub const REPICK_BORDER: usize = 2;

/// Which states the filmstrip shows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FilmstripPick {
    /// The first N states at which the option switched (filled up with evenly spaced states
    /// when the episode has fewer switches).
    Switches,
    /// The first N states at which an option terminated, switching or not (filled up likewise).
    Terminations,
    /// N states evenly spaced from the first to the last.
    Even,
    /// These states (steps), in order.
    Steps(Vec<usize>),
}

fn even(last: usize, n: usize) -> Vec<usize> {
    match n {
        0 => Vec::new(),
        1 => vec![0],
        _ => (0..n).map(|i| (i * last + (n - 1) / 2) / (n - 1)).collect(),
    }
}

/// The states of `e` to show: `n` of them (or the given steps), sorted, without repeats, all
/// within the episode (0 ..= L).
pub fn pick_states(e: &EpisodeTrace, n: usize, pick: &FilmstripPick) -> Result<Vec<usize>, VideoError> {
    let last = e.len();
    let mut states = match pick {
        FilmstripPick::Steps(steps) => {
            if let Some(&bad) = steps.iter().find(|&&s| s > last) {
                return Err(VideoError::FilmstripStep { step: bad, length: last });
            }
            steps.clone()
        }
        FilmstripPick::Even => even(last, n.min(last + 1)),
        FilmstripPick::Switches | FilmstripPick::Terminations => {
            let events = if *pick == FilmstripPick::Switches { e.switch_states() } else { e.termination_states() };
            let mut s: Vec<usize> = events.into_iter().take(n).collect();
            let want = n.min(last + 1);
            // Fill up with evenly spaced states, denser each round, until there are enough.
            let mut k = want;
            while s.len() < want {
                for t in even(last, k) {
                    if s.len() < want && !s.contains(&t) {
                        s.push(t);
                    }
                }
                k += 1;
            }
            s
        }
    };
    states.sort_unstable();
    states.dedup();
    Ok(states)
}

/// Everything a filmstrip shows besides the pictures.
#[derive(Debug, Clone)]
pub struct FilmstripText {
    /// First line of the title (task, algorithm, checkpoint, return).
    pub title: String,
    /// Number of options K (for the legend).
    pub num_options: usize,
    /// Seconds per step (the task's dt), for the captions (`None`: a pixel task, no time).
    pub dt: Option<f64>,
}

/// Composes the filmstrip of `states` of `e` in a grid of `columns`.
pub fn compose(
    view: &mut dyn StateView,
    e: &EpisodeTrace,
    states: &[usize],
    columns: usize,
    text: &FilmstripText,
) -> Result<Canvas, VideoError> {
    let (w, h) = view.size();
    let columns = columns.clamp(1, states.len().max(1));
    let rows = states.len().div_ceil(columns).max(1);
    let (pw, ph) = (w, h + CAPTION_HEIGHT);
    let width = GAP + columns * (pw + GAP);
    let height = TITLE_HEIGHT + rows * (ph + GAP);
    let mut c = Canvas::new(width, height, PAPER);
    c.text(GAP, 8, 17, INK, &text.title)?;
    legend(&mut c, GAP, 34, text.num_options)?;
    let mut picture = vec![0u8; w * h * 3];
    for (i, &t) in states.iter().enumerate() {
        let (x, y) = (GAP + (i % columns) * (pw + GAP), TITLE_HEIGHT + (i / columns) * (ph + GAP));
        view.render(e, t, &mut picture)?;
        c.paste(x, y, w, h, &picture);
        let option = e.option_at(t);
        let mark = e.mark_at(t);
        match mark {
            Mark::Switched => c.border(x, y, w, h, PANEL_BORDER, HIGHLIGHT),
            Mark::Terminated => c.border(x, y, w, h, REPICK_BORDER, HIGHLIGHT),
            Mark::None => {}
        }
        let note = view.note();
        let mut line1 = match text.dt {
            Some(dt) => format!("step {t}   {:.2} s", t as f64 * dt),
            None => format!("step {t}"),
        };
        if !note.is_empty() {
            line1 += &format!("   {note}");
        }
        c.text(x + 2, y + h + 4, 14, INK, &line1)?;
        c.fill(x + 2, y + h + 23, 14, 14, option_rgb(option));
        let line2 = if mark == Mark::Switched {
            c.border(x + 2, y + h + 23, 14, 14, 3, HIGHLIGHT);
            format!("option {} terminated here, option {option} picked", e.options[t - 1])
        } else if mark == Mark::Terminated {
            format!("option {option} terminated here and was picked again")
        } else if t == e.len() {
            format!("option {option} (episode end)")
        } else {
            format!("option {option}")
        };
        c.text(x + 22, y + h + 23, 14, INK, &line2)?;
    }
    Ok(c)
}

/// The legend: a chip per option, and the termination frame.
fn legend(c: &mut Canvas, x: usize, y: usize, num_options: usize) -> Result<(), VideoError> {
    let mut at = x;
    for o in 0..num_options {
        c.fill(at, y, 14, 14, option_rgb(o));
        at += 20 + c.text(at + 20, y, 14, INK, &format!("option {o}"))? + 16;
    }
    c.fill(at, y, 14, 14, PAPER);
    c.border(at, y, 14, 14, 4, HIGHLIGHT);
    at += 20 + c.text(at + 20, y, 14, INK, "thick frame: the option switched at this state")? + 16;
    c.border(at, y, 14, 14, 1, HIGHLIGHT);
    c.text(at + 20, y, 14, INK, "thin frame: it terminated and was picked again")?;
    Ok(())
}

/// Writes a canvas as an 8-bit RGB PNG.
pub fn write_png(path: &Path, c: &Canvas) -> Result<(), VideoError> {
    let file = super::encode::create_output(path)?;
    let bad = |e: png::EncodingError| VideoError::Encode { path: path.to_path_buf(), reason: e.to_string() };
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), c.width as u32, c.height as u32);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(bad)?;
    writer.write_image_data(&c.rgb).map_err(bad)?;
    writer.finish().map_err(bad)
}
