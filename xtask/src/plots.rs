//! The history picture of a critical-temperature study: every run's maximum solid
//! temperature and burnt fraction against time, GO runs in red, NO GO runs in blue, the two
//! runs of the final bracket drawn thick, the GO threshold dashed — what separates GO from
//! NO GO. Written by `cargo xtask critical-temp` beside its JSON report.

use crate::bisect::Verdict;
use crate::report::StudyReport;
use anyhow::Result;
use ignis::plotting::{draw_overlay, Curve, Overlay, Panel};
use plotters::style::RGBColor;
use std::path::Path;

/// Colour of GO runs.
pub const GO_COLOUR: RGBColor = RGBColor(205, 40, 30);
/// Colour of NO GO runs.
pub const NO_GO_COLOUR: RGBColor = RGBColor(30, 80, 200);
/// Size of the picture, px.
pub const HISTORIES_SIZE: (u32, u32) = (1100, 900);

/// What the picture holds, for the caller's message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HistoriesDrawn {
    /// GO runs drawn.
    pub go: usize,
    /// NO GO runs drawn.
    pub no_go: usize,
    /// GO and NO GO runs without a history (not drawn).
    pub without_history: usize,
    /// FAILED runs (never drawn).
    pub failed: usize,
}

/// Draws the history picture of `rep` at `path`. `case_name` goes into the title,
/// `threshold` is the burnt fraction of the GO criterion (`1 − verdict.solid_fraction`).
///
/// # Errors
/// If the picture cannot be drawn or written.
pub fn draw_study_histories(
    path: &Path,
    case_name: &str,
    threshold: f64,
    rep: &StudyReport,
) -> Result<HistoriesDrawn> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d)?;
    }
    let mut drawn = HistoriesDrawn {
        go: 0,
        no_go: 0,
        without_history: 0,
        failed: 0,
    };
    let mut thin = Vec::new();
    let mut bracket = Vec::new();
    let n_go = rep
        .runs
        .iter()
        .filter(|r| r.verdict == Verdict::Go && r.history.is_some())
        .count();
    let n_no_go = rep
        .runs
        .iter()
        .filter(|r| r.verdict == Verdict::NoGo && r.history.is_some())
        .count();
    for r in &rep.runs {
        let colour = match r.verdict {
            Verdict::Go => GO_COLOUR,
            Verdict::NoGo => NO_GO_COLOUR,
            Verdict::Failed => {
                drawn.failed += 1;
                continue;
            }
        };
        let Some(h) = &r.history else {
            drawn.without_history += 1;
            continue;
        };
        let t_ms: Vec<f64> = h.time_s.iter().map(|t| t * 1e3).collect();
        let panels = vec![
            t_ms.iter()
                .copied()
                .zip(h.max_ts_k.iter().copied())
                .collect(),
            t_ms.iter()
                .copied()
                .zip(h.burnt_fraction.iter().copied())
                .collect(),
        ];
        let in_bracket = (r.verdict == Verdict::Go && r.temperature_k == rep.go_k)
            || (r.verdict == Verdict::NoGo && r.temperature_k == rep.no_go_k);
        let first_of_kind = match r.verdict {
            Verdict::Go => drawn.go == 0,
            _ => drawn.no_go == 0,
        };
        match r.verdict {
            Verdict::Go => drawn.go += 1,
            _ => drawn.no_go += 1,
        }
        if in_bracket {
            let label = if r.verdict == Verdict::Go {
                format!("lowest GO, {:.2} K", r.temperature_k)
            } else {
                format!("highest NO GO below it, {:.2} K", r.temperature_k)
            };
            bracket.push(Curve {
                label: Some(label),
                color: colour,
                width: 4,
                panels,
            });
        } else {
            let label = first_of_kind.then(|| match r.verdict {
                Verdict::Go => format!("GO ({n_go} runs)"),
                _ => format!("NO GO ({n_no_go} runs)"),
            });
            thin.push(Curve {
                label,
                color: colour,
                width: 1,
                panels,
            });
        }
    }
    // The bracket's runs on top of the others.
    thin.extend(bracket);
    let mut title = format!(
        "{case_name}: Tc in [{:.2}, {:.2}] K, {} runs",
        rep.no_go_k,
        rep.go_k,
        rep.runs.len()
    );
    if drawn.failed + drawn.without_history > 0 {
        title.push_str(&format!(
            " ({} not drawn: {} FAILED, {} without history)",
            drawn.failed + drawn.without_history,
            drawn.failed,
            drawn.without_history
        ));
    }
    let overlay = Overlay {
        title,
        x_desc: "time (ms)".into(),
        size: HISTORIES_SIZE,
        panels: vec![
            Panel {
                y_desc: "max solid temperature (K)".into(),
                reference_lines: vec![],
            },
            Panel {
                y_desc: "burnt fraction (as the GO criterion counts it)".into(),
                reference_lines: vec![(threshold, format!("GO threshold {threshold:.3}"))],
            },
        ],
        legend_upper_left: false,
    };
    draw_overlay(path, &overlay, &thin).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(drawn)
}
