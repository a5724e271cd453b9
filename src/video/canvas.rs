//! An RGB picture to compose frames and filmstrips on: filled rectangles, borders, pasted
//! pictures, and text (plotters' text on DejaVu Sans, see `crate::plot::font`).
use super::error::VideoError;
use plotters::prelude::*;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// Text colour.
pub const INK: Rgb = [25, 25, 25];
/// Background of captions and bands.
pub const PAPER: Rgb = [255, 255, 255];
/// Marks an option termination (borders, ticks' legend).
pub const HIGHLIGHT: Rgb = [255, 214, 0];

/// The colour of option `o` (the trajectory figures' option colours, `plot::colours`).
pub fn option_rgb(o: usize) -> Rgb {
    let RGBColor(r, g, b) = crate::plot::colours::option_colour(o);
    [r, g, b]
}

/// Black or white, whichever reads better on `background`.
pub fn ink_on(background: Rgb) -> Rgb {
    let [r, g, b] = background.map(f64::from);
    if 0.299 * r + 0.587 * g + 0.114 * b > 150.0 {
        INK
    } else {
        PAPER
    }
}

/// A width × height RGB picture, rows top-down.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    /// Width (pixels).
    pub width: usize,
    /// Height (pixels).
    pub height: usize,
    /// width × height × 3 bytes.
    pub rgb: Vec<u8>,
}

impl Canvas {
    /// A canvas filled with `colour`.
    pub fn new(width: usize, height: usize, colour: Rgb) -> Canvas {
        Canvas { width, height, rgb: colour.iter().copied().cycle().take(width * height * 3).collect() }
    }

    /// The colour at (x, y).
    pub fn pixel(&self, x: usize, y: usize) -> Rgb {
        let i = 3 * (y * self.width + x);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// Fills the rectangle [x, x + w) × [y, y + h), clipped to the canvas.
    pub fn fill(&mut self, x: usize, y: usize, w: usize, h: usize, colour: Rgb) {
        for row in y..(y + h).min(self.height) {
            for col in x..(x + w).min(self.width) {
                let i = 3 * (row * self.width + col);
                self.rgb[i..i + 3].copy_from_slice(&colour);
            }
        }
    }

    /// Draws a border `thickness` pixels wide just inside the rectangle [x, x + w) × [y, y + h).
    pub fn border(&mut self, x: usize, y: usize, w: usize, h: usize, thickness: usize, colour: Rgb) {
        let t = thickness.min(w / 2).min(h / 2);
        self.fill(x, y, w, t, colour);
        self.fill(x, y + h - t, w, t, colour);
        self.fill(x, y, t, h, colour);
        self.fill(x + w - t, y, t, h, colour);
    }

    /// Copies a `w` × `h` RGB picture to (x, y), clipped to the canvas.
    pub fn paste(&mut self, x: usize, y: usize, w: usize, h: usize, rgb: &[u8]) {
        for row in 0..h.min(self.height.saturating_sub(y)) {
            let n = w.min(self.width.saturating_sub(x));
            let src = &rgb[3 * row * w..3 * (row * w + n)];
            let at = 3 * ((y + row) * self.width + x);
            self.rgb[at..at + 3 * n].copy_from_slice(src);
        }
    }

    /// Copies a `w` × `h` RGB picture to (x, y), each pixel enlarged to `scale` × `scale`
    /// (nearest neighbour), clipped to the canvas.
    pub fn paste_scaled(&mut self, x: usize, y: usize, w: usize, h: usize, rgb: &[u8], scale: usize) {
        let scale = scale.max(1);
        for row in 0..(h * scale).min(self.height.saturating_sub(y)) {
            for col in 0..(w * scale).min(self.width.saturating_sub(x)) {
                let src = 3 * ((row / scale) * w + col / scale);
                let at = 3 * ((y + row) * self.width + x + col);
                self.rgb[at..at + 3].copy_from_slice(&rgb[src..src + 3]);
            }
        }
    }

    /// Draws a line `thickness` pixels wide from `a` to `b` (pixel coordinates, may lie
    /// outside), clipped to the canvas.
    pub fn line(&mut self, a: [f64; 2], b: [f64; 2], thickness: usize, colour: Rgb) {
        let n = (b[0] - a[0]).abs().max((b[1] - a[1]).abs()).ceil().max(1.0) as usize;
        let half = thickness as f64 / 2.0;
        for i in 0..=n {
            let f = i as f64 / n as f64;
            let (x, y) = (a[0] + f * (b[0] - a[0]) - half, a[1] + f * (b[1] - a[1]) - half);
            if x > -(thickness as f64) && y > -(thickness as f64) && x.is_finite() && y.is_finite() {
                let (x0, y0) = (x.round().max(0.0) as usize, y.round().max(0.0) as usize);
                let (x1, y1) = ((x + thickness as f64).round().max(0.0) as usize, (y + thickness as f64).round().max(0.0) as usize);
                self.fill(x0, y0, x1.saturating_sub(x0), y1.saturating_sub(y0), colour);
            }
        }
    }

    /// Writes `text` with its top-left corner at (x, y), `size` pixels high; returns its width.
    pub fn text(&mut self, x: usize, y: usize, size: u32, colour: Rgb, text: &str) -> Result<usize, VideoError> {
        crate::plot::ensure_font()?;
        let (w, h) = (self.width as u32, self.height as u32);
        let root = BitMapBackend::with_buffer(&mut self.rgb, (w, h)).into_drawing_area();
        let style = ("sans-serif", size).into_font().color(&RGBColor(colour[0], colour[1], colour[2]));
        let draw = |e: &dyn std::fmt::Display| VideoError::Draw(e.to_string());
        let (width, _) = root.estimate_text_size(text, &style).map_err(|e| draw(&e))?;
        root.draw_text(text, &style, (x as i32, y as i32)).map_err(|e| draw(&e))?;
        root.present().map_err(|e| draw(&e))?;
        Ok(width as usize)
    }

    /// The width `text` would take at `size`.
    pub fn text_width(size: u32, text: &str) -> Result<usize, VideoError> {
        crate::plot::ensure_font()?;
        let style = ("sans-serif", size).into_font();
        let (w, _) = style.box_size(text).map_err(|e| VideoError::Draw(e.to_string()))?;
        Ok(w as usize)
    }
}
