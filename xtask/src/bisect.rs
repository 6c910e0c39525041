//! The GO/NO-GO search for the critical hot-spot temperature Tc.
//!
//! The search is generic over how one temperature is evaluated (a real ignis run, or a
//! synthetic verdict function in the tests). It proceeds in rounds; every round hands a
//! batch of temperatures to the evaluator, which may run them in parallel:
//!
//! 1. **Bracketing.** With `lo`/`hi` given, both ends are evaluated first. Otherwise the
//!    search starts at `start` and expands geometrically (step, 2·step, 4·step, …) away
//!    from the verdict it sees — downwards while it sees GO, upwards while it sees NO GO —
//!    until it holds a NO GO below a GO. While every run so far has FAILED it steps down
//!    from the lowest failure (failures come after ignition, in the violent phase). With `jobs = N`, each expansion round evaluates
//!    the next N expansion points at once; the first round evaluates the start and the
//!    first N − 1 points above it.
//! 2. **k-section.** With the bracket `[a, b]` (NO GO at `a`, GO at `b`), each round
//!    evaluates `N` equally spaced interior points, so the bracket shrinks by a factor
//!    `N + 1` per round (plain bisection for `N = 1`).
//!    A FAILED run inside the bracket caps the next points below it (a GO found below
//!    the failure takes it out of the bracket); only when nothing is left between the
//!    NO GO end and the failure does the search stop with a wider bracket.
//! 3. **Stop** when `b − a ≤ 2·tol`; `Tc` is reported as the midpoint `(a + b)/2`, so it
//!    is within `±tol` of every temperature in the final bracket.
//!
//! **Non-monotone results.** If a GO is ever seen below a NO GO, the verdict is not a
//! monotone function of temperature there (a physical or numerical surprise the user must
//! know about). The search records every such pair in [`Study::anomalies`], and goes on
//! with the *lowest* GO as the upper end of the bracket and the highest NO GO below it
//! as the lower end, i.e. it reports the lowest transition it found (the conservative
//! answer for safety). The caller prints the anomalies loudly.

use serde::{Deserialize, Serialize};

/// Outcome of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Verdict {
    /// Ignition.
    #[serde(rename = "GO")]
    Go,
    /// No ignition.
    #[serde(rename = "NO_GO")]
    NoGo,
    /// The run stopped on a numerical failure before a verdict: it takes no part in the
    /// bracket, and the caller reports it loudly.
    #[serde(rename = "FAILED")]
    Failed,
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Go => "GO",
            Verdict::NoGo => "NO_GO",
            Verdict::Failed => "FAILED",
        })
    }
}

/// One evaluated temperature.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Hot-spot temperature (K).
    pub temperature_k: f64,
    /// The run's verdict.
    pub verdict: Verdict,
    /// Ignition time (s), for GO runs.
    pub ignition_time_s: Option<f64>,
    /// Wall-clock time of the run (s); the original run's time for cached results.
    pub wall_time_s: f64,
    /// Whether the result came from the cache.
    #[serde(default)]
    pub cached: bool,
    /// For a FAILED run, the diagnostic of the numerical failure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// The run's thinned history (max solid temperature and burnt fraction against time),
    /// when known: kept in the run cache for the study's history picture, left out of the
    /// JSON report. `None` for FAILED runs and for cache entries written before histories
    /// were kept.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub history: Option<ignis::run::RunTrace>,
}

/// Search settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchParams {
    /// Known (or guessed) NO GO temperature (K).
    pub lo: Option<f64>,
    /// Known (or guessed) GO temperature (K).
    pub hi: Option<f64>,
    /// Half-width of the final bracket (K).
    pub tol: f64,
    /// Temperatures evaluated per round.
    pub jobs: usize,
    /// Start of the automatic bracketing (K).
    pub start: f64,
    /// First expansion step of the automatic bracketing (K).
    pub step: f64,
    /// Lowest temperature ever tried (K); bracketing fails below it.
    pub floor: f64,
    /// Highest temperature ever tried (K).
    pub ceiling: f64,
}

impl Default for SearchParams {
    fn default() -> Self {
        Self {
            lo: None,
            hi: None,
            tol: 0.5,
            jobs: 1,
            start: 600.0,
            step: 25.0,
            floor: 301.0,
            ceiling: 5000.0,
        }
    }
}

/// A pair of runs whose verdicts contradict monotonicity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Anomaly {
    /// Temperature of a GO run (K).
    pub go_at_k: f64,
    /// A higher temperature whose run was NO GO (K).
    pub no_go_at_k: f64,
}

/// Result of a search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Study {
    /// Estimated critical temperature, the bracket midpoint (K).
    pub tc_k: f64,
    /// Highest NO GO below the lowest GO (K).
    pub no_go_k: f64,
    /// Lowest GO (K).
    pub go_k: f64,
    /// Every run in evaluation order.
    pub runs: Vec<RunRecord>,
    /// Non-monotone pairs found.
    pub anomalies: Vec<Anomaly>,
}

/// Why a search could not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SearchError {
    /// Bad settings.
    #[error("invalid search settings: {0}")]
    Params(String),
    /// The expansion hit the floor or ceiling without finding both verdicts.
    #[error("no bracket: every run between {lowest} K and {highest} K was {verdict}")]
    NoBracket {
        /// Lowest temperature tried.
        lowest: f64,
        /// Highest temperature tried.
        highest: f64,
        /// The one verdict seen.
        verdict: Verdict,
    },
    /// The evaluator failed.
    #[error("run at {temperature} K failed: {message}")]
    Run {
        /// Temperature of the failing run.
        temperature: f64,
        /// What went wrong.
        message: String,
    },
}

/// Evaluates a batch of temperatures (possibly in parallel), returning one record per
/// temperature in the same order, or the first failure.
pub trait Evaluator {
    /// Runs every temperature of `temps`.
    fn evaluate(&mut self, temps: &[f64]) -> Result<Vec<RunRecord>, SearchError>;
}

impl<F> Evaluator for F
where
    F: FnMut(&[f64]) -> Result<Vec<RunRecord>, SearchError>,
{
    fn evaluate(&mut self, temps: &[f64]) -> Result<Vec<RunRecord>, SearchError> {
        self(temps)
    }
}

/// Finds the critical temperature. `on_run` is called for every record as it arrives.
pub fn find_tc(
    params: &SearchParams,
    evaluator: &mut dyn Evaluator,
    on_run: &mut dyn FnMut(&RunRecord),
) -> Result<Study, SearchError> {
    validate(params)?;
    let mut runs: Vec<RunRecord> = Vec::new();
    let mut run_batch = |temps: Vec<f64>, runs: &mut Vec<RunRecord>| -> Result<(), SearchError> {
        let records = evaluator.evaluate(&temps)?;
        if records.len() != temps.len() {
            return Err(SearchError::Run {
                temperature: temps[0],
                message: format!(
                    "evaluator returned {} results for {} temperatures",
                    records.len(),
                    temps.len()
                ),
            });
        }
        for r in records {
            on_run(&r);
            runs.push(r);
        }
        Ok(())
    };

    // 1. Bracketing.
    let mut initial = Vec::new();
    if let Some(lo) = params.lo {
        initial.push(lo);
    }
    if let Some(hi) = params.hi {
        initial.push(hi);
    }
    let mut step = params.step;
    if initial.is_empty() {
        // Every job of the first round is used: the start, and the first expansion
        // points above it (as if the start were NO GO; if it is GO the search expands
        // downwards from it as usual, the extra runs then being GO runs above it).
        initial.push(params.start);
        for k in 1..params.jobs {
            let t = (params.start + step * f64::powi(2.0, k as i32 - 1)).min(params.ceiling);
            if !initial.contains(&t) {
                initial.push(t);
            }
        }
        step *= f64::powi(2.0, params.jobs as i32 - 1);
    }
    run_batch(initial, &mut runs)?;
    while bracket(&runs).is_none() {
        let decided = || runs.iter().filter(|r| r.verdict != Verdict::Failed);
        if decided().next().is_none() {
            // Every run so far failed. Numerical failures come in the violent phase after
            // ignition, so a decided run is looked for below the lowest failure, stepping
            // down geometrically (a NO GO found there is then capped by the failures
            // above it, below).
            let lowest_failed = runs
                .iter()
                .map(|r| r.temperature_k)
                .fold(f64::INFINITY, f64::min);
            let mut batch = Vec::with_capacity(params.jobs);
            for k in 0..params.jobs {
                let t = (lowest_failed - step * f64::powi(2.0, k as i32)).max(params.floor);
                if batch.contains(&t) || runs.iter().any(|r| r.temperature_k == t) {
                    break;
                }
                batch.push(t);
            }
            if batch.is_empty() {
                return Err(SearchError::Run {
                    temperature: lowest_failed,
                    message: format!(
                        "every run failed numerically, down to the floor of {} K",
                        params.floor
                    ),
                });
            }
            step *= f64::powi(2.0, params.jobs as i32);
            run_batch(batch, &mut runs)?;
            continue;
        }
        // No bracket: either there is a GO but no NO GO below the lowest GO (every NO GO
        // lies above it: expand down from the lowest GO), or everything decided is NO GO
        // (expand up from the highest NO GO). Failed runs do not count.
        let lowest_go = decided()
            .filter(|r| r.verdict == Verdict::Go)
            .map(|r| r.temperature_k)
            .fold(f64::INFINITY, f64::min);
        let highest_no_go = decided()
            .filter(|r| r.verdict == Verdict::NoGo)
            .map(|r| r.temperature_k)
            .fold(f64::NEG_INFINITY, f64::max);
        let down = lowest_go.is_finite();
        // A failure above the highest NO GO caps the upward expansion: probe between the
        // two instead of stepping further up into failing territory.
        let cap = lowest_failure(&runs, highest_no_go, f64::INFINITY);
        if !down && cap.is_finite() {
            if cap - highest_no_go <= 2.0 * params.tol {
                return Err(SearchError::Run {
                    temperature: cap,
                    message: format!(
                        "no GO found: every run up to {highest_no_go} K was NO_GO and the run \
                         at {cap} K failed numerically"
                    ),
                });
            }
            run_batch(interior_points(highest_no_go, cap, params.jobs), &mut runs)?;
            continue;
        }
        let mut batch = Vec::with_capacity(params.jobs);
        for k in 0..params.jobs {
            let offset = step * f64::powi(2.0, k as i32);
            // Clamp to the limits so that the limit itself is tried once before giving up.
            let t = if down {
                (lowest_go - offset).max(params.floor)
            } else {
                (highest_no_go + offset).min(params.ceiling)
            };
            if batch.contains(&t) || runs.iter().any(|r| r.temperature_k == t) {
                break;
            }
            batch.push(t);
        }
        if batch.is_empty() {
            let (lowest, highest) = if down {
                (
                    lowest_go,
                    decided()
                        .map(|r| r.temperature_k)
                        .fold(f64::NEG_INFINITY, f64::max),
                )
            } else {
                (
                    decided()
                        .map(|r| r.temperature_k)
                        .fold(f64::INFINITY, f64::min),
                    highest_no_go,
                )
            };
            let verdict = if down { Verdict::Go } else { Verdict::NoGo };
            return Err(SearchError::NoBracket {
                lowest,
                highest,
                verdict,
            });
        }
        step *= f64::powi(2.0, params.jobs as i32);
        run_batch(batch, &mut runs)?;
    }

    // 2. k-section. A failed run inside the bracket caps the narrowing like a failure
    // caps the expansion: the next points lie between the NO GO end and the lowest
    // failure, so that a GO below the failure (which takes the failure out of the
    // bracket) is still found; if there is none down to within 2·tol of the failure,
    // the bracket is reported as it stands (wider than asked), with the failure in `runs`.
    loop {
        let (a, b) = bracket(&runs).expect("a bracket, once found, persists");
        if b - a <= 2.0 * params.tol {
            break;
        }
        let failure = lowest_failure(&runs, a, b);
        let top = if failure.is_finite() {
            if failure - a <= 2.0 * params.tol {
                break;
            }
            failure
        } else {
            b
        };
        run_batch(interior_points(a, top, params.jobs), &mut runs)?;
    }
    let (no_go_k, go_k) = bracket(&runs).expect("bracket");
    Ok(Study {
        tc_k: 0.5 * (no_go_k + go_k),
        no_go_k,
        go_k,
        anomalies: anomalies(&runs),
        runs,
    })
}

fn validate(p: &SearchParams) -> Result<(), SearchError> {
    let bad = |m: String| Err(SearchError::Params(m));
    if !(p.tol.is_finite() && p.tol > 0.0) {
        return bad(format!("--tol must be > 0 K, got {}", p.tol));
    }
    if p.jobs == 0 {
        return bad("--jobs must be >= 1".into());
    }
    if !(p.step.is_finite() && p.step > 0.0) {
        return bad(format!("bracketing step must be > 0 K, got {}", p.step));
    }
    for (name, v) in [("--lo", p.lo), ("--hi", p.hi)] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!("{name} must be a temperature > 0 K, got {v}"));
            }
        }
    }
    if let (Some(lo), Some(hi)) = (p.lo, p.hi) {
        if lo >= hi {
            return bad(format!("--lo ({lo} K) must be below --hi ({hi} K)"));
        }
    }
    Ok(())
}

/// The current bracket: the lowest GO and the highest NO GO below it.
/// The lowest temperature strictly between `lo` and `hi` whose run FAILED (∞ if none).
fn lowest_failure(runs: &[RunRecord], lo: f64, hi: f64) -> f64 {
    runs.iter()
        .filter(|r| r.verdict == Verdict::Failed && r.temperature_k > lo && r.temperature_k < hi)
        .map(|r| r.temperature_k)
        .fold(f64::INFINITY, f64::min)
}

/// `n` equally spaced points strictly inside `(lo, hi)`.
fn interior_points(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (1..=n)
        .map(|k| lo + (hi - lo) * k as f64 / (n + 1) as f64)
        .collect()
}

fn bracket(runs: &[RunRecord]) -> Option<(f64, f64)> {
    let go = runs
        .iter()
        .filter(|r| r.verdict == Verdict::Go)
        .map(|r| r.temperature_k)
        .fold(f64::INFINITY, f64::min);
    let no_go = runs
        .iter()
        .filter(|r| r.verdict == Verdict::NoGo && r.temperature_k < go)
        .map(|r| r.temperature_k)
        .fold(f64::NEG_INFINITY, f64::max);
    (go.is_finite() && no_go.is_finite()).then_some((no_go, go))
}

/// Every (GO, higher NO GO) pair, sorted by the GO temperature.
fn anomalies(runs: &[RunRecord]) -> Vec<Anomaly> {
    let mut out = Vec::new();
    for g in runs.iter().filter(|r| r.verdict == Verdict::Go) {
        for n in runs.iter().filter(|r| r.verdict == Verdict::NoGo) {
            if n.temperature_k > g.temperature_k {
                out.push(Anomaly {
                    go_at_k: g.temperature_k,
                    no_go_at_k: n.temperature_k,
                });
            }
        }
    }
    out.sort_by(|a, b| {
        a.go_at_k
            .total_cmp(&b.go_at_k)
            .then(a.no_go_at_k.total_cmp(&b.no_go_at_k))
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic evaluator: the verdict of each temperature from `rule`.
    fn by_rule(
        rule: impl Fn(f64) -> Verdict,
    ) -> impl FnMut(&[f64]) -> Result<Vec<RunRecord>, SearchError> {
        move |temps: &[f64]| {
            Ok(temps
                .iter()
                .map(|&t| {
                    let verdict = rule(t);
                    RunRecord {
                        temperature_k: t,
                        verdict,
                        ignition_time_s: (verdict == Verdict::Go).then_some(1e-3),
                        wall_time_s: 0.0,
                        cached: false,
                        failure: (verdict == Verdict::Failed).then(|| "synthetic failure".into()),
                        history: None,
                    }
                })
                .collect())
        }
    }

    /// A synthetic verdict: GO at and above `tc`.
    fn threshold(tc: f64) -> impl FnMut(&[f64]) -> Result<Vec<RunRecord>, SearchError> {
        by_rule(move |t| if t >= tc { Verdict::Go } else { Verdict::NoGo })
    }

    fn run(params: SearchParams, mut eval: impl Evaluator) -> Result<Study, SearchError> {
        find_tc(&params, &mut eval, &mut |_| {})
    }

    /// GO at and above `tc`, but runs above `fail_above` (or inside `fail_band`) fail.
    fn failing(
        tc: f64,
        fail_above: f64,
        fail_band: (f64, f64),
    ) -> impl FnMut(&[f64]) -> Result<Vec<RunRecord>, SearchError> {
        by_rule(move |t| {
            if t > fail_above || (t > fail_band.0 && t < fail_band.1) {
                Verdict::Failed
            } else if t >= tc {
                Verdict::Go
            } else {
                Verdict::NoGo
            }
        })
    }

    #[test]
    fn failed_runs_are_kept_out_of_the_bracket() {
        // Runs above 840 K fail: the expansion (600, 625; 675, 725; 925, 1125) meets
        // failures at 925 and 1125 K and then probes below them, which still brackets
        // the 800 K threshold.
        let params = SearchParams {
            jobs: 2,
            ..SearchParams::default()
        };
        let s = run(params, failing(800.0, 840.0, (0.0, 0.0))).unwrap();
        assert!((s.tc_k - 800.0).abs() <= 0.5, "got {}", s.tc_k);
        assert!(s.runs.iter().any(|r| r.verdict == Verdict::Failed));
        // Every FAILED run is above 840 K, i.e. none is an end of the bracket.
        for r in s.runs.iter().filter(|r| r.verdict == Verdict::Failed) {
            assert!(r.temperature_k > 840.0);
        }
    }

    #[test]
    fn a_first_batch_that_only_fails_is_followed_downwards() {
        // Runs above 900 K fail and Tc = 850 K; the given bracket [920, 980] fails at both
        // ends. The search steps down from 920 K (895, 870: GO), then (820: NO GO), and
        // narrows to ±0.5 K (seen with an activation energy 10 % below the default).
        let params = SearchParams {
            lo: Some(920.0),
            hi: Some(980.0),
            jobs: 2,
            ..SearchParams::default()
        };
        let s = run(params, failing(850.0, 900.0, (0.0, 0.0))).unwrap();
        assert!((s.tc_k - 850.0).abs() <= 0.5, "{s:?}");
        assert!(s.go_k - s.no_go_k <= 1.0);
        assert_eq!(
            s.runs
                .iter()
                .filter(|r| r.verdict == Verdict::Failed)
                .count(),
            2,
            "only the two given ends fail: {s:?}"
        );
        // Everything fails: an error naming the floor, not a loop.
        let params = SearchParams {
            lo: Some(920.0),
            hi: Some(980.0),
            jobs: 2,
            ..SearchParams::default()
        };
        let e = run(params, failing(850.0, 0.0, (0.0, 0.0))).unwrap_err();
        assert!(e.to_string().contains("floor"), "{e}");
    }

    #[test]
    fn a_go_below_every_no_go_expands_downwards() {
        // GO in 650–720 K and 850–890 K, NO GO below 650 and in 720–850 K, FAILED above
        // 890 K (the shape seen with an activation energy 10 % below the default: GO at
        // 870 and 670 K, NO GO at 770 K). From [920, 980] (both FAILED) the search steps
        // down (895 FAILED, 870 GO), then from the lowest GO (770 NO GO, 670 GO), then
        // from 670 K until a NO GO lies below the lowest GO, and reports the lowest
        // transition with the anomaly.
        let eval = by_rule(|t| {
            if t > 890.0 {
                Verdict::Failed
            } else if (650.0..720.0).contains(&t) || t >= 850.0 {
                Verdict::Go
            } else {
                Verdict::NoGo
            }
        });
        let params = SearchParams {
            lo: Some(920.0),
            hi: Some(980.0),
            jobs: 2,
            ..SearchParams::default()
        };
        let s = run(params, eval).unwrap();
        assert!((s.tc_k - 650.0).abs() <= 0.5, "{s:?}");
        assert!(
            s.anomalies
                .iter()
                .any(|a| a.go_at_k < 720.0 && a.no_go_at_k > 720.0),
            "the GO below the NO GO band must be reported: {:?}",
            s.anomalies
        );
    }

    #[test]
    fn a_failure_inside_the_bracket_stops_the_narrowing() {
        // The band 610–615 K fails; Tc = 612 K lies in it, so the bracket cannot close.
        let s = run(SearchParams::default(), failing(612.0, 1e9, (610.0, 615.0))).unwrap();
        assert!(s.no_go_k < 612.0 && s.go_k >= 612.0, "{s:?}");
        assert!(s.go_k - s.no_go_k > 1.0, "bracket should stay wide: {s:?}");
        assert!(s.runs.iter().any(|r| r.verdict == Verdict::Failed
            && r.temperature_k > s.no_go_k
            && r.temperature_k < s.go_k));
    }

    #[test]
    fn a_failure_inside_the_bracket_is_stepped_around_when_a_go_lies_below_it() {
        // Runs in 655–660 K fail; Tc = 640 K. The first k-section round of [625, 725]
        // meets a failure at 658.3 K and a GO at 691.7 K; the next points lie below the
        // failure, find a GO at 647.2 K, and the narrowing goes on to ±0.5 K.
        let params = SearchParams {
            lo: Some(625.0),
            hi: Some(725.0),
            jobs: 2,
            ..SearchParams::default()
        };
        let s = run(params, failing(640.0, 1e9, (655.0, 660.0))).unwrap();
        assert!((s.tc_k - 640.0).abs() <= 0.5, "{s:?}");
        assert!(s.go_k - s.no_go_k <= 1.0);
        assert!(s.runs.iter().any(|r| r.verdict == Verdict::Failed));
    }

    #[test]
    fn bisection_finds_threshold_within_tolerance() {
        for tc in [350.0, 599.3, 600.0, 611.0, 1234.5] {
            let s = run(SearchParams::default(), threshold(tc)).unwrap();
            assert!((s.tc_k - tc).abs() <= 0.5, "tc {tc}: got {}", s.tc_k);
            assert!(s.no_go_k < tc && s.go_k >= tc);
            assert!(s.go_k - s.no_go_k <= 1.0);
            assert!(s.anomalies.is_empty());
        }
    }

    #[test]
    fn given_bracket_is_used_and_wrong_bracket_expands() {
        let s = run(
            SearchParams {
                lo: Some(590.0),
                hi: Some(610.0),
                ..Default::default()
            },
            threshold(599.3),
        )
        .unwrap();
        assert_eq!(s.runs[0].temperature_k, 590.0);
        assert_eq!(s.runs[1].temperature_k, 610.0);
        assert!((s.tc_k - 599.3).abs() <= 0.5);
        // Both ends GO: the search expands downwards.
        let s = run(
            SearchParams {
                lo: Some(620.0),
                hi: Some(640.0),
                ..Default::default()
            },
            threshold(599.3),
        )
        .unwrap();
        assert!((s.tc_k - 599.3).abs() <= 0.5);
    }

    #[test]
    fn k_section_needs_fewer_rounds_than_bisection() {
        let rounds = |jobs: usize| {
            let mut calls = 0;
            let mut inner = threshold(599.3);
            let mut eval = |t: &[f64]| {
                calls += 1;
                inner(t)
            };
            let p = SearchParams {
                lo: Some(500.0),
                hi: Some(700.0),
                jobs,
                tol: 0.25,
                ..Default::default()
            };
            let s = find_tc(&p, &mut eval, &mut |_| {}).unwrap();
            assert!((s.tc_k - 599.3).abs() <= 0.25);
            calls
        };
        let (one, two, three) = (rounds(1), rounds(2), rounds(3));
        // Bracket 200 K -> 0.5 K: bisection needs ceil(log2 400) = 9 rounds, trisection
        // ceil(log3 400) = 6, 4-section ceil(log4 400) = 5 (plus one initial round).
        assert_eq!(one, 1 + 9);
        assert_eq!(two, 1 + 6);
        assert_eq!(three, 1 + 5);
    }

    #[test]
    fn the_first_automatic_round_uses_every_job() {
        let mut batches: Vec<Vec<f64>> = Vec::new();
        let mut inner = threshold(949.0);
        let mut eval = |t: &[f64]| {
            batches.push(t.to_vec());
            inner(t)
        };
        let p = SearchParams {
            jobs: 2,
            ..Default::default()
        };
        let s = find_tc(&p, &mut eval, &mut |_| {}).unwrap();
        assert!((s.tc_k - 949.0).abs() <= 0.5);
        // 600 and 625 together; then 675, 725 (offsets 50, 100); then 925, 1125.
        assert_eq!(batches[0], vec![600.0, 625.0]);
        assert_eq!(batches[1], vec![675.0, 725.0]);
        assert_eq!(batches[2], vec![925.0, 1125.0]);
        assert!(batches.iter().all(|b| b.len() == 2));
        // Bracket 200 K -> 1 K by trisection: ceil(log3 200) = 5 rounds.
        assert_eq!(batches.len(), 3 + 5);
        // A GO start expands downwards from the start.
        let s = run(p, threshold(450.0)).unwrap();
        assert!((s.tc_k - 450.0).abs() <= 0.5);
    }

    #[test]
    fn non_monotone_results_are_reported() {
        // GO above 600 K and in a spurious window [540, 545].
        let mut eval = |temps: &[f64]| {
            Ok(temps
                .iter()
                .map(|&t| {
                    let go = t >= 600.0 || (540.0..=545.0).contains(&t);
                    RunRecord {
                        temperature_k: t,
                        verdict: if go { Verdict::Go } else { Verdict::NoGo },
                        ignition_time_s: None,
                        wall_time_s: 0.0,
                        cached: false,
                        failure: None,
                        history: None,
                    }
                })
                .collect())
        };
        let p = SearchParams {
            lo: Some(500.0),
            hi: Some(700.0),
            jobs: 4,
            ..Default::default()
        };
        // 4-section of [500, 700] probes 540 (GO) while 580 and 620.. are NO GO/GO.
        let s = find_tc(&p, &mut eval, &mut |_| {}).unwrap();
        assert!(!s.anomalies.is_empty(), "runs: {:?}", s.runs);
        assert!(s
            .anomalies
            .iter()
            .any(|a| a.go_at_k == 540.0 && a.no_go_at_k == 580.0));
        // The conservative (lowest) transition is reported.
        assert!(s.tc_k < 545.5 && s.tc_k > 520.0, "tc {}", s.tc_k);
    }

    #[test]
    fn no_bracket_is_an_error() {
        let p = SearchParams {
            ceiling: 1000.0,
            ..Default::default()
        };
        let err = run(p, threshold(2000.0)).unwrap_err();
        assert!(
            matches!(
                err,
                SearchError::NoBracket {
                    verdict: Verdict::NoGo,
                    ..
                }
            ),
            "{err}"
        );
        let err = run(SearchParams::default(), threshold(100.0)).unwrap_err();
        assert!(
            matches!(
                err,
                SearchError::NoBracket {
                    verdict: Verdict::Go,
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn bad_params_are_errors() {
        for p in [
            SearchParams {
                tol: 0.0,
                ..Default::default()
            },
            SearchParams {
                jobs: 0,
                ..Default::default()
            },
            SearchParams {
                lo: Some(700.0),
                hi: Some(600.0),
                ..Default::default()
            },
            SearchParams {
                lo: Some(-1.0),
                ..Default::default()
            },
        ] {
            assert!(matches!(
                run(p, threshold(600.0)),
                Err(SearchError::Params(_))
            ));
        }
    }
}
