//! Shared plotting support: the bundled font and its one-time registration.
//!
//! A fresh machine may have no system fonts, so ignis ships DejaVu Sans
//! (`assets/DejaVuSans.ttf`, licence beside it) and registers it with plotters'
//! `ab_glyph` backend under the family name `"sans-serif"` before any text is drawn.

use std::sync::Once;

/// DejaVu Sans, embedded at compile time.
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The font family name every ignis picture uses.
pub const FONT_FAMILY: &str = "sans-serif";

/// Registers the bundled font with plotters (idempotent; cheap after the first call).
///
/// # Panics
/// Panics if the embedded font cannot be parsed, which would be a build defect.
pub fn ensure_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FONT_FAMILY, plotters::style::FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("bundled DejaVuSans.ttf is not a valid font"));
    });
}
