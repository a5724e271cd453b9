//! A video frame: the rendered state with a band below it. The band's left block is the
//! colour bar of the active option (its colour and name); beside it the step, the return so far
//! and the view's note; under it the episode's timeline (each step in the colour of the option
//! that acted; full-height black ticks at switches, short grey ones at terminations that picked
//! the same option again). A frame at which the option switched since the previous frame gets a
//! thick [`HIGHLIGHT`] border around the picture, one with only re-picking terminations a thin one.
use super::canvas::{ink_on, option_rgb, Canvas, HIGHLIGHT, INK, PAPER};
use super::error::VideoError;
use super::trace::{EpisodeTrace, Mark};

/// Height of the band below the picture (pixels; even, as H.264 needs).
pub const BAND_HEIGHT: usize = 40;
/// Height of the colour bar row of the band.
pub const BAR_HEIGHT: usize = 26;
/// Width of the colour bar block.
pub const BAR_WIDTH: usize = 104;
/// Width of the border of a switch.
pub const SWITCH_BORDER: usize = 5;
/// Width of the border of a termination that picked the same option again.
pub const TERMINATION_BORDER: usize = 2;
/// Ticks of terminations that picked the same option again.
pub const REPICK_TICK: [u8; 3] = [110, 110, 110];
/// Not-yet-played steps on the timeline.
pub const FUTURE: [u8; 3] = [222, 222, 222];
/// Text size in the band.
const TEXT_SIZE: u32 = 14;

/// What a frame shows besides the picture.
#[derive(Debug, Clone, Copy)]
pub struct FrameInfo<'a> {
    /// The episode.
    pub episode: &'a EpisodeTrace,
    /// The state shown.
    pub t: usize,
    /// The strongest mark of the states after the previous frame, up to this one.
    pub mark: Mark,
    /// Which episode (0-based) of how many.
    pub index: (usize, usize),
}

/// The frame size for pictures of `width` × `height`.
pub fn frame_size(width: usize, height: usize) -> (usize, usize) {
    (width, height + BAND_HEIGHT)
}

/// Composes one frame from a `width` × `height` picture.
pub fn compose(picture: &[u8], width: usize, height: usize, info: &FrameInfo<'_>, note: &str) -> Result<Canvas, VideoError> {
    let (fw, fh) = frame_size(width, height);
    let mut c = Canvas::new(fw, fh, PAPER);
    c.paste(0, 0, width, height, picture);
    match info.mark {
        Mark::Switched => c.border(0, 0, width, height, SWITCH_BORDER, HIGHLIGHT),
        Mark::Terminated => c.border(0, 0, width, height, TERMINATION_BORDER, HIGHLIGHT),
        Mark::None => {}
    }
    let e = info.episode;
    let option = e.option_at(info.t);
    let colour = option_rgb(option);
    let bar_w = BAR_WIDTH.min(width);
    c.fill(0, height, bar_w, BAR_HEIGHT, colour);
    let label = format!("option {option}");
    let lw = Canvas::text_width(TEXT_SIZE, &label)?;
    c.text(bar_w.saturating_sub(lw) / 2, height + 5, TEXT_SIZE, ink_on(colour), &label)?;
    let mut status = format!("step {}   return {:.2}", info.t, e.return_until(info.t));
    if !note.is_empty() {
        status += &format!("   {note}");
    }
    if info.index.1 > 1 {
        status += &format!("   episode {}/{}", info.index.0 + 1, info.index.1);
    }
    c.text(bar_w + 8, height + 5, TEXT_SIZE, INK, &status)?;
    timeline(&mut c, e, info.t, height + BAR_HEIGHT, BAND_HEIGHT - BAR_HEIGHT);
    Ok(c)
}

/// Draws the timeline of `e` up to state `t` in rows [y, y + h) of `c`.
fn timeline(c: &mut Canvas, e: &EpisodeTrace, t: usize, y: usize, h: usize) {
    let (w, n) = (c.width, e.len().max(1));
    let x_of = |s: usize| s * w / n;
    c.fill(0, y, w, h, FUTURE);
    for s in 0..t.min(e.len()) {
        let x0 = x_of(s);
        c.fill(x0, y + 2, (x_of(s + 1) - x0).max(1), h - 4, option_rgb(e.options[s]));
    }
    for s in e.termination_states().into_iter().filter(|&s| s <= t) {
        match e.mark_at(s) {
            Mark::Switched => c.fill(x_of(s).saturating_sub(1), y, 2, h, INK),
            _ => c.fill(x_of(s), y, 1, h / 2, REPICK_TICK),
        }
    }
}
