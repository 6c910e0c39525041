//! `cargo xtask robustness`: a seeded random set of runs through the violent phase.
//!
//! Each run draws (from a SplitMix64 stream of the seed, so a seed always gives the same
//! runs): one of the base cases (the central hot spot with pressure sides, the sliding
//! plate and the still plate with walls), the hot-spot temperature uniformly in
//! `[t_min, t_max]`, the initial gas fraction θg0 uniformly in `[0.01, 0.10]`, the grid
//! `n × n` with `n` uniform in `11..=42`, the hot spot's size (a square of 1 to 3 cells of
//! that grid) and its position (the centre moved by up to a quarter of the domain along
//! each axis from the case's own; a hot spot on a wall, as in the plate cases, stays on the
//! wall). Every run goes past GO (`verdict.stop_on_go = false`) to burn-out (99 % of the
//! solid consumed), `end_time` or a numerical failure, without output files. One line per run, then a summary; the runs
//! are also written to a JSON report.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use ignis::output::summary::Verdict as RunVerdict;
use ignis::run::{execute, load_case, RunBalance, RunError, RunOptions};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The base cases, relative to the repository root, and what their boundaries are.
pub const BASE_CASES: [(&str, &str); 3] = [
    ("cases/hotspot-2pct.ron", "pressure sides"),
    ("cases/plate-1spot-sliding.ron", "walls, sliding top"),
    ("cases/plate-1spot-still.ron", "walls"),
];

/// Settings of a study.
#[derive(Debug, Clone)]
pub struct RobustnessSettings {
    /// Number of runs.
    pub runs: usize,
    /// Seed of the draws.
    pub seed: u64,
    /// Range of the hot-spot temperature, K.
    pub t_min: f64,
    /// Upper end of the hot-spot temperature, K.
    pub t_max: f64,
    /// End time of every run, s.
    pub end_time: f64,
    /// Runs in parallel.
    pub jobs: usize,
    /// Extra overrides for every run (applied after the drawn ones).
    pub overrides: Vec<String>,
}

/// The drawn parameters of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Draw {
    /// Index of the run.
    pub index: usize,
    /// The base case file.
    pub case: String,
    /// Hot-spot temperature, K.
    pub temperature_k: f64,
    /// Initial gas fraction.
    pub theta_g: f64,
    /// Cells per direction.
    pub n: usize,
    /// Hot-spot centre, m.
    pub centre: [f64; 2],
    /// Hot-spot side, m.
    pub size: f64,
}

/// What one run gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustnessRun {
    /// The drawn parameters.
    pub draw: Draw,
    /// `GO`, `NO_GO` or `FAILED`.
    pub verdict: String,
    /// Time of GO, s.
    pub ignition_time_s: Option<f64>,
    /// Time the run ended, s.
    pub t_end_s: f64,
    /// `burn-out`, `end_time`, or the failure's message.
    pub end: String,
    /// Relative mass balance error of the summary.
    pub mass_balance_error: f64,
    /// Energy imbalance over the heat released by the reaction (over the absolute
    /// imbalance if nothing burnt: then the value is that of `energy_imbalance_j_per_m`).
    pub energy_imbalance_rel: f64,
    /// Energy imbalance, J/m.
    pub energy_imbalance_j_per_m: f64,
    /// Smallest accepted Δt, s.
    pub min_dt_s: f64,
    /// Wall time, s.
    pub wall_time_s: f64,
}

/// SplitMix64: a small, well-mixed generator whose stream depends only on the seed.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// Uniform integer in `lo..=hi`.
    fn integer(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }
}

/// The draws of a study (deterministic in `settings.seed`). `root` is the repository root,
/// for reading the base cases' domains and hot spots.
pub fn draws(root: &Path, settings: &RobustnessSettings) -> Result<Vec<Draw>> {
    let mut bases = Vec::new();
    for (file, _) in BASE_CASES {
        let loaded =
            load_case::<&str>(&root.join(file), &[]).map_err(|e| anyhow::anyhow!("{e}"))?;
        let c = &loaded.case;
        let spot = c
            .hot_spots
            .first()
            .and_then(|h| h.region.rectangle())
            .with_context(|| format!("{file}: the first hot spot is not given in metres"))?;
        bases.push((file, c.grid.lx, c.grid.ly, spot));
    }
    let mut rng = SplitMix64(settings.seed);
    let mut out = Vec::with_capacity(settings.runs);
    for index in 0..settings.runs {
        let (file, lx, ly, (x0, y0, x1, y1)) = bases[rng.integer(0, bases.len() - 1)];
        let temperature_k = rng.uniform(settings.t_min, settings.t_max);
        let theta_g = rng.uniform(0.01, 0.10);
        let n = rng.integer(11, 42);
        let h = (lx / n as f64).max(ly / n as f64);
        // A square of 1 to 3 cells (a side of at least one cell holds a cell centre).
        let size = h * rng.uniform(1.0, 3.0);
        let half = 0.5 * size;
        let place = |rng: &mut SplitMix64, lo: f64, hi: f64, l: f64| {
            let on_wall_lo = lo <= 1e-12 * l;
            let on_wall_hi = hi >= l * (1.0 - 1e-12);
            if on_wall_lo {
                half
            } else if on_wall_hi {
                l - half
            } else {
                let c = 0.5 * (lo + hi) + rng.uniform(-0.25, 0.25) * l;
                c.clamp(half, l - half)
            }
        };
        let cx = place(&mut rng, x0, x1, lx);
        let cy = place(&mut rng, y0, y1, ly);
        out.push(Draw {
            index,
            case: file.to_owned(),
            temperature_k,
            theta_g,
            n,
            centre: [cx, cy],
            size,
        });
    }
    Ok(out)
}

/// The overrides of a draw (before the study's own).
pub fn overrides(d: &Draw, end_time: f64) -> Vec<String> {
    vec![
        format!("grid.nx={}", d.n),
        format!("grid.ny={}", d.n),
        format!("initial.theta_g={:?}", d.theta_g),
        format!("hot_spots.temperature={:?}", d.temperature_k),
        format!(
            "hot_spots[0].region=Box(centre: ({:?}, {:?}), size: ({:?}, {:?}))",
            d.centre[0], d.centre[1], d.size, d.size
        ),
        "verdict.stop_on_go=false".to_owned(),
        format!("end_time={end_time:?}"),
    ]
}

/// Runs one draw.
fn run_draw(root: &Path, d: &Draw, settings: &RobustnessSettings) -> Result<RobustnessRun> {
    let mut sets = overrides(d, settings.end_time);
    sets.extend(settings.overrides.iter().cloned());
    let loaded = load_case(&root.join(&d.case), &sets)
        .map_err(|e| anyhow::anyhow!("run {}: {e}", d.index))?;
    let started = Instant::now();
    let opts = RunOptions {
        quiet: true,
        ..RunOptions::default()
    };
    let (summary, balance, verdict, end) = match execute(&loaded, &opts) {
        Ok(o) => {
            let v = match o.summary.verdict {
                RunVerdict::Go => "GO",
                RunVerdict::NoGo => "NO_GO",
            };
            let end = if o.summary.burnout_time_s.is_some() {
                "burn-out"
            } else {
                "end_time"
            };
            (o.summary, o.balance, v.to_owned(), end.to_owned())
        }
        Err(e) => {
            let message = e.to_string();
            let RunError::Numerical { summary, balance } = e else {
                return Err(anyhow::anyhow!("run {}: {message}", d.index));
            };
            (*summary, balance, "FAILED".to_owned(), message)
        }
    };
    Ok(RobustnessRun {
        draw: d.clone(),
        verdict,
        ignition_time_s: summary.ignition_time_s,
        t_end_s: summary.t_end_s,
        end,
        mass_balance_error: summary.mass_balance_error,
        energy_imbalance_rel: relative_imbalance(&balance),
        energy_imbalance_j_per_m: balance.energy_imbalance_j_per_m,
        min_dt_s: balance.min_dt_s,
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}

/// `|imbalance| / heat released`, or `|imbalance|` itself when nothing burnt.
fn relative_imbalance(b: &RunBalance) -> f64 {
    let e = b.energy_imbalance_j_per_m.abs();
    if b.heat_released_j_per_m > 0.0 {
        e / b.heat_released_j_per_m
    } else {
        e
    }
}

/// One line of the table.
pub fn line(r: &RobustnessRun) -> String {
    let d = &r.draw;
    let name = Path::new(&d.case)
        .file_stem()
        .map_or_else(|| d.case.clone(), |s| s.to_string_lossy().into_owned());
    let go = r
        .ignition_time_s
        .map_or_else(|| "-".to_owned(), |t| format!("{:.3} ms", 1e3 * t));
    format!(
        "#{:<3} {:<20} T {:7.1} K  θg0 {:.3}  {:>2}²  spot ({:.2}, {:.2}) mm × {:.2} mm  {:<6} ignition {:>9}  end {:.3} ms  mass {:.1e}  energy {:.1e}  min Δt {:.1e} s  {:.1} s  {}",
        d.index,
        name,
        d.temperature_k,
        d.theta_g,
        d.n,
        1e3 * d.centre[0],
        1e3 * d.centre[1],
        1e3 * d.size,
        r.verdict,
        go,
        1e3 * r.t_end_s,
        r.mass_balance_error,
        r.energy_imbalance_rel,
        r.min_dt_s,
        r.wall_time_s,
        if r.verdict == "FAILED" { &r.end } else { "" }
    )
}

/// Runs the study, printing a line per run as it finishes (in completion order) and
/// returning the runs in draw order.
pub fn study(root: &Path, settings: &RobustnessSettings) -> Result<Vec<RobustnessRun>> {
    let draws = draws(root, settings)?;
    let pool = crate::study::pool(settings.jobs)?;
    let results: Vec<Result<RobustnessRun>> = pool.install(|| {
        draws
            .par_iter()
            .map(|d| {
                let r = run_draw(root, d, settings)?;
                println!("{}", line(&r));
                Ok(r)
            })
            .collect()
    });
    results.into_iter().collect()
}

/// The closing summary.
pub fn summary_text(runs: &[RobustnessRun]) -> String {
    let count = |v: &str| runs.iter().filter(|r| r.verdict == v).count();
    let worst = |f: fn(&RobustnessRun) -> f64| runs.iter().map(f).fold(0.0_f64, f64::max);
    let min_dt = runs
        .iter()
        .map(|r| r.min_dt_s)
        .fold(f64::INFINITY, f64::min);
    format!(
        "{} runs: {} GO, {} NO GO, {} FAILED; worst mass balance {:.1e}, worst energy imbalance {:.1e}, smallest Δt {:.1e} s",
        runs.len(),
        count("GO"),
        count("NO_GO"),
        count("FAILED"),
        worst(|r| r.mass_balance_error),
        worst(|r| r.energy_imbalance_rel),
        min_dt
    )
}

/// Default report path: `target/xtask/reports/robustness-<seed>.json` under `root`.
pub fn default_report(root: &Path, seed: u64) -> PathBuf {
    root.join(format!("target/xtask/reports/robustness-{seed}.json"))
}

/// Writes the runs as JSON.
pub fn write_report(path: &Path, runs: &[RobustnessRun]) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let text = serde_json::to_string_pretty(runs)?;
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
    }

    fn settings(seed: u64) -> RobustnessSettings {
        RobustnessSettings {
            runs: 200,
            seed,
            t_min: 700.0,
            t_max: 1800.0,
            end_time: 0.01,
            jobs: 1,
            overrides: vec![],
        }
    }

    #[test]
    fn draws_depend_only_on_the_seed_and_stay_in_their_ranges() {
        let a = draws(&root(), &settings(7)).unwrap();
        assert_eq!(a, draws(&root(), &settings(7)).unwrap());
        assert_ne!(a, draws(&root(), &settings(8)).unwrap());
        for d in &a {
            assert!((700.0..1800.0).contains(&d.temperature_k), "{d:?}");
            assert!((0.01..0.10).contains(&d.theta_g), "{d:?}");
            assert!((11..=42).contains(&d.n), "{d:?}");
            // Every drawn case is valid: the box lies in the domain and holds a cell centre.
            let loaded = load_case(&root().join(&d.case), &overrides(d, 0.01));
            assert!(loaded.is_ok(), "{d:?}: {:?}", loaded.err());
        }
        // Every base case is drawn.
        for (file, _) in BASE_CASES {
            assert!(a.iter().any(|d| d.case == file), "{file} never drawn");
        }
    }
}
