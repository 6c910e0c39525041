//! `output.vtk = all`: the real VTK library (the `vtk` Python wheel, as used by ParaView)
//! reads every `.vtu` / `.vti` / `.pvd` a run writes, with the point counts, array names and
//! values of `particles.nc` / `fields.nc`, and its netCDF CF reader reads `fields.nc` with all
//! its variables and time steps.
//!
//! The test runs `cases/hotspot-coarse.ron` for 1.5 ms (four records), reads both netCDF files
//! with the `netcdf3` crate into `expected.json`, and runs `tests/vtk_check.py` (see its
//! docstring for what it checks) in a venv with `vtk==VTK_VERSION`. The venv lives in the
//! target directory (`target/tmp/vtk-venv-VERSION`) and is reused by later runs; creating it
//! (`pip install vtk`, with numpy and matplotlib) took 19 s on the 2-core test machine, the
//! checks themselves under 1 s. The test is skipped, with a `SKIPPED: PyPI unreachable: …`
//! message, only when pip cannot reach the package registry (and then fails instead if
//! `IGNIS_REQUIRE_EXTERNAL` is set, as `.ci/run` does); every other failure (no python3, no
//! venv module, a VTK read error, a mismatch) fails it.
//!
//! A second test (no Python) SIGKILLs a run with VTK output after a checkpoint and checks that
//! `--resume` leaves exactly the VTK files of an uninterrupted run.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use ignis::output::CELL_VARIABLES;
use ignis::run::{execute, load_case, RunOptions};
use netcdf3::FileReader;
use serde_json::{json, Value};

/// The pinned VTK wheel.
const VTK_VERSION: &str = "9.7.1";

/// What pip prints when it cannot reach the index (urllib3 / requests / OS messages).
const NETWORK_MARKERS: [&str; 10] = [
    "NewConnectionError",
    "Failed to establish a new connection",
    "Temporary failure in name resolution",
    "Name or service not known",
    "Network is unreachable",
    "Connection refused",
    "ConnectTimeoutError",
    "ReadTimeoutError",
    "ProxyError",
    "Max retries exceeded",
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(cmd: &mut Command) -> std::process::Output {
    cmd.output()
        .unwrap_or_else(|e| panic!("cannot start {cmd:?}: {e}"))
}

fn text(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The venv's python with `vtk == VTK_VERSION`, or `Err(reason)` when PyPI is unreachable.
fn vtk_python() -> Result<PathBuf, String> {
    let venv = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("vtk-venv-{VTK_VERSION}"));
    let python = venv.join("bin").join("python");
    let ready = venv.join("ignis-vtk-ready");
    if ready.is_file() && python.is_file() {
        return Ok(python);
    }
    let _ = fs::remove_dir_all(&venv);
    let o = run(Command::new("python3").arg("-m").arg("venv").arg(&venv));
    assert!(
        o.status.success(),
        "python3 -m venv {} failed:\n{}",
        venv.display(),
        text(&o)
    );
    let o = run(Command::new(&python).args([
        "-m",
        "pip",
        "install",
        "--disable-pip-version-check",
        "--no-input",
        "--timeout",
        "30",
        "--retries",
        "2",
        &format!("vtk=={VTK_VERSION}"),
    ]));
    if !o.status.success() {
        let t = text(&o);
        if NETWORK_MARKERS.iter().any(|m| t.contains(m)) {
            let last: Vec<&str> = t.lines().rev().take(3).collect();
            return Err(last.into_iter().rev().collect::<Vec<_>>().join(" | "));
        }
        panic!("pip install vtk=={VTK_VERSION} failed (not a network error):\n{t}");
    }
    let o = run(
        Command::new(&python).args(["-c", "import vtk; print(vtk.vtkVersion.GetVTKVersion())"])
    );
    assert!(o.status.success(), "import vtk failed:\n{}", text(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), VTK_VERSION);
    fs::write(&ready, VTK_VERSION).unwrap();
    Ok(python)
}

/// Names of the variables of `r` whose dimensions are exactly `dims`, in file order.
fn vars_with_dims(r: &FileReader, dims: &[&str]) -> Vec<String> {
    r.data_set()
        .get_vars()
        .into_iter()
        .filter(|v| v.dim_names() == dims)
        .map(|v| v.name().to_owned())
        .collect()
}

/// `particles.nc` and `fields.nc` of `dir`, record by record, as the JSON the script reads.
fn expected(dir: &Path) -> Value {
    let mut p = FileReader::open(dir.join("particles.nc")).unwrap();
    let mut f = FileReader::open(dir.join("fields.nc")).unwrap();
    let particle_vars = vars_with_dims(&p, &["time", "particle"]);
    let cell_vars = vars_with_dims(&f, &["time", "y", "x"]);
    let mut want_cells: Vec<String> = CELL_VARIABLES.iter().map(|v| v.name.to_string()).collect();
    let mut got_cells = cell_vars.clone();
    want_cells.sort();
    got_cells.sort();
    assert_eq!(got_cells, want_cells, "fields.nc holds the CELL_VARIABLES");
    let times = f.read_var_f64("time").unwrap();
    assert_eq!(p.read_var_f64("time").unwrap(), times, "same record times");
    let counts = p.read_var_i32("particle_count").unwrap();
    let mut records = Vec::new();
    for (r, &t) in times.iter().enumerate() {
        let n = usize::try_from(counts[r]).unwrap();
        let mut parts = BTreeMap::new();
        for name in &particle_vars {
            let mut v = p.read_record_f64(name, r).unwrap();
            v.truncate(n);
            parts.insert(name.clone(), v);
        }
        let mut cells = BTreeMap::new();
        for name in &cell_vars {
            cells.insert(name.clone(), f.read_record_f64(name, r).unwrap());
        }
        records.push(json!({"time": t, "particles": parts, "fields": cells}));
    }
    json!({
        "run_dir": dir,
        "particle_variables": particle_vars,
        "cell_variables": cell_vars,
        "x": f.read_var_f64("x").unwrap(),
        "y": f.read_var_f64("y").unwrap(),
        "records": records,
    })
}

#[test]
fn paraview_vtk_reads_every_vtk_file_and_fields_nc() {
    let start = Instant::now();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let case = load_case(
        &root().join("cases/hotspot-coarse.ron"),
        &["end_time=1.5e-3", "output.pictures=[]", "output.vtk=all"],
    )
    .unwrap();
    execute(
        &case,
        &RunOptions {
            out_dir: Some(out.clone()),
            quiet: true,
            ..RunOptions::default()
        },
    )
    .unwrap();
    let exp = expected(&out);
    let records = exp["records"].as_array().unwrap().len();
    // 0, 0.5, 1 and 1.5 ms.
    assert_eq!(records, 4, "records of fields.nc");
    let json_path = tmp.path().join("expected.json");
    fs::write(&json_path, serde_json::to_vec(&exp).unwrap()).unwrap();
    let ran = start.elapsed();

    let python = match vtk_python() {
        Ok(p) => p,
        Err(reason) => {
            // CI sets IGNIS_REQUIRE_EXTERNAL=1: there a skip would hide the check.
            assert!(
                std::env::var_os("IGNIS_REQUIRE_EXTERNAL").is_none(),
                "PyPI unreachable ({reason}) and IGNIS_REQUIRE_EXTERNAL is set"
            );
            eprintln!("SKIPPED: PyPI unreachable: {reason}");
            return;
        }
    };
    let venv_ready = start.elapsed();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vtk_check.py");
    let o = run(Command::new(&python).arg(&script).arg(&json_path));
    let report = text(&o);
    eprintln!("{report}");
    assert!(o.status.success(), "vtk_check.py failed:\n{report}");
    assert!(report.contains("VTK CHECK OK"), "{report}");
    eprintln!(
        "timing: run + netCDF read {:.1} s, venv {:.1} s, VTK checks {:.1} s",
        ran.as_secs_f64(),
        (venv_ready - ran).as_secs_f64(),
        (start.elapsed() - venv_ready).as_secs_f64()
    );
}

fn numrecs(path: &Path) -> usize {
    FileReader::open(path)
        .map(|r| r.data_set().num_records().unwrap_or(0))
        .unwrap_or(0)
}

/// Every VTK file of a run directory (the `.pvd`s and `vtk/*`) with its bytes.
fn vtk_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut m = BTreeMap::new();
    for pvd in ["particles.pvd", "fields.pvd"] {
        m.insert(pvd.to_owned(), fs::read(dir.join(pvd)).unwrap());
    }
    for e in fs::read_dir(dir.join("vtk")).unwrap() {
        let e = e.unwrap();
        let name = format!("vtk/{}", e.file_name().to_string_lossy());
        m.insert(name, fs::read(e.path()).unwrap());
    }
    m
}

/// A SIGKILLed run with VTK output resumes to exactly the files of an uninterrupted run:
/// the series is cut back to the checkpoint, later files deleted and written again.
#[test]
fn killed_and_resumed_run_has_the_vtk_series_of_an_uninterrupted_one() {
    let tmp = tempfile::tempdir().unwrap();
    let case = root().join("cases/hotspot-coarse.ron");
    let sets = [
        "end_time=2e-3",
        "output.interval=1e-4",
        "output.checkpoint_interval=5e-4",
        "output.pictures=[]",
        "output.vtk=all",
    ];
    let ignis = |out: &Path| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_ignis"));
        c.arg("run").arg(&case).arg("--out").arg(out).arg("--quiet");
        for s in sets {
            c.arg("--set").arg(s);
        }
        c
    };
    let whole = tmp.path().join("whole");
    let o = run(&mut ignis(&whole));
    assert!(o.status.success(), "{}", text(&o));
    let want = vtk_files(&whole);
    // 21 records (0, 0.1, …, 2 ms): two .pvd, 21 .vtu, 21 .vti.
    assert_eq!(want.len(), 2 + 2 * 21, "{:?}", want.keys());

    let cut = tmp.path().join("cut");
    let mut child = ignis(&cut)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    // Past the checkpoint at 0.5 ms (record 5), so that resuming rewrites later records.
    while numrecs(&cut.join("fields.nc")) < 8 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run finished before it was killed"
        );
        assert!(start.elapsed().as_secs() < 120, "no 8 records in 120 s");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(!cut.join("summary.json").exists(), "killed before the end");
    let killed = vtk_files(&cut);
    assert!(killed.len() < want.len(), "{} files", killed.len());
    // Records beyond the first checkpoint's (0.5 ms = record 5) were written before the kill.
    let vtus = killed.keys().filter(|k| k.ends_with(".vtu")).count();
    assert!(vtus >= 7, "{vtus} .vtu files at the kill");

    let o = run(Command::new(env!("CARGO_BIN_EXE_ignis"))
        .arg("run")
        .arg("--out")
        .arg(&cut)
        .arg("--resume")
        .arg("--quiet"));
    assert!(o.status.success(), "{}", text(&o));
    let got = vtk_files(&cut);
    assert_eq!(
        got.keys().collect::<Vec<_>>(),
        want.keys().collect::<Vec<_>>()
    );
    for (name, bytes) in &want {
        assert!(
            got[name] == *bytes,
            "{name} differs from the uninterrupted run"
        );
    }
}
