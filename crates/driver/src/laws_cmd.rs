//! `ignis laws`: every coupling law of ignis-laws at one state (a table, or JSON), a
//! tabulated sweep over temperature (CSV) and a picture of the laws (PNG).
//!
//! This module owns the command's arguments, their validation and the presentation; the
//! physics is [`ignis_laws::Material::evaluate`].
//!
//! # Sweep
//! `--sweep START:STOP:STEP` (kelvin) evaluates the laws at `T = START + i·STEP ≤ STOP`.
//! The columns without suffix are at **`Ts = Tg = T`** (so the A3 regime choice does not
//! matter and `R = R_A(T)`); the columns ending in `_hot_gas` are at **`Ts = --t-solid`,
//! `Tg = T`**: the pore-burning rate (16) of a solid at fixed temperature under hotter (or
//! colder) gas. θg, slip and pressure are the fixed values of the other options; the gas
//! density follows `Tg`, the solid density `Ts`. All values SI (see the table of
//! `ignis laws` without `--json` for units).

use std::fmt;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use clap::{Args, ValueEnum};
use ignis_laws::{Evaluation, Material, RegimeTemperature, State};

/// Bad input to a command (arguments, parameter file): the binary exits with code 2.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UsageError(pub String);

impl fmt::Display for UsageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

fn usage(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(UsageError(msg.into()))
}

/// Which temperature selects the regimes of the drag (17) and Nusselt (18) laws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RegimeArg {
    /// The solid temperature (the default of decision A3).
    Solid,
    /// The gas temperature.
    Gas,
}

/// Arguments of `ignis laws`.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Sweep columns: unsuffixed at Ts = Tg = T; `_hot_gas` at Ts = --t-solid, \
Tg = T. All quantities SI. Exit code 2 on bad arguments."
)]
pub struct LawsArgs {
    /// Solid temperature Ts, K (> 0).
    #[arg(
        long,
        value_name = "K",
        default_value_t = 300.0,
        allow_negative_numbers = true
    )]
    pub t_solid: f64,
    /// Gas temperature Tg, K (> 0).
    #[arg(
        long,
        value_name = "K",
        default_value_t = 300.0,
        allow_negative_numbers = true
    )]
    pub t_gas: f64,
    /// Gas volume fraction θg, in the open interval (0, 1).
    #[arg(
        long,
        value_name = "X",
        default_value_t = 0.02,
        allow_negative_numbers = true
    )]
    pub theta_g: f64,
    /// Slip velocity ug − us, m/s (its magnitude enters the laws).
    #[arg(
        long,
        value_name = "M_PER_S",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub slip: f64,
    /// Pressure p, Pa (> 0).
    #[arg(
        long,
        value_name = "PA",
        default_value_t = 50.33e6,
        allow_negative_numbers = true
    )]
    pub pressure: f64,
    /// Temperature selecting the regimes of (17) and (18); default: the material's
    /// `regime_temperature` (solid for PBX 9501).
    #[arg(long, value_enum)]
    pub regime_temperature: Option<RegimeArg>,
    /// RON file overriding material parameters, e.g. `(k_solid: 0.5, drag_scale: 0.1)`.
    #[arg(long, value_name = "FILE.ron")]
    pub material: Option<PathBuf>,
    /// Print one JSON object (SI units) instead of the table.
    #[arg(long, conflicts_with_all = ["sweep", "csv", "plot"])]
    pub json: bool,
    /// Temperature sweep START:STOP:STEP in K, e.g. 250:2500:10 (CSV to stdout unless
    /// --csv or --plot is given).
    #[arg(long, value_name = "START:STOP:STEP", allow_hyphen_values = true)]
    pub sweep: Option<String>,
    /// Write the sweep (default 250:2500:10) as CSV to FILE.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Draw Kgs, Nu and R of the sweep (default 250:2500:10) on log axes into FILE.png.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

/// The sweep used by `--csv`/`--plot` without `--sweep`, K.
pub const DEFAULT_SWEEP: Sweep = Sweep {
    start: 250.0,
    stop: 2500.0,
    step: 10.0,
};

/// Largest number of sweep points accepted.
pub const MAX_SWEEP_POINTS: usize = 1_000_000;

/// A temperature sweep `start:stop:step`, K.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sweep {
    /// First temperature, K (> 0).
    pub start: f64,
    /// Last temperature (included when reached), K (≥ start).
    pub stop: f64,
    /// Increment, K (> 0).
    pub step: f64,
}

impl Sweep {
    /// Parses `START:STOP:STEP`.
    ///
    /// # Errors
    /// A [`UsageError`] saying what is wrong and what would be valid.
    pub fn parse(spec: &str) -> Result<Self> {
        let parts: Vec<&str> = spec.split(':').collect();
        if parts.len() != 3 {
            return Err(usage(format!(
                "--sweep `{spec}`: expected START:STOP:STEP in kelvin, e.g. 250:2500:10"
            )));
        }
        let num = |name: &str, s: &str| -> Result<f64> {
            let v: f64 = s
                .trim()
                .parse()
                .map_err(|_| usage(format!("--sweep `{spec}`: {name} `{s}` is not a number")))?;
            if !v.is_finite() {
                return Err(usage(format!("--sweep `{spec}`: {name} must be finite")));
            }
            Ok(v)
        };
        let sweep = Sweep {
            start: num("START", parts[0])?,
            stop: num("STOP", parts[1])?,
            step: num("STEP", parts[2])?,
        };
        if sweep.start <= 0.0 {
            return Err(usage(format!(
                "--sweep `{spec}`: START must be a temperature > 0 K"
            )));
        }
        if sweep.stop < sweep.start {
            return Err(usage(format!("--sweep `{spec}`: STOP must be >= START")));
        }
        if sweep.step <= 0.0 {
            return Err(usage(format!("--sweep `{spec}`: STEP must be > 0")));
        }
        let n = sweep.count_f64();
        if n > MAX_SWEEP_POINTS as f64 {
            return Err(usage(format!(
                "--sweep `{spec}`: {n:.0} points, at most {MAX_SWEEP_POINTS} allowed"
            )));
        }
        Ok(sweep)
    }

    fn count_f64(&self) -> f64 {
        // A relative slack so that 250:2500:10 includes 2500 despite rounding.
        ((self.stop - self.start) / self.step * (1.0 + 1e-12)).floor() + 1.0
    }

    /// The temperatures of the sweep, K: `start + i·step` for `i = 0, 1, …` up to `stop`.
    pub fn temperatures(&self) -> Vec<f64> {
        let n = self.count_f64() as usize;
        (0..n).map(|i| self.start + i as f64 * self.step).collect()
    }
}

/// One row of the sweep: the laws at `Ts = Tg = T` and at `Ts = --t-solid`, `Tg = T`.
#[derive(Debug, Clone, Copy)]
pub struct SweepRow {
    /// The swept temperature, K.
    pub t: f64,
    /// Everything at `Ts = Tg = T`.
    pub equal: Evaluation,
    /// Everything at `Ts = --t-solid`, `Tg = T`.
    pub hot_gas: Evaluation,
}

/// Evaluates the sweep around `base` (its θg, slip, pressure and `t_solid`).
pub fn sweep_rows(material: &Material, base: &State, sweep: &Sweep) -> Vec<SweepRow> {
    sweep
        .temperatures()
        .into_iter()
        .map(|t| SweepRow {
            t,
            equal: material.evaluate(&State {
                t_solid: t,
                t_gas: t,
                ..*base
            }),
            hot_gas: material.evaluate(&State { t_gas: t, ..*base }),
        })
        .collect()
}

/// Runs `ignis laws`.
///
/// # Errors
/// [`UsageError`] for bad arguments or a bad material file (exit code 2); I/O and plotting
/// failures otherwise.
pub fn run(args: &LawsArgs) -> Result<()> {
    let material = load_material(args)?;
    let state = State {
        t_solid: args.t_solid,
        t_gas: args.t_gas,
        theta_g: args.theta_g,
        slip: args.slip,
        pressure: args.pressure,
    };
    state.validate().map_err(|e| usage(argument_message(&e)))?;
    if let Some(path) = &args.plot {
        let ok = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png"));
        if !ok {
            return Err(usage(format!(
                "--plot `{}`: the file name must end in .png",
                path.display()
            )));
        }
    }
    let sweep = match &args.sweep {
        Some(spec) => Some(Sweep::parse(spec)?),
        None if args.csv.is_some() || args.plot.is_some() => Some(DEFAULT_SWEEP),
        None => None,
    };

    let stdout = io::stdout();
    let mut out = stdout.lock();
    let Some(sweep) = sweep else {
        let eval = material.evaluate(&state);
        if args.json {
            serde_json::to_writer_pretty(&mut out, &eval)?;
            writeln!(out)?;
        } else {
            write_table(&mut out, &eval)?;
        }
        return Ok(());
    };

    let rows = sweep_rows(&material, &state, &sweep);
    match &args.csv {
        Some(path) => {
            let file = File::create(path)
                .with_context(|| format!("cannot create CSV file `{}`", path.display()))?;
            let mut w = BufWriter::new(file);
            write_csv(&mut w, &rows)?;
            w.flush()
                .with_context(|| format!("cannot write `{}`", path.display()))?;
        }
        None if args.plot.is_none() => write_csv(&mut out, &rows)?,
        None => {}
    }
    if let Some(path) = &args.plot {
        draw_plot(path, &rows, &state)?;
    }
    Ok(())
}

fn argument_message(e: &ignis_laws::LawError) -> String {
    match e {
        ignis_laws::LawError::InvalidState {
            field,
            value,
            expected,
        } => format!(
            "--{} = {value} is invalid: expected {expected}",
            field.replace('_', "-")
        ),
        other => other.to_string(),
    }
}

fn load_material(args: &LawsArgs) -> Result<Material> {
    let mut material = match &args.material {
        None => Material::default(),
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| {
                usage(format!(
                    "cannot read material file `{}`: {e}",
                    path.display()
                ))
            })?;
            ron::from_str::<Material>(&text)
                .map_err(|e| usage(format!("{}:{e}", path.display())))?
        }
    };
    if let Some(r) = args.regime_temperature {
        material.regime_temperature = match r {
            RegimeArg::Solid => RegimeTemperature::Solid,
            RegimeArg::Gas => RegimeTemperature::Gas,
        };
    }
    material.validate().map_err(|e| usage(e.to_string()))?;
    Ok(material)
}

/// Unit and meaning of every key of [`Evaluation`], in display order.
pub const TABLE: &[(&str, &str, &str)] = &[
    ("t_solid", "K", "solid temperature Ts"),
    ("t_gas", "K", "gas temperature Tg"),
    ("theta_g", "1", "gas volume fraction"),
    ("slip", "m/s", "slip velocity ug - us"),
    ("pressure", "Pa", "pressure"),
    (
        "regime_temperature",
        "K",
        "temperature selecting regimes of (17), (18) (A3)",
    ),
    ("rho_s", "kg/m^3", "solid density (11)"),
    ("rho_g", "kg/m^3", "gas density (12)"),
    ("drho_s_dp", "kg/(m^3 Pa)", "d rho_s / dp (11)"),
    ("drho_s_dt", "kg/(m^3 K)", "d rho_s / dT (11)"),
    ("drho_g_dp", "kg/(m^3 Pa)", "d rho_g / dp (12)"),
    ("drho_g_dt", "kg/(m^3 K)", "d rho_g / dT (12)"),
    ("bulk_modulus", "Pa", "solid bulk modulus B"),
    ("shear_modulus", "Pa", "solid shear modulus G"),
    ("elastic_wave_speed", "m/s", "solid longitudinal wave speed"),
    ("h_s", "J/kg", "solid specific enthalpy (10)"),
    ("h_g", "J/kg", "gas specific enthalpy (10)"),
    (
        "re_p",
        "1",
        "drag Reynolds number th_g rho_g |u| dp / mu_g (17)",
    ),
    (
        "re_p_nusselt",
        "1",
        "Nusselt Reynolds number rho_g |u| dp / mu_g (18)",
    ),
    ("drag_regime", "-", "regime of (17)"),
    ("k_gs", "kg/(m^3 s)", "drag coefficient Kgs (17)"),
    ("nusselt_regime", "-", "regime of (18)"),
    ("nusselt", "1", "Nusselt number (18)"),
    ("k_e", "W/(m^3 K)", "heat-exchange coefficient Ke (18)"),
    (
        "heat_exchange_to_solid",
        "W/m^3",
        "Ke th_s th_g (Tg - Ts), gained by solid",
    ),
    ("arrhenius_rate", "1/s", "Arrhenius rate R_A(Ts) (2)"),
    ("arrhenius_rate_gas", "1/s", "Arrhenius rate R_A(Tg) (2)"),
    (
        "thermal_diffusivity",
        "m^2/s",
        "solid thermal diffusivity Ds (A6)",
    ),
    ("combustion_wave_speed", "m/s", "sqrt(Ds R_A(Tg)) (13)"),
    ("front_thickness", "m", "front thickness w(Tg) (14)"),
    ("phi", "1", "composition correction phi (15)"),
    ("wave_speed_gas", "m/s", "u_c = phi sqrt(Ds R_A(Tg)) (15)"),
    ("wave_speed_solid", "m/s", "u_s = phi sqrt(Ds R_A(Ts)) (16)"),
    (
        "subgrid_rate",
        "1/s",
        "pore-burning term of (16), max(0, .) (A7)",
    ),
    ("reaction_rate", "1/s", "effective reaction rate R (16)"),
    (
        "mass_transfer_rate",
        "kg/(m^3 s)",
        "m_dot = th_s rho_s R (1)",
    ),
];

fn write_table(out: &mut impl Write, eval: &Evaluation) -> Result<()> {
    let value = serde_json::to_value(eval)?;
    writeln!(
        out,
        "ignis laws: PBX 9501 model laws at one state (SI units)\n"
    )?;
    writeln!(
        out,
        "{:<24} {:>16}  {:<13} meaning",
        "quantity", "value", "unit"
    )?;
    writeln!(out, "{}", "-".repeat(96))?;
    for (key, unit, meaning) in TABLE {
        let v = &value[*key];
        let shown = match v {
            serde_json::Value::Number(n) => {
                let x = n.as_f64().unwrap_or(f64::NAN);
                format!("{x:.6e}")
            }
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Null => "inf/NaN".to_string(),
            other => other.to_string(),
        };
        writeln!(out, "{key:<24} {shown:>16}  {unit:<13} {meaning}")?;
    }
    Ok(())
}

const CSV_EQUAL: &[&str] = &[
    "rho_s",
    "rho_g",
    "re_p",
    "drag_regime",
    "k_gs",
    "nusselt_regime",
    "nusselt",
    "k_e",
    "arrhenius_rate",
    "thermal_diffusivity",
    "combustion_wave_speed",
    "front_thickness",
    "phi",
    "reaction_rate",
];
const CSV_HOT_GAS: &[&str] = &[
    "t_solid",
    "phi",
    "wave_speed_gas",
    "wave_speed_solid",
    "subgrid_rate",
    "reaction_rate",
];

fn csv_field(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) => format!("{:e}", n.as_f64().unwrap_or(f64::NAN)),
        serde_json::Value::String(s) => s.clone(),
        _ => String::new(),
    }
}

fn write_csv(out: &mut impl Write, rows: &[SweepRow]) -> Result<()> {
    let mut header = vec!["temperature".to_string()];
    header.extend(CSV_EQUAL.iter().map(|k| k.to_string()));
    header.extend(CSV_HOT_GAS.iter().map(|k| format!("{k}_hot_gas")));
    writeln!(out, "{}", header.join(","))?;
    for row in rows {
        let eq = serde_json::to_value(row.equal)?;
        let hot = serde_json::to_value(row.hot_gas)?;
        let mut fields = vec![format!("{:e}", row.t)];
        fields.extend(CSV_EQUAL.iter().map(|k| csv_field(&eq[*k])));
        fields.extend(CSV_HOT_GAS.iter().map(|k| csv_field(&hot[*k])));
        writeln!(out, "{}", fields.join(","))?;
    }
    Ok(())
}

/// A log-axis range `[10^⌊log min⌋, 10^⌈log max⌉]` covering the positive finite values.
fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (1e-1, 1e1);
    }
    let lo = 10f64.powf(lo.log10().floor());
    let mut hi = 10f64.powf(hi.log10().ceil());
    if hi <= lo {
        hi = lo * 10.0;
    }
    (lo, hi)
}

fn draw_plot(path: &Path, rows: &[SweepRow], base: &State) -> Result<()> {
    use plotters::prelude::*;
    crate::plotting::ensure_font();
    let font = crate::plotting::FONT_FAMILY;
    let err = |e: &dyn fmt::Display| anyhow!("cannot draw `{}`: {e}", path.display());

    let root = BitMapBackend::new(path, (1000, 1300)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (title_area, body) = root.split_vertically(60);
    title_area
        .titled(
            &format!(
                "PBX 9501 coupling laws: θg = {}, |ug − us| = {} m/s, p = {} MPa",
                base.theta_g,
                base.slip.abs(),
                base.pressure / 1e6
            ),
            (font, 24),
        )
        .map_err(|e| err(&e))?;
    let panels = body.split_evenly((3, 1));
    let t0 = rows.first().map_or(250.0, |r| r.t);
    let t1 = rows.last().map_or(2500.0, |r| r.t).max(t0 + 1e-9);

    type Series<'a> = (&'a str, Vec<(f64, f64)>, RGBColor);
    let kgs: Vec<Series> = vec![(
        "Kgs (17), Ts = Tg = T",
        rows.iter().map(|r| (r.t, r.equal.k_gs)).collect(),
        BLUE,
    )];
    let nu: Vec<Series> = vec![(
        "Nu (18), Ts = Tg = T",
        rows.iter().map(|r| (r.t, r.equal.nusselt)).collect(),
        RED,
    )];
    let rate: Vec<Series> = vec![
        (
            "R (16) = R_A(T), Ts = Tg = T",
            rows.iter().map(|r| (r.t, r.equal.reaction_rate)).collect(),
            BLACK,
        ),
        (
            "R (16), Ts = --t-solid, Tg = T (pore burning)",
            rows.iter()
                .map(|r| (r.t, r.hot_gas.reaction_rate))
                .collect(),
            RGBColor(0, 150, 0),
        ),
    ];
    let solid_t = format!(" (--t-solid = {} K)", base.t_solid);
    let specs: [(&str, &str, &Vec<Series>); 3] = [
        ("drag coefficient Kgs", "Kgs (kg m⁻³ s⁻¹)", &kgs),
        ("Nusselt number", "Nu", &nu),
        ("reaction rate R", "R (1/s)", &rate),
    ];
    for (i, (area, (caption, y_desc, series))) in panels.iter().zip(specs).enumerate() {
        let (lo, hi) = log_range(series.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
        let caption = if i == 2 {
            format!("{caption}{solid_t}")
        } else {
            caption.to_string()
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (font, 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(90)
            .build_cartesian_2d(t0..t1, (lo..hi).log_scale())
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("temperature T (K)")
            .y_desc(y_desc.to_string())
            .label_style((font, 15))
            .axis_desc_style((font, 17))
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(|e| err(&e))?;
        for (label, points, color) in series.iter() {
            let color = *color;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    points
                        .iter()
                        .copied()
                        .filter(|p| p.1 > 0.0 && p.1.is_finite())
                        .collect::<Vec<_>>(),
                    color.stroke_width(2),
                )))
                .map_err(|e| err(&e))?
                .label(*label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(if i == 2 {
                SeriesLabelPosition::LowerRight
            } else {
                SeriesLabelPosition::UpperRight
            })
            .label_font((font, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_parsing() {
        let s = Sweep::parse("250:2500:10").unwrap();
        let t = s.temperatures();
        assert_eq!(t.len(), 226);
        assert_eq!(t[0], 250.0);
        assert_eq!(*t.last().unwrap(), 2500.0);
        assert_eq!(
            Sweep::parse("300:300:1").unwrap().temperatures(),
            vec![300.0]
        );
        assert_eq!(Sweep::parse("0.5:1.0:0.1").unwrap().temperatures().len(), 6);
        for bad in [
            "",
            "250",
            "250:2500",
            "a:2500:10",
            "250:2500:0",
            "250:2500:-1",
            "2500:250:10",
            "0:100:1",
            "-5:100:1",
            "250:inf:10",
            "nan:300:1",
            "1:1e9:1e-3",
            "1:2:3:4",
        ] {
            let e = Sweep::parse(bad).expect_err(bad);
            assert!(e.downcast_ref::<UsageError>().is_some(), "{bad}");
        }
    }

    #[test]
    fn table_covers_every_evaluation_key() {
        let v = serde_json::to_value(Material::default().evaluate(&State::default())).unwrap();
        let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
        for k in &keys {
            assert!(
                TABLE.iter().any(|r| r.0 == k.as_str()),
                "{k} has no table row"
            );
        }
        assert_eq!(keys.len(), TABLE.len());
    }

    #[test]
    fn log_range_brackets() {
        assert_eq!(log_range([3.0, 450.0].into_iter()), (1.0, 1000.0));
        assert_eq!(log_range([2.0, 2.0].into_iter()), (1.0, 10.0));
        assert_eq!(log_range([0.0, f64::NAN].into_iter()), (0.1, 10.0));
    }
}
