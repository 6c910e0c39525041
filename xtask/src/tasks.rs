//! The study tasks built on [`crate::study::critical_temperature`]: the paper's table,
//! grid convergence, sensitivity, local sweeps, gathering, and the benchmark summary.
//! Each writes its results into a marked section of a Markdown file under `docs/`, so
//! that re-running a task replaces its own section and leaves the rest alone.

use crate::report::StudyReport;
use crate::study::{self, StudySettings};
use crate::sweep::{self, Manifest, SweepRow};
use anyhow::{bail, Context, Result};
use ignis::output::summary::Summary;
use ignis::run::{execute, load_case, RunOptions};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Replaces the text between `<!-- begin:NAME -->` and `<!-- end:NAME -->` in `path`
/// (appending the marked section if it is not there; creating the file with `title`).
pub fn update_section(path: &Path, title: &str, name: &str, content: &str) -> Result<()> {
    let begin = format!("<!-- begin:{name} -->");
    let end = format!("<!-- end:{name} -->");
    let old = fs::read_to_string(path).unwrap_or_else(|_| format!("# {title}\n"));
    let block = format!("{begin}\n{}\n{end}", content.trim_end());
    let new = match (old.find(&begin), old.find(&end)) {
        (Some(b), Some(e)) if e > b => format!("{}{}{}", &old[..b], block, &old[e + end.len()..]),
        _ => format!("{}\n{}\n", old.trim_end(), block),
    };
    if let Some(dir) = path.parent() {
        fs::create_dir_all(dir)?;
    }
    fs::write(path, new).with_context(|| format!("writing {}", path.display()))
}

fn docs() -> PathBuf {
    study::repo_root().join("docs")
}

fn validation_md() -> PathBuf {
    docs().join("validation.md")
}

const VALIDATION_TITLE: &str = "Validation: critical temperatures against the paper";

fn machine() -> String {
    let cpu = fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    format!("{cpu}, {} cores", crate::study::cores())
}

fn today() -> String {
    ignis::output::now_iso8601()
}

/// The six paper cases: file, paper Tc where the paper gives it (docs/equations.md §8).
const PAPER_CASES: [(&str, Option<f64>); 6] = [
    ("hotspot-2pct.ron", Some(599.0)),
    ("hotspot-5pct.ron", Some(584.0)),
    ("plate-1spot-sliding.ron", None),
    ("plate-2spot-sliding.ron", None),
    ("plate-1spot-still.ron", None),
    ("plate-2spot-still.ron", None),
];

fn grid_label(case: &Path, overrides: &[String]) -> String {
    match load_case(case, overrides) {
        Ok(l) => format!("{}×{} cells", l.case.grid.nx, l.case.grid.ny),
        Err(_) => "?".into(),
    }
}

/// The wall time of a study: its elapsed seconds, and, when runs came from the cache, how
/// many and the wall time they took when they ran (so a re-generated table still shows
/// what the study cost), e.g. `0.1 (19 of 19 runs cached; 3960 s of run time)`.
fn wall_label(rep: &StudyReport) -> String {
    let cached: Vec<_> = rep.runs.iter().filter(|r| r.cached).collect();
    if cached.is_empty() {
        format!("{:.1}", rep.wall_time_s)
    } else {
        format!(
            "{:.1} ({} of {} runs cached; {:.0} s of run time)",
            rep.wall_time_s,
            cached.len(),
            rep.runs.len(),
            rep.runs.iter().map(|r| r.wall_time_s).sum::<f64>()
        )
    }
}

/// The FAILED runs of a study, e.g. `2 (1650, 1250 K)`, or `0`.
fn failed_label(rep: &StudyReport) -> String {
    let temps: Vec<String> = rep
        .runs
        .iter()
        .filter(|r| r.verdict == crate::bisect::Verdict::Failed)
        .map(|r| format!("{:.0}", r.temperature_k))
        .collect();
    if temps.is_empty() {
        "0".into()
    } else {
        format!("{} ({} K)", temps.len(), temps.join(", "))
    }
}

/// `cargo xtask paper`.
pub fn paper(settings: &StudySettings, pictures: bool) -> Result<()> {
    let started = Instant::now();
    let pool = study::pool(settings.search.jobs)?;
    let cases = study::repo_root().join("cases");
    let mut reports: Vec<(String, Option<f64>, StudyReport)> = Vec::new();
    // Cases whose study ended without a Tc: reported in the table, not fatal.
    let mut failed_cases: Vec<(String, String)> = Vec::new();
    for (file, paper_tc) in PAPER_CASES {
        let path = cases.join(file);
        println!("== {file}");
        let rep = match study::critical_temperature(&path, settings, &pool) {
            Ok(rep) => rep,
            Err(e) => {
                eprintln!("!!! {file}: no Tc: {e:#}");
                failed_cases.push((file.to_string(), format!("{e:#}")));
                continue;
            }
        };
        println!("{}", rep.closing_line());
        study::write_report(
            &study::xtask_dir()
                .join("reports")
                .join(format!("paper-{file}.json")),
            &rep,
        )?;
        reports.push((file.to_string(), paper_tc, rep));
    }
    let tc = |name: &str| reports.iter().find(|r| r.0 == name).map(|r| r.2.tc_k);
    let mut s = String::new();
    let _ = writeln!(s, "## The paper's cases (`cargo xtask paper`)\n");
    let _ = writeln!(
        s,
        "Measured {} on {} with `cargo xtask paper` (tolerance ±{} K, {} runs in parallel{}).\n",
        today(),
        machine(),
        settings.search.tol,
        settings.search.jobs,
        if settings.overrides.is_empty() {
            String::new()
        } else {
            format!(", overrides {:?}", settings.overrides)
        }
    );
    let _ = writeln!(s, "| case | our Tc (K) | paper Tc (K) | difference (K) | bracket (K) | grid | runs | failed runs | wall (s) |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for (file, paper_tc, rep) in &reports {
        let (p, d) = match paper_tc {
            Some(p) => (format!("{p:.0}"), format!("{:+.1}", rep.tc_k - p)),
            None => ("held out".into(), "—".into()),
        };
        let _ = writeln!(
            s,
            "| `{file}` | {:.1} | {p} | {d} | [{:.1}, {:.1}] | {} | {} | {} | {} |",
            rep.tc_k,
            rep.no_go_k,
            rep.go_k,
            grid_label(&cases.join(file), &settings.overrides),
            rep.runs.len(),
            failed_label(rep),
            wall_label(rep)
        );
    }
    for (file, why) in &failed_cases {
        let _ = writeln!(
            s,
            "| `{file}` | **no Tc** | | | | {} | | | |",
            grid_label(&cases.join(file), &settings.overrides)
        );
        let _ = writeln!(s, "\n`{file}`: {why}\n");
    }
    let anomalies: usize = reports.iter().map(|r| r.2.anomalies.len()).sum();
    if anomalies > 0 {
        let _ = writeln!(
            s,
            "\n**{anomalies} non-monotone GO/NO-GO pair(s) were found; see the JSON reports.**"
        );
    }
    let _ = writeln!(
        s,
        "\n### Qualitative findings (docs/equations.md §8.1, §8.2)\n"
    );
    let _ = writeln!(s, "| finding of the paper | expected | ours | agrees |");
    let _ = writeln!(s, "|---|---|---|---|");
    let checks = [
        (
            "more porous explosive is more sensitive (§8.1)",
            "Tc(5 %) < Tc(2 %)",
            tc("hotspot-5pct.ron"),
            tc("hotspot-2pct.ron"),
            "5 %",
            "2 %",
        ),
        (
            "with sliding, two hot spots are more sensitive than one (§8.2)",
            "Tc(2 spots, sliding) < Tc(1 spot, sliding)",
            tc("plate-2spot-sliding.ron"),
            tc("plate-1spot-sliding.ron"),
            "2 spots",
            "1 spot",
        ),
        (
            "without sliding the order reverses (§8.2)",
            "Tc(1 spot, still) < Tc(2 spots, still)",
            tc("plate-1spot-still.ron"),
            tc("plate-2spot-still.ron"),
            "1 spot",
            "2 spots",
        ),
    ];
    for (what, expected, a, b, la, lb) in checks {
        match (a, b) {
            (Some(a), Some(b)) => {
                let _ = writeln!(
                    s,
                    "| {what} | {expected} | {la}: {a:.1} K, {lb}: {b:.1} K | {} |",
                    if a < b { "yes" } else { "**no**" }
                );
            }
            _ => {
                let _ = writeln!(
                    s,
                    "| {what} | {expected} | a study ended without Tc | **not determined** |"
                );
            }
        }
    }
    if pictures {
        s.push_str(&paper_pictures(
            &reports
                .iter()
                .map(|r| {
                    // The lowest GO of the study and its ignition time.
                    let t_ig =
                        r.2.runs
                            .iter()
                            .find(|run| run.temperature_k == r.2.go_k)
                            .and_then(|run| run.ignition_time_s);
                    (r.0.clone(), r.2.tc_k, r.2.go_k, t_ig)
                })
                .collect::<Vec<_>>(),
        )?);
    }
    let _ = writeln!(
        s,
        "\nTotal wall time of `cargo xtask paper`: {:.0} s.",
        started.elapsed().as_secs_f64()
    );
    update_section(&validation_md(), VALIDATION_TITLE, "paper", &s)?;
    println!("wrote {}", validation_md().display());
    Ok(())
}

/// Runs GO cases with pictures at the paper's figure times and copies them to docs/img.
fn paper_pictures(tcs: &[(String, f64, f64, Option<f64>)]) -> Result<String> {
    let tc = |n: &str| tcs.iter().find(|t| t.0 == n).map(|t| t.1);
    let cases = study::repo_root().join("cases");
    let img = docs().join("img");
    fs::create_dir_all(&img)?;
    let mut s = String::from("\n### Pictures of GO cases\n\n");
    // Fig. 1: gas volume fraction sequence of the central hot spot just above Tc: the
    // study's lowest GO (the paper's Fig. 1 is a GO case just above Tc, with its long slow
    // phase; a run a few kelvin higher ignites at half the time), at the paper's times
    // and, when the study recorded it, just after the ignition.
    let Some(&(_, _, t1, t_ig)) = tcs.iter().find(|t| t.0 == "hotspot-2pct.ron") else {
        return Ok(s + "(no Tc for `hotspot-2pct`: no pictures)\n");
    };
    let mut fig1_times = vec![1e-4, 2e-3, 4e-3, 6e-3, 8e-3, 1e-2];
    // Fig. 2: the same run from the start of strong gas production (GO: 2 % of the solid
    // consumed) through the burn-through, at GO + FIG2_AFTER_GO; the run goes on to
    // FIG2_SPAN after GO.
    let fig2_times: Vec<f64> = t_ig
        .map(|t| FIG2_AFTER_GO.iter().map(|d| t + d).collect())
        .unwrap_or_default();
    if let Some(t_ig) = t_ig {
        // The first 0.05 ms mark after the ignition, if it is not one of the above.
        let t = ((t_ig / 5e-5).floor() + 1.0) * 5e-5;
        if t < 1e-2 && !fig1_times.iter().any(|&f| (f - t).abs() < 1e-9) {
            fig1_times.push(t);
            fig1_times.sort_by(f64::total_cmp);
        }
    }
    let mut all_times = fig1_times.clone();
    all_times.extend(&fig2_times);
    all_times.sort_by(f64::total_cmp);
    let end = t_ig.map_or(1e-2, |t| (t + FIG2_SPAN).max(1e-2));
    let (dir, run) = run_pictures(
        &cases.join("hotspot-2pct.ron"),
        t1,
        &all_times,
        &[format!("end_time={end:?}")],
        "paper-fig1",
    )?;
    let ignition = t_ig.map_or(String::new(), |t| format!(", GO at {:.2} ms", t * 1e3));
    let _ = writeln!(
        s,
        "Fig. 1 analogue — `hotspot-2pct` at {t1:.2} K (the study's lowest GO{ignition}), gas \
         volume fraction:\n"
    );
    for t in fig1_times {
        if let Some(p) = copy_picture(&dir, "theta_g", t, &img, "fig1")? {
            let ms = format!("{:.3}", t * 1e3);
            let ms = ms.trim_end_matches('0').trim_end_matches('.');
            let _ = write!(s, "![θg at {ms} ms]({p}) ");
        }
    }
    s.push('\n');
    if let Some(t_study) = t_ig {
        // The picture times follow the study's GO; the extra step breaks they add may move
        // this run's own GO a little, and the caption gives this run's.
        let _ = match run.ignition_time_s {
            Some(t_run) => writeln!(
                s,
                "\nFig. 2 analogue — the same run from GO (2 % of the solid consumed: strong \
                 gas production; at {:.3} ms in this run, {:.3} ms in the study) through the \
                 burn-through, gas volume fraction; {}:\n",
                t_run * 1e3,
                t_study * 1e3,
                burn_through(&run, t_run)
            ),
            None => writeln!(
                s,
                "\nFig. 2 analogue — the picture run did not reach GO (the study's GO at \
                 {:.3} ms); gas volume fraction:\n",
                t_study * 1e3
            ),
        };
        for t in &fig2_times {
            if let Some(p) = copy_picture(&dir, "theta_g", *t, &img, "fig2")? {
                let _ = write!(s, "![θg at {:.3} ms]({p}) ", t * 1e3);
            }
        }
        s.push('\n');
    }
    // Fig. 3: gas temperature of one vs two hot spots at 5 ms, same hot-spot temperature.
    let (Some(a), Some(b), Some(tc4)) = (
        tc("plate-1spot-sliding.ron"),
        tc("plate-2spot-sliding.ron"),
        tc("plate-2spot-still.ron"),
    ) else {
        return Ok(
            s + "\n(a sliding-plate study ended without Tc: no Fig. 3 and Fig. 4 analogues)\n"
        );
    };
    let t3 = (a.max(b) + 5.0).round();
    let _ = writeln!(s, "\nFig. 3 analogue — sliding plate, one vs two hot spots at {t3} K, gas temperature at 5 ms:\n");
    for case in ["plate-1spot-sliding.ron", "plate-2spot-sliding.ron"] {
        let tag = case.trim_end_matches(".ron");
        let (dir, _) = run_pictures(
            &cases.join(case),
            t3,
            &[5e-3],
            &[],
            &format!("paper-fig3-{tag}"),
        )?;
        if let Some(p) = copy_picture(&dir, "temperature_gas", 5e-3, &img, &format!("fig3-{tag}"))?
        {
            let _ = write!(s, "![{tag}]({p}) ");
        }
    }
    s.push('\n');
    // Fig. 4: particles by temperature with velocity arrows, two hot spots without sliding.
    let t4 = (tc4 + 5.0).round();
    let (dir, _) = run_pictures(
        &cases.join("plate-2spot-still.ron"),
        t4,
        &[5e-3],
        &[],
        "paper-fig4",
    )?;
    let _ = writeln!(s, "\nFig. 4 analogue — `plate-2spot-still` at {t4} K, particles coloured by temperature with velocity arrows at 5 ms:\n");
    if let Some(p) = copy_picture(&dir, "particles", 5e-3, &img, "fig4")? {
        let _ = writeln!(s, "![particles]({p})");
    }
    Ok(s)
}

/// Times after GO of the Fig. 2 analogue's pictures, s.
const FIG2_AFTER_GO: [f64; 8] = [0.0, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3];
/// How long after GO the Fig. 2 run goes on (picture runs do not stop at burn-out), s.
const FIG2_SPAN: f64 = 5.5e-3;

/// What a run past GO reached, for the Fig. 2 caption: burn-out or the end, the wave speed
/// and the peak pressure, or where it failed.
fn burn_through(s: &Summary, t_ig: f64) -> String {
    let consumed = 100.0 * (1.0 - s.solid_mass_final_kg_per_m / s.solid_mass_initial_kg_per_m);
    let mut out = match (&s.failure, s.burnout_time_s) {
        (Some(f), _) => format!(
            "the run FAILED at {:.3} ms, {:.3} ms after GO with {consumed:.1} % of the solid \
             consumed ({})",
            f.time_s * 1e3,
            (f.time_s - t_ig) * 1e3,
            f.message
        ),
        (None, Some(t)) => format!(
            "burn-out (99 % consumed) at {:.3} ms, {:.3} ms after GO",
            t * 1e3,
            (t - t_ig) * 1e3
        ),
        (None, None) => format!(
            "at the end, {:.3} ms, {consumed:.1} % of the solid consumed",
            s.t_end_s * 1e3
        ),
    };
    if let Some(w) = s.wave_speed_m_per_s {
        let _ = write!(out, "; apparent wave speed {w:.3} m/s");
    }
    if let (Some(p), Some([i, j]), Some(t)) = (
        s.max_pressure_pa,
        s.max_pressure_cell,
        s.max_pressure_time_s,
    ) {
        let _ = write!(
            out,
            "; peak pressure {:.1} MPa in cell ({i}, {j}) at {:.3} ms",
            p * 1e-6,
            t * 1e3
        );
    }
    out
}

/// Runs `case` at `temperature` past GO with pictures at `times` (and the `extra`
/// overrides) into a folder named by `tag`; returns the folder and the run's summary (that
/// of the state reached, with its `failure`, when the run failed).
fn run_pictures(
    case: &Path,
    temperature: f64,
    times: &[f64],
    extra: &[String],
    tag: &str,
) -> Result<(PathBuf, Summary)> {
    let dir = study::xtask_dir().join("pictures").join(tag);
    let times: Vec<String> = times.iter().map(|t| format!("{t:?}")).collect();
    let mut sets = vec![
        format!("hot_spots.temperature={temperature:?}"),
        format!("output.pictures=[{}]", times.join(",")),
        "verdict.stop_on_go=false".to_string(),
        // The figures are at fixed times, which a run that burnt out would not reach.
        "verdict.stop_on_burnout=false".to_string(),
    ];
    sets.extend_from_slice(extra);
    let loaded = load_case(case, &sets).map_err(|e| anyhow::anyhow!("{e}"))?;
    println!(
        "pictures: {} at {temperature} K -> {}",
        case.display(),
        dir.display()
    );
    let summary = match execute(
        &loaded,
        &RunOptions {
            out_dir: Some(dir.clone()),
            quiet: true,
            force: true,
            ..Default::default()
        },
    ) {
        Ok(o) => o.summary,
        // The violent phase after ignition may end in a numerical failure; the pictures
        // drawn before it are kept (the later ones are reported missing).
        Err(ignis::run::RunError::Numerical { summary, .. }) => {
            let why = summary.failure.as_ref().map_or("", |f| f.message.as_str());
            eprintln!(
                "warning: {}: numerical failure: {why}; pictures up to the failure kept",
                case.display()
            );
            *summary
        }
        Err(e) => bail!("{}: {e}", case.display()),
    };
    Ok((dir, summary))
}

/// Copies `<name>_<t>ms.png` from `dir` into `img` as `<tag>-<name>-<t>ms.png`; returns
/// the path relative to docs/.
fn copy_picture(dir: &Path, name: &str, t: f64, img: &Path, tag: &str) -> Result<Option<String>> {
    let file = format!("{name}_{:.4}ms.png", t * 1e3);
    let src = dir.join(&file);
    if !src.exists() {
        eprintln!(
            "warning: {} was not drawn (the run may have ended earlier)",
            src.display()
        );
        return Ok(None);
    }
    let dst = format!("{tag}-{file}");
    fs::copy(&src, img.join(&dst))?;
    Ok(Some(format!("img/{dst}")))
}

/// `cargo xtask convergence CASE`: Tc at 21², 42² and 84² cells (22, 43, 85 nodes).
///
/// The issue asks for 22², 44², 88² nodes. With 21 × 21 cells the central hot spot is
/// one cell of width L/21; with 43 or 87 cells no whole number of cells has that width,
/// while with 42 and 84 cells exactly 2 × 2 and 4 × 4 cells cover the same square. We
/// keep the heated area exact and the refinement ratio exactly 2, which Richardson
/// extrapolation needs.
/// `brackets` holds the (NO GO, GO) guesses of each factor's study.
pub fn convergence(
    case: &Path,
    factors: &[usize],
    brackets: &[(Option<f64>, Option<f64>)],
    settings: &StudySettings,
) -> Result<()> {
    if factors.is_empty() || factors.contains(&0) {
        bail!("--factors must be positive integers, e.g. 1,2,4");
    }
    if brackets.len() != factors.len() {
        bail!("one bracket per factor is needed");
    }
    let base = load_case(case, &settings.overrides).map_err(|e| anyhow::anyhow!("{e}"))?;
    let g = base.case.grid;
    let pool = study::pool(settings.search.jobs)?;
    let mut rows = Vec::new();
    for (&factor, &(lo, hi)) in factors.iter().zip(brackets) {
        let mut s = settings.clone();
        s.search.lo = lo;
        s.search.hi = hi;
        s.overrides.push(format!("grid.nx={}", g.nx * factor));
        s.overrides.push(format!("grid.ny={}", g.ny * factor));
        // Hot spots as physical rectangles covering exactly the original cells.
        for (k, _) in base.case.hot_spots.iter().enumerate() {
            let cells = base.case.hot_spot_cells(k);
            let (dx, dy) = (g.lx / g.nx as f64, g.ly / g.ny as f64);
            let (mut x0, mut y0, mut x1, mut y1) = (
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            );
            for c in cells {
                let (i, j) = (c % g.nx, c / g.nx);
                x0 = x0.min(i as f64 * dx);
                x1 = x1.max((i + 1) as f64 * dx);
                y0 = y0.min(j as f64 * dy);
                y1 = y1.max((j + 1) as f64 * dy);
            }
            s.overrides.push(format!(
                "hot_spots[{k}].region=Rect(x0: {x0:?}, y0: {y0:?}, x1: {x1:?}, y1: {y1:?})"
            ));
        }
        println!("== {} × {} cells", g.nx * factor, g.ny * factor);
        let rep = study::critical_temperature(case, &s, &pool)?;
        println!("{}", rep.closing_line());
        rows.push((g.nx * factor, g.ny * factor, rep));
    }
    let t: Vec<f64> = rows.iter().map(|r| r.2.tc_k).collect();
    let mut s = String::new();
    let name = case
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let _ = writeln!(
        s,
        "## Grid convergence of Tc: `{name}` (`cargo xtask convergence`)\n"
    );
    let _ = writeln!(s, "Measured {} on {}; tolerance ±{} K. Hot spots kept as the same physical squares (see `xtask/src/tasks.rs` for why 21/42/84 cells rather than 22/44/88 nodes).\n", today(), machine(), settings.search.tol);
    if !settings.overrides.is_empty() {
        let sets: Vec<String> = settings
            .overrides
            .iter()
            .map(|o| format!("`--set {o}`"))
            .collect();
        let _ = writeln!(s, "Settings on every grid: {}.\n", sets.join(", "));
    }
    let _ = writeln!(
        s,
        "| grid (cells) | Tc (K) | bracket (K) | runs | failed runs | wall (s) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for (nx, ny, rep) in &rows {
        let _ = writeln!(
            s,
            "| {nx}×{ny} | {:.2} | [{:.2}, {:.2}] | {} | {} | {} |",
            rep.tc_k,
            rep.no_go_k,
            rep.go_k,
            rep.runs.len(),
            failed_label(rep),
            wall_label(rep)
        );
    }
    let _ = writeln!(s);
    if t.len() < 3 {
        if t.len() == 2 {
            let _ = writeln!(
                s,
                "Difference {:+.2} K between the two grids; a third grid is needed for an \
                 observed order and a Richardson estimate (not run).",
                t[0] - t[1]
            );
        }
    } else {
        let (d1, d2) = (t[0] - t[1], t[1] - t[2]);
        if d1 * d2 > 0.0 && d2.abs() > 2.0 * settings.search.tol {
            let order = (d1 / d2).abs().log2();
            let rich = t[2] + (t[2] - t[1]) / (2f64.powf(order) - 1.0);
            let _ = writeln!(s, "Differences {d1:+.2} K and {d2:+.2} K: observed order p = log2(|d1/d2|) = {order:.2}; Richardson estimate Tc(h→0) = {rich:.1} K.");
        } else {
            let _ = writeln!(
                s,
                "Differences {d1:+.2} K and {d2:+.2} K: not monotone or within the bisection tolerance (±{} K), so no order or Richardson estimate can be given honestly.",
                settings.search.tol
            );
        }
    }
    update_section(
        &validation_md(),
        VALIDATION_TITLE,
        &format!("convergence:{name}"),
        &s,
    )?;
    println!("wrote {}", validation_md().display());
    Ok(())
}

/// The documented uncertain inputs (what `sensitivity` varies by default).
/// An entry `PATH=VALUE` is a discrete alternative (a choice, not a number): its row
/// compares Tc with the alternative against the base case.
pub const DEFAULT_SENSITIVITY_PARAMS: [&str; 13] = [
    "material.regime_temperature=Gas",
    "material.phi_normalization=Gas",
    "material.arrhenius_z",
    "material.activation_energy",
    "material.h_formation_solid",
    "material.pore_radius",
    "material.particle_diameter",
    "material.k_solid",
    "material.drag_scale",
    "material.nusselt_scale",
    "hot_spots.heating_time",
    "boundaries.reduced_coupling.factor",
    "verdict.solid_fraction",
];

/// The value at a dotted path of the case (first element of a sequence), from its JSON form.
fn value_at(case: &ignis::case::Case, path: &str) -> Option<f64> {
    let mut v = serde_json::to_value(case).ok()?;
    for step in path.split('.') {
        while let serde_json::Value::Array(a) = v {
            v = a.into_iter().next()?;
        }
        v = v.get(step)?.clone();
    }
    while let serde_json::Value::Array(a) = v {
        v = a.into_iter().next()?;
    }
    v.as_f64()
}

/// `cargo xtask sensitivity CASE [--param PATH]... [--rel R]`.
pub fn sensitivity(
    case: &Path,
    params: &[String],
    rel: f64,
    settings: &StudySettings,
) -> Result<()> {
    let base = load_case(case, &settings.overrides).map_err(|e| anyhow::anyhow!("{e}"))?;
    let params: Vec<String> = if params.is_empty() {
        DEFAULT_SENSITIVITY_PARAMS
            .iter()
            .filter(|p| p.contains('=') || value_at(&base.case, p).is_some())
            .map(|p| p.to_string())
            .collect()
    } else {
        params.to_vec()
    };
    let pool = study::pool(settings.search.jobs)?;
    println!("== base");
    let tc0 = study::critical_temperature(case, settings, &pool)?;
    println!("{}", tc0.closing_line());
    struct Row {
        param: String,
        value: f64,
        lo: f64,
        hi: f64,
        dtc: f64,
        elasticity: f64,
        runs: usize,
        /// Set when a study's bracket was left wide by FAILED runs inside it.
        note: String,
    }
    let note = |rep: &StudyReport| {
        let inside = rep
            .runs
            .iter()
            .filter(|r| {
                r.verdict == crate::bisect::Verdict::Failed
                    && r.temperature_k > rep.no_go_k
                    && r.temperature_k < rep.go_k
            })
            .count();
        if inside > 0 {
            format!(
                " — **not resolved**: bracket [{:.1}, {:.1}] K left wide by {inside} FAILED run(s)",
                rep.no_go_k, rep.go_k
            )
        } else {
            String::new()
        }
    };
    let mut rows = Vec::new();
    // Studies that ended without a Tc (e.g. every run above the highest NO GO failed):
    // listed below the table, not dropped silently.
    let mut no_tc: Vec<(String, String)> = Vec::new();
    for p in &params {
        if p.contains('=') {
            let mut s = settings.clone();
            s.overrides.push(p.clone());
            println!("== {p}");
            let rep = match study::critical_temperature(case, &s, &pool) {
                Ok(rep) => rep,
                Err(e) => {
                    eprintln!("!!! {p}: no Tc: {e:#}");
                    no_tc.push((p.clone(), format!("{e:#}")));
                    continue;
                }
            };
            println!("{}", rep.closing_line());
            rows.push(Row {
                param: p.clone(),
                value: f64::NAN,
                lo: tc0.tc_k,
                hi: rep.tc_k,
                dtc: f64::NAN,
                elasticity: f64::NAN,
                runs: rep.runs.len(),
                note: note(&rep),
            });
            continue;
        }
        let Some(v) = value_at(&base.case, p) else {
            bail!("{}: no numeric value at `{p}` in this case", case.display());
        };
        if v == 0.0 {
            bail!("{p} is 0 in this case: a relative change is meaningless");
        }
        let mut res = Vec::new();
        for sign in [-1.0, 1.0] {
            let mut s = settings.clone();
            let pv = v * (1.0 + sign * rel);
            s.overrides.push(format!("{p}={pv:?}"));
            println!("== {p} = {pv:e}");
            match study::critical_temperature(case, &s, &pool) {
                Ok(rep) => {
                    println!("{}", rep.closing_line());
                    res.push(rep);
                }
                Err(e) => {
                    eprintln!("!!! {p} = {pv:e}: no Tc: {e:#}");
                    no_tc.push((format!("{p}={pv:e}"), format!("{e:#}")));
                }
            }
        }
        if res.len() < 2 {
            continue;
        }
        let (lo, hi) = (res[0].tc_k, res[1].tc_k);
        let dtc = (hi - lo) / (2.0 * rel * v);
        rows.push(Row {
            param: p.clone(),
            value: v,
            lo,
            hi,
            dtc,
            elasticity: dtc * v / tc0.tc_k,
            runs: res[0].runs.len() + res[1].runs.len(),
            note: note(&res[0]) + &note(&res[1]),
        });
    }
    rows.sort_by(|a, b| (b.hi - b.lo).abs().total_cmp(&(a.hi - a.lo).abs()));
    let name = case
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem = name.trim_end_matches(".ron").to_string();
    let png = format!("img/tornado-{stem}.png");
    draw_tornado(
        &docs().join(&png),
        &format!("Tc sensitivity, {stem} (±{:.0} %)", rel * 100.0),
        tc0.tc_k,
        &rows
            .iter()
            .map(|r| (r.param.clone(), r.lo, r.hi))
            .collect::<Vec<_>>(),
    )?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "## Sensitivity of Tc: `{name}` (`cargo xtask sensitivity`)\n"
    );
    let _ = writeln!(
        s,
        "Measured {} on {}: each parameter changed by ±{:.0} % (central differences), tolerance ±{} K per study. Base Tc = {:.1} K. The bisection tolerance bounds the resolvable ΔTc: differences below ~{:.1} K are noise.\n",
        today(),
        machine(),
        rel * 100.0,
        settings.search.tol,
        tc0.tc_k,
        2.0 * settings.search.tol
    );
    let _ = writeln!(s, "| rank | parameter | base value | Tc at −{0:.0} % (K) | Tc at +{0:.0} % (K) | dTc/dparam | (p/Tc)·dTc/dp | runs |", rel * 100.0);
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for (k, r) in rows.iter().enumerate() {
        if r.value.is_nan() {
            let _ = writeln!(s, "| {} | `{}` (alternative) | base | {:.1} (base) | {:.1} (alternative){} | — | — | {} |", k + 1, r.param, r.lo, r.hi, r.note, r.runs);
        } else {
            let _ = writeln!(
                s,
                "| {} | `{}` | {:e} | {:.1} | {:.1}{} | {:.3e} | {:+.3} | {} |",
                k + 1,
                r.param,
                r.value,
                r.lo,
                r.hi,
                r.note,
                r.dtc,
                r.elasticity,
                r.runs
            );
        }
    }
    for (p, why) in &no_tc {
        let _ = writeln!(s, "\n**No Tc for `{p}`:** {why}");
    }
    let _ = writeln!(s, "\n![tornado]({png})");
    update_section(
        &validation_md(),
        VALIDATION_TITLE,
        &format!("sensitivity:{name}"),
        &s,
    )?;
    println!("wrote {}", validation_md().display());
    Ok(())
}

fn draw_tornado(path: &Path, title: &str, tc0: f64, rows: &[(String, f64, f64)]) -> Result<()> {
    ignis::plotting::ensure_font();
    if let Some(d) = path.parent() {
        fs::create_dir_all(d)?;
    }
    let font = ignis::plotting::FONT_FAMILY;
    let h = 120 + 40 * rows.len() as u32;
    let root = BitMapBackend::new(path, (1000, h.max(300))).into_drawing_area();
    root.fill(&WHITE)?;
    let span = rows
        .iter()
        .flat_map(|r| [(r.1 - tc0).abs(), (r.2 - tc0).abs()])
        .fold(1.0f64, f64::max)
        * 1.15;
    let n = rows.len().max(1);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (font, 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(330)
        .build_cartesian_2d((tc0 - span)..(tc0 + span), 0f64..n as f64)?;
    let labels: Vec<String> = rows.iter().map(|r| r.0.clone()).collect();
    chart
        .configure_mesh()
        .x_desc("Tc (K)")
        .y_labels(n)
        .y_label_formatter(&|y| {
            let k = (n as f64 - y - 0.5).round();
            if k >= 0.0 && (k as usize) < labels.len() && ((n as f64 - y - 0.5) - k).abs() < 1e-6 {
                labels[k as usize].clone()
            } else {
                String::new()
            }
        })
        .label_style((font, 16))
        .draw()?;
    for (k, (_, lo, hi)) in rows.iter().enumerate() {
        let y = n as f64 - k as f64 - 1.0;
        chart.draw_series([Rectangle::new(
            [(tc0.min(*lo), y + 0.15), (tc0.max(*lo), y + 0.85)],
            BLUE.mix(0.6).filled(),
        )])?;
        chart.draw_series([Rectangle::new(
            [(tc0.min(*hi), y + 0.15), (tc0.max(*hi), y + 0.85)],
            RED.mix(0.6).filled(),
        )])?;
    }
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(tc0, 0.0), (tc0, n as f64)],
        BLACK.stroke_width(2),
    )))?;
    root.present()?;
    Ok(())
}

/// A local sweep: one study per value, then the table and plot in `dir`.
pub fn sweep_local(dir: &Path, m: &Manifest, settings: &StudySettings) -> Result<()> {
    let pool = study::pool(settings.search.jobs)?;
    fs::create_dir_all(dir.join("reports"))?;
    fs::write(dir.join("manifest.json"), serde_json::to_string_pretty(m)?)?;
    for (k, v) in m.values.iter().enumerate() {
        let mut s = settings.clone();
        s.overrides.push(format!("{}={v}", m.param));
        println!("== {} = {v}", m.param);
        let rep = study::critical_temperature(&m.case, &s, &pool)?;
        println!("{}", rep.closing_line());
        study::write_report(&Manifest::report_path(dir, k), &rep)?;
    }
    gather(dir)
}

/// `cargo xtask gather DIR`: prints the table of the finished tasks and the progress line
/// (`k of N tasks finished, missing: …`), and writes `DIR/sweep.md` and, if a task has
/// finished, `DIR/sweep.png`. A partial sweep is not an error.
pub fn gather(dir: &Path) -> Result<()> {
    let (m, rows) = sweep::gather(dir).map_err(anyhow::Error::msg)?;
    let found = rows.iter().filter(|r| r.report.is_some()).count();
    let table = sweep::table(&m.param, &rows);
    let progress = sweep::progress(dir, &m.param, &rows);
    let png = dir.join("sweep.png");
    let drawn = found > 0 && draw_sweep(&png, &m.param, &rows)?;
    let picture = if drawn {
        "\n![Tc](sweep.png)\n"
    } else {
        let _ = fs::remove_file(&png);
        ""
    };
    let md = format!(
        "# Tc against `{}` ({})\n\n{progress}.\n\n{table}{picture}",
        m.param,
        m.case.display(),
    );
    fs::write(dir.join("sweep.md"), md)
        .with_context(|| format!("writing {}", dir.join("sweep.md").display()))?;
    print!("{table}");
    println!("{progress}");
    if drawn {
        println!(
            "wrote {} and {}",
            dir.join("sweep.md").display(),
            png.display()
        );
    } else {
        println!("wrote {}", dir.join("sweep.md").display());
    }
    Ok(())
}

/// Draws Tc against the swept value; `false` (nothing drawn) when no finished task has a
/// numeric value.
fn draw_sweep(path: &Path, param: &str, rows: &[SweepRow]) -> Result<bool> {
    ignis::plotting::ensure_font();
    let font = ignis::plotting::FONT_FAMILY;
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| Some((r.value.parse::<f64>().ok()?, r.report.as_ref()?.tc_k)))
        .collect();
    if pts.is_empty() {
        return Ok(false);
    }
    let (x0, x1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
        (a.0.min(p.0), a.1.max(p.0))
    });
    let (y0, y1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
        (a.0.min(p.1), a.1.max(p.1))
    });
    let (dx, dy) = (((x1 - x0) * 0.05).max(1e-12), ((y1 - y0) * 0.1).max(1.0));
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("Critical temperature against {param}"), (font, 24))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((x0 - dx)..(x1 + dx), (y0 - dy)..(y1 + dy))?;
    chart
        .configure_mesh()
        .x_desc(param)
        .y_desc("Tc (K)")
        .label_style((font, 16))
        .draw()?;
    chart.draw_series(std::iter::once(PathElement::new(
        pts.clone(),
        BLUE.stroke_width(2),
    )))?;
    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 5, BLUE.filled())))?;
    root.present()?;
    Ok(true)
}

/// `cargo xtask bench`: criterion benchmarks, then end-to-end timings, written into the
/// generated section of docs/performance.md.
pub fn bench(criterion: bool, fine: bool) -> Result<()> {
    let root = study::repo_root();
    // Only the estimates this run writes are reported (target/criterion keeps those of
    // benchmarks since renamed or removed); without criterion, the last ones of each.
    let started = criterion.then(std::time::SystemTime::now);
    if criterion {
        for (pkg, bench) in [("ignis-pic", "cycle"), ("ignis-solver", "step")] {
            println!("== cargo bench -p {pkg} --bench {bench}");
            let status = std::process::Command::new(
                std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()),
            )
            .current_dir(&root)
            .args([
                "bench",
                "-p",
                pkg,
                "--bench",
                bench,
                "--",
                "--warm-up-time",
                "1",
                "--measurement-time",
                "3",
            ])
            .status()
            .context("running cargo bench")?;
            if !status.success() {
                bail!("cargo bench -p {pkg} failed");
            }
        }
    }
    let mut s = String::new();
    let _ = writeln!(s, "## Generated by `cargo xtask bench`\n");
    let _ = writeln!(s, "Measured {} on {}.\n", today(), machine());
    let estimates = criterion_estimates(&root.join("target").join("criterion"), started);
    if !estimates.is_empty() {
        let _ = writeln!(s, "### Criterion benchmarks (median of the last run)\n");
        let _ = writeln!(s, "| benchmark | median |");
        let _ = writeln!(s, "|---|---|");
        for (id, ns) in &estimates {
            let _ = writeln!(s, "| `{id}` | {} |", human_ns(*ns));
        }
        let _ = writeln!(s);
    }
    // End-to-end: one hot-spot run to 10 ms (NO GO just below the paper's Tc, so the
    // whole 10 ms are simulated), then one full critical-temperature study.
    let case = root.join("cases").join("hotspot-2pct.ron");
    // One run of the case with `sets`, no output files: its outcome and wall time (s).
    let timed_run = |sets: &[&str]| -> Result<_> {
        let c = load_case(&case, sets).map_err(|e| anyhow::anyhow!("{e}"))?;
        let t0 = Instant::now();
        let out = execute(
            &c,
            &RunOptions {
                quiet: true,
                ..Default::default()
            },
        )
        .map_err(|e| anyhow::anyhow!("{e}"))?;
        Ok((out, t0.elapsed().as_secs_f64()))
    };
    let (out, single) = timed_run(&["hot_spots.temperature=560.0"])?;
    let _ = writeln!(s, "### End-to-end\n");
    let _ = writeln!(s, "| what | wall time | notes |");
    let _ = writeln!(s, "|---|---|---|");
    let _ = writeln!(
        s,
        "| one `hotspot-2pct` run, hot spot 560 K, no output files | {single:.2} s | {:?}, {} steps, t_end = {:.4} s, {:.2} µs/step |",
        out.summary.verdict,
        out.summary.steps,
        out.summary.t_end_s,
        single / out.summary.steps.max(1) as f64 * 1e6
    );
    if fine {
        // Fine grids: the first millisecond of the same run at 42² and 84², with the
        // solid's stress explicit (the default: Δt ∝ Δx² from the viscous limit) and with
        // its viscosity implicit (Δt ∝ Δx from the elastic CFL).
        for n in [42usize, 84] {
            for stress in ["explicit", "implicit_viscous"] {
                let sets = [
                    "hot_spots.temperature=560.0".to_string(),
                    format!("grid.nx={n}"),
                    format!("grid.ny={n}"),
                    "end_time=0.001".to_string(),
                    format!("numerics.solver.solid_stress={stress}"),
                ];
                let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
                println!("== {n}x{n}, solid_stress: {stress}, 1 ms");
                let (out, wall) = timed_run(&refs)?;
                let steps = out.summary.steps.max(1) as f64;
                let _ = writeln!(
                    s,
                    "| the same run on {n} × {n} cells to 1 ms, `solid_stress: {stress}` | {wall:.2} s | {} steps, mean Δt {:.3e} s, {:.2} ms/step, {:.2} µs per cell-step |",
                    out.summary.steps,
                    out.summary.t_end_s / steps,
                    wall / steps * 1e3,
                    wall / steps / (n * n) as f64 * 1e6
                );
            }
        }
    }
    let jobs = crate::study::cores();
    let settings = StudySettings {
        search: crate::bisect::SearchParams {
            tol: 0.5,
            jobs,
            ..Default::default()
        },
        overrides: vec![],
        use_cache: false,
        verbose: true,
        cache_dir: None,
        need_history: false,
    };
    let pool = study::pool(jobs)?;
    let rep = study::critical_temperature(&case, &settings, &pool)?;
    let _ = writeln!(
        s,
        "| `cargo xtask critical-temp cases/hotspot-2pct.ron` (automatic bracket, ±0.5 K, {jobs} jobs, no cache) | {:.1} s | {} |",
        rep.wall_time_s,
        rep.closing_line()
    );
    update_section(
        &root.join("docs").join("performance.md"),
        "Performance",
        "xtask-bench",
        &s,
    )?;
    println!("wrote docs/performance.md");
    Ok(())
}

/// Criterion's median estimates under `dir`, by benchmark id; with `since`, only those
/// written at or after it.
fn criterion_estimates(dir: &Path, since: Option<std::time::SystemTime>) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = fs::read_dir(&d) else { continue };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                if p.file_name().is_some_and(|n| n == "new") {
                    let est = p.join("estimates.json");
                    let bench = p.join("benchmark.json");
                    let fresh = since.is_none_or(|t0| {
                        fs::metadata(&est)
                            .and_then(|m| m.modified())
                            .is_ok_and(|m| m >= t0)
                    });
                    if !fresh {
                        continue;
                    }
                    if let (Ok(t), Ok(b)) = (fs::read_to_string(&est), fs::read_to_string(&bench)) {
                        let v: serde_json::Value = serde_json::from_str(&t).unwrap_or_default();
                        let b: serde_json::Value = serde_json::from_str(&b).unwrap_or_default();
                        if let (Some(ns), Some(id)) = (
                            v["median"]["point_estimate"].as_f64(),
                            b["full_id"].as_str(),
                        ) {
                            out.push((id.to_string(), ns));
                        }
                    }
                } else {
                    stack.push(p);
                }
            }
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

fn human_ns(ns: f64) -> String {
    if ns < 1e3 {
        format!("{ns:.1} ns")
    } else if ns < 1e6 {
        format!("{:.2} µs", ns / 1e3)
    } else if ns < 1e9 {
        format!("{:.2} ms", ns / 1e6)
    } else {
        format!("{:.2} s", ns / 1e9)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_are_replaced_not_duplicated() {
        let p = std::env::temp_dir().join(format!("ignis-xtask-section-{}.md", std::process::id()));
        let _ = fs::remove_file(&p);
        update_section(&p, "T", "a", "one").unwrap();
        update_section(&p, "T", "b", "two").unwrap();
        update_section(&p, "T", "a", "three").unwrap();
        let s = fs::read_to_string(&p).unwrap();
        assert!(s.starts_with("# T\n"));
        assert_eq!(s.matches("<!-- begin:a -->").count(), 1);
        assert!(s.contains("three") && !s.contains("one") && s.contains("two"));
        assert!(
            s.find("three").unwrap() < s.find("two").unwrap(),
            "section a keeps its place"
        );
        fs::remove_file(&p).unwrap();
    }

    #[test]
    fn stale_criterion_estimates_are_left_out() {
        use std::time::{Duration, SystemTime};
        let root = std::env::temp_dir().join(format!("ignis-xtask-crit-{}", std::process::id()));
        let _ = fs::remove_dir_all(&root);
        let write = |name: &str, ns: f64, age: Duration| {
            let d = root.join(name).join("new");
            fs::create_dir_all(&d).unwrap();
            let est = d.join("estimates.json");
            fs::write(&est, format!(r#"{{"median": {{"point_estimate": {ns}}}}}"#)).unwrap();
            fs::write(
                d.join("benchmark.json"),
                format!(r#"{{"full_id": "{name}"}}"#),
            )
            .unwrap();
            fs::File::options()
                .write(true)
                .open(&est)
                .unwrap()
                .set_modified(SystemTime::now() - age)
                .unwrap();
        };
        write("old", 1.0, Duration::from_secs(3600));
        write("fresh", 2.0, Duration::ZERO);
        let since = SystemTime::now() - Duration::from_secs(60);
        let all = criterion_estimates(&root, None);
        let recent = criterion_estimates(&root, Some(since));
        fs::remove_dir_all(&root).unwrap();
        assert_eq!(
            all,
            vec![("fresh".to_string(), 2.0), ("old".to_string(), 1.0)]
        );
        assert_eq!(recent, vec![("fresh".to_string(), 2.0)]);
    }

    #[test]
    fn human_units() {
        assert_eq!(human_ns(12.0), "12.0 ns");
        assert_eq!(human_ns(2.5e4), "25.00 µs");
        assert_eq!(human_ns(3.0e9), "3.00 s");
    }
}
