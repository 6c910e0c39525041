//! Shared plotting support: the bundled font and its one-time registration, colour maps,
//! and [`draw_overlay`], curves of several runs in stacked panels (`ignis compare`, the
//! history picture of `cargo xtask critical-temp`).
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

/// One curve of an [`Overlay`] picture: a line in every panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Legend entry (`None`: the curve has no entry of its own).
    pub label: Option<String>,
    /// Line colour.
    pub color: plotters::style::RGBColor,
    /// Line width, px.
    pub width: u32,
    /// The points `(x, y)` of the curve in each panel, panel by panel (non-finite points are
    /// left out).
    pub panels: Vec<Vec<(f64, f64)>>,
}

/// One panel of an [`Overlay`] picture.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Panel {
    /// The y-axis description.
    pub y_desc: String,
    /// Horizontal reference lines (y value, legend text), drawn dashed in grey.
    pub reference_lines: Vec<(f64, String)>,
}

/// Curves of several runs overlaid in panels stacked vertically, sharing the x axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Overlay {
    /// Title above the panels.
    pub title: String,
    /// The x-axis description (every panel).
    pub x_desc: String,
    /// Picture size in pixels (width, height).
    pub size: (u32, u32),
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Where the legend of the first panel goes.
    pub legend_upper_left: bool,
}

/// Draws `curves` into the panels of `overlay` as a PNG at `path`. The legend of the
/// labelled curves is in the first panel, that of the reference lines in their panel; a
/// panel with a legend has 30 % of its data range free above the curves to hold it.
///
/// # Errors
/// A message if there are no panels, a curve does not have one point list per panel, or
/// plotting/writing fails.
pub fn draw_overlay(
    path: &std::path::Path,
    overlay: &Overlay,
    curves: &[Curve],
) -> Result<(), String> {
    use plotters::element::DashedPathElement;
    use plotters::prelude::*;
    ensure_font();
    let n = overlay.panels.len();
    if n == 0 {
        return Err("an overlay picture needs at least one panel".to_owned());
    }
    if let Some(c) = curves.iter().find(|c| c.panels.len() != n) {
        return Err(format!(
            "curve {:?} has {} point lists for {n} panels",
            c.label.as_deref().unwrap_or("(unlabelled)"),
            c.panels.len()
        ));
    }
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let range = |vals: &mut dyn Iterator<Item = f64>| -> (f64, f64) {
        finite_range(vals).map_or((0.0, 1.0), |(lo, hi)| widen(lo, hi))
    };
    let (x0, x1) = range(
        &mut curves
            .iter()
            .flat_map(|c| c.panels.iter().flatten().filter(finite).map(|p| p.0))
            .chain(std::iter::once(0.0)),
    );
    let root = BitMapBackend::new(path, overlay.size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let body = root
        .titled(&overlay.title, (FONT_FAMILY, 24))
        .map_err(|e| e.to_string())?;
    let areas = body.split_evenly((n, 1));
    let grey = RGBColor(90, 90, 90);
    for (k, (panel, area)) in overlay.panels.iter().zip(&areas).enumerate() {
        let (y0, y1) = range(
            &mut curves
                .iter()
                .flat_map(|c| c.panels[k].iter().filter(finite).map(|p| p.1))
                .chain(panel.reference_lines.iter().map(|r| r.0)),
        );
        // Room above the curves for the legend of a panel that has one.
        let labelled = curves.iter().any(|c| c.label.is_some()) && k == 0;
        let legend = labelled || !panel.reference_lines.is_empty();
        let pad = 0.05 * (y1 - y0);
        let top = if legend { 0.3 * (y1 - y0) } else { pad };
        let mut chart = ChartBuilder::on(area)
            .margin(14)
            .margin_right(30)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + top))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .x_desc(overlay.x_desc.as_str())
            .y_desc(panel.y_desc.as_str())
            .x_label_formatter(&|v| tick_label(*v))
            .y_label_formatter(&|v| tick_label(*v))
            .label_style((FONT_FAMILY, 16))
            .axis_desc_style((FONT_FAMILY, 18))
            .draw()
            .map_err(|e| e.to_string())?;
        for c in curves {
            let pts: Vec<(f64, f64)> = c.panels[k].iter().filter(finite).copied().collect();
            let style = c.color.stroke_width(c.width);
            let drawn = chart
                .draw_series(std::iter::once(PathElement::new(pts, style)))
                .map_err(|e| e.to_string())?;
            if let (Some(label), 0) = (&c.label, k) {
                drawn
                    .label(label.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
            }
        }
        for (y, label) in &panel.reference_lines {
            let style = grey.stroke_width(2);
            chart
                .draw_series(std::iter::once(DashedPathElement::new(
                    vec![(x0, *y), (x1, *y)],
                    8,
                    6,
                    style,
                )))
                .map_err(|e| e.to_string())?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 4, style)
                });
        }
        if legend {
            chart
                .configure_series_labels()
                .position(if overlay.legend_upper_left {
                    SeriesLabelPosition::UpperLeft
                } else {
                    SeriesLabelPosition::UpperRight
                })
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(160, 160, 160))
                .label_font((FONT_FAMILY, 16))
                .draw()
                .map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Ten distinct line colours (matplotlib's `tab10`), for curves told apart by colour.
pub const PALETTE: [plotters::style::RGBColor; 10] = [
    plotters::style::RGBColor(31, 119, 180),
    plotters::style::RGBColor(255, 127, 14),
    plotters::style::RGBColor(44, 160, 44),
    plotters::style::RGBColor(214, 39, 40),
    plotters::style::RGBColor(148, 103, 189),
    plotters::style::RGBColor(140, 86, 75),
    plotters::style::RGBColor(227, 119, 194),
    plotters::style::RGBColor(127, 127, 127),
    plotters::style::RGBColor(188, 189, 34),
    plotters::style::RGBColor(23, 190, 207),
];

/// `v` with `digits` significant digits, trailing zeros removed.
pub fn trim_number(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor() as i32;
    let decimals = (digits as i32 - 1 - mag).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// Tick label for a colour bar or axis: plain for moderate magnitudes, else scientific.
pub fn tick_label(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".to_owned()
    } else if (1e-3..1e5).contains(&a) {
        trim_number(v, 4)
    } else {
        format!("{v:.2e}")
    }
}

/// The smallest and largest finite value, if any.
pub fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Widens a degenerate range so that axes and colour bars can be drawn.
pub fn widen(lo: f64, hi: f64) -> (f64, f64) {
    if hi > lo {
        (lo, hi)
    } else {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 1e-3 };
        (lo - d, hi + d)
    }
}
