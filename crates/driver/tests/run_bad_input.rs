//! Robustness of `ignis check` / `ignis run` (issue 5, item 5): every class of bad input is
//! exit 2 with `FILE:LINE:COL: message` (or the field path and what is allowed) and writes
//! nothing; a numerical failure is exit 3 with a diagnostic and readable output; the case
//! parser never panics on mutated case text (proptest).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use ignis::output::summary::read_summary;
use ignis::run::load_case_str;
use netcdf3::FileReader;
use proptest::prelude::*;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn valid_text() -> String {
    fs::read_to_string(root().join("cases/hotspot-2pct.ron")).unwrap()
}

fn ignis() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ignis"))
}

/// Runs `check` and `run` on `text` (written to a file) with `sets`; both must exit 2 with
/// `want` in stderr, and `run` must not create its output directory. Returns run's stderr.
fn rejected(text: &str, sets: &[&str], want: &str) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("case.ron");
    fs::write(&case, text).unwrap();
    let out = tmp.path().join("out");
    let mut check = ignis();
    check.arg("check").arg(&case);
    let mut run = ignis();
    run.arg("run").arg(&case).arg("--out").arg(&out);
    for s in sets {
        check.arg("--set").arg(s);
        run.arg("--set").arg(s);
    }
    let mut last = String::new();
    for (name, mut cmd) in [("check", check), ("run", run)] {
        let o = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(want), "{name}: expected `{want}` in:\n{err}");
        assert!(!err.contains("panicked"), "{err}");
        last = err;
    }
    assert!(!out.exists(), "nothing may be written for bad input");
    last
}

/// `FILE:LINE:COL: ` at the start of the message, with this line.
fn assert_position(err: &str, line: usize) {
    let first = err.lines().next().unwrap();
    let rest = first.split_once("case.ron:").expect("names the file").1;
    let mut parts = rest.splitn(3, ':');
    let l: usize = parts.next().unwrap().parse().expect("line number");
    let c: usize = parts.next().unwrap().parse().expect("column number");
    assert_eq!(l, line, "{first}");
    assert!(c >= 1);
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn syntax_error() {
    let t = valid_text().replace("ly: 0.0254),", "ly: 0.0254,");
    let err = rejected(&t, &[], "case.ron:");
    // ron reports where it noticed the problem: at or after the grid line.
    assert!(err.lines().next().unwrap().split(':').count() >= 4, "{err}");
}

#[test]
fn unknown_field() {
    let t = valid_text().replace("theta_g: 0.02)", "theta_g: 0.02, colour: 3)");
    let err = rejected(&t, &[], "Unexpected field named `colour`");
    assert_position(&err, line_of(&t, "colour"));
}

#[test]
fn wrong_type() {
    let t = valid_text().replace("nx: 21", "nx: \"many\"");
    let err = rejected(&t, &[], "Expected integer");
    assert_position(&err, line_of(&t, "many"));
}

#[test]
fn zero_and_negative_sizes() {
    let t = valid_text().replace("nx: 21", "nx: 0");
    let err = rejected(&t, &[], "grid.nx: must be >= 1 cell, got 0");
    assert_position(&err, line_of(&t, "nx: 0"));
    let t = valid_text().replace("lx: 0.0254", "lx: -0.0254");
    rejected(&t, &[], "grid.lx: must be > 0 m, got -0.0254");
    rejected(
        &valid_text(),
        &["grid.ly=0"],
        "grid.ly: must be > 0 m, got 0",
    );
}

#[test]
fn theta_g_outside_the_unit_interval() {
    for bad in ["0.0", "-0.1", "1.5"] {
        let t = valid_text().replace("theta_g: 0.02", &format!("theta_g: {bad}"));
        let err = rejected(&t, &[], "initial.theta_g: must be in (0, 1)");
        assert_position(&err, line_of(&t, "theta_g"));
    }
    rejected(
        &valid_text(),
        &["initial.theta_g=2"],
        "initial.theta_g: must be in (0, 1)",
    );
}

#[test]
fn temperatures_not_positive() {
    let t = valid_text().replace("temperature: 300.0, theta_g", "temperature: 0.0, theta_g");
    rejected(&t, &[], "initial.temperature: must be > 0 K, got 0");
    rejected(
        &valid_text(),
        &["hot_spots.temperature=-650"],
        "hot_spots[0].temperature: must be > 0 K, got -650",
    );
    rejected(
        &valid_text(),
        &["initial.temperature=-1"],
        "initial.temperature: must be > 0 K",
    );
}

#[test]
fn hot_spot_outside_the_domain() {
    let t = valid_text().replace(
        "Box(centre: (0.0127, 0.0127), size: (1.2e-3, 1.2e-3))",
        "Cell(i: 21, j: 10)",
    );
    let err = rejected(
        &t,
        &[],
        "hot_spots[0].region: cell (21, 10) is outside the grid",
    );
    assert!(err.contains("valid i is 0..=20"), "{err}");
    assert_position(&err, line_of(&t, "i: 21"));
    rejected(
        &valid_text(),
        &["hot_spots.region=Rect(x0: 0.02, y0: 0.0, x1: 0.03, y1: 0.01)"],
        "must lie in the domain",
    );
    let t = valid_text().replace("centre: (0.0127, 0.0127)", "centre: (0.0127, 0.0254)");
    let err = rejected(&t, &[], "hot_spots[0].region: rectangle");
    assert_position(&err, line_of(&t, "centre: (0.0127, 0.0254)"));
}

#[test]
fn end_time_not_positive() {
    let t = valid_text().replace("end_time: 0.01", "end_time: 0.0");
    let err = rejected(&t, &[], "end_time: must be > 0 s, got 0");
    assert_position(&err, line_of(&t, "end_time"));
    rejected(
        &valid_text(),
        &["end_time=-1e-3"],
        "end_time: must be > 0 s",
    );
}

#[test]
fn unknown_set_path_and_bad_set_value() {
    rejected(
        &valid_text(),
        &["initial.colour=3"],
        "no `colour` at `initial`",
    );
    rejected(
        &valid_text(),
        &["hot_spots.temperature=hot"],
        "invalid value",
    );
    rejected(&valid_text(), &["no_equals_sign"], "--set");
}

#[test]
fn existing_output_directory_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    fs::create_dir(&out).unwrap();
    fs::write(out.join("keep.txt"), "mine").unwrap();
    let o = ignis()
        .arg("run")
        .arg(root().join("cases/hotspot-2pct.ron"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("output directory exists"), "{err}");
    let names: Vec<_> = fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        names,
        vec![std::ffi::OsString::from("keep.txt")],
        "nothing written"
    );
    // With --force the run goes ahead; files that are not ignis's are left alone.
    let o = ignis()
        .arg("run")
        .arg(root().join("cases/hotspot-2pct.ron"))
        .arg("--out")
        .arg(&out)
        .arg("--force")
        .arg("--quiet")
        .args(["--set", "grid.nx=5", "--set", "grid.ny=5"])
        .args([
            "--set",
            "hot_spots.region=Cell(i: 2, j: 2)",
            "--set",
            "end_time=2e-5",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("summary.json").is_file());
    assert_eq!(fs::read_to_string(out.join("keep.txt")).unwrap(), "mine");
    fs::remove_file(out.join("case.ron")).unwrap();
    // --resume of a directory that is not a run is bad input too.
    let o = ignis()
        .arg("run")
        .arg(root().join("cases/hotspot-2pct.ron"))
        .arg("--out")
        .arg(&out)
        .arg("--resume")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn numerical_failure_is_exit_3_with_a_diagnostic_and_valid_output() {
    // A pressure iteration that can never converge: every step is rejected.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = ignis()
        .arg("run")
        .arg(root().join("cases/hotspot-2pct.ron"))
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .args(["--set", "grid.nx=5", "--set", "grid.ny=5"])
        .args(["--set", "hot_spots.region=Cell(i: 2, j: 2)"])
        .args(["--set", "numerics.solver.max_outer_iterations=1"])
        .args(["--set", "numerics.solver.outer_tolerance=1e-300"])
        .args(["--set", "numerics.max_retries=3"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("numerical failure at t = 0e0 s"), "{err}");
    assert!(err.contains("in cell (i = "), "{err}");
    assert!(err.contains("volume_residual"), "{err}");
    assert!(err.contains("rejected 4 times"), "{err}");
    let s = read_summary(&out.join("summary.json")).unwrap();
    let f = s.failure.expect("failure object");
    assert_eq!(f.step, 0);
    assert!(f.cell.is_some());
    assert!(s.stopped_early);
    let r = FileReader::open(out.join("fields.nc")).unwrap();
    assert_eq!(r.data_set().num_records(), Some(1), "the initial record");
}

/// A mutation of the case text: delete, insert or replace one character.
#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize),
    Insert(usize, char),
    Replace(usize, char),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let ch = prop::sample::select(vec![
        '(', ')', '[', ']', ',', ':', '"', '.', '-', 'e', '0', '1', '9', ' ', '\n', '/', '*', 'x',
        'S', '_', 'é',
    ]);
    prop_oneof![
        any::<usize>().prop_map(Mutation::Delete),
        (any::<usize>(), ch.clone()).prop_map(|(i, c)| Mutation::Insert(i, c)),
        (any::<usize>(), ch).prop_map(|(i, c)| Mutation::Replace(i, c)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    let n = chars.len();
    match *m {
        Mutation::Delete(i) => {
            chars.remove(i % n);
        }
        Mutation::Insert(i, c) => chars.insert(i % (n + 1), c),
        Mutation::Replace(i, c) => chars[i % n] = c,
    }
    chars.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn mutated_case_text_never_panics(muts in prop::collection::vec(mutation(), 1..6)) {
        let mut text = valid_text();
        for m in &muts {
            text = apply(&text, m);
        }
        // Ok (a harmless mutation, e.g. in a comment) or an error with a message; never a panic.
        match load_case_str("mutated.ron", &text, &[] as &[&str]) {
            Ok(c) => prop_assert!(c.case.validate().is_ok()),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn random_set_arguments_never_panic(path in "[a-z_.\\[\\]0-9]{1,24}", value in "[ -~]{0,12}") {
        let set = format!("{path}={value}");
        let _ = load_case_str("case.ron", &valid_text(), &[set]);
    }
}

#[test]
fn collapsing_time_step_and_step_budget_end_the_run_with_exit_3() {
    for (set, want) in [
        ("numerics.min_dt=1.0", "is below numerics.min_dt = 1e0 s"),
        (
            "numerics.max_steps=Some(3)",
            "numerics.max_steps = 3 steps reached",
        ),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        let o = ignis()
            .arg("run")
            .arg(root().join("cases/hotspot-2pct.ron"))
            .arg("--out")
            .arg(&out)
            .arg("--quiet")
            .args(["--set", "grid.nx=5", "--set", "grid.ny=5"])
            .args(["--set", "hot_spots.region=Cell(i: 2, j: 2)", "--set", set])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{err}");
        assert!(err.contains(want), "{err}");
        let s = read_summary(&out.join("summary.json")).unwrap();
        assert_eq!(s.failure.expect("failure").quantity, "time_step");
        let r = FileReader::open(out.join("fields.nc")).unwrap();
        // The initial record and the state at the failure.
        assert_eq!(r.data_set().num_records(), Some(2));
    }
}

/// An output directory that cannot be created (under a regular file, or in /proc) is bad
/// input: exit 2, naming the directory and what to do, nothing written.
#[test]
fn unusable_output_directory_is_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("a-file");
    fs::write(&file, "x").unwrap();
    let mut outs = vec![file.join("out")];
    if Path::new("/proc/self").exists() {
        outs.push(PathBuf::from("/proc/ignis-cannot-be-here/out"));
    }
    for out in outs {
        let o = ignis()
            .arg("run")
            .arg(root().join("cases/hotspot-coarse.ron"))
            .arg("--out")
            .arg(&out)
            .arg("--quiet")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", out.display());
        assert!(err.contains(&out.display().to_string()), "{err}");
        assert!(err.contains("cannot create the output directory"), "{err}");
        assert!(!out.exists());
    }
    assert_eq!(fs::read_to_string(&file).unwrap(), "x");
}

/// A value ron cannot read names the field it belongs to and what would be valid.
#[test]
fn unreadable_value_names_its_field() {
    let t = valid_text().replace("nx: 21", "nx: -5");
    let err = rejected(&t, &[], "grid.nx: ");
    assert!(err.contains("valid: a whole number"), "{err}");
    assert_position(&err, line_of(&t, "nx: -5"));
    let t = valid_text().replace("end_time: 0.01", "end_time: \"soon\"");
    let err = rejected(&t, &[], "end_time: ");
    assert!(err.contains("valid: a number"), "{err}");
}

/// An error the overrides cause in a field they do not name keeps the field's position in
/// the file but names the overrides (it is not the file's fault alone).
#[test]
fn an_error_caused_by_an_override_names_it() {
    let t = valid_text().replace(
        "Box(centre: (0.0127, 0.0127), size: (1.2e-3, 1.2e-3))",
        "Cell(i: 10, j: 10)",
    );
    let err = rejected(&t, &["grid.nx=3"], "(after --set grid.nx=3)");
    assert!(
        err.contains("hot_spots[0].region: cell (10, 10) is outside the grid"),
        "{err}"
    );
    assert!(
        err.contains("Box(centre"),
        "suggests a region in metres: {err}"
    );
}
