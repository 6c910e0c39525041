//! Sweeps: one critical-temperature study per value of a case parameter, run here or
//! emitted as a Slurm job array and gathered afterwards.
//!
//! `--emit-slurm DIR` writes, instead of running:
//! - `DIR/manifest.json` — the sweep (case, parameter, values, common overrides, study
//!   settings, repository root);
//! - `DIR/sweep.sbatch` — a job-array script, one task per value, each running
//!   `cargo xtask critical-temp … --set PARAM=VALUE --report DIR/reports/task-K.json`;
//! - empty `DIR/reports/` and `DIR/logs/`.
//!
//! `cargo xtask gather DIR` reads the manifest and whatever reports exist and writes the
//! same table and plot a local sweep writes (`DIR/sweep.md`, `DIR/sweep.png`).

use crate::report::StudyReport;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

/// A sweep definition, as stored in `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Case file (absolute path).
    pub case: PathBuf,
    /// Dotted case path of the swept parameter, e.g. `initial.theta_g`.
    pub param: String,
    /// The values, as RON text (what `--set PARAM=VALUE` receives).
    pub values: Vec<String>,
    /// Overrides applied to every study.
    pub overrides: Vec<String>,
    /// Half-width of each study's final bracket (K).
    pub tol_k: f64,
    /// Parallel runs per study (also the CPUs each Slurm task asks for).
    pub jobs: usize,
    /// Repository root, where the job runs `cargo xtask`.
    pub repo_root: PathBuf,
}

impl Manifest {
    /// Report path of task `k`.
    pub fn report_path(dir: &Path, k: usize) -> PathBuf {
        dir.join("reports").join(format!("task-{k}.json"))
    }
}

/// Parses `--values 0.01,0.02` or `--range A:B:STEP` (inclusive of B within half a step)
/// into RON value texts.
pub fn parse_values(values: Option<&str>, range: Option<&str>) -> Result<Vec<String>, String> {
    match (values, range) {
        (Some(v), None) => {
            let out: Vec<String> = v
                .split(',')
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect();
            if out.is_empty() {
                return Err("--values needs at least one value".into());
            }
            Ok(out)
        }
        (None, Some(r)) => {
            let parts: Vec<&str> = r.split(':').collect();
            let nums: Result<Vec<f64>, _> = parts.iter().map(|p| p.trim().parse::<f64>()).collect();
            match nums {
                Ok(n)
                    if n.len() == 3
                        && n.iter().all(|x| x.is_finite())
                        && n[2] > 0.0
                        && n[1] >= n[0] =>
                {
                    let count = ((n[1] - n[0]) / n[2] + 0.5).floor() as usize + 1;
                    if count > 10_000 {
                        return Err(format!("--range {r} gives {count} values; at most 10000"));
                    }
                    Ok((0..count)
                        .map(|k| format!("{}", n[0] + k as f64 * n[2]))
                        .collect())
                }
                _ => Err(format!(
                    "--range must be START:END:STEP with END >= START and STEP > 0, got {r:?}"
                )),
            }
        }
        (Some(_), Some(_)) => Err("give either --values or --range, not both".into()),
        (None, None) => Err("a sweep needs --values V1,V2,... or --range A:B:STEP".into()),
    }
}

fn shell_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// Writes the manifest, the Slurm script and the empty report/log folders into `dir`.
pub fn emit_slurm(dir: &Path, m: &Manifest) -> std::io::Result<()> {
    fs::create_dir_all(dir.join("reports"))?;
    fs::create_dir_all(dir.join("logs"))?;
    let dir_abs = fs::canonicalize(dir)?;
    fs::write(dir.join("manifest.json"), serde_json::to_string_pretty(m)?)?;
    let mut s = String::new();
    let n = m.values.len();
    let _ = writeln!(s, "#!/bin/bash");
    let _ = writeln!(
        s,
        "# ignis critical-temperature sweep of {} over {n} values.",
        m.param
    );
    let _ = writeln!(
        s,
        "# Submit with: sbatch {}",
        dir_abs.join("sweep.sbatch").display()
    );
    let _ = writeln!(s, "# Then: cargo xtask gather {}", dir_abs.display());
    let _ = writeln!(s, "#SBATCH --job-name=ignis-sweep");
    let _ = writeln!(s, "#SBATCH --array=0-{}", n.saturating_sub(1));
    let _ = writeln!(s, "#SBATCH --cpus-per-task={}", m.jobs);
    let _ = writeln!(s, "#SBATCH --output={}/logs/task-%a.out", dir_abs.display());
    let _ = writeln!(s, "set -euo pipefail");
    let values: Vec<String> = m.values.iter().map(|v| shell_quote(v)).collect();
    let _ = writeln!(s, "VALUES=({})", values.join(" "));
    let _ = writeln!(s, "K=${{SLURM_ARRAY_TASK_ID:?run this under sbatch}}");
    let _ = writeln!(s, "cd {}", shell_quote(&m.repo_root.display().to_string()));
    let mut cmd = format!(
        "cargo xtask critical-temp {} --tol {} --jobs \"${{SLURM_CPUS_PER_TASK:-{}}}\"",
        shell_quote(&m.case.display().to_string()),
        m.tol_k,
        m.jobs
    );
    for o in &m.overrides {
        let _ = write!(cmd, " --set {}", shell_quote(o));
    }
    let _ = write!(cmd, " --set {}=\"${{VALUES[$K]}}\"", shell_quote(&m.param));
    let _ = write!(
        cmd,
        " --report {}/reports/task-\"$K\".json",
        shell_quote(&dir_abs.display().to_string())
    );
    let _ = writeln!(s, "{cmd}");
    let script = dir.join("sweep.sbatch");
    fs::write(&script, s)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(&script, fs::Permissions::from_mode(0o755))?;
    }
    Ok(())
}

/// One row of a sweep table.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// The parameter value (RON text).
    pub value: String,
    /// The study's report, if it finished.
    pub report: Option<StudyReport>,
}

/// Reads the manifest and the reports present in `dir`.
pub fn gather(dir: &Path) -> Result<(Manifest, Vec<SweepRow>), String> {
    let mpath = dir.join("manifest.json");
    let text = fs::read_to_string(&mpath).map_err(|e| format!("{}: {e}", mpath.display()))?;
    let m: Manifest =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", mpath.display()))?;
    let mut rows = Vec::with_capacity(m.values.len());
    for (k, v) in m.values.iter().enumerate() {
        let p = Manifest::report_path(dir, k);
        let report = match fs::read_to_string(&p) {
            Ok(t) => Some(serde_json::from_str(&t).map_err(|e| format!("{}: {e}", p.display()))?),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(format!("{}: {e}", p.display())),
        };
        rows.push(SweepRow {
            value: v.clone(),
            report,
        });
    }
    Ok((m, rows))
}

/// The Markdown table of a sweep.
pub fn table(param: &str, rows: &[SweepRow]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| {param} | Tc (K) | NO_GO at (K) | GO at (K) | runs | wall (s) | notes |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for r in rows {
        match &r.report {
            Some(rep) => {
                let notes = if rep.anomalies.is_empty() {
                    String::new()
                } else {
                    format!("NON-MONOTONE: {} pair(s)", rep.anomalies.len())
                };
                let _ = writeln!(
                    s,
                    "| {} | {:.1} | {:.1} | {:.1} | {} | {:.1} | {} |",
                    r.value,
                    rep.tc_k,
                    rep.no_go_k,
                    rep.go_k,
                    rep.runs.len(),
                    rep.wall_time_s,
                    notes
                );
            }
            None => {
                let _ = writeln!(s, "| {} | — | — | — | — | — | missing report |", r.value);
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bisect::{RunRecord, Study, Verdict};

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ignis-xtask-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn values_and_ranges_parse() {
        assert_eq!(
            parse_values(Some("0.01, 0.02,0.05"), None).unwrap(),
            vec!["0.01", "0.02", "0.05"]
        );
        assert_eq!(
            parse_values(None, Some("0.01:0.03:0.01")).unwrap(),
            vec!["0.01", "0.02", "0.03"]
        );
        assert_eq!(parse_values(None, Some("1:10:1")).unwrap().len(), 10);
        assert!(parse_values(None, Some("1:0:1")).is_err());
        assert!(parse_values(None, Some("1:2:0")).is_err());
        assert!(parse_values(None, Some("a:b")).is_err());
        assert!(parse_values(Some("1"), Some("1:2:1")).is_err());
        assert!(parse_values(None, None).is_err());
    }

    fn manifest(dir: &Path) -> Manifest {
        Manifest {
            case: PathBuf::from("/repo/cases/hotspot-2pct.ron"),
            param: "initial.theta_g".into(),
            values: vec!["0.01".into(), "0.02".into(), "0.05".into()],
            overrides: vec!["end_time=5e-3".into(), "title=\"it's\"".into()],
            tol_k: 0.5,
            jobs: 2,
            repo_root: dir.to_path_buf(),
        }
    }

    #[test]
    fn slurm_script_has_one_task_per_value() {
        let dir = tmp("slurm");
        let m = manifest(&dir);
        emit_slurm(&dir, &m).unwrap();
        let script = fs::read_to_string(dir.join("sweep.sbatch")).unwrap();
        assert!(script.starts_with("#!/bin/bash\n"));
        assert!(script.contains("#SBATCH --array=0-2\n"));
        assert!(script.contains("#SBATCH --cpus-per-task=2\n"));
        assert!(script.contains("VALUES=('0.01' '0.02' '0.05')"));
        assert!(script.contains("--set 'initial.theta_g'=\"${VALUES[$K]}\""));
        assert!(script.contains("--set 'end_time=5e-3'"));
        // A quote inside an override survives shell quoting.
        assert!(script.contains(r#"--set 'title="it'\''s"'"#));
        assert!(script.contains("/reports/task-\"$K\".json"));
        assert!(dir.join("reports").is_dir() && dir.join("logs").is_dir());
        let back: Manifest =
            serde_json::from_str(&fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
        assert_eq!(back, m);
        // The script is valid shell (bash -n parses without running).
        let ok = std::process::Command::new("bash")
            .arg("-n")
            .arg(dir.join("sweep.sbatch"))
            .status();
        if let Ok(status) = ok {
            assert!(status.success(), "bash -n rejected the script:\n{script}");
        }
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn gather_assembles_reports_and_marks_missing_ones() {
        let dir = tmp("gather");
        let m = manifest(&dir);
        emit_slurm(&dir, &m).unwrap();
        for (k, tc) in [(0usize, 610.0), (2, 580.0)] {
            let study = Study {
                tc_k: tc,
                no_go_k: tc - 0.25,
                go_k: tc + 0.25,
                runs: vec![RunRecord {
                    temperature_k: tc + 0.25,
                    verdict: Verdict::Go,
                    ignition_time_s: Some(1e-3),
                    wall_time_s: 2.0,
                    cached: false,
                    failure: None,
                }],
                anomalies: vec![],
            };
            let rep = StudyReport::new("c".into(), "h".into(), vec![], 0.5, 2, study, 3.0);
            fs::write(
                Manifest::report_path(&dir, k),
                serde_json::to_string(&rep).unwrap(),
            )
            .unwrap();
        }
        let (back, rows) = gather(&dir).unwrap();
        assert_eq!(back.values.len(), 3);
        assert_eq!(rows[0].report.as_ref().unwrap().tc_k, 610.0);
        assert!(rows[1].report.is_none());
        let t = table(&back.param, &rows);
        assert!(t.contains("| 0.01 | 610.0 |"));
        assert!(t.contains("| 0.02 | — | — | — | — | — | missing report |"));
        assert!(t.contains("| 0.05 | 580.0 |"));
        fs::remove_dir_all(&dir).unwrap();
    }
}
