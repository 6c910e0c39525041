//! The JSON report of one critical-temperature study, and the text it prints.

use crate::bisect::{Anomaly, RunRecord, Study};
use serde::{Deserialize, Serialize};

/// Everything a critical-temperature study found, as written to its JSON report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyReport {
    /// The case file, as given on the command line.
    pub case: String,
    /// SHA-256 of the case file's bytes.
    pub case_sha256: String,
    /// The `--set` overrides applied to every run (the hot-spot temperature excluded).
    pub overrides: Vec<String>,
    /// Requested half-width of the final bracket (K).
    pub tol_k: f64,
    /// Temperatures evaluated per round.
    pub jobs: usize,
    /// Estimated critical temperature, the bracket midpoint (K).
    pub tc_k: f64,
    /// Highest NO GO below the lowest GO (K).
    pub no_go_k: f64,
    /// Lowest GO (K).
    pub go_k: f64,
    /// Every run, in evaluation order.
    pub runs: Vec<RunRecord>,
    /// GO/NO-GO pairs that contradict monotonicity (should be empty).
    pub anomalies: Vec<Anomaly>,
    /// Wall time of the whole study (s).
    pub wall_time_s: f64,
}

impl StudyReport {
    /// Builds the report of `study`.
    pub fn new(
        case: String,
        case_sha256: String,
        overrides: Vec<String>,
        tol_k: f64,
        jobs: usize,
        study: Study,
        wall_time_s: f64,
    ) -> Self {
        Self {
            case,
            case_sha256,
            overrides,
            tol_k,
            jobs,
            tc_k: study.tc_k,
            no_go_k: study.no_go_k,
            go_k: study.go_k,
            runs: study.runs,
            anomalies: study.anomalies,
            wall_time_s,
        }
    }

    /// The closing line, e.g.
    /// `Tc = 599.3 K (NO_GO at 599.1 K, GO at 599.5 K, 9 runs, 14.2 s)`.
    pub fn closing_line(&self) -> String {
        format!(
            "Tc = {:.1} K (NO_GO at {:.1} K, GO at {:.1} K, {} runs, {:.1} s)",
            self.tc_k,
            self.no_go_k,
            self.go_k,
            self.runs.len(),
            self.wall_time_s
        )
    }
}

/// One line per run: temperature, verdict, ignition time, wall time.
pub fn run_line(r: &RunRecord) -> String {
    let ignition = match r.ignition_time_s {
        Some(t) => format!("{:>9.3} ms", t * 1e3),
        None => format!("{:>12}", "-"),
    };
    format!(
        "T = {:>8.3} K  {:<5}  ignition {}  wall {:>7.2} s{}",
        r.temperature_k,
        r.verdict.to_string(),
        ignition,
        r.wall_time_s,
        if r.cached { "  (cached)" } else { "" }
    ) + &r
        .failure
        .as_ref()
        .map(|f| format!("  [{f}]"))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bisect::Verdict;

    #[test]
    fn lines_have_the_documented_form() {
        let runs = vec![
            RunRecord {
                temperature_k: 599.1,
                verdict: Verdict::NoGo,
                ignition_time_s: None,
                wall_time_s: 1.5,
                cached: false,
                failure: None,
                history: None,
            },
            RunRecord {
                temperature_k: 599.5,
                verdict: Verdict::Go,
                ignition_time_s: Some(6.25e-3),
                wall_time_s: 0.75,
                cached: true,
                failure: None,
                history: None,
            },
        ];
        let study = Study {
            tc_k: 599.3,
            no_go_k: 599.1,
            go_k: 599.5,
            runs,
            anomalies: vec![],
        };
        let r = StudyReport::new("c.ron".into(), "ab".into(), vec![], 0.5, 2, study, 14.2);
        assert_eq!(
            r.closing_line(),
            "Tc = 599.3 K (NO_GO at 599.1 K, GO at 599.5 K, 2 runs, 14.2 s)"
        );
        assert!(run_line(&r.runs[0]).contains("NO_GO"));
        assert!(
            run_line(&r.runs[1]).contains("6.250 ms") && run_line(&r.runs[1]).ends_with("(cached)")
        );
        let back: StudyReport = serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
        assert_eq!(back, r);
    }
}
