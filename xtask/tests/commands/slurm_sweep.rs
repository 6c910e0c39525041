//! `cargo xtask sweep --emit-slurm` end to end, without a cluster: the emitted script is
//! checked with `bash -n`, then submitted to a stub `sbatch` (a shell script that runs the
//! array tasks one after the other, with `SLURM_ARRAY_TASK_ID` set and the output in the
//! log file the script's header names) and a stub `srun` (which only runs its arguments).
//! The gathered table is compared with a critical-temperature search done here, through
//! the driver library, at the temperatures the search visits.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::write_exe;
use ignis::output::summary::Verdict;
use ignis::run::{execute, load_case, RunOptions};

const XTASK: &str = env!("CARGO_BIN_EXE_xtask");

/// Common overrides: a short end time, so that a run takes about a second.
const SETS: [&str; 1] = ["end_time=2.2e-3"];
const PARAM: &str = "initial.theta_g";
const VALUES: [&str; 2] = ["0.02", "0.05"];
const LO: f64 = 800.0;
const HI: f64 = 1600.0;
const TOL: f64 = 150.0;
const JOBS: usize = 2;

const SBATCH_STUB: &str = r#"#!/bin/bash
# Stub sbatch: runs every task of the script's --array (or only those in $STUB_TASKS)
# here, one after the other, each with its output in the --output file (%a = task id).
set -euo pipefail
script="$1"
array=$(sed -n 's/^#SBATCH --array=\([0-9]*\)-\([0-9]*\).*/\1 \2/p' "$script")
output=$(sed -n 's/^#SBATCH --output=//p' "$script")
read -r first last <<< "$array"
tasks="${STUB_TASKS:-$(seq "$first" "$last")}"
for k in $tasks; do
    log="${output//%a/$k}"
    SLURM_ARRAY_TASK_ID="$k" SLURM_CPUS_PER_TASK=2 bash "$script" > "$log" 2>&1 \
        || { echo "task $k failed:"; cat "$log"; exit 1; }
done
echo "Submitted batch job 1"
"#;

const SRUN_STUB: &str = "#!/bin/bash\nexec \"$@\"\n";

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn xtask(args: &[&str]) -> Output {
    Command::new(XTASK).args(args).output().expect("xtask runs")
}

/// The verdict of the case at `value` and hot-spot temperature `t`, run here.
fn verdict(case: &Path, value: &str, t: f64) -> Verdict {
    let mut sets: Vec<String> = SETS.iter().map(|s| s.to_string()).collect();
    sets.push(format!("{PARAM}={value}"));
    sets.push(format!("hot_spots.temperature={t:?}"));
    let loaded = load_case(case, &sets).unwrap();
    execute(
        &loaded,
        &RunOptions {
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap()
    .summary
    .verdict
}

/// The verdicts at `temps`, one thread per temperature.
fn verdicts(case: &Path, value: &str, temps: &[f64]) -> Vec<Verdict> {
    std::thread::scope(|s| {
        let h: Vec<_> = temps
            .iter()
            .map(|&t| s.spawn(move || verdict(case, value, t)))
            .collect();
        h.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

/// The table row a k-section from [LO, HI] with JOBS points per round and tolerance TOL
/// must end with, from verdicts computed here (in parallel, one thread per temperature).
fn expected_row(case: &Path, value: &str) -> String {
    let mut temps = vec![LO, HI];
    let mut runs = 0;
    let (mut a, mut b) = (LO, HI);
    let v = verdicts(case, value, &temps);
    runs += 2;
    assert_eq!(
        v,
        [Verdict::NoGo, Verdict::Go],
        "{PARAM} = {value}: the test needs NO GO at {LO} K and GO at {HI} K"
    );
    while b - a > 2.0 * TOL {
        temps = (1..=JOBS)
            .map(|k| a + (b - a) * k as f64 / (JOBS + 1) as f64)
            .collect();
        let v = verdicts(case, value, &temps);
        runs += JOBS;
        // The new bracket: the highest NO GO below the lowest GO.
        let go = temps
            .iter()
            .zip(&v)
            .filter(|(_, v)| **v == Verdict::Go)
            .map(|(t, _)| *t)
            .fold(b, f64::min);
        let no_go = temps
            .iter()
            .zip(&v)
            .filter(|(t, v)| **v == Verdict::NoGo && **t < go)
            .map(|(t, _)| *t)
            .fold(a, f64::max);
        (a, b) = (no_go, go);
    }
    format!(
        "| {value} | {:.1} | {a:.1} | {b:.1} | {runs} |",
        0.5 * (a + b)
    )
}

#[test]
fn emitted_array_runs_with_stub_slurm_and_gathers_the_table() {
    let tmp = tempfile::tempdir().unwrap();
    // The case outside the checkout, as on a cluster.
    let case = tmp.path().join("hotspot-coarse.ron");
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    fs::copy(repo.join("cases/hotspot-coarse.ron"), &case).unwrap();
    let bin = tmp.path().join("bin");
    fs::create_dir(&bin).unwrap();
    write_exe(&bin.join("sbatch"), SBATCH_STUB);
    write_exe(&bin.join("srun"), SRUN_STUB);
    let sweep = tmp.path().join("sweep");
    let values = VALUES.join(",");
    let (tol, jobs, lo, hi) = (
        TOL.to_string(),
        JOBS.to_string(),
        LO.to_string(),
        HI.to_string(),
    );
    let mut emit: Vec<&str> = vec![
        "sweep",
        case.to_str().unwrap(),
        "--param",
        PARAM,
        "--values",
        &values,
        "--tol",
        &tol,
        "--jobs",
        &jobs,
        "--lo",
        &lo,
        "--hi",
        &hi,
        "--time",
        "0:10:00",
        "--mem",
        "1G",
        "--partition",
        "debug",
        "--account",
        "ignis",
        "--max-parallel",
        "1",
        "--emit-slurm",
        sweep.to_str().unwrap(),
    ];
    for s in SETS {
        emit.extend(["--set", s]);
    }
    let out = xtask(&emit);
    assert!(out.status.success(), "{}", text(&out));

    // The script: valid bash, the header options, the recorded executable, no checkout.
    let script_path = sweep.join("sweep.sbatch");
    let script = fs::read_to_string(&script_path).unwrap();
    let n = Command::new("bash")
        .arg("-n")
        .arg(&script_path)
        .output()
        .unwrap();
    assert!(n.status.success(), "bash -n: {}\n{script}", text(&n));
    for line in [
        "#SBATCH --array=0-1%1",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --time=0:10:00",
        "#SBATCH --mem=1G",
        "#SBATCH --partition=debug",
        "#SBATCH --account=ignis",
    ] {
        assert!(
            script.lines().any(|l| l == line),
            "no `{line}` in\n{script}"
        );
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(sweep.join("manifest.json")).unwrap()).unwrap();
    // The tasks run a copy of this executable in the sweep folder, byte for byte.
    let exe = fs::canonicalize(sweep.join("bin").join("xtask")).unwrap();
    assert_eq!(
        manifest["binary"].as_str().map(PathBuf::from),
        Some(exe.clone())
    );
    assert_eq!(
        manifest["binary_source"].as_str().map(PathBuf::from),
        Some(fs::canonicalize(XTASK).unwrap())
    );
    assert_eq!(fs::read(&exe).unwrap(), fs::read(XTASK).unwrap());
    assert!(script.contains(&format!("BIN='{}'", exe.display())));
    assert!(!script.contains("cargo "), "{script}");
    assert!(
        !script.contains(&repo.display().to_string())
            || script
                .lines()
                .filter(|l| l.contains(&repo.display().to_string()))
                .all(|l| l.starts_with("BIN=") || l.starts_with("# Then:")),
        "the script refers to the checkout:\n{script}"
    );

    // Re-emitting without --force is refused and leaves the sweep alone.
    let again = xtask(&emit);
    assert!(!again.status.success());
    assert!(
        String::from_utf8_lossy(&again.stderr).contains("--force"),
        "{}",
        text(&again)
    );

    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let submit = |only: Option<&str>| {
        let mut c = Command::new("sbatch");
        c.arg(&script_path)
            .env("PATH", &path)
            .current_dir(tmp.path());
        if let Some(k) = only {
            c.env("STUB_TASKS", k);
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", text(&o));
    };
    let gather = || {
        let o = xtask(&["gather", sweep.to_str().unwrap()]);
        assert!(o.status.success(), "{}", text(&o));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };

    // Only task 1 runs: a partial sweep.
    submit(Some("1"));
    let partial = gather();
    assert!(
        partial.contains(&format!(
            "1 of 2 tasks finished, missing: task-0 ({PARAM} = {}, not started)",
            VALUES[0]
        )),
        "{partial}"
    );
    assert!(
        !partial.contains(&format!("| {} |", VALUES[0])),
        "{partial}"
    );
    assert!(partial.contains(&format!("| {} |", VALUES[1])), "{partial}");

    // The whole array (task 1 again: its runs come from its own cache).
    submit(None);
    let full = gather();
    assert!(full.contains("2 of 2 tasks finished\n"), "{full}");
    for (k, v) in VALUES.iter().enumerate() {
        let row = expected_row(&case, v);
        assert!(
            full.lines().any(|l| l.starts_with(&row)),
            "expected a row starting `{row}` in\n{full}"
        );
        let run = sweep.join("runs").join(format!("task-{k}"));
        let cached = fs::read_dir(run.join("cache")).unwrap().count();
        assert!(
            cached >= 4,
            "task-{k}: {cached} cached runs in its own cache"
        );
        assert!(sweep.join("logs").join(format!("task-{k}.out")).is_file());
        assert!(sweep
            .join("reports")
            .join(format!("task-{k}-histories.png"))
            .is_file());
    }
    let log1 = fs::read_to_string(sweep.join("logs/task-1.out")).unwrap();
    assert!(
        log1.contains("(cached)"),
        "task 1 reran from its cache:\n{log1}"
    );
    assert!(sweep.join("sweep.md").is_file() && sweep.join("sweep.png").is_file());
}

#[test]
fn gather_without_a_manifest_says_what_to_do() {
    let tmp = tempfile::tempdir().unwrap();
    let o = xtask(&["gather", tmp.path().to_str().unwrap()]);
    assert!(!o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no manifest.json") && err.contains("--emit-slurm"),
        "{}",
        text(&o)
    );
}
