//! Registers DejaVu Sans as plotters' "sans-serif" font (ab_glyph backend needs a font file).

use std::path::Path;
use std::sync::OnceLock;

use plotters::style::FontStyle;

use super::error::PlotError;

/// The font file (Debian package fonts-dejavu-core).
const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Whether the one registration attempt succeeded (`None`: not tried yet).
static REGISTERED: OnceLock<bool> = OnceLock::new();

/// Loads DejaVu Sans once and registers it as "sans-serif"; later calls are free.
pub fn ensure_font() -> Result<(), PlotError> {
    let font_err = |source| PlotError::Font { path: Path::new(FONT_PATH).to_path_buf(), source };
    let invalid = || std::io::Error::new(std::io::ErrorKind::InvalidData, "not a valid TrueType font");
    match REGISTERED.get() {
        Some(true) => return Ok(()),
        Some(false) => return Err(font_err(invalid())),
        None => {}
    }
    let bytes = std::fs::read(FONT_PATH).map_err(font_err)?;
    let ok = *REGISTERED.get_or_init(|| {
        // Leaked once: plotters keeps a &'static reference for the life of the process.
        let leaked: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, leaked).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(font_err(invalid()))
    }
}
