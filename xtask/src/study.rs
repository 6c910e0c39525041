//! Critical-temperature studies of real ignis cases: the [`Evaluator`] that runs the
//! driver in-process (several runs in parallel on a rayon pool), with the resumable
//! cache, and the helpers the study tasks share.

use crate::bisect::{find_tc, Evaluator, RunRecord, SearchError, SearchParams, Verdict};
use crate::cache::{file_sha256, RunCache};
use crate::report::{run_line, StudyReport};
use anyhow::{bail, Context, Result};
use ignis::output::summary::Verdict as RunVerdict;
use ignis::run::{execute, load_case, LoadedCase, RunError, RunOptions};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The workspace root (xtask lives one level below it).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask has a parent directory")
        .to_path_buf()
}

/// Where xtask keeps its cache and reports.
pub fn xtask_dir() -> PathBuf {
    repo_root().join("target").join("xtask")
}

/// The identity of the model code for the cache (see `xtask/build.rs`), so that a
/// changed model never reuses results of older code.
pub fn code_identity() -> String {
    // A hash of the model code's sources, computed by build.rs: cached runs stay valid
    // across changes to xtask itself and are invalidated by any change to the model.
    env!("IGNIS_MODEL_ID").to_string()
}

/// Settings of one study besides the case.
#[derive(Debug, Clone)]
pub struct StudySettings {
    /// Bracket and tolerance.
    pub search: SearchParams,
    /// Overrides applied to every run.
    pub overrides: Vec<String>,
    /// Whether cached runs are reused.
    pub use_cache: bool,
    /// Print one line per run.
    pub verbose: bool,
}

/// Runs the case at a batch of hot-spot temperatures in parallel, in-process.
struct CaseEvaluator<'a> {
    loaded: &'a LoadedCase,
    cache: RunCache,
    code: String,
    pool: &'a rayon::ThreadPool,
}

impl CaseEvaluator<'_> {
    fn run_one(&self, t: f64) -> Result<RunRecord, SearchError> {
        let key = RunCache::key(&self.loaded.source, &self.loaded.overrides, t, &self.code);
        if let Some(rec) = self.cache.get(&key) {
            return Ok(rec);
        }
        let err = |message: String| SearchError::Run {
            temperature: t,
            message,
        };
        let case = self
            .loaded
            .with_overrides(&[format!("hot_spots.temperature={t:?}")])
            .map_err(|e| err(e.to_string()))?;
        let started = Instant::now();
        let result = execute(
            &case,
            &RunOptions {
                quiet: true,
                ..Default::default()
            },
        );
        let rec = match result {
            Ok(outcome) => {
                let s = outcome.summary;
                RunRecord {
                    temperature_k: t,
                    verdict: match s.verdict {
                        RunVerdict::Go => Verdict::Go,
                        RunVerdict::NoGo => Verdict::NoGo,
                    },
                    ignition_time_s: s.ignition_time_s,
                    wall_time_s: started.elapsed().as_secs_f64(),
                    cached: false,
                    failure: None,
                }
            }
            // A numerical failure is a result of the model at this temperature: the run
            // is recorded as FAILED (reported, kept out of the bracket), not fatal.
            Err(e @ RunError::Numerical { .. }) => RunRecord {
                temperature_k: t,
                verdict: Verdict::Failed,
                ignition_time_s: None,
                wall_time_s: started.elapsed().as_secs_f64(),
                cached: false,
                failure: Some(e.to_string()),
            },
            Err(other) => return Err(err(other.to_string())),
        };
        // A failed cache write only costs a repeat later; the study goes on.
        if let Err(e) = self.cache.put(&key, &rec) {
            eprintln!("warning: could not cache the run at {t} K: {e}");
        }
        Ok(rec)
    }
}

impl Evaluator for CaseEvaluator<'_> {
    fn evaluate(&mut self, temps: &[f64]) -> Result<Vec<RunRecord>, SearchError> {
        let this = &*self;
        this.pool
            .install(|| temps.par_iter().map(|&t| this.run_one(t)).collect())
    }
}

/// A rayon pool of `jobs` threads for parallel runs.
pub fn pool(jobs: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .context("building the thread pool")
}

/// Runs one critical-temperature study of `case_path`.
pub fn critical_temperature(
    case_path: &Path,
    settings: &StudySettings,
    pool: &rayon::ThreadPool,
) -> Result<StudyReport> {
    let started = Instant::now();
    let loaded = load_case(case_path, &settings.overrides).map_err(|e| anyhow::anyhow!("{e}"))?;
    if loaded.case.hot_spots.is_empty() {
        bail!(
            "{}: the case has no hot spots, so there is no hot-spot temperature to vary",
            case_path.display()
        );
    }
    let mut eval = CaseEvaluator {
        loaded: &loaded,
        cache: RunCache::new(xtask_dir().join("cache"), settings.use_cache),
        code: code_identity(),
        pool,
    };
    let verbose = settings.verbose;
    let study = find_tc(&settings.search, &mut eval, &mut |r| {
        if verbose {
            println!("{}", run_line(r));
        }
    })
    .map_err(|e| anyhow::anyhow!("{}: {e}", case_path.display()))?;
    if !study.anomalies.is_empty() {
        eprintln!(
            "!!! NON-MONOTONE RESULT for {}: GO below NO_GO at",
            case_path.display()
        );
        for a in &study.anomalies {
            eprintln!(
                "!!!   GO at {:.3} K but NO_GO at {:.3} K",
                a.go_at_k, a.no_go_at_k
            );
        }
        eprintln!("!!! The reported Tc is the lowest transition found.");
    }
    let failed: Vec<&RunRecord> = study
        .runs
        .iter()
        .filter(|r| r.verdict == Verdict::Failed)
        .collect();
    if !failed.is_empty() {
        eprintln!(
            "!!! {} run(s) of {} FAILED numerically and take no part in the bracket:",
            failed.len(),
            case_path.display()
        );
        for r in &failed {
            eprintln!(
                "!!!   {:.3} K: {}",
                r.temperature_k,
                r.failure.as_deref().unwrap_or("(no diagnostic)")
            );
        }
        if failed
            .iter()
            .any(|r| r.temperature_k > study.no_go_k && r.temperature_k < study.go_k)
        {
            if study.go_k - study.no_go_k > 2.0 * settings.search.tol {
                eprintln!(
                    "!!! A failure lies inside the bracket: it was not narrowed to the tolerance."
                );
            } else {
                eprintln!(
                    "!!! A failure lies inside the bracket (the bracket is within the tolerance)."
                );
            }
        }
    }
    Ok(StudyReport::new(
        case_path.display().to_string(),
        file_sha256(case_path).with_context(|| format!("hashing {}", case_path.display()))?,
        settings.overrides.clone(),
        settings.search.tol,
        settings.search.jobs,
        study,
        started.elapsed().as_secs_f64(),
    ))
}

/// Runs `case` (with `overrides`) at hot-spot temperature `t` with full output into
/// `dir` (replacing it): what a user looks at after a study — the GO run at the upper end
/// of the bracket, with its pictures.
pub fn run_with_output(case: &Path, overrides: &[String], t: f64, dir: &Path) -> Result<()> {
    let mut sets = overrides.to_vec();
    sets.push(format!("hot_spots.temperature={t:?}"));
    let loaded = load_case(case, &sets).map_err(|e| anyhow::anyhow!("{e}"))?;
    println!(
        "output: {} at {t:.3} K (the lowest GO) -> {}",
        case.display(),
        dir.display()
    );
    let outcome = execute(
        &loaded,
        &RunOptions {
            out_dir: Some(dir.to_path_buf()),
            quiet: true,
            force: true,
            ..Default::default()
        },
    )
    .map_err(|e| anyhow::anyhow!("{}: {e}", case.display()))?;
    let verdict = match outcome.summary.verdict {
        RunVerdict::Go => "GO",
        RunVerdict::NoGo => "NO_GO",
    };
    println!(
        "output: {verdict} at {:.3} ms; fields, history and pictures in {}",
        outcome.summary.t_end_s * 1e3,
        dir.display()
    );
    Ok(())
}

/// Writes `report` as pretty JSON to `path` (creating its folder).
pub fn write_report(path: &Path, report: &StudyReport) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(path, serde_json::to_string_pretty(report)?)
        .with_context(|| format!("writing {}", path.display()))
}

/// The default report path of a study of `case` with `overrides`.
pub fn default_report_path(case: &Path, overrides: &[String]) -> PathBuf {
    let stem = case
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "case".into());
    let key = RunCache::key(&case.display().to_string(), overrides, 0.0, "report");
    xtask_dir()
        .join("reports")
        .join(format!("critical-temp-{stem}-{}.json", &key[..12]))
}
