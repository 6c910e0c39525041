//! PNG pictures in the style of the paper's figures: cell-field maps with a colour bar,
//! particle pictures (coloured by temperature or mass, with velocity arrows) and
//! `history.png`.
//!
//! Axes are in millimetres, the time is in the title, and the plotting area has the
//! domain's aspect ratio (a square domain gives a square picture of the field). All text uses
//! the bundled font ([`crate::plotting::ensure_font`]).

use std::path::Path;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::history::HistoryRow;
use super::{FieldSnapshot, GridGeometry, ParticleSnapshot};
use crate::plotting::{
    ensure_font, finite_range, tick_label, trim_number, widen, ColorMap, FONT_FAMILY,
};

/// Errors drawing a picture.
#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    /// Drawing or PNG encoding failed (includes I/O errors writing the file).
    #[error("{path}: drawing failed: {message}")]
    Plot {
        /// File concerned.
        path: std::path::PathBuf,
        /// plotters' error, formatted.
        message: String,
    },
    /// The data cannot be drawn (wrong length, nothing to draw).
    #[error("{path}: {message}")]
    Input {
        /// File concerned.
        path: std::path::PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Style of a cell-field map.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldPicture {
    /// Title before the time, e.g. "Gas volume fraction θg".
    pub title: String,
    /// Units shown on the colour bar (after scaling), e.g. "MPa".
    pub units: String,
    /// Factor applied to the data before display (e.g. 1e-6 for Pa → MPa).
    pub scale: f64,
    /// Colour map.
    pub colormap: ColorMap,
    /// Colour range in displayed units; `None` = min and max of the finite data.
    pub range: Option<(f64, f64)>,
    /// Picture size in pixels (width, height).
    pub size: (u32, u32),
}

impl FieldPicture {
    /// The style used for one of the stable cell variables (a generic style otherwise).
    pub fn for_variable(name: &str) -> Self {
        let (title, units, scale, colormap) = match name {
            "theta_g" => ("Gas volume fraction θg", "1", 1.0, ColorMap::Viridis),
            "pressure" => ("Pressure", "MPa", 1e-6, ColorMap::Viridis),
            "temperature_gas" => ("Gas temperature", "K", 1.0, ColorMap::Inferno),
            "temperature_solid" => ("Solid temperature", "K", 1.0, ColorMap::Inferno),
            "density_gas" => ("Gas density", "kg/m³", 1.0, ColorMap::Viridis),
            "density_solid" => ("Solid density", "kg/m³", 1.0, ColorMap::Viridis),
            "reaction_rate" => ("Reaction rate", "1/s", 1.0, ColorMap::Inferno),
            "velocity_gas_x" => ("Gas velocity, x", "m/s", 1.0, ColorMap::Viridis),
            "velocity_gas_y" => ("Gas velocity, y", "m/s", 1.0, ColorMap::Viridis),
            "velocity_solid_x" => ("Solid velocity, x", "m/s", 1.0, ColorMap::Viridis),
            "velocity_solid_y" => ("Solid velocity, y", "m/s", 1.0, ColorMap::Viridis),
            other => (other, "", 1.0, ColorMap::Viridis),
        };
        Self {
            title: title.to_owned(),
            units: units.to_owned(),
            scale,
            colormap,
            range: None,
            size: (820, 700),
        }
    }
}

/// What the dots of a particle picture are coloured by.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParticleColour {
    /// Particle temperature, K (colour range from the coolest to the hottest particle): shows
    /// the hot spot and the spreading reaction.
    Temperature,
    /// Particle mass, kg/m (colour range from 0 to the largest mass): shows burning; all
    /// particles have the same mass until the reaction consumes some.
    Mass,
}

/// Style of a particle picture.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticlePicture {
    /// Title before the time.
    pub title: String,
    /// What the dots are coloured by.
    pub colour_by: ParticleColour,
    /// Colour map.
    pub colormap: ColorMap,
    /// Colour range in SI units of `colour_by` (K or kg/m); `None` = from the data (see
    /// [`ParticleColour`]).
    pub range: Option<(f64, f64)>,
    /// At most this many arrows along each side of the domain (particles are binned on a
    /// square lattice and one arrow is drawn per occupied bin).
    pub arrows_per_side: usize,
    /// Picture size in pixels (width, height).
    pub size: (u32, u32),
}

impl Default for ParticlePicture {
    fn default() -> Self {
        Self {
            title: "Solid particles".to_owned(),
            colour_by: ParticleColour::Temperature,
            colormap: ColorMap::Inferno,
            range: None,
            arrows_per_side: 21,
            size: (820, 700),
        }
    }
}

/// Style of `history.png`.
#[derive(Clone, Debug, PartialEq)]
pub struct HistoryPicture {
    /// Overall title.
    pub title: String,
    /// The GO threshold as a fraction of the initial solid consumed (`1 −
    /// verdict.solid_fraction`, e.g. 0.02), drawn as a dashed line in the bottom panel, with
    /// its label; `None` draws none.
    pub go_threshold: Option<(f64, String)>,
    /// Picture size in pixels (width, height).
    pub size: (u32, u32),
}

impl Default for HistoryPicture {
    fn default() -> Self {
        Self {
            title: "Run history".to_owned(),
            go_threshold: Some((0.02, "GO threshold, 2 % consumed".to_owned())),
            size: (900, 800),
        }
    }
}

/// Time with a readable unit and 4 significant digits: `0 s`, `812.5 µs`, `10 ms`, `1.5 s`.
pub fn format_time(t: f64) -> String {
    let (v, unit) = if t == 0.0 || !t.is_finite() {
        (t, "s")
    } else if t.abs() < 1e-6 {
        (t * 1e9, "ns")
    } else if t.abs() < 1e-3 {
        (t * 1e6, "µs")
    } else if t.abs() < 1.0 {
        (t * 1e3, "ms")
    } else {
        (t, "s")
    };
    format!("{} {unit}", trim_number(v, 4))
}

const TITLE_SIZE: i32 = 26;
const LABEL_SIZE: i32 = 18;
const DESC_SIZE: i32 = 20;
const MARGIN: u32 = 16;
const X_LABEL_AREA: u32 = 56;
const Y_LABEL_AREA: u32 = 70;
const BAR_WIDTH: u32 = 170;

struct Layout<'a> {
    plot: DrawingArea<BitMapBackend<'a>, Shift>,
    bar: DrawingArea<BitMapBackend<'a>, Shift>,
    /// Margins (top, bottom) that align the colour bar with the plotting area.
    bar_top: u32,
    bar_bottom: u32,
}

/// Title on top, a plotting region whose plotting area has aspect `height / width` = `aspect`,
/// and a colour-bar region on the right aligned with it.
fn layout<'a>(
    root: &DrawingArea<BitMapBackend<'a>, Shift>,
    title: &str,
    aspect: f64,
) -> Result<Layout<'a>, String> {
    let body = root
        .titled(title, (FONT_FAMILY, TITLE_SIZE))
        .map_err(|e| e.to_string())?;
    let (bw, bh) = body.dim_in_pixel();
    let (region, bar) = body.split_horizontally(bw.saturating_sub(BAR_WIDTH));
    let (rw, rh) = region.dim_in_pixel();
    let avail_w = rw.saturating_sub(Y_LABEL_AREA + 2 * MARGIN).max(1) as f64;
    let avail_h = bh.min(rh).saturating_sub(X_LABEL_AREA + 2 * MARGIN).max(1) as f64;
    let (w, h) = if avail_h / avail_w > aspect {
        (avail_w, avail_w * aspect)
    } else {
        (avail_h / aspect, avail_h)
    };
    let extra_w = (avail_w - w).max(0.0) as u32;
    let extra_h = (avail_h - h).max(0.0) as u32;
    let (top, bottom) = (extra_h / 2, extra_h - extra_h / 2);
    let plot = region.margin(top, bottom, extra_w / 2, extra_w - extra_w / 2);
    Ok(Layout {
        plot,
        bar,
        bar_top: top + MARGIN,
        bar_bottom: bottom + MARGIN + X_LABEL_AREA,
    })
}

fn draw_colour_bar(
    bar: &DrawingArea<BitMapBackend<'_>, Shift>,
    top: u32,
    bottom: u32,
    colormap: ColorMap,
    (lo, hi): (f64, f64),
    label: &str,
) -> Result<(), String> {
    // 24 px left gap, a 28 px bar, tick labels and the rotated description to its right.
    let (w, _) = bar.dim_in_pixel();
    let area = bar.margin(top, bottom, 24, 18);
    let label_area = w.saturating_sub(24 + 18 + 28);
    let mut chart = ChartBuilder::on(&area)
        .set_label_area_size(LabelAreaPosition::Right, label_area)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .set_tick_mark_size(LabelAreaPosition::Right, 6)
        .y_labels(6)
        .y_label_formatter(&|v| tick_label(*v))
        .y_desc(label)
        .label_style((FONT_FAMILY, LABEL_SIZE))
        .axis_desc_style((FONT_FAMILY, DESC_SIZE))
        .draw()
        .map_err(|e| e.to_string())?;
    let n = 256;
    chart
        .draw_series((0..n).map(|k| {
            let a = lo + (hi - lo) * k as f64 / n as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / n as f64;
            let c = colormap.rgb((k as f64 + 0.5) / n as f64);
            Rectangle::new([(0.0, a), (1.0, b)], c.filled())
        }))
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(0.0, lo), (1.0, hi)],
            BLACK.stroke_width(1),
        )))
        .map_err(|e| e.to_string())?;
    Ok(())
}

fn colour_label(name: &str, units: &str) -> String {
    if units.is_empty() || units == "1" {
        name.to_owned()
    } else {
        format!("{name} ({units})")
    }
}

/// Draws a map of one cell field (`data[j * nx + i]`) at time `time` to `path` (PNG).
/// Non-finite cells are drawn light grey.
pub fn draw_field(
    path: &Path,
    grid: &GridGeometry,
    time: f64,
    data: &[f64],
    style: &FieldPicture,
) -> Result<(), PictureError> {
    let input = |message: String| PictureError::Input {
        path: path.to_path_buf(),
        message,
    };
    grid.validate().map_err(|e| input(e.to_string()))?;
    if data.len() != grid.n_cells() {
        return Err(input(format!(
            "{} values for a {}×{} grid",
            data.len(),
            grid.nx,
            grid.ny
        )));
    }
    draw_field_inner(path, grid, time, data, style).map_err(|message| PictureError::Plot {
        path: path.to_path_buf(),
        message,
    })
}

fn draw_field_inner(
    path: &Path,
    grid: &GridGeometry,
    time: f64,
    data: &[f64],
    style: &FieldPicture,
) -> Result<(), String> {
    ensure_font();
    let shown: Vec<f64> = data.iter().map(|v| v * style.scale).collect();
    let (lo, hi) = style
        .range
        .or_else(|| finite_range(shown.iter().copied()))
        .unwrap_or((0.0, 1.0));
    let (lo, hi) = widen(lo, hi);
    let [x0, x1, y0, y1] = grid.extent().map(|v| v * 1e3);

    let root = BitMapBackend::new(path, style.size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let title = format!("{}, t = {}", style.title, format_time(time));
    let l = layout(&root, &title, (y1 - y0) / (x1 - x0))?;
    let mut chart = ChartBuilder::on(&l.plot)
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    let (dx, dy) = (grid.dx * 1e3, grid.dy * 1e3);
    chart
        .draw_series((0..grid.ny).flat_map(|j| {
            let shown = &shown;
            (0..grid.nx).map(move |i| {
                let v = shown[j * grid.nx + i];
                let c = if v.is_finite() {
                    style.colormap.rgb((v - lo) / (hi - lo))
                } else {
                    RGBColor(200, 200, 200)
                };
                let (cx, cy) = (x0 + i as f64 * dx, y0 + j as f64 * dy);
                Rectangle::new([(cx, cy), (cx + dx, cy + dy)], c.filled())
            })
        }))
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (mm)")
        .y_desc("y (mm)")
        .x_label_formatter(&|v| trim_number(*v, 3))
        .y_label_formatter(&|v| trim_number(*v, 3))
        .label_style((FONT_FAMILY, LABEL_SIZE))
        .axis_desc_style((FONT_FAMILY, DESC_SIZE))
        .draw()
        .map_err(|e| e.to_string())?;
    let label = colour_label(&style.title, &style.units);
    draw_colour_bar(
        &l.bar,
        l.bar_top,
        l.bar_bottom,
        style.colormap,
        (lo, hi),
        &label,
    )?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws the field `name` of `snapshot` with [`FieldPicture::for_variable`]'s style.
pub fn draw_snapshot_field(
    path: &Path,
    snapshot: &FieldSnapshot<'_>,
    name: &str,
) -> Result<(), PictureError> {
    let field = snapshot.field(name).ok_or_else(|| PictureError::Input {
        path: path.to_path_buf(),
        message: format!("snapshot has no field `{name}`"),
    })?;
    draw_field(
        path,
        &snapshot.grid,
        snapshot.time,
        &field.data,
        &FieldPicture::for_variable(name),
    )
}

/// Draws the particles of `snapshot` in the domain of `grid` to `path` (PNG): one dot per
/// particle coloured by [`ParticlePicture::colour_by`], and velocity arrows (one per bin of a square lattice of at most
/// [`ParticlePicture::arrows_per_side`] bins per side, the longest arrow = one bin).
pub fn draw_particles(
    path: &Path,
    grid: &GridGeometry,
    snapshot: &ParticleSnapshot<'_>,
    style: &ParticlePicture,
) -> Result<(), PictureError> {
    let input = |message: String| PictureError::Input {
        path: path.to_path_buf(),
        message,
    };
    grid.validate().map_err(|e| input(e.to_string()))?;
    snapshot.validate().map_err(|e| input(e.to_string()))?;
    draw_particles_inner(path, grid, snapshot, style).map_err(|message| PictureError::Plot {
        path: path.to_path_buf(),
        message,
    })
}

fn draw_particles_inner(
    path: &Path,
    grid: &GridGeometry,
    p: &ParticleSnapshot<'_>,
    style: &ParticlePicture,
) -> Result<(), String> {
    ensure_font();
    let [x0, x1, y0, y1] = grid.extent().map(|v| v * 1e3);
    let (values, bar_scale, bar_label): (&[f64], f64, &str) = match style.colour_by {
        ParticleColour::Temperature => (&p.temperature, 1.0, "particle temperature (K)"),
        ParticleColour::Mass => (&p.mass, 1e3, "particle mass (g/m)"),
    };
    let (mlo, mhi) = style.range.unwrap_or_else(|| match style.colour_by {
        ParticleColour::Temperature => finite_range(values.iter().copied()).unwrap_or((0.0, 1.0)),
        ParticleColour::Mass => (
            0.0,
            finite_range(values.iter().copied()).map_or(1.0, |r| r.1),
        ),
    });
    let (mlo, mhi) = widen(mlo, mhi);

    let root = BitMapBackend::new(path, style.size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let title = format!("{}, t = {}", style.title, format_time(p.time));
    let l = layout(&root, &title, (y1 - y0) / (x1 - x0))?;
    let mut chart = ChartBuilder::on(&l.plot)
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (mm)")
        .y_desc("y (mm)")
        .x_label_formatter(&|v| trim_number(*v, 3))
        .y_label_formatter(&|v| trim_number(*v, 3))
        .label_style((FONT_FAMILY, LABEL_SIZE))
        .axis_desc_style((FONT_FAMILY, DESC_SIZE))
        .draw()
        .map_err(|e| e.to_string())?;

    // Dot radius: about a third of the mean particle spacing, in pixels.
    let (pw, _) = chart.plotting_area().dim_in_pixel();
    let px_per_mm = pw as f64 / (x1 - x0);
    let spacing_mm = if p.is_empty() {
        1.0
    } else {
        ((x1 - x0) * (y1 - y0) / p.len() as f64).sqrt()
    };
    let radius = (0.33 * spacing_mm * px_per_mm).clamp(1.0, 12.0).round() as i32;
    chart
        .draw_series((0..p.len()).map(|k| {
            let c = style.colormap.rgb((values[k] - mlo) / (mhi - mlo));
            Circle::new((p.x[k] * 1e3, p.y[k] * 1e3), radius, c.filled())
        }))
        .map_err(|e| e.to_string())?;

    // Arrows: the first particle of each bin represents it.
    let n_side = style.arrows_per_side.max(1);
    let bin = ((x1 - x0).max(y1 - y0)) / n_side as f64;
    let nbx = ((x1 - x0) / bin).ceil().max(1.0) as usize;
    let nby = ((y1 - y0) / bin).ceil().max(1.0) as usize;
    let mut rep: Vec<Option<usize>> = vec![None; nbx * nby];
    for k in 0..p.len() {
        let (x, y) = (p.x[k] * 1e3, p.y[k] * 1e3);
        if !(x.is_finite() && y.is_finite() && p.vx[k].is_finite() && p.vy[k].is_finite()) {
            continue;
        }
        let bx = (((x - x0) / bin).floor().max(0.0) as usize).min(nbx - 1);
        let by = (((y - y0) / bin).floor().max(0.0) as usize).min(nby - 1);
        rep[by * nbx + bx].get_or_insert(k);
    }
    let vmax = rep
        .iter()
        .flatten()
        .map(|&k| p.vx[k].hypot(p.vy[k]))
        .fold(0.0, f64::max);
    if vmax > 0.0 {
        let scale = 0.9 * bin / vmax; // mm per (m/s)
        let arrow_color = RGBColor(220, 30, 30);
        for &k in rep.iter().flatten() {
            let (x, y) = (p.x[k] * 1e3, p.y[k] * 1e3);
            let (u, v) = (p.vx[k] * scale, p.vy[k] * scale);
            let len = u.hypot(v);
            if len < 0.05 * bin {
                continue;
            }
            let tip = (x + u, y + v);
            let (dxn, dyn_) = (u / len, v / len);
            let head = 0.3 * len;
            let (c, s) = (0.9_f64, 0.436_f64); // cos, sin of ±25.8°
            let left = (
                tip.0 - head * (c * dxn - s * dyn_),
                tip.1 - head * (s * dxn + c * dyn_),
            );
            let right = (
                tip.0 - head * (c * dxn + s * dyn_),
                tip.1 - head * (-s * dxn + c * dyn_),
            );
            chart
                .draw_series([
                    PathElement::new(vec![(x, y), tip], arrow_color.stroke_width(2)),
                    PathElement::new(vec![left, tip, right], arrow_color.stroke_width(2)),
                ])
                .map_err(|e| e.to_string())?;
        }
    }

    // Right-hand side: colour bar above, arrow key below.
    let (_, bh) = l.bar.dim_in_pixel();
    let key_h = 70u32.min(bh / 3);
    let (bar_area, key_area) = l.bar.split_vertically(bh.saturating_sub(key_h));
    draw_colour_bar(
        &bar_area,
        l.bar_top,
        l.bar_bottom.saturating_sub(key_h),
        style.colormap,
        (mlo * bar_scale, mhi * bar_scale),
        bar_label,
    )?;
    let key = if vmax > 0.0 {
        format!("longest arrow: {} m/s", trim_number(vmax, 3))
    } else {
        "solid at rest".to_owned()
    };
    key_area
        .draw(&Text::new(
            key,
            (4, (key_h as i32 - LABEL_SIZE) / 2),
            (FONT_FAMILY, 15).into_font().color(&arrow_or_black(vmax)),
        ))
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

fn arrow_or_black(vmax: f64) -> RGBColor {
    if vmax > 0.0 {
        RGBColor(220, 30, 30)
    } else {
        BLACK
    }
}

/// Draws `history.png`: maximum gas and solid temperature against time (top panel) and the
/// solid mass lost, in % of the first row's (consumed by the reaction or gone through open
/// sides), against time with the GO threshold (bottom panel), time in ms. The bottom panel's
/// range always shows the threshold: the interesting part of a NO GO run lies below it.
pub fn draw_history(
    path: &Path,
    rows: &[HistoryRow],
    style: &HistoryPicture,
) -> Result<(), PictureError> {
    if rows.is_empty() {
        return Err(PictureError::Input {
            path: path.to_path_buf(),
            message: "no history rows to draw".to_owned(),
        });
    }
    draw_history_inner(path, rows, style).map_err(|message| PictureError::Plot {
        path: path.to_path_buf(),
        message,
    })
}

fn draw_history_inner(
    path: &Path,
    rows: &[HistoryRow],
    style: &HistoryPicture,
) -> Result<(), String> {
    ensure_font();
    let t: Vec<f64> = rows.iter().map(|r| r.time_s * 1e3).collect();
    let (t0, t1) = widen(
        finite_range(t.iter().copied())
            .map_or(0.0, |r| r.0)
            .min(0.0),
        finite_range(t.iter().copied()).map_or(1.0, |r| r.1),
    );
    let (tlo, thi) =
        finite_range(rows.iter().flat_map(|r| [r.max_tg_k, r.max_ts_k])).unwrap_or((0.0, 1.0));
    let pad = 0.05 * (thi - tlo);
    let (tlo, thi) = widen(tlo - pad, thi + pad);
    // Solid lost, % of the first row's solid mass.
    let m0 = rows[0].solid_mass_kg_per_m;
    let lost = |r: &HistoryRow| {
        if m0 > 0.0 {
            100.0 * (1.0 - r.solid_mass_kg_per_m / m0)
        } else {
            f64::NAN
        }
    };
    let threshold = style.go_threshold.as_ref().map(|(f, _)| 100.0 * f);
    let (_, lhi) = finite_range(rows.iter().map(lost)).unwrap_or((0.0, 1.0));
    let top_of = lhi.max(threshold.map_or(0.0, |t| 1.5 * t));
    let (mlo, mhi) = widen(0.0, top_of * 1.05);

    let root = BitMapBackend::new(path, style.size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let body = root
        .titled(&style.title, (FONT_FAMILY, TITLE_SIZE))
        .map_err(|e| e.to_string())?;
    let (_, h) = body.dim_in_pixel();
    let (top, bottom) = body.split_vertically(h * 55 / 100);

    let gas = RGBColor(200, 40, 30);
    let solid = RGBColor(30, 80, 200);
    let mut chart = ChartBuilder::on(&top)
        .margin(MARGIN)
        .margin_right(30)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA + 10)
        .build_cartesian_2d(t0..t1, tlo..thi)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .x_desc("time (ms)")
        .y_desc("max temperature (K)")
        .x_label_formatter(&|v| trim_number(*v, 3))
        .y_label_formatter(&|v| tick_label(*v))
        .label_style((FONT_FAMILY, LABEL_SIZE))
        .axis_desc_style((FONT_FAMILY, DESC_SIZE))
        .draw()
        .map_err(|e| e.to_string())?;
    let series = |f: fn(&HistoryRow) -> f64, scale: f64| {
        t.iter()
            .zip(rows)
            .map(move |(&ti, r)| (ti, f(r) * scale))
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .collect::<Vec<_>>()
    };
    chart
        .draw_series(std::iter::once(PathElement::new(
            series(|r| r.max_tg_k, 1.0),
            gas.stroke_width(2),
        )))
        .map_err(|e| e.to_string())?
        .label("max gas temperature")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], gas.stroke_width(2)));
    chart
        .draw_series(std::iter::once(PathElement::new(
            series(|r| r.max_ts_k, 1.0),
            solid.stroke_width(2),
        )))
        .map_err(|e| e.to_string())?
        .label("max solid temperature")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], solid.stroke_width(2)));
    draw_legend(&mut chart)?;

    let mut chart = ChartBuilder::on(&bottom)
        .margin(MARGIN)
        .margin_right(30)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA + 10)
        .build_cartesian_2d(t0..t1, mlo..mhi)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .x_desc("time (ms)")
        .y_desc("solid lost (% of initial)")
        .x_label_formatter(&|v| trim_number(*v, 3))
        .y_label_formatter(&|v| tick_label(*v))
        .label_style((FONT_FAMILY, LABEL_SIZE))
        .axis_desc_style((FONT_FAMILY, DESC_SIZE))
        .draw()
        .map_err(|e| e.to_string())?;
    let lost_series: Vec<(f64, f64)> = t
        .iter()
        .zip(rows)
        .map(|(&ti, r)| (ti, lost(r)))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    chart
        .draw_series(std::iter::once(PathElement::new(
            lost_series,
            BLACK.stroke_width(2),
        )))
        .map_err(|e| e.to_string())?
        .label("solid lost")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.stroke_width(2)));
    if let (Some(level), Some((_, label))) = (threshold, style.go_threshold.as_ref()) {
        let orange = RGBColor(230, 120, 0).stroke_width(2);
        chart
            .draw_series(std::iter::once(DashedPathElement::new(
                vec![(t0, level), (t1, level)],
                8,
                6,
                orange,
            )))
            .map_err(|e| e.to_string())?
            .label(label.clone())
            .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 4, orange));
    }
    draw_legend(&mut chart)?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// The legend box of a history panel, upper left.
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FONT_FAMILY, LABEL_SIZE))
        .draw()
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_formatting_picks_readable_units() {
        assert_eq!(format_time(0.0), "0 s");
        assert_eq!(format_time(1e-4), "100 µs");
        assert_eq!(format_time(0.01), "10 ms");
        assert_eq!(format_time(2.3456e-3), "2.346 ms");
        assert_eq!(format_time(1.5), "1.5 s");
        assert_eq!(format_time(5e-9), "5 ns");
    }

    #[test]
    fn tick_labels() {
        assert_eq!(tick_label(50.33), "50.33");
        assert_eq!(tick_label(0.0), "0");
        assert_eq!(tick_label(1.5e6), "1.50e6");
    }
}
