//! `ignis compare DIR... [--out FILE.png] [--var VAR,...]`: overlays the histories of
//! several runs in one picture.
//!
//! Each `DIR` is an output directory of `ignis run` (or `cargo xtask critical-temp --out`):
//! its `history.csv` gives the curves; `summary.json` (if the run finished), `case.ron` and
//! `overrides.json` give the legend entry, `<dir name>: <hot-spot temperature(s)> K,
//! <verdict>` (`unfinished` for a run without `summary.json`, `FAILED at … ms` for a numerical
//! failure). There is one panel per variable, stacked, against time in ms; each run has its
//! own colour. The variables are the columns of `history.csv` ([`HISTORY_VARIABLES`]) and
//! `burnt_fraction`, the fraction of the initial solid mass no longer in the domain,
//! `1 − m_s(t)/m_s(0)` (in a box with open sides it includes solid that left; the GO
//! criterion does not). When every run has the same `verdict.solid_fraction` `f` and this
//! is the criterion's quantity (`verdict.basis: total` and no solid leaving through open
//! sides, [`crate::case::Case::go_fraction_is_solid_lost`]), the `burnt_fraction` panel
//! shows the GO threshold `1 − f` as a dashed line.
//!
//! The picture is [`PICTURE_WIDTH`] px wide and [`PICTURE_TITLE_HEIGHT`] +
//! [`PICTURE_PANEL_HEIGHT`] px per variable high. A directory without `history.csv`, an
//! unreadable history or an unknown variable is bad input (exit 2).

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::laws_cmd::UsageError;
use crate::output::history::{read_history, HistoryRow};
use crate::output::summary::{read_summary, Verdict};
use crate::plotting::{draw_overlay, Curve, Overlay, Panel, PALETTE};
use crate::run::{files, load_case_str};

/// Width of the picture, px.
pub const PICTURE_WIDTH: u32 = 1000;
/// Height of the title band, px.
pub const PICTURE_TITLE_HEIGHT: u32 = 100;
/// Height of one panel, px.
pub const PICTURE_PANEL_HEIGHT: u32 = 330;

/// The variables `--var` accepts besides `burnt_fraction`: the numeric columns of
/// `history.csv` after `time_s`, with their descriptions.
pub const HISTORY_VARIABLES: [(&str, &str); 7] = [
    ("dt_s", "time step (s)"),
    ("max_tg_k", "max gas temperature (K)"),
    ("max_ts_k", "max solid temperature (K)"),
    ("solid_mass_kg_per_m", "solid mass (kg/m)"),
    ("gas_mass_kg_per_m", "gas mass (kg/m)"),
    ("gas_outflow_kg_per_m", "gas outflow (kg/m)"),
    ("energy_j_per_m", "energy (J/m)"),
];

/// `ignis compare DIR... [--out FILE.png] [--var VAR,...]`.
#[derive(Debug, Clone, clap::Args)]
pub struct CompareArgs {
    /// Run directories (written by `ignis run --out DIR`).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// The picture to write (PNG).
    #[arg(long, value_name = "FILE.png", default_value = "compare.png")]
    pub out: PathBuf,
    /// Variables to plot, one panel each, comma-separated: burnt_fraction or a history.csv
    /// column (dt_s, max_tg_k, max_ts_k, solid_mass_kg_per_m, gas_mass_kg_per_m,
    /// gas_outflow_kg_per_m, energy_j_per_m).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "VAR,...",
        default_value = "max_ts_k,burnt_fraction"
    )]
    pub var: Vec<String>,
}

/// One run directory, read.
struct RunDir {
    label: String,
    rows: Vec<HistoryRow>,
    solid0: f64,
    solid_fraction: Option<f64>,
}

fn usage(msg: String) -> anyhow::Error {
    anyhow::Error::new(UsageError(msg))
}

fn value(row: &HistoryRow, var: &str, solid0: f64) -> f64 {
    match var {
        "dt_s" => row.dt_s,
        "max_tg_k" => row.max_tg_k,
        "max_ts_k" => row.max_ts_k,
        "solid_mass_kg_per_m" => row.solid_mass_kg_per_m,
        "gas_mass_kg_per_m" => row.gas_mass_kg_per_m,
        "gas_outflow_kg_per_m" => row.gas_outflow_kg_per_m,
        "energy_j_per_m" => row.energy_j_per_m,
        // "burnt_fraction" (the only other name `check_vars` lets through).
        _ => 1.0 - row.solid_mass_kg_per_m / solid0,
    }
}

fn describe(var: &str) -> String {
    HISTORY_VARIABLES.iter().find(|v| v.0 == var).map_or_else(
        || "burnt fraction, 1 − m_s/m_s(0)".to_owned(),
        |v| v.1.to_owned(),
    )
}

fn check_vars(vars: &[String]) -> anyhow::Result<()> {
    if vars.is_empty() {
        return Err(usage("--var: give at least one variable".to_owned()));
    }
    for v in vars {
        if v != "burnt_fraction" && !HISTORY_VARIABLES.iter().any(|h| h.0 == v) {
            let valid: Vec<&str> = HISTORY_VARIABLES
                .iter()
                .map(|h| h.0)
                .chain(["burnt_fraction"])
                .collect();
            return Err(usage(format!(
                "--var: unknown variable `{v}`; valid: {}",
                valid.join(", ")
            )));
        }
    }
    Ok(())
}

fn read_run_dir(dir: &Path) -> anyhow::Result<RunDir> {
    let name = dir.display();
    if !dir.is_dir() {
        return Err(usage(format!(
            "{name}: not a directory (give run directories written by `ignis run --out DIR`)"
        )));
    }
    let history = dir.join(files::HISTORY);
    if !history.is_file() {
        return Err(usage(format!(
            "{name}: not an ignis run directory (no {}; give directories written by `ignis run --out DIR`)",
            files::HISTORY
        )));
    }
    let rows = read_history(&history).map_err(|e| usage(e.to_string()))?;
    if rows.is_empty() {
        return Err(usage(format!(
            "{}: no history rows yet (the run has not taken a step)",
            history.display()
        )));
    }
    let summary_path = dir.join(files::SUMMARY);
    let summary = if summary_path.is_file() {
        Some(read_summary(&summary_path).map_err(|e| usage(e.to_string()))?)
    } else {
        None
    };
    // The case as run (for the hot-spot temperature and the GO threshold); a directory
    // without a readable case still gets its curves.
    let case = std::fs::read_to_string(dir.join(files::CASE))
        .ok()
        .and_then(|source| {
            let overrides: Vec<String> = std::fs::read_to_string(dir.join(files::OVERRIDES))
                .ok()
                .and_then(|t| serde_json::from_str(&t).ok())
                .unwrap_or_default();
            let file = dir.join(files::CASE).display().to_string();
            load_case_str(&file, &source, &overrides).ok()
        });
    let dir_name = dir
        .file_name()
        .map_or_else(|| name.to_string(), |n| n.to_string_lossy().into_owned());
    let mut label = dir_name;
    if let Some(c) = &case {
        let temps: Vec<String> = c
            .case
            .hot_spots
            .iter()
            .map(|h| crate::plotting::trim_number(h.temperature, 6))
            .collect();
        if !temps.is_empty() {
            label.push_str(&format!(": {} K", temps.join(", ")));
        }
    }
    let verdict = match &summary {
        None => "unfinished".to_owned(),
        Some(s) => match (&s.failure, s.verdict) {
            (Some(f), _) => format!("FAILED at {:.3} ms", f.time_s * 1e3),
            (None, Verdict::Go) => "GO".to_owned(),
            (None, Verdict::NoGo) => "NO GO".to_owned(),
        },
    };
    label.push_str(&format!(", {verdict}"));
    let solid0 = summary
        .as_ref()
        .map(|s| s.solid_mass_initial_kg_per_m)
        .filter(|m| *m > 0.0)
        .unwrap_or(rows[0].solid_mass_kg_per_m);
    Ok(RunDir {
        label,
        rows,
        solid0,
        // The threshold applies to this panel's burnt fraction only when that is the
        // criterion's quantity (all the solid counted, none leaving through open sides).
        solid_fraction: case
            .filter(|c| c.case.go_fraction_is_solid_lost())
            .map(|c| c.case.verdict.solid_fraction),
    })
}

/// Runs `ignis compare`: writes the picture and prints its path.
///
/// # Errors
/// A [`UsageError`] (exit 2) for a directory that is not a run directory, an unreadable
/// history or summary, or an unknown variable; another error (exit 1) if the picture cannot
/// be written.
pub fn run(args: &CompareArgs) -> anyhow::Result<()> {
    check_vars(&args.var)?;
    let runs = args
        .dirs
        .iter()
        .map(|d| read_run_dir(d))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let threshold = {
        let f: Vec<Option<f64>> = runs.iter().map(|r| r.solid_fraction).collect();
        match f.first() {
            Some(Some(first)) if f.iter().all(|x| *x == Some(*first)) => Some(1.0 - first),
            _ => None,
        }
    };
    let panels: Vec<Panel> = args
        .var
        .iter()
        .map(|v| Panel {
            y_desc: describe(v),
            reference_lines: match (v.as_str(), threshold) {
                ("burnt_fraction", Some(th)) => {
                    vec![(th, format!("GO threshold ({:.3})", th))]
                }
                _ => vec![],
            },
        })
        .collect();
    let curves: Vec<Curve> = runs
        .iter()
        .enumerate()
        .map(|(k, r)| Curve {
            label: Some(r.label.clone()),
            color: PALETTE[k % PALETTE.len()],
            width: 2,
            panels: args
                .var
                .iter()
                .map(|v| {
                    r.rows
                        .iter()
                        .map(|row| (row.time_s * 1e3, value(row, v, r.solid0)))
                        .collect()
                })
                .collect(),
        })
        .collect();
    let overlay = Overlay {
        title: format!("{} runs compared", runs.len()),
        x_desc: "time (ms)".to_owned(),
        size: (
            PICTURE_WIDTH,
            PICTURE_TITLE_HEIGHT + PICTURE_PANEL_HEIGHT * args.var.len() as u32,
        ),
        panels,
        legend_upper_left: false,
    };
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    draw_overlay(&args.out, &overlay, &curves)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.out.display()))?;
    println!("wrote {}", args.out.display());
    Ok(())
}
