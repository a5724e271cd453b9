//! Font registration: DejaVu Sans loads once; the error names the Debian package.

use std::path::PathBuf;

use deoc::plot::{ensure_font, PlotError};

#[test]
fn font_registers_and_second_call_is_ok() {
    ensure_font().expect("fonts-dejavu-core installed (apt-get install fonts-dejavu-core)");
    ensure_font().expect("second call");
}

#[test]
fn font_error_tells_how_to_fix_it() {
    let err = PlotError::Font {
        path: PathBuf::from("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"),
        source: std::io::Error::from(std::io::ErrorKind::NotFound),
    };
    let msg = err.to_string();
    assert!(msg.contains("DejaVuSans.ttf") && msg.contains("fonts-dejavu-core"), "{msg}");
}
