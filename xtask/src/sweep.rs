//! Sweeps: one critical-temperature study per value of a case parameter, run here or
//! emitted as a Slurm job array and gathered afterwards.
//!
//! `--emit-slurm DIR` writes, instead of running:
//! - `DIR/manifest.json` — the sweep (case, parameter, values, common overrides, study
//!   settings, the xtask executable the tasks run, the Slurm options);
//! - `DIR/sweep.sbatch` — a job-array script, one task per value. Task `K` makes its own
//!   run folder `DIR/runs/task-K/`, works there, and runs the recorded executable (no
//!   checkout, no cargo on the compute node):
//!   `srun XTASK critical-temp CASE … --set PARAM=VALUE --cache-dir DIR/runs/task-K/cache
//!   --report DIR/reports/task-K.json`, so tasks share no cache and a requeued task
//!   resumes from its own cache;
//! - empty `DIR/reports/`, `DIR/runs/` and `DIR/logs/` (Slurm writes `logs/task-K.out`).
//!
//! A folder that already holds a manifest is refused unless `--force`, which also removes
//! the old sweep's `reports/`, `runs/` and `logs/`.
//!
//! `cargo xtask gather DIR` reads the manifest and whatever reports exist, prints the table
//! of the finished tasks and `k of N tasks finished`, naming the missing ones, and writes the
//! same table and plot a local sweep writes (`DIR/sweep.md`, `DIR/sweep.png`).

use crate::report::StudyReport;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

/// The `#SBATCH` options of an emitted sweep besides the array and the CPUs.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SlurmOptions {
    /// Wall-time limit of each task (`--time`, e.g. `2:00:00` or `1-12:00:00`).
    #[serde(default)]
    pub time: Option<String>,
    /// Memory of each task (`--mem`, e.g. `4G`).
    #[serde(default)]
    pub mem: Option<String>,
    /// Partition (`--partition`).
    #[serde(default)]
    pub partition: Option<String>,
    /// Account to charge (`--account`).
    #[serde(default)]
    pub account: Option<String>,
    /// At most this many tasks at once (the `%N` of `--array`).
    #[serde(default)]
    pub max_parallel: Option<usize>,
}

fn is_number(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit())
}

/// Whether `t` is a Slurm time: `MIN`, `MIN:SEC`, `H:MIN:SEC`, `D-H`, `D-H:MIN`,
/// `D-H:MIN:SEC`, or `UNLIMITED` / `infinite`.
pub fn is_slurm_time(t: &str) -> bool {
    if t.eq_ignore_ascii_case("unlimited") || t.eq_ignore_ascii_case("infinite") {
        return true;
    }
    let (days, rest) = match t.split_once('-') {
        Some((d, r)) => (Some(d), r),
        None => (None, t),
    };
    if days.is_some_and(|d| !is_number(d)) {
        return false;
    }
    let parts: Vec<&str> = rest.split(':').collect();
    parts.len() <= 3 && parts.iter().all(|p| is_number(p))
}

impl SlurmOptions {
    /// Checks the options, naming the bad one and what would be valid.
    pub fn validate(&self) -> Result<(), String> {
        if let Some(t) = &self.time {
            if !is_slurm_time(t) {
                return Err(format!(
                    "--time {t:?}: expected a Slurm time, MINUTES, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS"
                ));
            }
        }
        if let Some(m) = &self.mem {
            let digits = m.trim_end_matches(|c: char| "KMGTkmgt".contains(c));
            if !is_number(digits) || m.len() > digits.len() + 1 {
                return Err(format!(
                    "--mem {m:?}: expected a size, a whole number with an optional K, M, G or T suffix (e.g. 4G)"
                ));
            }
        }
        for (flag, v) in [
            ("--partition", &self.partition),
            ("--account", &self.account),
        ] {
            if let Some(v) = v {
                if v.is_empty()
                    || !v
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || "_-.,".contains(c))
                {
                    return Err(format!(
                        "{flag} {v:?}: expected a Slurm name (letters, digits, `_`, `-`, `.`, `,`)"
                    ));
                }
            }
        }
        if self.max_parallel == Some(0) {
            return Err("--max-parallel must be at least 1".into());
        }
        Ok(())
    }
}

/// A sweep definition, as stored in `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// A temperature guessed NO GO for every value (K), passed as `--lo`.
    #[serde(default)]
    pub lo_k: Option<f64>,
    /// A temperature guessed GO for every value (K), passed as `--hi`.
    #[serde(default)]
    pub hi_k: Option<f64>,
    /// Parallel runs per study (also the CPUs each Slurm task asks for).
    pub jobs: usize,
    /// The xtask executable the Slurm tasks run (absolute; `None` for a local sweep): a copy
    /// in `DIR/bin/` of the one that emitted the sweep (or of `--binary`).
    #[serde(default)]
    pub binary: Option<PathBuf>,
    /// The executable `binary` was copied from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub binary_source: Option<PathBuf>,
    /// The Slurm options of an emitted sweep.
    #[serde(default)]
    pub slurm: SlurmOptions,
}

impl Manifest {
    /// Report path of task `k`.
    pub fn report_path(dir: &Path, k: usize) -> PathBuf {
        dir.join("reports").join(format!("task-{k}.json"))
    }

    /// Run folder of task `k` (its working directory and cache).
    pub fn run_dir(dir: &Path, k: usize) -> PathBuf {
        dir.join("runs").join(format!("task-{k}"))
    }

    /// Log file of task `k` (written by Slurm).
    pub fn log_path(dir: &Path, k: usize) -> PathBuf {
        dir.join("logs").join(format!("task-{k}.out"))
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

/// Why a sweep could not be emitted.
#[derive(Debug, thiserror::Error)]
pub enum EmitError {
    /// The folder already holds a sweep.
    #[error(
        "{0}: already holds a sweep (manifest.json); give --force to replace it (its reports/, runs/ and logs/ are removed) or choose another folder"
    )]
    Exists(PathBuf),
    /// The manifest has no executable for the tasks.
    #[error("the manifest names no xtask executable for the Slurm tasks")]
    NoBinary,
    /// A bad Slurm option.
    #[error("{0}")]
    Option(String),
    /// Writing failed.
    #[error("{path}: {source}")]
    Io {
        /// File or folder concerned.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

/// Writes the manifest, the Slurm script and the empty report/run/log folders into `dir`;
/// refuses a folder with a manifest unless `force` (which removes the old sweep's reports,
/// runs and logs).
pub fn emit_slurm(dir: &Path, m: &Manifest, force: bool) -> Result<(), EmitError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| EmitError::Io { path, source }
    };
    let bin = m.binary.as_ref().ok_or(EmitError::NoBinary)?;
    m.slurm.validate().map_err(EmitError::Option)?;
    let mpath = dir.join("manifest.json");
    if mpath.exists() {
        if !force {
            return Err(EmitError::Exists(dir.to_path_buf()));
        }
        for sub in ["reports", "runs", "logs"] {
            let d = dir.join(sub);
            if d.exists() {
                fs::remove_dir_all(&d).map_err(io(&d))?;
            }
        }
    }
    for sub in ["reports", "runs", "logs"] {
        fs::create_dir_all(dir.join(sub)).map_err(io(&dir.join(sub)))?;
    }
    let dir_abs = fs::canonicalize(dir).map_err(io(dir))?;
    let text = serde_json::to_string_pretty(m).map_err(|e| EmitError::Io {
        path: mpath.clone(),
        source: e.into(),
    })?;
    fs::write(&mpath, text).map_err(io(&mpath))?;
    let q = |p: &Path| shell_quote(&p.display().to_string());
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
    let _ = writeln!(s, "# Then: {} gather {}", bin.display(), dir_abs.display());
    let _ = writeln!(s, "#SBATCH --job-name=ignis-sweep");
    let throttle = m
        .slurm
        .max_parallel
        .map(|p| format!("%{p}"))
        .unwrap_or_default();
    let _ = writeln!(s, "#SBATCH --array=0-{}{throttle}", n.saturating_sub(1));
    let _ = writeln!(s, "#SBATCH --cpus-per-task={}", m.jobs);
    let _ = writeln!(s, "#SBATCH --output={}/logs/task-%a.out", dir_abs.display());
    for (flag, v) in [
        ("time", &m.slurm.time),
        ("mem", &m.slurm.mem),
        ("partition", &m.slurm.partition),
        ("account", &m.slurm.account),
    ] {
        if let Some(v) = v {
            let _ = writeln!(s, "#SBATCH --{flag}={v}");
        }
    }
    let _ = writeln!(s, "set -euo pipefail");
    let _ = writeln!(s, "BIN={}", q(bin));
    let _ = writeln!(s, "SWEEP={}", q(&dir_abs));
    let values: Vec<String> = m.values.iter().map(|v| shell_quote(v)).collect();
    let _ = writeln!(s, "VALUES=({})", values.join(" "));
    let _ = writeln!(s, "K=${{SLURM_ARRAY_TASK_ID:?run this under sbatch}}");
    let _ = writeln!(
        s,
        "if [ \"$K\" -ge \"${{#VALUES[@]}}\" ]; then echo \"task $K: the sweep has ${{#VALUES[@]}} values\" >&2; exit 2; fi"
    );
    let _ = writeln!(s, "RUN=\"$SWEEP/runs/task-$K\"");
    let _ = writeln!(s, "mkdir -p \"$RUN\"");
    let _ = writeln!(s, "cd \"$RUN\"");
    let mut cmd = format!(
        "srun \"$BIN\" critical-temp {} --tol {:?} --jobs \"${{SLURM_CPUS_PER_TASK:-{}}}\"",
        q(&m.case),
        m.tol_k,
        m.jobs
    );
    if let Some(lo) = m.lo_k {
        let _ = write!(cmd, " --lo {lo:?}");
    }
    if let Some(hi) = m.hi_k {
        let _ = write!(cmd, " --hi {hi:?}");
    }
    for o in &m.overrides {
        let _ = write!(cmd, " --set {}", shell_quote(o));
    }
    let _ = write!(cmd, " --set {}=\"${{VALUES[$K]}}\"", shell_quote(&m.param));
    let _ = write!(
        cmd,
        " --cache-dir \"$RUN/cache\" --report \"$SWEEP/reports/task-$K.json\""
    );
    let _ = writeln!(s, "{cmd}");
    let script = dir.join("sweep.sbatch");
    fs::write(&script, s).map_err(io(&script))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(&script, fs::Permissions::from_mode(0o755)).map_err(io(&script))?;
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
    let text = match fs::read_to_string(&mpath) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(format!(
                "{}: no manifest.json, so this is not a sweep folder; create one with `cargo xtask sweep CASE --param PATH --values V1,V2,... --emit-slurm {}` (or give the folder of a local sweep, `--out`)",
                dir.display(),
                dir.display()
            ))
        }
        Err(e) => return Err(format!("{}: {e}", mpath.display())),
    };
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

/// The progress line of a sweep: `k of N tasks finished`, and, if some are missing,
/// `, missing: task-1 (PARAM = V, started: see logs/task-1.out), task-2 (PARAM = V, not
/// started)` (a task has started once its run folder exists).
pub fn progress(dir: &Path, param: &str, rows: &[SweepRow]) -> String {
    let done = rows.iter().filter(|r| r.report.is_some()).count();
    let mut s = format!("{done} of {} tasks finished", rows.len());
    let missing: Vec<String> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.report.is_none())
        .map(|(k, r)| {
            let state = if Manifest::run_dir(dir, k).exists() {
                format!("started: see logs/task-{k}.out")
            } else {
                "not started".to_string()
            };
            format!("task-{k} ({param} = {}, {state})", r.value)
        })
        .collect();
    if !missing.is_empty() {
        let _ = write!(s, ", missing: {}", missing.join(", "));
    }
    s
}

/// The Markdown table of the finished studies of a sweep.
pub fn table(param: &str, rows: &[SweepRow]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| {param} | Tc (K) | NO_GO at (K) | GO at (K) | runs | wall (s) | notes |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for r in rows {
        let Some(rep) = &r.report else { continue };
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
            lo_k: Some(550.0),
            hi_k: None,
            jobs: 2,
            binary: Some(dir.join("bin dir").join("xtask")),
            binary_source: None,
            slurm: SlurmOptions {
                time: Some("1-02:00:00".into()),
                mem: Some("4G".into()),
                partition: Some("short".into()),
                account: None,
                max_parallel: Some(2),
            },
        }
    }

    #[test]
    fn slurm_script_has_one_task_per_value() {
        let dir = tmp("slurm");
        let m = manifest(&dir);
        emit_slurm(&dir, &m, false).unwrap();
        let script = fs::read_to_string(dir.join("sweep.sbatch")).unwrap();
        assert!(script.starts_with("#!/bin/bash\n"));
        assert!(script.contains("#SBATCH --array=0-2%2\n"));
        assert!(script.contains("#SBATCH --cpus-per-task=2\n"));
        assert!(script.contains("#SBATCH --time=1-02:00:00\n"));
        assert!(script.contains("#SBATCH --mem=4G\n"));
        assert!(script.contains("#SBATCH --partition=short\n"));
        assert!(!script.contains("--account"));
        assert!(script.contains("VALUES=('0.01' '0.02' '0.05')"));
        assert!(script.contains("--set 'initial.theta_g'=\"${VALUES[$K]}\""));
        assert!(script.contains("--set 'end_time=5e-3'"));
        assert!(script.contains(" --lo 550.0 ") && !script.contains("--hi"));
        // A quote inside an override survives shell quoting.
        assert!(script.contains(r#"--set 'title="it'\''s"'"#));
        // The recorded executable, quoted (its path has a space); no checkout, no cargo.
        let bin = m.binary.as_ref().unwrap().display().to_string();
        assert!(script.contains(&format!("BIN='{bin}'\n")));
        assert!(script.contains("srun \"$BIN\" critical-temp "));
        assert!(!script.contains("cargo xtask critical") && !script.contains("cargo run"));
        assert!(script.contains("--cache-dir \"$RUN/cache\""));
        assert!(script.contains("--report \"$SWEEP/reports/task-$K.json\""));
        for sub in ["reports", "runs", "logs"] {
            assert!(dir.join(sub).is_dir(), "{sub}/");
        }
        let back: Manifest =
            serde_json::from_str(&fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
        assert_eq!(back, m);
        // The script is valid shell (bash -n parses without running).
        let status = std::process::Command::new("bash")
            .arg("-n")
            .arg(dir.join("sweep.sbatch"))
            .status()
            .expect("bash runs");
        assert!(status.success(), "bash -n rejected the script:\n{script}");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn re_emitting_needs_force_which_clears_the_old_results() {
        let dir = tmp("reemit");
        let m = manifest(&dir);
        emit_slurm(&dir, &m, false).unwrap();
        fs::write(Manifest::report_path(&dir, 0), "{}").unwrap();
        let mut m2 = m.clone();
        m2.values.pop();
        let e = emit_slurm(&dir, &m2, false).unwrap_err();
        assert!(matches!(e, EmitError::Exists(_)), "{e}");
        assert!(e.to_string().contains("--force"), "{e}");
        let read = || -> Manifest {
            serde_json::from_str(&fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap()
        };
        assert_eq!(read(), m, "a refused emit leaves the manifest alone");
        assert!(Manifest::report_path(&dir, 0).exists());
        emit_slurm(&dir, &m2, true).unwrap();
        assert_eq!(read(), m2);
        assert!(
            !Manifest::report_path(&dir, 0).exists(),
            "old reports removed"
        );
        let (_, rows) = gather(&dir).unwrap();
        assert_eq!(rows.len(), 2);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_slurm_options_are_refused_by_name() {
        assert!([
            "30",
            "30:00",
            "2:00:00",
            "1-12",
            "1-12:30",
            "1-12:30:00",
            "UNLIMITED"
        ]
        .iter()
        .all(|t| is_slurm_time(t)));
        assert!(["", "2h", "1:2:3:4", "1-", "-5", "1 2", "1:00\n#SBATCH"]
            .iter()
            .all(|t| !is_slurm_time(t)));
        let bad = |o: SlurmOptions, flag: &str| {
            let e = o.validate().unwrap_err();
            assert!(e.starts_with(flag), "{e}");
        };
        bad(
            SlurmOptions {
                time: Some("2h".into()),
                ..Default::default()
            },
            "--time",
        );
        for mem in ["4GB", "G", "4 G", "-4G"] {
            bad(
                SlurmOptions {
                    mem: Some(mem.into()),
                    ..Default::default()
                },
                "--mem",
            );
        }
        bad(
            SlurmOptions {
                partition: Some("a b".into()),
                ..Default::default()
            },
            "--partition",
        );
        bad(
            SlurmOptions {
                account: Some("x\n#SBATCH --mem=1".into()),
                ..Default::default()
            },
            "--account",
        );
        bad(
            SlurmOptions {
                max_parallel: Some(0),
                ..Default::default()
            },
            "--max-parallel",
        );
        assert!(SlurmOptions {
            mem: Some("4096".into()),
            ..Default::default()
        }
        .validate()
        .is_ok());
    }

    #[test]
    fn gather_without_manifest_says_what_to_do() {
        let dir = tmp("nomanifest");
        fs::create_dir_all(&dir).unwrap();
        let e = gather(&dir).unwrap_err();
        assert!(
            e.contains("no manifest.json") && e.contains("--emit-slurm"),
            "{e}"
        );
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn gather_assembles_reports_and_names_missing_ones() {
        let dir = tmp("gather");
        let m = manifest(&dir);
        emit_slurm(&dir, &m, false).unwrap();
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
                    history: None,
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
        assert!(
            !t.contains("| 0.02 |"),
            "unfinished tasks are not rows:\n{t}"
        );
        assert!(t.contains("| 0.05 | 580.0 |"));
        assert_eq!(
            progress(&dir, &back.param, &rows),
            "2 of 3 tasks finished, missing: task-1 (initial.theta_g = 0.02, not started)"
        );
        fs::create_dir_all(Manifest::run_dir(&dir, 1)).unwrap();
        assert!(progress(&dir, &back.param, &rows)
            .ends_with("task-1 (initial.theta_g = 0.02, started: see logs/task-1.out)"));
        fs::remove_dir_all(&dir).unwrap();
    }
}
