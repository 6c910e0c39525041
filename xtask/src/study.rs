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
    /// The run cache's folder (`None`: `target/xtask/cache` of the repository).
    pub cache_dir: Option<PathBuf>,
    /// Whether the study needs every run's history (for its history picture): a cached
    /// run without one (stored before histories were kept) is then run again.
    pub need_history: bool,
}

/// Runs the case at a batch of hot-spot temperatures in parallel, in-process.
struct CaseEvaluator<'a> {
    loaded: &'a LoadedCase,
    cache: RunCache,
    code: String,
    pool: &'a rayon::ThreadPool,
    need_history: bool,
}

impl CaseEvaluator<'_> {
    fn run_one(&self, t: f64) -> Result<RunRecord, SearchError> {
        let key = RunCache::key(&self.loaded.source, &self.loaded.overrides, t, &self.code);
        if let Some(rec) = self.cache.get(&key) {
            // A FAILED run has no history to keep; any other entry without one is from
            // before histories were kept: a miss when the study draws them.
            if !self.need_history || rec.history.is_some() || rec.verdict == Verdict::Failed {
                return Ok(rec);
            }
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
                let history = Some(outcome.trace);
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
                    history,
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
                history: None,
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

/// The number of cores (1 if unknown): the default number of runs in parallel.
pub fn cores() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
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
        cache: RunCache::new(
            settings
                .cache_dir
                .clone()
                .unwrap_or_else(|| xtask_dir().join("cache")),
            settings.use_cache,
        ),
        code: code_identity(),
        pool,
        need_history: settings.need_history,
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

/// Writes `report` as pretty JSON to `path` (creating its folder), without the runs'
/// histories (they stay in the run cache and go into the history picture).
pub fn write_report(path: &Path, report: &StudyReport) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let mut bare = report.clone();
    for r in &mut bare.runs {
        r.history = None;
    }
    // Atomically (temporary file + rename): `gather` may read reports while tasks run.
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, serde_json::to_string_pretty(&bare)?)
        .with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))
}

/// The history picture's path of the report at `report`: `<stem>-histories.png` beside it.
pub fn histories_path(report: &Path) -> PathBuf {
    let stem = report
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "report".into());
    report.with_file_name(format!("{stem}-histories.png"))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A cache entry written before histories were kept (no `history` key) is used as it
    /// is by studies that draw no histories, and is a miss for one that does (the run is
    /// repeated and stored with its history).
    #[test]
    fn entries_without_history_are_misses_only_when_histories_are_needed() {
        let tmp = tempfile::tempdir().unwrap();
        let case = repo_root().join("cases").join("hotspot-coarse.ron");
        let loaded = load_case(&case, &["end_time=2e-4"]).unwrap();
        let pool = pool(1).unwrap();
        let t = 700.0;
        let code = code_identity();
        let key = RunCache::key(&loaded.source, &loaded.overrides, t, &code);
        // An old entry, as the JSON of the earlier format (and a verdict no run would give
        // here, so that a reused entry is told from a rerun).
        let old = format!(
            r#"{{"temperature_k": {t:?}, "verdict": "GO", "ignition_time_s": 1e-4, "wall_time_s": 3.0, "cached": false}}"#
        );
        std::fs::write(tmp.path().join(format!("{key}.json")), old).unwrap();
        let eval = |need_history| CaseEvaluator {
            loaded: &loaded,
            cache: RunCache::new(tmp.path(), true),
            code: code.clone(),
            pool: &pool,
            need_history,
        };
        let reused = eval(false).run_one(t).unwrap();
        assert!(reused.cached && reused.history.is_none());
        assert_eq!(reused.verdict, Verdict::Go);

        let rerun = eval(true).run_one(t).unwrap();
        assert!(!rerun.cached);
        assert_eq!(
            rerun.verdict,
            Verdict::NoGo,
            "700 K for 0.2 ms does not ignite"
        );
        let h = rerun.history.as_ref().expect("a fresh run has its history");
        assert_eq!(h.time_s.last().copied(), Some(2e-4));
        // Stored in place of the old entry, with its history.
        let back = RunCache::new(tmp.path(), true).get(&key).unwrap();
        assert_eq!(back.history, rerun.history);
        assert_eq!(back.verdict, Verdict::NoGo);
    }
}
