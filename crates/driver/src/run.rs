//! `ignis run`: loading a case, the run loop, hot-spot sources (A8), the GO/NO-GO verdict
//! (A11), output, progress and checkpoints — as a library API that `cargo xtask` calls
//! in-process, from several threads at once.
//!
//! # Library API
//! ```no_run
//! use ignis::run::{execute, load_case, RunOptions};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let case = load_case("cases/hotspot-2pct.ron".as_ref(), &["hot_spots.temperature=700"])?;
//! // No files at all (fastest): only the outcome.
//! let outcome = execute(&case, &RunOptions::default())?;
//! println!("{:?} after {} steps", outcome.summary.verdict, outcome.summary.steps);
//! # Ok(()) }
//! ```
//! - [`load_case`] / [`load_case_str`] parse a RON case (syntax, unknown fields, types), apply
//!   `--set` overrides in order, validate the result, and check that a model can be built from
//!   it; every problem is an [`InputError`] (`FILE:LINE:COL: message`, exit 2).
//!   [`LoadedCase::with_overrides`] derives a case with more overrides (a bisection varies
//!   `hot_spots.temperature` of one loaded case).
//! - [`execute`] runs a loaded case with [`RunOptions`]: `out_dir: None` writes nothing (no
//!   files, no checkpoints, no pictures); `Some(dir)` writes the files of docs/output.md.
//!   It returns a [`RunOutcome`] with the [`Summary`] (verdict, ignition time, wall time…) or
//!   a [`RunError`] whose [`RunError::exit_code`] is the CLI's exit code.
//! - Thread safety: `execute` has no global state: no statics, no tracing-subscriber set-up
//!   (it only emits `tracing` events, which go wherever the caller's subscriber sends them, or
//!   nowhere), no change of the working directory. Separate calls on separate threads are
//!   independent; give each its own `out_dir` (or `None`).
//!
//! # The run loop
//! 1. Build the model (grid, particles seeded `n × n` per cell where θg < 1, gas filling θg of
//!    every cell at the cell's p and T), compute the hot-spot heating rates (A8).
//! 2. Write the initial record (t = 0), pictures due at 0, a history row, a checkpoint.
//! 3. Repeat: choose Δt = the solver's recommendation of the previous step
//!    ([`ignis_solver::StepInfo::dt_next`]) — the first Δt is [`crate::case::Numerics::initial_dt`]
//!    or a tenth of the smallest CFL/viscous bound of the initial state — capped by
//!    `numerics.max_dt` and shortened so that the step ends exactly at the next *break*: a
//!    multiple of `output.interval`, an `output.times` or `output.pictures` entry, a hot spot's
//!    heating time, a moving wall's stop time, or `end_time` (when a break is less than two
//!    steps away the remaining interval is split in two equal steps, to avoid slivers). The
//!    heat sources are on for a step iff it starts before the hot spot's heating time, so no
//!    step straddles it. A rejected step ([`ignis_solver::StepError`]; the state is unchanged)
//!    is retried with half the Δt, at most `numerics.max_retries` times; then the run fails
//!    (exit 3) with a diagnostic naming time, cell, quantity and value. A recommended Δt
//!    below `numerics.min_dt` (a collapsing time step) or more than `numerics.max_steps` steps
//!    also end the run with exit 3 (quantity `time_step`), so that a study never hangs.
//! 4. After each step: the verdict (GO once the solid mass not consumed by the reaction — in
//!    the domain plus what left through open sides — is below `verdict.solid_fraction` of the
//!    initial solid mass; stop if `verdict.stop_on_go`), burn-out (stop once the reaction has
//!    consumed [`BURNOUT_CONSUMED`] of the initial solid and the verdict is GO, if
//!    `verdict.stop_on_burnout`), the peak
//!    pressure and the times of the apparent wave speed (docs/output.md), output records and
//!    pictures due,
//!    a history row every `output.history_every` steps (and at every record and at the end),
//!    a checkpoint after the first step reaching each multiple of `output.checkpoint_interval`.
//! 5. At the end (at `end_time`, at burn-out, or at GO with `stop_on_go`): the final record
//!    and pictures (unless just written), a final history row, `history.png`,
//!    `summary.json`.
//!
//! # Files in `out_dir`
//! `case.ron` (the case text as given), `overrides.json` (the `--set` list), `fields.nc`,
//! `particles.nc` (if `output.particles`), `history.csv`, `summary.json`,
//! `checkpoints/checkpoint_<t>s.bin` (at t = 0, after the first step reaching each multiple
//! of `output.checkpoint_interval`, and at the end; see [`checkpoint_file`]),
//! `theta_g_<t>ms.png`, `temperature_gas_<t>ms.png`, `particles_<t>ms.png`, `history.png`.
//!
//! # Resume, extend, restart ([`resume`])
//! The case and overrides stored in `out_dir` are used, plus [`RunOptions::resume_overrides`]
//! (only the fields of [`RESUME_OVERRIDABLE`]: `end_time`, `verdict.stop_on_go`,
//! `verdict.stop_on_burnout`, `numerics.max_steps`, `numerics.min_dt`), appended to
//! `overrides.json`. The run restarts
//! from its newest checkpoint, or with [`RunOptions::restart_at`] from the newest one at or
//! before that time (model state and run-loop state: next output times, verdict, running
//! maxima, Δt); the netCDF and CSV files are cut back to the checkpoint's time, later
//! checkpoints and pictures are removed, and the run continues. A run whose `summary.json`
//! exists is finished: resuming it without overrides or restart time is a no-op that returns
//! the stored summary; with `--set end_time=…` it goes on from its final checkpoint (a run
//! that burnt out also needs `--set verdict.stop_on_burnout=false`).
//! - A killed run resumed equals an uninterrupted run bit for bit (apart from `wall_time_s`),
//!   because the checkpoint holds every `f64` exactly and the run loop's decisions depend
//!   only on the checkpointed state. The same holds for a restart without overrides.
//! - An extended run equals a run straight to the later end time bit for bit when the earlier
//!   end time is a multiple of `output.interval` (then the straight run's steps end there
//!   too); otherwise the steps near the earlier end differ (a step was shortened to end on
//!   it), and so does the trajectory, within the time-discretisation error.
//! - A run stopped at GO and continued with `verdict.stop_on_go=false` takes the same steps as
//!   a run that never stopped (the GO step is not shortened); it has what the end of the
//!   stopped run wrote in addition: a field record (and VTK files), a `history.csv` row and
//!   pictures at the GO time.

use std::fs;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use ignis_grid::{BoundaryCondition, Grid, Side};
use ignis_pic::{CellSeed, Particles};
use ignis_solver::{GasState, Model, StepError, StepInfo};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::case::{Case, HotSpotSolidMass};
use crate::checkpoint::{read_checkpoint, write_checkpoint, CheckpointError};
use crate::diagnostics::{parse_ron, InputError};
use crate::output::history::{read_history, HistoryRow, HistoryWriter};
use crate::output::netcdf::{FieldsWriter, NcMetadata, ParticlesWriter, Resume};
use crate::output::pictures::{
    draw_field, draw_history, draw_particles, FieldPicture, HistoryPicture, ParticlePicture,
};
use crate::output::summary::{
    read_summary, write_summary, Failure, Summary, Verdict, BURNOUT_CONSUMED, WAVE_WINDOW,
};
use crate::output::vtk::VtkWriter;
use crate::output::{FieldSnapshot, GridGeometry, ParticleSnapshot, CELL_VARIABLES};
use crate::overrides::apply_set_args;

/// How often a step may be shortened for its accuracy limits
/// ([`ignis_solver::StepError::TooLong`]) before it is taken as it is.
const MAX_SHORTENINGS: u32 = 30;

/// File names inside the output directory.
pub mod files {
    /// The case text as given.
    pub const CASE: &str = "case.ron";
    /// The `--set` overrides (a JSON list of strings).
    pub const OVERRIDES: &str = "overrides.json";
    /// Cell fields.
    pub const FIELDS: &str = "fields.nc";
    /// Particle snapshots.
    pub const PARTICLES: &str = "particles.nc";
    /// Time history.
    pub const HISTORY: &str = "history.csv";
    /// Run summary (its presence marks a finished run).
    pub const SUMMARY: &str = "summary.json";
    /// Directory of the checkpoints, one file per checkpoint time (see [`super::checkpoint_file`]).
    pub const CHECKPOINTS: &str = "checkpoints";
    /// History picture.
    pub const HISTORY_PNG: &str = "history.png";
}

/// Version of the checkpointed run state ([`crate::checkpoint`]'s state version).
pub const RUN_STATE_VERSION: u32 = 1;

/// A parsed, overridden and validated case, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedCase {
    /// File name as given (for messages).
    pub file: String,
    /// The case text as read.
    pub source: String,
    /// The `--set` overrides applied, in order.
    pub overrides: Vec<String>,
    /// The case after overrides.
    pub case: Case,
    /// SHA-256 (hex) of the effective case (canonical RON of the case after overrides).
    pub sha256: String,
}

/// Reads, parses, overrides and validates the case file `path`.
///
/// # Errors
/// [`InputError`] (`FILE:LINE:COL: message`) for an unreadable file, a syntax error, an
/// unknown field, a wrong type, a bad `--set`, or a semantic error.
pub fn load_case<S: AsRef<str>>(path: &Path, overrides: &[S]) -> Result<LoadedCase, InputError> {
    let file = path.display().to_string();
    let source = fs::read_to_string(path).map_err(|e| InputError {
        file: file.clone(),
        position: None,
        message: format!("cannot read the case file: {e}"),
    })?;
    load_case_str(&file, &source, overrides)
}

/// As [`load_case`], for case text already in memory (`file` names it in messages).
///
/// # Errors
/// As [`load_case`].
pub fn load_case_str<S: AsRef<str>>(
    file: &str,
    source: &str,
    overrides: &[S],
) -> Result<LoadedCase, InputError> {
    let parsed: Case = parse_ron(file, source)?;
    let overrides: Vec<String> = overrides.iter().map(|s| s.as_ref().to_owned()).collect();
    let case = if overrides.is_empty() {
        parsed
    } else {
        apply_set_args(&parsed, &overrides).map_err(|e| InputError {
            file: file.to_owned(),
            position: None,
            message: e.to_string(),
        })?
    };
    if let Err(errors) = case.validate() {
        // All problems, one per line; the first carries the position of the error.
        let mut it = errors.iter().map(|e| {
            // A field changed by --set is not where the file says: no position then.
            // (One path is a prefix of the other, segment by segment: `output.times` is not
            // a prefix of `output.timesx`.)
            let overridden = overrides.iter().any(|o| {
                let p = strip_indices(o.split('=').next().unwrap_or("").trim());
                let plain = strip_indices(&e.path);
                let (a, b): (Vec<&str>, Vec<&str>) =
                    (p.split('.').collect(), plain.split('.').collect());
                let n = a.len().min(b.len());
                !p.is_empty() && a[..n] == b[..n]
            });
            let mut ie = InputError::from_validation(file, source, e);
            if overridden {
                ie.position = None;
                ie.message = format!("{} (set by --set)", ie.message);
            } else if !overrides.is_empty() {
                // The field is where the file says, but the overrides may be what makes it
                // wrong (e.g. a cell index after `--set grid.nx=...`): name them.
                let sets: Vec<String> = overrides.iter().map(|o| format!("--set {o}")).collect();
                ie.message = format!("{} (after {})", ie.message, sets.join(" "));
            }
            ie
        });
        let mut first = it.next().expect("validate returns at least one error");
        for more in it {
            first.message.push('\n');
            first.message.push_str(&more.to_string());
        }
        return Err(first);
    }
    let sha256 = case_digest(&case);
    let loaded = LoadedCase {
        file: file.to_owned(),
        source: source.to_owned(),
        overrides,
        case,
        sha256,
    };
    Ok(loaded)
}

/// Builds the model of a loaded case once (seeding the particles) to find problems only the
/// set-up can see; `ignis check` calls it. [`execute`] does the same before writing anything.
///
/// # Errors
/// The set-up problem as an [`InputError`] without position.
pub fn check_model(loaded: &LoadedCase) -> Result<(), InputError> {
    build_model(&loaded.case)
        .map(drop)
        .map_err(|message| InputError {
            file: loaded.file.clone(),
            position: None,
            message,
        })
}

fn strip_indices(path: &str) -> String {
    let mut out = String::new();
    let mut depth = 0;
    for c in path.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            _ if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out
}

impl LoadedCase {
    /// The same case text with `extra` overrides applied after the existing ones.
    ///
    /// # Errors
    /// As [`load_case`].
    pub fn with_overrides<S: AsRef<str>>(&self, extra: &[S]) -> Result<LoadedCase, InputError> {
        let mut all = self.overrides.clone();
        all.extend(extra.iter().map(|s| s.as_ref().to_owned()));
        load_case_str(&self.file, &self.source, &all)
    }
}

fn case_digest(case: &Case) -> String {
    let text = ron::to_string(case).unwrap_or_default();
    Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// How to run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunOptions {
    /// Output directory; `None` writes no files at all (fastest; what bisections use).
    pub out_dir: Option<PathBuf>,
    /// No log lines (tracing events) and no progress bar.
    pub quiet: bool,
    /// Draw a progress bar on stderr (only if stderr is a terminal and not `quiet`);
    /// otherwise, unless `quiet`, a log line (tracing `info`) every 10 s of wall time.
    pub progress: bool,
    /// Continue the run in `out_dir` from its last checkpoint (see the module docs).
    pub resume: bool,
    /// With `resume`: continue from the newest checkpoint at or before this time (s)
    /// instead of the last one; the output after it is cut off.
    pub restart_at: Option<f64>,
    /// With `resume`: overrides applied after the stored ones; only the fields of
    /// [`RESUME_OVERRIDABLE`] may be set (the rest would not fit the checkpoint).
    pub resume_overrides: Vec<String>,
    /// Overwrite an existing output directory's run files.
    pub force: bool,
}

/// The result of a finished run (GO or NO GO).
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// The summary (also written to `summary.json` when there is an output directory).
    pub summary: Summary,
    /// The output directory, if any.
    pub out_dir: Option<PathBuf>,
    /// Simulated time of the checkpoint the run resumed from, if it was resumed.
    pub resumed_from: Option<f64>,
    /// Whether the run had already finished (`--resume` of a finished run: nothing done).
    pub already_finished: bool,
    /// The run's history, thinned (see [`RunTrace`]); kept also without an output directory.
    pub trace: RunTrace,
    /// Energy balance and smallest Δt ([`RunBalance::UNKNOWN`] when `already_finished`).
    pub balance: RunBalance,
}

/// A thinned time history of a run, for plotting many runs together (e.g. every run of a
/// critical-temperature study): the state at the start, then after the first step ending at
/// least `end_time / TRACE_POINTS` after the previous point, plus the states at GO and at the
/// end, so at most about `TRACE_POINTS + 3` points (none without solid). A resumed run's
/// trace starts at the checkpoint; a finished run that is not rerun (resume of a finished
/// run) has none.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RunTrace {
    /// Simulated time, s.
    pub time_s: Vec<f64>,
    /// Maximum solid temperature (as in `history.csv`), K.
    pub max_ts_k: Vec<f64>,
    /// Fraction of the solid consumed by the reaction, as the GO criterion counts it (of all
    /// the solid, or with `verdict.basis: outside_hot_spots` of the solid outside the hot-spot
    /// cells; solid that left through open sides is not consumed): GO once it exceeds
    /// `1 − verdict.solid_fraction`.
    pub burnt_fraction: Vec<f64>,
}

/// Number of intervals of `end_time` a [`RunTrace`] samples.
pub const TRACE_POINTS: usize = 400;

impl RunTrace {
    /// Records the state of `model`, whose burnt fraction is `burnt`, if due or `force`d.
    fn record(&mut self, model: &Model, burnt: f64, end: f64, force: bool) {
        let t = model.time();
        let due = self
            .time_s
            .last()
            .is_none_or(|&last| t - last >= end / TRACE_POINTS as f64);
        if !(due || force) || !burnt.is_finite() || self.time_s.last() == Some(&t) {
            return;
        }
        let ts = max_solid_temperature(model);
        if !ts.is_finite() {
            return;
        }
        self.time_s.push(t);
        self.max_ts_k.push(ts);
        self.burnt_fraction.push(burnt);
    }
}

/// Why a run did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Bad input (exit 2); nothing was written.
    #[error("{0}")]
    Input(#[from] InputError),
    /// A numerical failure that step rejection could not cure (exit 3); the summary (with its
    /// `failure` object) is in `summary.json` too, and the output written so far is valid.
    #[error("{}", numerical_message(.summary))]
    Numerical {
        /// The summary of the state reached, with `failure` set.
        summary: Box<Summary>,
        /// Energy balance and smallest Δt of the state reached ([`RunBalance::UNKNOWN`] for
        /// a failed run found already finished on `--resume`).
        balance: RunBalance,
    },
    /// Writing output failed (exit 1).
    #[error("output: {0}")]
    Output(String),
}

fn numerical_message(s: &Summary) -> String {
    match &s.failure {
        Some(f) => {
            let cell = f
                .cell
                .map(|[i, j]| format!(" in cell (i = {i}, j = {j})"))
                .unwrap_or_default();
            format!(
                "numerical failure at t = {:e} s (step {}){cell}: {} = {:e}: {}",
                f.time_s, f.step, f.quantity, f.value, f.message
            )
        }
        None => "numerical failure".to_owned(),
    }
}

impl RunError {
    /// The exit code of `ignis run`: 2 bad input, 3 numerical failure, 1 output error.
    pub fn exit_code(&self) -> u8 {
        match self {
            RunError::Input(_) => 2,
            RunError::Numerical { .. } => 3,
            RunError::Output(_) => 1,
        }
    }
}

fn out_err(e: impl std::fmt::Display) -> RunError {
    RunError::Output(e.to_string())
}

// ---------------------------------------------------------------------------------------------
// Model set-up
// ---------------------------------------------------------------------------------------------

/// Builds the model of a validated case; the error is a message for an [`InputError`].
fn build_model(case: &Case) -> Result<Model, String> {
    let grid = case.make_grid().map_err(|e| e.to_string())?;
    let m = case.material;
    let cells = case.initial_cells();
    let v = grid.cell_volume();
    let particles = if cells.iter().all(|c| c.theta_g >= 1.0) {
        Particles::default()
    } else {
        Particles::seed(&grid, case.numerics.particles_per_cell, |c| {
            let s = cells[c];
            (s.theta_g < 1.0).then(|| CellSeed {
                density: m.solid_density(s.pressure, s.temperature),
                solid_fraction: 1.0 - s.theta_g,
                temperature: s.temperature,
                velocity: s.velocity_solid,
            })
        })
        .map_err(|e| format!("seeding particles: {e}"))?
    };
    let gas = GasState {
        pressure: cells.iter().map(|s| s.pressure).collect(),
        temperature: cells.iter().map(|s| s.temperature).collect(),
        mass: cells
            .iter()
            .map(|s| s.theta_g * m.gas_density(s.pressure, s.temperature) * v)
            .collect(),
        velocity_x: cells.iter().map(|s| s.velocity_gas[0]).collect(),
        velocity_y: cells.iter().map(|s| s.velocity_gas[1]).collect(),
    };
    Model::new(
        grid,
        case.boundaries.clone(),
        m,
        case.numerics.solver,
        gas,
        particles,
    )
    .map_err(|e| format!("model set-up: {e}"))
}

/// The hot-spot heating of decision A8: per hot spot, its heating time and, per heated cell,
/// the heating rate `(T_hot − T0) / t_heat` (K/s) with the cell's initial temperature T0.
fn hot_spot_rates(case: &Case) -> Vec<(f64, Vec<(usize, f64)>)> {
    let cells = case.initial_cells();
    (0..case.hot_spots.len())
        .map(|k| {
            let h = case.hot_spots[k];
            let rates = case
                .hot_spot_cells(k)
                .into_iter()
                .map(|c| (c, (h.temperature - cells[c].temperature) / h.heating_time))
                .collect();
            (h.heating_time, rates)
        })
        .collect()
}

/// Sets the A8 sources for the next step: `q_k = θk ρk Cpk (T_hot − T0) / t_heat` in each
/// phase of each cell of an active hot spot, with θk ρk = Mk / V of the cell *now* — for the
/// solid the smooth solid of the volume fraction or, with [`HotSpotSolidMass::Exchange`],
/// the solid the exchange heats (`Model::exchange_solid_mass`) — so each phase heats at the
/// rate (T_hot − T0)/t_heat whatever flows in or out or burns. Clears the sources when no
/// hot spot is active.
fn set_hot_spot_sources(
    model: &mut Model,
    basis: HotSpotSolidMass,
    spots: &[(f64, Vec<(usize, f64)>)],
    active: &[bool],
    qs: &mut [f64],
    qg: &mut [f64],
) {
    if !active.iter().any(|&a| a) {
        model.clear_heat_sources();
        return;
    }
    let v = model.grid().cell_volume();
    let (cps, cpg) = (model.material().cp_solid, model.material().cp_gas);
    qs.fill(0.0);
    qg.fill(0.0);
    let ms = match basis {
        HotSpotSolidMass::Smooth => &model.cells().solid_mass,
        HotSpotSolidMass::Exchange => model.exchange_solid_mass(),
    };
    let mg = &model.gas().mass;
    for ((_, rates), _) in spots.iter().zip(active).filter(|(_, &a)| a) {
        for &(c, rate) in rates {
            qs[c] += ms[c] / v * cps * rate;
            qg[c] += mg[c] / v * cpg * rate;
        }
    }
    model.set_heat_sources(qs, qg);
}

/// The first Δt: a tenth of the smallest of the solver's elastic CFL, advective CFL and viscous
/// bounds evaluated on the initial state.
fn initial_dt(case: &Case, model: &Model) -> f64 {
    if let Some(dt) = case.numerics.initial_dt {
        return dt;
    }
    // A tenth of what the state allows (the model's own rule); with nothing moving and no
    // explicit term, a thousandth of the run.
    let best = model
        .state_dt_limit()
        .map_or(case.end_time * 1e-2, |(dt, _)| dt);
    (0.1 * best).min(case.end_time)
}

// ---------------------------------------------------------------------------------------------
// Run-loop state (checkpointed)
// ---------------------------------------------------------------------------------------------

/// Everything the run loop decides from, besides the model: checkpointed with it so that a
/// resumed run takes exactly the same decisions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LoopState {
    /// Δt to try next, s.
    dt_next: f64,
    /// Limiter of the last accepted step (for history rows).
    limiter: String,
    /// Next multiple `k` of `output.interval` to write.
    next_interval: u64,
    /// Next index into the sorted `output.times`.
    next_time: usize,
    /// Next index into the sorted `output.pictures`.
    next_picture: usize,
    /// Next multiple of `output.checkpoint_interval` to checkpoint at.
    next_checkpoint: u64,
    /// Field records written.
    records: usize,
    /// Time of the last field record, s.
    last_record_time: Option<f64>,
    /// Time of the last pictures, s.
    last_picture_time: Option<f64>,
    /// Step count of the last history row.
    last_history_step: Option<u64>,
    /// Time at which the verdict became GO, s.
    ignition_time: Option<f64>,
    /// Running maxima over all states so far, K.
    max_tg: f64,
    /// Running maximum of the solid temperature, K.
    max_ts: f64,
    /// Initial solid and gas mass, kg/m.
    solid0: f64,
    /// Initial gas mass, kg/m.
    gas0: f64,
    /// Wall time spent before this process, s.
    wall_before: f64,
    /// Smallest accepted Δt so far, s (∞ before the first step; absent from checkpoints
    /// written before it was kept, which then start from ∞).
    #[serde(default = "infinity")]
    min_dt: f64,
    /// Largest cell pressure so far: (Pa, cell, time s). This and the fields below are
    /// absent from checkpoints written before they were kept; such a run keeps them from its
    /// restart (`LoopState::track_from_checkpoint`).
    #[serde(default)]
    peak_p: Option<(f64, usize, f64)>,
    /// Times at which the consumed fraction first reached `WAVE_WINDOW.0` and `.1`, s.
    #[serde(default)]
    wave_marks: [Option<f64>; 2],
    /// Time at which the consumed fraction reached `BURNOUT_CONSUMED`, s.
    #[serde(default)]
    burnout_time: Option<f64>,
    /// (time s, consumed fraction) of the previous state, for the crossing times (`None`
    /// only in a run without solid, or in a checkpoint written before it was kept).
    #[serde(default)]
    last_consumed: Option<(f64, f64)>,
    /// Whether the wave-speed window had begun before the burn was tracked (its crossing
    /// times unknown: no wave speed).
    #[serde(default)]
    wave_unknown: bool,
}

impl LoopState {
    /// A state read from a checkpoint written before the burn was tracked: the tracking
    /// starts at the checkpoint's state. A crossing already passed has an unknown time, so
    /// the wave speed is unknown if its window had begun; a burn-out already passed is
    /// dated at the checkpoint.
    fn track_from_checkpoint(&mut self, model: &Model) {
        let consumed = self.consumed(model);
        if self.last_consumed.is_some() || !consumed.is_finite() {
            return;
        }
        self.wave_unknown = consumed >= WAVE_WINDOW.0;
        if consumed >= BURNOUT_CONSUMED {
            self.burnout_time = Some(model.time());
        }
        self.last_consumed = Some((model.time(), consumed));
    }

    /// Fraction of the initial solid the reaction has consumed in `model`: all of it, whatever
    /// the verdict's basis (solid that left through open sides has not burnt); NaN without
    /// solid.
    fn consumed(&self, model: &Model) -> f64 {
        let b = model.budgets();
        1.0 - (b.solid_mass + b.solid_outflow) / self.solid0
    }

    /// Whether the run is over at time `t`: `end` reached, or GO with `verdict.stop_on_go`,
    /// or GO and burn-out with `verdict.stop_on_burnout`.
    fn done(&self, case: &Case, t: f64, end: f64) -> bool {
        let v = &case.verdict;
        reached(t, end)
            || (self.ignition_time.is_some()
                && (v.stop_on_go || (v.stop_on_burnout && self.burnout_time.is_some())))
    }

    /// Keeps the running peak pressure, the consumed-fraction crossing times and the
    /// burn-out time up to date with the state of `model`.
    fn track_burn(&mut self, model: &Model) {
        let t = model.time();
        let consumed = self.consumed(model);
        if let Some((c, &p)) = model
            .gas()
            .pressure
            .iter()
            .enumerate()
            .filter(|(_, p)| p.is_finite())
            .max_by(|a, b| a.1.total_cmp(b.1))
        {
            if self.peak_p.is_none_or(|(q, _, _)| p > q) {
                self.peak_p = Some((p, c, t));
            }
        }
        if !consumed.is_finite() {
            return;
        }
        // The time the consumed fraction crossed `f`, linear between the two states.
        let last = self.last_consumed;
        let crossing = |f: f64| match last {
            Some((t0, c0)) if c0 < f && consumed > c0 => t0 + (f - c0) / (consumed - c0) * (t - t0),
            _ => t,
        };
        for (mark, f) in self
            .wave_marks
            .iter_mut()
            .zip([WAVE_WINDOW.0, WAVE_WINDOW.1])
        {
            if mark.is_none() && consumed >= f {
                *mark = Some(crossing(f));
            }
        }
        if self.burnout_time.is_none() && consumed >= BURNOUT_CONSUMED {
            self.burnout_time = Some(t);
        }
        self.last_consumed = Some((t, consumed));
    }
}

/// The apparent combustion-wave speed of a run whose crossing times are `marks`, m/s: the
/// burnt region taken as the part of a disc inside the domain centred on the one hot spot
/// (a whole disc for a hot spot away from the sides, a half or a quarter disc for one whose
/// cells touch one side or two) whose area is the consumed solid's initial area, its radius
/// R(f) = √(f·lx·ly / (π q)) at consumed fraction f, and the speed
/// (R(f₁) − R(f₀)) / (t₁ − t₀) between the two crossing times. `None` without both
/// crossings or without exactly one hot spot.
fn wave_speed(case: &Case, marks: [Option<f64>; 2]) -> Option<f64> {
    let (t0, t1) = (marks[0]?, marks[1]?);
    if case.hot_spots.len() != 1 || t1 <= t0 {
        return None;
    }
    let g = &case.grid;
    let (is, js): (Vec<usize>, Vec<usize>) = case
        .hot_spot_cells(0)
        .iter()
        .map(|&c| (c % g.nx, c / g.nx))
        .unzip();
    // A hot spot whose cells touch a side sits on it: half the disc is outside (a quarter
    // in a corner).
    let half = |k: &[usize], n: usize| {
        if k.contains(&0) || k.contains(&(n - 1)) {
            0.5
        } else {
            1.0
        }
    };
    let q = half(&is, g.nx) * half(&js, g.ny);
    let radius = |f: f64| (f * g.lx * g.ly / (std::f64::consts::PI * q)).sqrt();
    Some((radius(WAVE_WINDOW.1) - radius(WAVE_WINDOW.0)) / (t1 - t0))
}

fn infinity() -> f64 {
    f64::INFINITY
}

/// The energy balance and the smallest time step of a run (for robustness studies; not in
/// `summary.json`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunBalance {
    /// The solver's energy imbalance at the end, J/m: enthalpy now − initial − pressure work
    /// − heat sources − dissipated kinetic energy − drag heating + enthalpy that left
    /// ([`ignis_solver::Budgets::energy_imbalance`]).
    pub energy_imbalance_j_per_m: f64,
    /// Heat released by the reaction, J/m: the burnt mass (initial solid − solid now − solid
    /// that left) times `h_formation_solid − h_formation_gas`.
    pub heat_released_j_per_m: f64,
    /// Smallest accepted Δt, s (∞ for a run of no step).
    pub min_dt_s: f64,
}

impl RunBalance {
    /// NaN everywhere: a run whose model was not at hand (an already finished run).
    pub const UNKNOWN: RunBalance = RunBalance {
        energy_imbalance_j_per_m: f64::NAN,
        heat_released_j_per_m: f64::NAN,
        min_dt_s: f64::NAN,
    };

    fn of(model: &Model, material: &ignis_laws::Material, st: &LoopState) -> Self {
        let b = model.budgets();
        let burnt = st.solid0 - b.solid_mass - b.solid_outflow;
        RunBalance {
            energy_imbalance_j_per_m: b.energy_imbalance(),
            heat_released_j_per_m: burnt * (material.h_formation_solid - material.h_formation_gas),
            min_dt_s: st.min_dt,
        }
    }
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Saved {
    run: LoopState,
    model: ignis_solver::Checkpoint,
}

/// Breaks (times at which a step must end), sorted, plus the periodic output interval.
struct Schedule {
    /// Non-periodic breaks: heating times, moving-wall stops, output times, pictures, end.
    breaks: Vec<f64>,
    /// `output.times`, sorted.
    times: Vec<f64>,
    /// `output.pictures`, sorted.
    pictures: Vec<f64>,
    interval: f64,
    checkpoint_interval: f64,
    end: f64,
    heating: Vec<f64>,
}

/// Whether time `t` has reached the scheduled time `at` (up to the round-off of summing Δt).
fn reached(t: f64, at: f64) -> bool {
    t >= at - 1e-9 * at.abs()
}

impl Schedule {
    fn new(case: &Case) -> Self {
        let end = case.end_time;
        let sorted = |v: &[f64]| {
            let mut v: Vec<f64> = v.iter().copied().filter(|&t| t <= end).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let times = sorted(&case.output.times);
        let pictures = sorted(&case.output.pictures);
        let heating: Vec<f64> = case.hot_spots.iter().map(|h| h.heating_time).collect();
        let mut breaks: Vec<f64> = times
            .iter()
            .chain(&pictures)
            .chain(&heating)
            .copied()
            .collect();
        for s in Side::ALL {
            if let BoundaryCondition::MovingWall { until: Some(u), .. } = case.boundaries.side(s) {
                breaks.push(*u);
            }
        }
        breaks.push(end);
        let breaks = sorted(&breaks);
        Self {
            breaks,
            times,
            pictures,
            interval: case.output.interval,
            checkpoint_interval: case.output.checkpoint_interval,
            end,
            heating,
        }
    }

    /// The next break strictly after `t`.
    fn next_break(&self, t: f64, next_interval: u64) -> f64 {
        let periodic = next_interval as f64 * self.interval;
        let listed = self
            .breaks
            .iter()
            .copied()
            .find(|&b| !reached(t, b))
            .unwrap_or(self.end);
        let mut b = listed.min(self.end);
        if !reached(t, periodic) {
            b = b.min(periodic);
        }
        b
    }
}

// ---------------------------------------------------------------------------------------------
// Output sinks
// ---------------------------------------------------------------------------------------------

struct Sinks {
    dir: PathBuf,
    fields: FieldsWriter,
    particles: Option<ParticlesWriter>,
    history: HistoryWriter,
    geometry: GridGeometry,
    vtk: VtkWriter,
}

fn geometry(grid: &Grid) -> GridGeometry {
    GridGeometry {
        nx: grid.nx(),
        ny: grid.ny(),
        dx: grid.dx(),
        dy: grid.dy(),
        origin: grid.origin(),
    }
}

fn field_snapshot<'a>(model: &'a Model, geo: GridGeometry) -> FieldSnapshot<'a> {
    let c = model.cells();
    let g = model.gas();
    let data: [(&str, &'a [f64]); 14] = [
        ("theta_g", &c.theta_g),
        ("pressure", &g.pressure),
        ("temperature_gas", &g.temperature),
        ("temperature_solid", &c.temperature_solid),
        ("density_gas", &c.density_gas),
        ("density_solid", &c.density_solid),
        ("reaction_rate", &c.reaction_rate),
        ("velocity_gas_x", &g.velocity_x),
        ("velocity_gas_y", &g.velocity_y),
        ("velocity_solid_x", &c.velocity_solid_x),
        ("velocity_solid_y", &c.velocity_solid_y),
        ("exchange_slip", &c.exchange_slip),
        ("drag_coefficient", &c.drag_coefficient),
        ("heat_exchange_coefficient", &c.heat_exchange_coefficient),
    ];
    let mut snap = FieldSnapshot::new(model.time(), geo);
    for (name, d) in data {
        snap = snap
            .with(name, d)
            .expect("every name is one of CELL_VARIABLES");
    }
    snap
}

fn particle_snapshot(model: &Model) -> ParticleSnapshot<'_> {
    let p = model.particles();
    ParticleSnapshot {
        time: model.time(),
        x: p.x().into(),
        y: p.y().into(),
        mass: p.mass().into(),
        vx: p.vx().into(),
        vy: p.vy().into(),
        temperature: p.temperature().into(),
    }
}

fn history_row(model: &Model, st: &LoopState, dt: f64) -> HistoryRow {
    let b = model.budgets();
    HistoryRow {
        time_s: model.time(),
        dt_s: dt,
        dt_limiter: st.limiter.clone(),
        max_tg_k: max_of(&model.gas().temperature),
        max_ts_k: max_solid_temperature(model),
        solid_mass_kg_per_m: b.solid_mass,
        gas_mass_kg_per_m: b.gas_mass,
        gas_outflow_kg_per_m: b.gas_outflow,
        energy_j_per_m: b.enthalpy + b.kinetic_energy,
    }
}

fn max_of(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Largest solid temperature over the cells holding solid (NaN-free; −∞ without solid).
fn max_solid_temperature(model: &Model) -> f64 {
    let c = model.cells();
    c.temperature_solid
        .iter()
        .zip(&c.solid_mass)
        .filter(|(_, &m)| m > 0.0)
        .map(|(&t, _)| t)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The pictures drawn at a time: `<name>_<t>ms.png` ([`picture_name`]).
const PICTURE_NAMES: [&str; 3] = ["theta_g", "temperature_gas", "particles"];

fn picture_name(name: &str, t: f64) -> String {
    format!("{name}_{:.4}ms.png", t * 1e3)
}

/// The inverse of [`picture_name`]: the time (ms, as written in the name) of a picture file
/// of a run directory, if it is one.
fn picture_time_ms(file_name: &str) -> Option<f64> {
    let stem = file_name.strip_suffix("ms.png")?;
    PICTURE_NAMES
        .iter()
        .find_map(|p| stem.strip_prefix(p)?.strip_prefix('_'))
        .and_then(|t| t.parse::<f64>().ok())
}

fn draw_pictures(dir: &Path, model: &Model, geo: &GridGeometry) -> Result<(), RunError> {
    let t = model.time();
    let snap = field_snapshot(model, *geo);
    for name in ["theta_g", "temperature_gas"] {
        let data = &snap.field(name).expect("standard field").data;
        let style = FieldPicture::for_variable(name);
        draw_field(&dir.join(picture_name(name, t)), geo, t, data, &style).map_err(out_err)?;
    }
    if !model.particles().is_empty() {
        draw_particles(
            &dir.join(picture_name("particles", t)),
            geo,
            &particle_snapshot(model),
            &ParticlePicture::default(),
        )
        .map_err(out_err)?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Progress
// ---------------------------------------------------------------------------------------------

struct Progress {
    bar: Option<indicatif::ProgressBar>,
    log: bool,
    last_log: Instant,
    last_draw: Instant,
    started: Instant,
    end: f64,
}

impl Progress {
    fn new(opts: &RunOptions, end: f64) -> Self {
        let bar = (opts.progress && !opts.quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = indicatif::ProgressBar::new(1000);
            let style = indicatif::ProgressStyle::with_template(
                "{bar:30} {percent:>3}% [{elapsed_precise} < {eta_precise}] {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
            bar.set_style(style);
            bar
        });
        let log = bar.is_none() && !opts.quiet;
        Self {
            bar,
            log,
            last_log: Instant::now(),
            last_draw: Instant::now() - Duration::from_secs(1),
            started: Instant::now(),
            end,
        }
    }

    fn update(&mut self, model: &Model, info: &StepInfo, solid0: f64, force: bool) {
        let now = Instant::now();
        let msg = || {
            format!(
                "t = {:.4e} s, Δt = {:.2e} s ({:?}), max Tg = {:.1} K, solid left = {:.4} %",
                model.time(),
                info.dt,
                info.limit,
                max_of(&model.gas().temperature),
                100.0 * model.budgets().solid_mass / if solid0 > 0.0 { solid0 } else { 1.0 },
            )
        };
        if let Some(bar) = &self.bar {
            if force || now - self.last_draw > Duration::from_millis(100) {
                self.last_draw = now;
                bar.set_position(((model.time() / self.end) * 1000.0).clamp(0.0, 1000.0) as u64);
                bar.set_message(msg());
            }
        } else if self.log && (force || now - self.last_log > Duration::from_secs(10)) {
            self.last_log = now;
            let frac = (model.time() / self.end).clamp(1e-12, 1.0);
            let elapsed = (now - self.started).as_secs_f64();
            tracing::info!(
                "{:5.1} % step {}: {}, ETA {:.0} s",
                100.0 * frac,
                model.steps(),
                msg(),
                elapsed * (1.0 - frac) / frac
            );
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

// ---------------------------------------------------------------------------------------------
// execute
// ---------------------------------------------------------------------------------------------

fn input_err(file: &str, message: impl Into<String>) -> RunError {
    RunError::Input(InputError {
        file: file.to_owned(),
        position: None,
        message: message.into(),
    })
}

/// Runs a loaded case (see the module documentation).
///
/// # Errors
/// [`RunError::Input`] for an unusable output directory (exists without `force`/`resume`,
/// not a run directory on `resume`) — nothing is written then; [`RunError::Numerical`] for a
/// failure step rejection cannot cure; [`RunError::Output`] if writing fails.
pub fn execute(loaded: &LoadedCase, opts: &RunOptions) -> Result<RunOutcome, RunError> {
    let wall = Instant::now();
    let Some(dir) = opts.out_dir.clone() else {
        return run_loop(loaded, opts, None, None, None, wall);
    };
    let dir_name = dir.display().to_string();
    if opts.resume {
        return resume(&dir, Some(loaded), opts, wall);
    }
    if dir.exists() && !opts.force {
        return Err(input_err(
            &dir_name,
            "output directory exists (use --force to overwrite its run files, or --resume to continue the run in it)",
        ));
    }
    run_loop(loaded, opts, Some(&dir), None, None, wall)
}

/// The case fields that `--set` may change when a run is resumed: the end of the run and
/// when it stops, none of which enters the state a checkpoint holds. `end_time` may move
/// either way, but not before the checkpoint resumed from.
pub const RESUME_OVERRIDABLE: &[&str] = &[
    "end_time",
    "verdict.stop_on_go",
    "verdict.stop_on_burnout",
    "numerics.max_steps",
    "numerics.min_dt",
];

/// The checkpoint file of simulated time `t` in run directory `dir`:
/// `checkpoints/checkpoint_<t>s.bin`, with `t` in Rust's shortest round-trip `{:e}` form
/// (e.g. `checkpoint_1.0000001e-3s.bin`), so the name gives the exact time.
pub fn checkpoint_file(dir: &Path, t: f64) -> PathBuf {
    dir.join(files::CHECKPOINTS)
        .join(format!("checkpoint_{t:e}s.bin"))
}

/// The checkpoints of run directory `dir`, as (time, file), sorted by time.
pub fn list_checkpoints(dir: &Path) -> Vec<(f64, PathBuf)> {
    let mut out = Vec::new();
    if let Ok(entries) = fs::read_dir(dir.join(files::CHECKPOINTS)) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let t = name
                .strip_prefix("checkpoint_")
                .and_then(|r| r.strip_suffix("s.bin"))
                .and_then(|t| t.parse::<f64>().ok());
            if let Some(t) = t {
                out.push((t, e.path()));
            }
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Continues the run in `dir` (see the module documentation, "Resume"). `given` is the case
/// the caller loaded, if any (only compared with the stored one, for a warning).
///
/// # Errors
/// As [`execute`]; bad input for a directory that is not a run, an override outside
/// [`RESUME_OVERRIDABLE`], or a `restart_at` / `end_time` no checkpoint fits.
pub fn resume(
    dir: &Path,
    given: Option<&LoadedCase>,
    opts: &RunOptions,
    wall: Instant,
) -> Result<RunOutcome, RunError> {
    let dir_name = dir.display().to_string();
    let case_path = dir.join(files::CASE);
    if !case_path.is_file() {
        return Err(input_err(
            &dir_name,
            "cannot resume: not an ignis run directory (no case.ron)",
        ));
    }
    for set in &opts.resume_overrides {
        let path = set.split('=').next().unwrap_or("").trim();
        if !RESUME_OVERRIDABLE.contains(&path) {
            return Err(input_err(
                "--set",
                format!(
                    "`{set}`: `{path}` cannot be changed when resuming (the checkpoint holds a state of the stored case); \
                     allowed: {}; for other changes start a new run",
                    RESUME_OVERRIDABLE.join(", ")
                ),
            ));
        }
    }
    let source = fs::read_to_string(&case_path)
        .map_err(|e| input_err(&dir_name, format!("cannot read case.ron: {e}")))?;
    let mut overrides: Vec<String> = match fs::read_to_string(dir.join(files::OVERRIDES)) {
        Ok(text) => serde_json::from_str(&text)
            .map_err(|e| input_err(&dir_name, format!("overrides.json: {e}")))?,
        Err(_) => Vec::new(),
    };
    let case_name = case_path.display().to_string();
    if let Some(given) = given {
        if given.source != source {
            tracing::warn!(
                "resuming {}: using the case and overrides stored there, not {}",
                dir_name,
                given.file
            );
        }
    }
    overrides.extend(opts.resume_overrides.iter().cloned());
    let stored = load_case_str(&case_name, &source, &overrides)?;

    let summary_path = dir.join(files::SUMMARY);
    let changes = !opts.resume_overrides.is_empty() || opts.restart_at.is_some();
    if summary_path.is_file() && !changes {
        let summary = read_summary(&summary_path).map_err(out_err)?;
        if summary.failure.is_some() {
            tracing::warn!(
                "{dir_name} is a failed run; `--restart-at T` restarts it from a checkpoint, \
                 `--set numerics.min_dt=...` or `--set numerics.max_steps=...` continues it with another limit"
            );
            return Err(RunError::Numerical {
                summary: Box::new(summary),
                balance: RunBalance::UNKNOWN,
            });
        }
        return Ok(RunOutcome {
            summary,
            out_dir: Some(dir.to_path_buf()),
            resumed_from: None,
            already_finished: true,
            trace: RunTrace::default(),
            balance: RunBalance::UNKNOWN,
        });
    }

    let all = list_checkpoints(dir);
    let chosen = match opts.restart_at {
        // The newest checkpoint, or, if the end time was moved before it, the newest one at
        // or before the new end time.
        None => all
            .iter()
            .rev()
            .find(|(t, _)| reached(stored.case.end_time, *t))
            .or(all.first())
            .cloned(),
        Some(at) => {
            let found = all.iter().rev().find(|(t, _)| reached(at, *t)).cloned();
            if found.is_none() {
                let times: Vec<String> = all.iter().map(|(t, _)| format!("{t:e}")).collect();
                return Err(input_err(
                    &dir_name,
                    format!(
                        "--restart-at {at:e}: no checkpoint at or before that time; checkpoints at [{}] s",
                        times.join(", ")
                    ),
                ));
            }
            found
        }
    };
    let saved = match &chosen {
        Some((_, file)) => Some(
            read_checkpoint::<Saved>(file, RUN_STATE_VERSION)
                .map_err(|e: CheckpointError| out_err(e))?,
        ),
        None => None,
    };
    if let Some(sv) = &saved {
        if stored.case.end_time < sv.model.time * (1.0 - 1e-12) {
            return Err(input_err(
                "--set",
                format!(
                    "end_time = {:e} s is before the checkpoint resumed from, at {:e} s",
                    stored.case.end_time, sv.model.time
                ),
            ));
        }
    }
    if saved.is_none() {
        tracing::warn!(
            "resuming {dir_name}: no checkpoint in {}; the run starts again from t = 0",
            dir.join(files::CHECKPOINTS).display()
        );
    }
    // What changes in the directory — the summary (the run is not finished any more), the
    // checkpoints and pictures after the restart time, the stored overrides — is done by
    // the run loop only once the model is rebuilt from the checkpoint and the output files
    // are reopened, so that a resume that fails on those leaves the directory as it was.
    let t0 = saved.as_ref().map_or(0.0, |sv| sv.model.time);
    // Pictures are named by their time in ms to 4 decimals: compare on that scale.
    let t0_ms: f64 = format!("{:.4}", t0 * 1e3).parse().unwrap_or(0.0);
    let mut remove = vec![summary_path, dir.join(files::HISTORY_PNG)];
    remove.extend(all.iter().filter(|(t, _)| *t > t0).map(|(_, f)| f.clone()));
    if let Ok(entries) = fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if picture_time_ms(&name).is_some_and(|ms| ms > t0_ms + 1e-6) {
                remove.push(e.path());
            }
        }
    }
    let cleanup = Cleanup {
        remove,
        overrides: (!opts.resume_overrides.is_empty()).then(|| {
            (
                dir.join(files::OVERRIDES),
                serde_json::to_string_pretty(&overrides).unwrap_or_default(),
            )
        }),
    };
    run_loop(&stored, opts, Some(dir), saved, Some(cleanup), wall)
}

/// The changes a resume makes to its run directory, applied once the run can go on.
struct Cleanup {
    /// Files to remove (missing ones are fine).
    remove: Vec<PathBuf>,
    /// `overrides.json` and its new text, if the overrides changed.
    overrides: Option<(PathBuf, String)>,
}

impl Cleanup {
    fn apply(self) -> Result<(), RunError> {
        if let Some((path, text)) = &self.overrides {
            crate::output::atomic_write(path, text.as_bytes()).map_err(out_err)?;
        }
        for f in &self.remove {
            match fs::remove_file(f) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(out_err(e)),
                _ => {}
            }
        }
        Ok(())
    }
}

/// Removes the run files of an earlier run in `dir` (for `--force`).
fn clean_run_files(dir: &Path) -> Result<(), RunError> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let ours = [
            files::FIELDS,
            files::PARTICLES,
            files::HISTORY,
            files::SUMMARY,
            files::HISTORY_PNG,
        ]
        .contains(&name.as_str())
            || picture_time_ms(&name).is_some();
        if ours {
            fs::remove_file(e.path()).map_err(out_err)?;
        }
    }
    crate::output::vtk::remove_series(dir).map_err(out_err)?;
    Ok(())
}

#[allow(clippy::too_many_lines)]
fn run_loop(
    loaded: &LoadedCase,
    opts: &RunOptions,
    dir: Option<&Path>,
    saved: Option<Saved>,
    cleanup: Option<Cleanup>,
    wall: Instant,
) -> Result<RunOutcome, RunError> {
    let case = &loaded.case;
    let fresh = build_model(case).map_err(|m| input_err(&loaded.file, m))?;
    let sched = Schedule::new(case);
    let spots = hot_spot_rates(case);
    // The cells the GO criterion counts with basis `outside_hot_spots`, and their initial
    // solid mass (from the fresh model, also on resume).
    let outside = (case.verdict.basis == crate::case::VerdictBasis::OutsideHotSpots).then(|| {
        let hot = case.hot_spot_cells_all();
        let cold: Vec<usize> = (0..fresh.grid().n_cells())
            .filter(|c| hot.binary_search(c).is_err())
            .collect();
        let m0 = cold
            .iter()
            .map(|&c| fresh.cells().solid_mass[c])
            .sum::<f64>();
        (cold, m0)
    });
    let resumed_from = saved.as_ref().map(|s| s.model.time);
    if !opts.quiet {
        for w in case.warnings() {
            tracing::warn!("{}: {w}", loaded.file);
        }
    }

    let (mut model, mut st) = match saved {
        Some(s) => {
            let grid = case
                .make_grid()
                .map_err(|e| input_err(&loaded.file, e.to_string()))?;
            let model = Model::from_checkpoint(
                grid,
                case.boundaries.clone(),
                case.material,
                case.numerics.solver,
                s.model,
            )
            .map_err(|e| out_err(format!("checkpoint does not fit the case: {e}")))?;
            let mut st = s.run;
            st.track_from_checkpoint(&model);
            (model, st)
        }
        None => {
            let b = fresh.budgets();
            let mut st = LoopState {
                dt_next: initial_dt(case, &fresh),
                limiter: "initial".to_owned(),
                next_interval: 0,
                next_time: 0,
                next_picture: 0,
                next_checkpoint: 0,
                records: 0,
                last_record_time: None,
                last_picture_time: None,
                last_history_step: None,
                ignition_time: None,
                max_tg: max_of(&fresh.gas().temperature),
                max_ts: max_solid_temperature(&fresh),
                solid0: b.solid_mass,
                gas0: b.gas_mass,
                wall_before: 0.0,
                min_dt: f64::INFINITY,
                peak_p: None,
                wave_marks: [None; 2],
                burnout_time: None,
                last_consumed: None,
                wave_unknown: false,
            };
            st.track_burn(&fresh);
            (fresh, st)
        }
    };

    // Output files.
    let mut sinks = match dir {
        None => None,
        Some(dir) => Some(open_sinks(
            dir,
            loaded,
            &model,
            &st,
            resumed_from.is_some(),
            opts,
        )?),
    };
    if let Some(c) = cleanup {
        c.apply()?;
    }

    let mut progress = Progress::new(opts, sched.end);
    let n_cells = model.grid().n_cells();
    let (mut qs, mut qg) = (vec![0.0; n_cells], vec![0.0; n_cells]);
    let mut was_active = true;
    let title = case.title.clone();

    // Events at the current state (t = 0 for a fresh run; nothing on resume, since the
    // checkpoint was taken after the events of its step).
    let fresh_start = resumed_from.is_none();
    if fresh_start {
        if let Some(s) = sinks.as_mut() {
            events(&model, &mut st, &sched, s, case, 0.0, false)?;
            pass_checkpoint_times(&mut st, &sched, model.time());
            save_checkpoint(s, &model, &st, wall)?;
        } else {
            advance_schedule(&model, &mut st, &sched);
        }
    }

    // The cell the step trace follows instead of the Δt-limit cell (`IGNIS_WATCH=i,j`,
    // ignored if outside the grid).
    let (nx, ny) = (model.grid().nx(), model.grid().ny());
    let watch = std::env::var("IGNIS_WATCH").ok().and_then(|w| {
        let (i, j) = w.split_once(',')?;
        let (i, j) = (
            i.trim().parse::<usize>().ok()?,
            j.trim().parse::<usize>().ok()?,
        );
        (i < nx && j < ny).then_some(i + nx * j)
    });
    let mut finished = st.done(case, model.time(), sched.end);
    let mut last_info: Option<StepInfo> = None;
    let mut trace = RunTrace::default();
    if resumed_from.is_none() {
        // Nothing has burnt yet (a resumed run's trace starts after its first step).
        trace.record(&model, 0.0, sched.end, true);
    }
    while !finished {
        let t = model.time();
        // Heat sources: hot spot k is on iff this step starts before its heating time; the
        // sources follow the cell's current masses (A8), so they are set before every step.
        let active: Vec<bool> = sched.heating.iter().map(|&h| !reached(t, h)).collect();
        let any = active.iter().any(|&a| a);
        if any || was_active {
            set_hot_spot_sources(
                &mut model,
                case.numerics.hot_spot_solid_mass,
                &spots,
                &active,
                &mut qs,
                &mut qg,
            );
        }
        was_active = any;

        // Δt: the recommendation, capped, ending exactly on the next break.
        let mut dt = st.dt_next;
        if let Some(m) = case.numerics.max_dt {
            dt = dt.min(m);
        }
        let b = sched.next_break(t, st.next_interval);
        let rem = b - t;
        if dt >= rem * (1.0 - 1e-9) {
            dt = rem;
        } else if dt > 0.5 * rem {
            dt = 0.5 * rem;
        }

        let mut tries = 0u32;
        let mut shortened = 0u32;
        let mut checked = true;
        let mut last_overshoot = f64::INFINITY;
        let info = loop {
            let result = if checked {
                model.step_within_limits(dt)
            } else {
                model.step(dt)
            };
            match result {
                Ok(info) => break info,
                // Over its accuracy limits: retry at the Δt they give (not a failure).
                // A change that does not shrink with the step (a discrete event: the last
                // particle of a cell burnt out) cannot be met by shortening: once the
                // overshoot no longer halves, or after MAX_SHORTENINGS, the step is taken
                // as it is.
                Err(StepError::TooLong {
                    suggested,
                    dt: tried,
                    ..
                }) if suggested > 0.0 => {
                    let overshoot = tried / suggested;
                    tracing::debug!(
                        "step of {tried:e} s over its accuracy limits; the limits give {suggested:e} s"
                    );
                    shortened += 1;
                    if overshoot > 0.5 * last_overshoot || shortened > MAX_SHORTENINGS {
                        checked = false;
                    } else {
                        dt = suggested;
                    }
                    last_overshoot = overshoot;
                }
                Err(e) if tries < case.numerics.max_retries => {
                    tracing::debug!("step rejected ({e}); retrying with Δt = {:e} s", 0.5 * dt);
                    tries += 1;
                    dt *= 0.5;
                }
                Err(e) => {
                    progress.finish();
                    return Err(fail(
                        &model,
                        &mut st,
                        sinks.as_mut(),
                        loaded,
                        Failed::Step(e),
                        dt,
                        tries,
                        wall,
                    ));
                }
            }
        };
        st.dt_next = info.dt_next;
        st.min_dt = st.min_dt.min(info.dt);
        if tracing::enabled!(tracing::Level::TRACE) {
            // One line per step at `RUST_LOG=ignis=trace`: Δt, its limit and the state of
            // the cell that set it (what collapses Δt in a failing run).
            // `IGNIS_WATCH=i,j` follows that cell instead.
            let state = watch.or(info.limit_cell).map(|c| {
                let (gas, cells) = (model.gas(), model.cells());
                let g = model.grid();
                let (i, j) = (c % g.nx(), c / g.nx());
                // The face-normal slips the next step's exchange sees (A17): left, right,
                // bottom, top.
                let (sx, sy) = model.face_slip();
                format!(
                    "({}, {}): p {:.4e} θg {:.3e} Mg {:.3e} Tg {:.1} ug ({:.1}, {:.1}) Ms {:.3e} dMs {:.3e} Ts {:.1} us ({:.2}, {:.2}) slip ({:.3}, {:.3}, {:.3}, {:.3})",
                    i,
                    j,
                    gas.pressure[c],
                    cells.theta_g[c],
                    gas.mass[c],
                    gas.temperature[c],
                    gas.velocity_x[c],
                    gas.velocity_y[c],
                    cells.solid_mass[c],
                    cells.solid_mass[c] - model.constraint_solid_mass()[c],
                    cells.temperature_solid[c],
                    cells.velocity_solid_x[c],
                    cells.velocity_solid_y[c],
                    sx[g.xface(i, j)],
                    sx[g.xface(i + 1, j)],
                    sy[g.yface(i, j)],
                    sy[g.yface(i, j + 1)],
                )
            });
            tracing::trace!(
                "step {} t {:e} dt {:e} next {:e} limit {:?} outer {} solid_cg {} {}",
                model.steps(),
                model.time(),
                info.dt,
                info.dt_next,
                info.limit,
                info.outer_iterations,
                info.solid_iterations,
                state.unwrap_or_default()
            );
        }
        let stalled = if info.dt_next.is_nan() || info.dt_next < case.numerics.min_dt {
            let nx = model.grid().nx();
            let at = info
                .limit_cell
                .map(|c| format!(" in cell ({}, {})", c % nx, c / nx))
                .unwrap_or_default();
            Some((
                format!(
                    "the recommended time step {:e} s ({:?}{at}) is below numerics.min_dt = {:e} s",
                    info.dt_next, info.limit, case.numerics.min_dt
                ),
                info.limit_cell,
            ))
        } else if case.numerics.max_steps.is_some_and(|m| model.steps() >= m) {
            Some((
                format!("numerics.max_steps = {} steps reached", model.steps()),
                None,
            ))
        } else {
            None
        };
        st.limiter = format!("{:?}", info.limit);
        st.max_tg = st.max_tg.max(max_of(&model.gas().temperature));
        st.max_ts = st.max_ts.max(max_solid_temperature(&model));
        // A11: GO once the reaction has consumed more than (1 − solid_fraction) of the initial
        // solid (with basis `outside_hot_spots`: of the solid outside the hot-spot cells);
        // solid that left through open sides has not burnt and still counts.
        let b = model.budgets();
        let (solid, solid0) = match &outside {
            None => (b.solid_mass + b.solid_outflow, st.solid0),
            Some((cold, cold0)) => (
                cold.iter()
                    .map(|&c| model.cells().solid_mass[c])
                    .sum::<f64>()
                    + b.solid_outflow,
                *cold0,
            ),
        };
        if st.ignition_time.is_none()
            && solid0 > 0.0
            && solid < case.verdict.solid_fraction * solid0
        {
            st.ignition_time = Some(model.time());
            tracing::debug!("GO at t = {:e} s", model.time());
        }
        // Burn-out: `BURNOUT_CONSUMED` of all the initial solid consumed; it ends the run
        // only after GO (with `verdict.solid_fraction` below 1 − BURNOUT_CONSUMED the run
        // goes on to GO).
        st.track_burn(&model);
        finished = st.done(case, model.time(), sched.end);
        let went_go = st.ignition_time == Some(model.time());
        trace.record(&model, 1.0 - solid / solid0, sched.end, finished || went_go);
        match sinks.as_mut() {
            Some(s) => {
                events(&model, &mut st, &sched, s, case, info.dt, finished)?;
                if !finished && pass_checkpoint_times(&mut st, &sched, model.time()) {
                    save_checkpoint(s, &model, &st, wall)?;
                }
            }
            None => advance_schedule(&model, &mut st, &sched),
        }
        if let (Some((message, cell)), false) = (stalled, finished) {
            progress.finish();
            let e = Stall {
                message,
                dt: info.dt_next,
                cell,
            };
            return Err(fail(
                &model,
                &mut st,
                sinks.as_mut(),
                loaded,
                Failed::Stall(e),
                info.dt,
                0,
                wall,
            ));
        }
        progress.update(&model, &info, st.solid0, false);
        last_info = Some(info);
    }
    if let Some(info) = &last_info {
        progress.update(&model, info, st.solid0, true);
    }
    progress.finish();
    // A resumed run that is finished before its first step (its end time is the
    // checkpoint's): the final record, history row and pictures (each written only if not
    // already there).
    if let (None, Some(_), Some(s)) = (&last_info, resumed_from, sinks.as_mut()) {
        events(&model, &mut st, &sched, s, case, 0.0, true)?;
    }

    let summary = make_summary(&model, &st, loaded, wall, None);
    if let Some(s) = sinks.as_mut() {
        let rows = read_history(&s.dir.join(files::HISTORY)).map_err(out_err)?;
        if !rows.is_empty() {
            let style = HistoryPicture {
                title: if title.is_empty() {
                    "Run history".to_owned()
                } else {
                    format!("{title}: history")
                },
                // The threshold only where the curve is the criterion's quantity.
                go_threshold: case.go_fraction_is_solid_lost().then(|| {
                    (
                        1.0 - case.verdict.solid_fraction,
                        format!(
                            "GO: {} % of the solid consumed",
                            crate::plotting::trim_number(
                                100.0 * (1.0 - case.verdict.solid_fraction),
                                3
                            )
                        ),
                    )
                }),
                ..HistoryPicture::default()
            };
            draw_history(&s.dir.join(files::HISTORY_PNG), &rows, &style).map_err(out_err)?;
        }
        // The final state is checkpointed too, so that the run can be extended (`--resume
        // --set end_time=...`); summary.json, written last, marks the run finished.
        pass_checkpoint_times(&mut st, &sched, model.time());
        save_checkpoint(s, &model, &st, wall)?;
        write_summary(&s.dir.join(files::SUMMARY), &summary).map_err(out_err)?;
    }
    if !opts.quiet {
        tracing::info!(
            "{}: {} at t = {:e} s after {} steps, {:.2} s wall",
            loaded.file,
            verdict_text(summary.verdict),
            summary.t_end_s,
            summary.steps,
            summary.wall_time_s
        );
    }
    Ok(RunOutcome {
        summary,
        out_dir: dir.map(Path::to_path_buf),
        resumed_from,
        already_finished: false,
        trace,
        balance: RunBalance::of(&model, &case.material, &st),
    })
}

fn open_sinks(
    dir: &Path,
    loaded: &LoadedCase,
    model: &Model,
    st: &LoopState,
    resuming: bool,
    opts: &RunOptions,
) -> Result<Sinks, RunError> {
    let geo = geometry(model.grid());
    let capacity = model.particles().len();
    let case = &loaded.case;
    if resuming {
        let keep = Resume::KeepUpTo(model.time());
        let fields = FieldsWriter::resume(&dir.join(files::FIELDS), &geo, &CELL_VARIABLES, keep)
            .map_err(out_err)?;
        if fields.records() != st.records {
            return Err(out_err(format!(
                "{}: {} records up to the checkpoint, expected {}",
                fields.path().display(),
                fields.records(),
                st.records
            )));
        }
        let particles = if case.output.particles {
            // The capacity is the initial particle count, stored in the file itself.
            let cap = particle_capacity(&dir.join(files::PARTICLES))?;
            Some(ParticlesWriter::resume(&dir.join(files::PARTICLES), cap, keep).map_err(out_err)?)
        } else {
            None
        };
        let history = HistoryWriter::resume(&dir.join(files::HISTORY), keep).map_err(out_err)?;
        let vtk = VtkWriter::resume(dir, case.output.vtk, model.time(), fields.records())
            .map_err(out_err)?;
        return Ok(Sinks {
            dir: dir.to_path_buf(),
            fields,
            particles,
            history,
            geometry: geo,
            vtk,
        });
    }
    // An unusable output directory is bad input (exit 2), found before anything is written.
    let dir_name = dir.display().to_string();
    fs::create_dir_all(dir).map_err(|e| {
        input_err(
            &dir_name,
            format!("cannot create the output directory: {e}; give --out a writable path"),
        )
    })?;
    if opts.force {
        clean_run_files(dir)?;
        let _ = fs::remove_dir_all(dir.join(files::CHECKPOINTS));
    }
    crate::output::atomic_write(&dir.join(files::CASE), loaded.source.as_bytes()).map_err(|e| {
        input_err(
            &dir_name,
            format!("cannot write in the output directory: {e}; give --out a writable path"),
        )
    })?;
    let overrides = serde_json::to_string_pretty(&loaded.overrides).map_err(out_err)?;
    crate::output::atomic_write(&dir.join(files::OVERRIDES), overrides.as_bytes())
        .map_err(out_err)?;
    let mut meta = NcMetadata::default();
    if !case.title.is_empty() {
        meta.title = case.title.clone();
    }
    meta.extra
        .push(("case_sha256".to_owned(), loaded.sha256.clone()));
    meta.extra
        .push(("case_file".to_owned(), loaded.file.clone()));
    if !loaded.overrides.is_empty() {
        meta.extra
            .push(("overrides".to_owned(), loaded.overrides.join(" ")));
    }
    let fields = FieldsWriter::create(&dir.join(files::FIELDS), &geo, &CELL_VARIABLES, &meta)
        .map_err(out_err)?;
    let particles = if case.output.particles {
        Some(
            ParticlesWriter::create(&dir.join(files::PARTICLES), capacity, &meta)
                .map_err(out_err)?,
        )
    } else {
        None
    };
    let history = HistoryWriter::create(&dir.join(files::HISTORY)).map_err(out_err)?;
    let vtk = VtkWriter::create(dir, case.output.vtk).map_err(out_err)?;
    Ok(Sinks {
        dir: dir.to_path_buf(),
        fields,
        particles,
        history,
        geometry: geo,
        vtk,
    })
}

fn particle_capacity(path: &Path) -> Result<usize, RunError> {
    let reader = netcdf3::FileReader::open(path)
        .map_err(|e| out_err(format!("{}: {e:?}", path.display())))?;
    reader
        .data_set()
        .dim_size(crate::output::netcdf::PARTICLE_DIM)
        .ok_or_else(|| out_err(format!("{}: no particle dimension", path.display())))
}

/// Advances the output schedule past the current time when nothing is written.
fn advance_schedule(model: &Model, st: &mut LoopState, sched: &Schedule) {
    let t = model.time();
    while reached(t, st.next_interval as f64 * sched.interval) {
        st.next_interval += 1;
    }
    while st.next_time < sched.times.len() && reached(t, sched.times[st.next_time]) {
        st.next_time += 1;
    }
    while st.next_picture < sched.pictures.len() && reached(t, sched.pictures[st.next_picture]) {
        st.next_picture += 1;
    }
}

/// Writes what is due at the current state.
#[allow(clippy::too_many_arguments)]
fn events(
    model: &Model,
    st: &mut LoopState,
    sched: &Schedule,
    s: &mut Sinks,
    case: &Case,
    dt: f64,
    last: bool,
) -> Result<(), RunError> {
    let t = model.time();
    let mut record = last;
    while reached(t, st.next_interval as f64 * sched.interval) {
        st.next_interval += 1;
        record = true;
    }
    while st.next_time < sched.times.len() && reached(t, sched.times[st.next_time]) {
        st.next_time += 1;
        record = true;
    }
    let mut picture = last;
    while st.next_picture < sched.pictures.len() && reached(t, sched.pictures[st.next_picture]) {
        st.next_picture += 1;
        picture = true;
    }
    if record && st.last_record_time.map(f64::to_bits) != Some(t.to_bits()) {
        s.fields
            .write(&field_snapshot(model, s.geometry))
            .map_err(out_err)?;
        if let Some(p) = s.particles.as_mut() {
            p.write(&particle_snapshot(model)).map_err(out_err)?;
        }
        s.vtk
            .write(
                &field_snapshot(model, s.geometry),
                &particle_snapshot(model),
            )
            .map_err(out_err)?;
        st.records += 1;
        st.last_record_time = Some(t);
    }
    if picture && st.last_picture_time.map(f64::to_bits) != Some(t.to_bits()) {
        draw_pictures(&s.dir, model, &s.geometry)?;
        st.last_picture_time = Some(t);
    }
    let step = model.steps();
    let due = record || last || step.is_multiple_of(case.output.history_every);
    if due && st.last_history_step != Some(step) {
        s.history
            .append(&history_row(model, st, dt))
            .map_err(out_err)?;
        st.last_history_step = Some(step);
    }
    Ok(())
}

/// Moves the next checkpoint time past `t`; whether a checkpoint time was reached.
fn pass_checkpoint_times(st: &mut LoopState, sched: &Schedule, t: f64) -> bool {
    let mut passed = false;
    while reached(t, st.next_checkpoint as f64 * sched.checkpoint_interval) {
        st.next_checkpoint += 1;
        passed = true;
    }
    passed
}

fn save_checkpoint(
    s: &mut Sinks,
    model: &Model,
    st: &LoopState,
    wall: Instant,
) -> Result<(), RunError> {
    s.history.sync().map_err(out_err)?;
    let mut run = st.clone();
    run.wall_before = st.wall_before + wall.elapsed().as_secs_f64();
    let saved = Saved {
        run,
        model: model.checkpoint(),
    };
    let file = checkpoint_file(&s.dir, model.time());
    if let Some(parent) = file.parent() {
        fs::create_dir_all(parent).map_err(out_err)?;
    }
    write_checkpoint(&file, RUN_STATE_VERSION, &saved).map_err(out_err)
}

fn make_summary(
    model: &Model,
    st: &LoopState,
    loaded: &LoadedCase,
    wall: Instant,
    failure: Option<Failure>,
) -> Summary {
    let b = model.budgets();
    let initial = st.solid0 + st.gas0;
    let now = b.solid_mass + b.gas_mass + b.gas_outflow + b.solid_outflow;
    let t = model.time();
    Summary {
        verdict: if st.ignition_time.is_some() {
            Verdict::Go
        } else {
            Verdict::NoGo
        },
        t_end_s: t,
        stopped_early: failure.is_some() || !reached(t, loaded.case.end_time),
        ignition_time_s: st.ignition_time,
        burnout_time_s: st.burnout_time,
        solid_mass_initial_kg_per_m: st.solid0,
        solid_mass_final_kg_per_m: b.solid_mass,
        gas_mass_initial_kg_per_m: st.gas0,
        gas_mass_final_kg_per_m: b.gas_mass,
        gas_mass_outflow_kg_per_m: b.gas_outflow,
        mass_balance_error: if initial > 0.0 {
            ((now - initial) / initial).abs()
        } else {
            0.0
        },
        max_gas_temperature_k: st.max_tg,
        max_solid_temperature_k: st.max_ts,
        max_pressure_pa: st.peak_p.map(|(p, _, _)| p),
        max_pressure_cell: st.peak_p.map(|(_, c, _)| {
            let nx = model.grid().nx();
            [c % nx, c / nx]
        }),
        max_pressure_time_s: st.peak_p.map(|(_, _, t)| t),
        wave_speed_m_per_s: if st.wave_unknown {
            None
        } else {
            wave_speed(&loaded.case, st.wave_marks)
        },
        steps: model.steps(),
        wall_time_s: st.wall_before + wall.elapsed().as_secs_f64(),
        case_sha256: loaded.sha256.clone(),
        failure,
    }
}

/// Ends a run after an incurable step failure: diagnostic, final record of the last good
/// state, summary with `failure`.
#[allow(clippy::too_many_arguments)]
fn fail(
    model: &Model,
    st: &mut LoopState,
    sinks: Option<&mut Sinks>,
    loaded: &LoadedCase,
    e: Failed,
    dt: f64,
    tries: u32,
    wall: Instant,
) -> RunError {
    let e = match e {
        Failed::Step(e) => e,
        Failed::Stall(s) => {
            let nx = model.grid().nx();
            let failure = Failure {
                time_s: model.time(),
                step: model.steps(),
                cell: s.cell.map(|c| [c % nx, c / nx]),
                quantity: "time_step".to_owned(),
                value: s.dt,
                message: s.message,
            };
            return finish_failure(model, st, sinks, loaded, failure, dt, wall);
        }
    };
    let nx = model.grid().nx();
    let ij = |c: usize| Some([c % nx, c / nx]);
    let (cell, quantity, value) = match &e {
        StepError::BadTimeStep { dt } => (None, "time_step".to_owned(), *dt),
        StepError::OutOfRange {
            cell,
            quantity,
            value,
            ..
        } => (ij(*cell), quantity_name(*quantity), *value),
        StepError::OuterIterations { cell, value, .. } => {
            (ij(*cell), "volume_residual".to_owned(), *value)
        }
        StepError::LinearSolver { .. } => (None, "linear_solver".to_owned(), f64::NAN),
        StepError::TooLong { dt, cell, .. } => (cell.and_then(ij), "time_step".to_owned(), *dt),
        StepError::SolidMomentum { residual, .. } => {
            (None, "solid_momentum_residual".to_owned(), *residual)
        }
        StepError::Exchange { cell, .. } => (ij(*cell), "exchange".to_owned(), f64::NAN),
    };
    let failure = Failure {
        time_s: model.time(),
        step: model.steps(),
        cell,
        quantity,
        value,
        message: format!(
            "{e}; step rejected {} times (not counting shortenings for the accuracy limits), the last with Δt = {dt:e} s",
            tries + 1
        ),
    };
    finish_failure(model, st, sinks, loaded, failure, dt, wall)
}

/// Why a run cannot go on.
enum Failed {
    /// A step rejected more often than allowed.
    Step(StepError),
    /// The time step collapsed or the step budget ran out.
    Stall(Stall),
}

struct Stall {
    message: String,
    dt: f64,
    /// The cell that set the collapsed time step, if a cell-local limit did.
    cell: Option<usize>,
}

/// The final record, history row and summary of a failed run.
fn finish_failure(
    model: &Model,
    st: &mut LoopState,
    sinks: Option<&mut Sinks>,
    loaded: &LoadedCase,
    failure: Failure,
    dt: f64,
    wall: Instant,
) -> RunError {
    let summary = make_summary(model, st, loaded, wall, Some(failure));
    if let Some(s) = sinks {
        let t = model.time();
        if st.last_record_time.map(f64::to_bits) != Some(t.to_bits()) {
            let _ = s.fields.write(&field_snapshot(model, s.geometry));
            if let Some(p) = s.particles.as_mut() {
                let _ = p.write(&particle_snapshot(model));
            }
            let _ = s.vtk.write(
                &field_snapshot(model, s.geometry),
                &particle_snapshot(model),
            );
        }
        let _ = s.history.append(&history_row(model, st, dt));
        let _ = s.history.sync();
        if let Err(e) = write_summary(&s.dir.join(files::SUMMARY), &summary) {
            return out_err(e);
        }
    }
    RunError::Numerical {
        summary: Box::new(summary),
        balance: RunBalance::of(model, &loaded.case.material, st),
    }
}

/// `GO` / `NO_GO`, as in `summary.json`.
pub fn verdict_text(v: Verdict) -> &'static str {
    match v {
        Verdict::Go => "GO",
        Verdict::NoGo => "NO_GO",
    }
}

fn quantity_name(q: ignis_solver::Quantity) -> String {
    use ignis_solver::Quantity as Q;
    match q {
        Q::Pressure => "pressure",
        Q::GasFraction => "theta_g",
        Q::GasMass => "gas_mass",
        Q::GasTemperature => "temperature_gas",
        Q::VolumeResidual => "volume_residual",
    }
    .to_owned()
}

// ---------------------------------------------------------------------------------------------
// check
// ---------------------------------------------------------------------------------------------

/// `ignis check`: a one-paragraph description of a valid case (what would be run).
pub fn describe(loaded: &LoadedCase) -> String {
    let c = &loaded.case;
    let g = &c.grid;
    let cells = c.initial_cells();
    let solid_cells = cells.iter().filter(|s| s.theta_g < 1.0).count();
    format!(
        "{}: ok — {}{} × {} cells over {} m × {} m, {} cells with solid ({} particles per cell), \
         {} hot spot(s), end at {} s, a field record every {} s",
        loaded.file,
        if c.title.is_empty() {
            String::new()
        } else {
            format!("\"{}\": ", c.title)
        },
        g.nx,
        g.ny,
        g.lx,
        g.ly,
        solid_cells,
        c.numerics.particles_per_cell * c.numerics.particles_per_cell,
        c.hot_spots.len(),
        c.end_time,
        c.output.interval
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use ignis_grid::Boundaries;
    use ignis_laws::PBX9501;
    use ignis_solver::Params;

    /// A8 with `HotSpotSolidMass::Exchange`: the solid's source is sized by the solid the
    /// exchange heats, so a cell without particles of its own — a burnt-out hot cell, which
    /// still holds the smooth solid of its neighbours' particles — gives its solid nothing;
    /// with the default `Smooth` that smooth solid sizes a source the exchange then gives
    /// to the cell's gas.
    #[test]
    fn hot_spot_source_follows_the_chosen_solid_mass() {
        let m = PBX9501;
        let grid = Grid::new(5, 5, 5e-3, 5e-3, [0.0, 0.0]).unwrap();
        let centre = grid.cell(2, 2);
        let (p, t) = (50.33e6, 300.0);
        let particles = Particles::seed(&grid, 2, |c| {
            (c != centre).then_some(CellSeed {
                density: m.solid_density(p, t),
                solid_fraction: 0.95,
                temperature: t,
                velocity: [0.0; 2],
            })
        })
        .unwrap();
        let gas = GasState::uniform(&grid, &m, 0.05, p, t, [0.0; 2]);
        let b = Boundaries::all(BoundaryCondition::Pressure {
            pressure: p,
            temperature: t,
        });
        let mut model = Model::new(grid, b, m, Params::default(), gas, particles).unwrap();
        let beside = grid.cell(1, 2);
        let rate = 8.4e6;
        let spots = vec![(1e-4, vec![(centre, rate), (beside, rate)])];
        let n = grid.n_cells();
        let v = grid.cell_volume();
        let smooth = model.cells().solid_mass[centre];
        assert!(
            smooth > 0.1 * m.solid_density(p, t) * v,
            "the centre holds its neighbours' smooth solid"
        );
        let (mut qs, mut qg) = (vec![0.0; n], vec![0.0; n]);
        for basis in [HotSpotSolidMass::Exchange, HotSpotSolidMass::Smooth] {
            set_hot_spot_sources(&mut model, basis, &spots, &[true], &mut qs, &mut qg);
            let heat = model.checkpoint();
            let (centre_mass, beside_mass) = match basis {
                HotSpotSolidMass::Exchange => (0.0, model.exchange_solid_mass()[beside]),
                HotSpotSolidMass::Smooth => (smooth, model.cells().solid_mass[beside]),
            };
            assert_eq!(heat.heat_solid[centre], centre_mass / v * m.cp_solid * rate);
            assert!(beside_mass > 0.0);
            assert_eq!(heat.heat_solid[beside], beside_mass / v * m.cp_solid * rate);
            let want_g = model.gas().mass[centre] / v * m.cp_gas * rate;
            assert_eq!(heat.heat_gas[centre], want_g);
        }
    }
}
