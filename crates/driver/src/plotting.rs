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

/// Perceptually uniform colour maps for field and particle pictures (matplotlib's, sampled at
/// nine points and interpolated linearly in RGB, which is visually indistinguishable).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorMap {
    /// Dark blue → green → yellow (volume fractions, masses).
    Viridis,
    /// Black → red → pale yellow (temperatures).
    Inferno,
}

const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

const INFERNO: [(u8, u8, u8); 9] = [
    (0, 0, 4),
    (31, 12, 72),
    (85, 15, 109),
    (136, 34, 106),
    (186, 54, 85),
    (227, 89, 51),
    (249, 140, 10),
    (249, 201, 50),
    (252, 255, 164),
];

impl ColorMap {
    /// The colour at `t` in `[0, 1]` (clamped; NaN gives the low end).
    pub fn rgb(self, t: f64) -> plotters::style::RGBColor {
        let table = match self {
            ColorMap::Viridis => &VIRIDIS,
            ColorMap::Inferno => &INFERNO,
        };
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let s = t * (table.len() - 1) as f64;
        let k = (s.floor() as usize).min(table.len() - 2);
        let f = s - k as f64;
        let lerp = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
        let (a, b) = (table[k], table[k + 1]);
        plotters::style::RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
    }
}
