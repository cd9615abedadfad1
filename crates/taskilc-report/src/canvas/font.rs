//! The embedded font every figure is drawn with: Ubuntu Light, from the `epaint_default_fonts`
//! crate, registered with plotters once per process, so that no system font is needed and the
//! same input gives the same files on any machine.

use plotters::style::FontStyle;
use std::sync::Once;

static FONT: Once = Once::new();
pub(crate) const FONT_NAME: &str = "sans-serif";
pub(crate) const FONT_DATA: &[u8] = epaint_default_fonts::UBUNTU_LIGHT;

/// Registers the embedded font once per process.
pub(crate) fn ensure_font() {
    FONT.call_once(|| {
        // Ubuntu Light, embedded by the epaint_default_fonts crate
        let _ = plotters::style::register_font(FONT_NAME, FontStyle::Normal, FONT_DATA);
    });
}
