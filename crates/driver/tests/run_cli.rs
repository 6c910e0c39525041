//! End-to-end tests of `ignis run` / `ignis check` and of the library API `ignis::run`
//! (issue 5, items 1–7): bundled cases pass `check`; a coarse hot spot far above Tc is GO
//! and far below is NO_GO; mass balance; netCDF read back with the expected record count;
//! a SIGKILLed run leaves readable files; resume equals an uninterrupted run bit for bit;
//! resuming a finished run is a no-op.
//!
//! The coarse hot-spot runs use `cases/hotspot-2pct.ron` in a closed box (walls on all sides,
//! as `cases/hotspot-coarse.ron`): open constant-pressure sides of coarse grids let solid
//! flow out, which would make a GO/NO-GO test about the boundary, not about ignition.
//! Measured with the present model (release build, 17 Dec 2026): the 11 × 11 closed box is
//! NO_GO at 1000 and 1200 K and GO at 1400 K (t = 2.06 ms). "Far above" is 1400 K, "far
//! below" 400 K (100 K above ambient).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use ignis::output::summary::{read_summary, Summary, Verdict, SUMMARY_KEYS};
use ignis::output::CELL_VARIABLES;
use ignis::run::{execute, load_case, RunOptions};
use netcdf3::FileReader;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn hotspot() -> PathBuf {
    root().join("cases/hotspot-2pct.ron")
}

/// `hotspot-2pct.ron` on `n × n` cells in a closed box, the hot spot in the centre cell.
fn closed(n: usize, t_hot: f64) -> Vec<String> {
    let mut v: Vec<String> = vec![
        format!("grid.nx={n}"),
        format!("grid.ny={n}"),
        format!("hot_spots.region=Cell(i: {}, j: {})", n / 2, n / 2),
        format!("hot_spots.temperature={t_hot}"),
        "output.pictures=[0.0001]".into(),
    ];
    for side in ["left", "right", "bottom", "top"] {
        v.push(format!("boundaries.{side}=wall"));
    }
    v
}

/// The fast NO_GO configuration: 7 × 7 cells, 400 K.
fn coarse(t_hot: f64) -> Vec<String> {
    closed(7, t_hot)
}

fn ignis() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ignis"))
}

fn run_cli(case: &Path, out: &Path, sets: &[String], extra: &[&str]) -> std::process::Output {
    let mut c = ignis();
    c.arg("run").arg(case).arg("--out").arg(out).arg("--quiet");
    for s in sets {
        c.arg("--set").arg(s);
    }
    c.args(extra);
    c.output().expect("spawn ignis")
}

fn numrecs(path: &Path) -> usize {
    FileReader::open(path)
        .map(|r| r.data_set().num_records().unwrap_or(0))
        .unwrap_or(0)
}

/// Every cell variable of every record, as bit patterns.
fn fields_bits(path: &Path) -> Vec<(String, Vec<u64>)> {
    let mut r = FileReader::open(path).expect("open fields.nc");
    let mut out = vec![(
        "time".to_owned(),
        r.read_var_f64("time")
            .unwrap()
            .iter()
            .map(|v| v.to_bits())
            .collect(),
    )];
    for v in CELL_VARIABLES.iter() {
        let data = r.read_var_f64(&v.name).unwrap();
        out.push((
            v.name.to_string(),
            data.iter().map(|x| x.to_bits()).collect(),
        ));
    }
    out
}

/// Every variable of a netCDF file (fill values are ordinary numbers, so `==` is exact
/// except for NaN, which no variable holds here).
fn all_vars(path: &Path) -> Vec<(String, netcdf3::DataVector)> {
    let mut r = FileReader::open(path).expect("open");
    let names = r.data_set().get_var_names();
    names
        .into_iter()
        .map(|n| {
            let v = r.read_var(&n).unwrap();
            (n, v)
        })
        .collect()
}

fn without_wall_time(mut s: Summary) -> Summary {
    s.wall_time_s = 0.0;
    s
}

#[test]
fn every_bundled_case_passes_check() {
    let mut cases: Vec<PathBuf> = Vec::new();
    for dir in ["cases", "cases/verification"] {
        for e in fs::read_dir(root().join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "ron") {
                cases.push(p);
            }
        }
    }
    cases.sort();
    let names: Vec<String> = cases
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for want in [
        "hotspot-2pct.ron",
        "hotspot-5pct.ron",
        "plate-1spot-sliding.ron",
        "plate-2spot-sliding.ron",
        "plate-1spot-still.ron",
        "plate-2spot-still.ron",
        "shock-tube.ron",
        "vibrating-bar.ron",
        "stokes-wall.ron",
        "thermal-explosion.ron",
    ] {
        assert!(
            names.iter().any(|n| n == want),
            "missing bundled case {want}"
        );
    }
    for case in &cases {
        let out = ignis().arg("check").arg(case).output().unwrap();
        assert!(
            out.status.success(),
            "{}: {}",
            case.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stdout).contains(": ok"));
    }
}

#[test]
fn coarse_hot_spot_far_below_tc_is_no_go_with_files_read_back() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("nogo");
    let o = run_cli(&hotspot(), &out, &coarse(400.0), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read_summary(&out.join("summary.json")).unwrap();
    assert_eq!(s.verdict, Verdict::NoGo);
    assert!(!s.stopped_early);
    assert_eq!(s.ignition_time_s, None);
    assert_eq!(
        s.t_end_s.to_bits(),
        0.01f64.to_bits(),
        "ends exactly at end_time"
    );
    assert!(s.mass_balance_error <= 1e-10, "{}", s.mass_balance_error);
    assert!(s.solid_mass_final_kg_per_m > 0.5 * s.solid_mass_initial_kg_per_m);
    // Exactly the keys of docs/output.md.
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let keys: Vec<&str> = json
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    let mut want = SUMMARY_KEYS.to_vec();
    want.sort_unstable();
    let mut got = keys.clone();
    got.sort_unstable();
    assert_eq!(got, want);
    // Records: t = 0, every 0.5 ms, the last at 10 ms = the final state: 21.
    let mut r = FileReader::open(out.join("fields.nc")).unwrap();
    assert_eq!(r.data_set().num_records(), Some(21));
    let times = r.read_var_f64("time").unwrap();
    for (k, t) in times.iter().enumerate() {
        assert!((t - k as f64 * 5e-4).abs() <= 1e-15, "record {k} at {t}");
    }
    for v in CELL_VARIABLES.iter() {
        let d = r.read_var_f64(&v.name).unwrap();
        assert_eq!(d.len(), 21 * 49);
        assert!(d.iter().all(|x| x.is_finite()), "{}", v.name);
    }
    assert_eq!(numrecs(&out.join("particles.nc")), 21);
    for f in [
        "history.csv",
        "history.png",
        "case.ron",
        "overrides.json",
        "theta_g_0.1000ms.png",
        "temperature_gas_0.1000ms.png",
        "particles_0.1000ms.png",
        "theta_g_10.0000ms.png",
        "particles_10.0000ms.png",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    // The checkpoints are kept (t = 0, every checkpoint_interval, the end), named by time.
    let times = ignis::run::list_checkpoints(&out)
        .into_iter()
        .map(|(t, _)| t)
        .collect::<Vec<_>>();
    assert_eq!(times.first(), Some(&0.0), "{times:?}");
    assert_eq!(times.last(), Some(&0.01), "{times:?}");
}

#[test]
fn coarse_hot_spot_far_above_tc_is_go_and_stops_early() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("go");
    let case = load_case(&hotspot(), &closed(11, 1400.0)).unwrap();
    let outcome = execute(
        &case,
        &RunOptions {
            out_dir: Some(out.clone()),
            quiet: true,
            ..RunOptions::default()
        },
    )
    .unwrap();
    let s = &outcome.summary;
    assert_eq!(s.verdict, Verdict::Go);
    assert!(s.stopped_early);
    let t_ig = s.ignition_time_s.expect("GO has an ignition time");
    assert_eq!(t_ig.to_bits(), s.t_end_s.to_bits());
    assert!(t_ig > 0.0 && t_ig < 0.01, "{t_ig}");
    // GO means the A11 threshold was crossed (closed box: nothing leaves).
    let threshold = case.case.verdict.solid_fraction;
    assert!(s.solid_mass_final_kg_per_m < threshold * s.solid_mass_initial_kg_per_m);
    assert!(s.mass_balance_error <= 1e-10, "{}", s.mass_balance_error);
    assert!(s.max_gas_temperature_k > 1000.0);
    // The file holds this summary (compared as text: serde_json's parser is not
    // round-trip exact for every f64).
    assert_eq!(
        fs::read_to_string(out.join("summary.json")).unwrap().trim(),
        s.to_json().unwrap().trim()
    );
    // t = 0, each 0.5 ms before ignition, and the final (GO) state.
    let expected = 1 + (t_ig / 5e-4).floor() as usize + 1;
    assert_eq!(numrecs(&out.join("fields.nc")), expected);
    // The same run without files gives the same verdict and state.
    let quiet = execute(&case, &RunOptions::default()).unwrap();
    assert_eq!(
        without_wall_time(quiet.summary),
        without_wall_time(s.clone())
    );
}

#[test]
fn library_runs_in_parallel_threads_agree_with_a_serial_run() {
    let case = load_case(&hotspot(), &coarse(400.0))
        .unwrap()
        .with_overrides(&["end_time=1e-3"])
        .unwrap();
    let serial = execute(&case, &RunOptions::default()).unwrap().summary;
    let handles: Vec<_> = (0..2)
        .map(|_| {
            let c = case.clone();
            std::thread::spawn(move || execute(&c, &RunOptions::default()).unwrap().summary)
        })
        .collect();
    for h in handles {
        assert_eq!(
            without_wall_time(h.join().unwrap()),
            without_wall_time(serial.clone())
        );
    }
}

/// A run long enough to be killed: 51 records, a checkpoint every 0.5 ms.
fn killable() -> Vec<String> {
    let mut s = coarse(400.0);
    s.push("output.interval=2e-4".into());
    s.push("output.checkpoint_interval=5e-4".into());
    s
}

#[test]
fn killed_run_leaves_readable_files_and_resume_equals_uninterrupted() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    let cut = tmp.path().join("cut");
    let o = run_cli(&hotspot(), &whole, &killable(), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // Start the same run and SIGKILL it once a checkpoint beyond t = 0 exists.
    let mut c = ignis();
    c.arg("run")
        .arg(hotspot())
        .arg("--out")
        .arg(&cut)
        .arg("--quiet");
    for s in killable() {
        c.arg("--set").arg(s);
    }
    let mut child = c
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if numrecs(&cut.join("fields.nc")) >= 8 {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the run did not write 8 records in time"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run finished before it was killed"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(!cut.join("summary.json").exists());
    // The files left are readable, every counted record complete.
    let n = numrecs(&cut.join("fields.nc"));
    assert!((8..51).contains(&n), "{n} records");
    let mut r = FileReader::open(cut.join("fields.nc")).unwrap();
    for v in CELL_VARIABLES.iter() {
        let d = r.read_var_f64(&v.name).unwrap();
        assert_eq!(d.len(), n * 49);
        assert!(d.iter().all(|x| x.is_finite()));
    }
    assert!(numrecs(&cut.join("particles.nc")) >= n.min(1));
    assert!(!ignis::run::list_checkpoints(&cut).is_empty());

    // Resume: no case argument, the stored case and overrides are used.
    let o = ignis()
        .arg("run")
        .arg("--out")
        .arg(&cut)
        .arg("--resume")
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = read_summary(&whole.join("summary.json")).unwrap();
    let b = read_summary(&cut.join("summary.json")).unwrap();
    assert_eq!(without_wall_time(a), without_wall_time(b));
    assert_eq!(
        fields_bits(&whole.join("fields.nc")),
        fields_bits(&cut.join("fields.nc"))
    );
    assert_eq!(
        all_vars(&whole.join("particles.nc")),
        all_vars(&cut.join("particles.nc"))
    );
    assert_eq!(
        fs::read_to_string(whole.join("history.csv")).unwrap(),
        fs::read_to_string(cut.join("history.csv")).unwrap()
    );

    // Resuming a finished run is a no-op.
    let before = fs::read(cut.join("summary.json")).unwrap();
    let o = ignis()
        .arg("run")
        .arg(hotspot())
        .arg("--out")
        .arg(&cut)
        .arg("--resume")
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("finished run"));
    assert_eq!(before, fs::read(cut.join("summary.json")).unwrap());
}

#[test]
fn stable_set_paths_reach_their_fields() {
    let c = load_case(
        &root().join("cases/plate-2spot-sliding.ron"),
        &[
            "initial.theta_g=0.05",
            "initial.temperature=310",
            "initial.pressure=40e6",
            "end_time=2e-3",
            "hot_spots.temperature=777",
        ],
    )
    .unwrap();
    let k = &c.case;
    assert_eq!(k.initial.theta_g, 0.05);
    assert_eq!(k.initial.temperature, 310.0);
    assert_eq!(k.initial.pressure, 40e6);
    assert_eq!(k.end_time, 2e-3);
    assert_eq!(k.hot_spots.len(), 2);
    assert!(
        k.hot_spots.iter().all(|h| h.temperature == 777.0),
        "every hot spot"
    );
    assert_eq!(c.overrides.len(), 5);
    // The digest names the effective case: a different override, a different digest.
    let d = c.with_overrides(&["hot_spots.temperature=778"]).unwrap();
    assert_ne!(c.sha256, d.sha256);
    assert_eq!(d.case.hot_spots[1].temperature, 778.0);
}

/// Runs `ignis run --resume --out DIR` with `args` (no case argument).
fn resume_cli(out: &Path, args: &[&str]) -> std::process::Output {
    ignis()
        .arg("run")
        .arg("--resume")
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .args(args)
        .output()
        .expect("spawn ignis")
}

/// The fast NO_GO configuration with a 1 ms checkpoint interval and 2e-4 s records.
fn extendable(end: f64) -> Vec<String> {
    let mut s = coarse(400.0);
    s.push("output.interval=2e-4".into());
    s.push("output.checkpoint_interval=1e-3".into());
    s.push(format!("end_time={end}"));
    s
}

fn assert_same_run(a: &Path, b: &Path) {
    assert_eq!(
        without_wall_time(read_summary(&a.join("summary.json")).unwrap()),
        without_wall_time(read_summary(&b.join("summary.json")).unwrap())
    );
    assert_eq!(
        fields_bits(&a.join("fields.nc")),
        fields_bits(&b.join("fields.nc"))
    );
    assert_eq!(
        all_vars(&a.join("particles.nc")),
        all_vars(&b.join("particles.nc"))
    );
    assert_eq!(
        fs::read_to_string(a.join("history.csv")).unwrap(),
        fs::read_to_string(b.join("history.csv")).unwrap()
    );
}

/// A finished run extended with `--set end_time` equals one run straight to the later end,
/// bit for bit: the earlier end (2 ms) is a multiple of `output.interval`, so the straight
/// run's steps also end there. Restarting the extended run from 1 ms (`--restart-at`) cuts
/// its output back to 1 ms and reproduces it again.
#[test]
fn extended_and_restarted_runs_equal_a_straight_run() {
    let tmp = tempfile::tempdir().unwrap();
    let straight = tmp.path().join("straight");
    let ext = tmp.path().join("extended");
    let o = run_cli(&hotspot(), &straight, &extendable(4e-3), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run_cli(&hotspot(), &ext, &extendable(2e-3), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let short = read_summary(&ext.join("summary.json")).unwrap();
    assert_eq!(short.t_end_s, 2e-3);

    let o = resume_cli(&ext, &["--set", "end_time=4e-3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same_run(&straight, &ext);
    let stored: Vec<String> =
        serde_json::from_str(&fs::read_to_string(ext.join("overrides.json")).unwrap()).unwrap();
    assert_eq!(stored.last().map(String::as_str), Some("end_time=4e-3"));

    // Restart from the newest checkpoint at or before 1.5 ms: the one at 1 ms.
    let o = resume_cli(&ext, &["--restart-at", "1.5e-3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same_run(&straight, &ext);

    // The output is cut back to the checkpoint when the restart ends earlier.
    let o = resume_cli(&ext, &["--restart-at", "1e-3", "--set", "end_time=3e-3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let times = FileReader::open(ext.join("fields.nc"))
        .unwrap()
        .read_var_f64("time")
        .unwrap();
    let all = FileReader::open(straight.join("fields.nc"))
        .unwrap()
        .read_var_f64("time")
        .unwrap();
    let expected: Vec<f64> = all
        .into_iter()
        .filter(|&t| t <= 3e-3 * (1.0 + 1e-12))
        .collect();
    assert_eq!(times, expected);
    let last = ignis::run::list_checkpoints(&ext).last().unwrap().0;
    assert_eq!(last, 3e-3);
}

/// A run stopped at GO continues past it with `--set verdict.stop_on_go=false`, and its
/// summary equals that of a run that never stopped (the GO step is not shortened, so the
/// steps are the same; the stopped run only has one more field record, at the GO time).
#[test]
fn a_run_stopped_at_go_continues_with_stop_on_go_false() {
    let tmp = tempfile::tempdir().unwrap();
    let once = tmp.path().join("once");
    let stopped = tmp.path().join("stopped");
    let mut sets = closed(11, 1400.0);
    sets.push("end_time=2.4e-3".into());
    let mut never = sets.clone();
    never.push("verdict.stop_on_go=false".into());
    let o = run_cli(&hotspot(), &once, &never, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run_cli(&hotspot(), &stopped, &sets, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read_summary(&stopped.join("summary.json")).unwrap();
    assert_eq!(s.verdict, Verdict::Go);
    let t_go = s.ignition_time_s.expect("GO time");
    assert!(s.t_end_s < 2.4e-3, "stopped at GO, {s:?}");

    // Nothing changes: nothing to do.
    let o = resume_cli(&stopped, &[]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("finished run"));
    let go_picture = stopped.join(format!("particles_{:.4}ms.png", t_go * 1e3));
    assert!(go_picture.is_file(), "{}", go_picture.display());
    let o = resume_cli(&stopped, &["--set", "verdict.stop_on_go=false"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The pictures drawn at the GO time (the checkpoint resumed from) are kept.
    assert!(go_picture.is_file(), "{}", go_picture.display());
    let a = read_summary(&once.join("summary.json")).unwrap();
    let b = read_summary(&stopped.join("summary.json")).unwrap();
    assert_eq!(b.t_end_s, 2.4e-3);
    assert_eq!(without_wall_time(a), without_wall_time(b));
    let ta = FileReader::open(once.join("fields.nc"))
        .unwrap()
        .read_var_f64("time")
        .unwrap();
    let mut tb = FileReader::open(stopped.join("fields.nc"))
        .unwrap()
        .read_var_f64("time")
        .unwrap();
    tb.retain(|&t| (t - t_go).abs() > 1e-9 * t_go); // summary.json rounds in the last bit
    assert_eq!(ta, tb);
}

/// On resume, a `--set` of a field the checkpoint depends on, an `end_time` before the
/// checkpoint, or a `--restart-at` before every checkpoint is bad input (exit 2) that names
/// the problem and leaves the run directory unchanged.
#[test]
fn resume_refuses_overrides_that_do_not_fit_the_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = run_cli(&hotspot(), &out, &extendable(2e-3), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let before = fs::read(out.join("summary.json")).unwrap();
    let fields = fs::read(out.join("fields.nc")).unwrap();
    for (args, says) in [
        (
            vec!["--set", "grid.nx=9"],
            "`grid.nx` cannot be changed when resuming",
        ),
        (
            vec!["--set", "hot_spots.temperature=900"],
            "allowed: end_time, verdict.stop_on_go",
        ),
        (
            vec!["--restart-at", "1e-3", "--set", "end_time=5e-4"],
            "is before the checkpoint",
        ),
        (vec!["--restart-at=-1"], "no checkpoint at or before"),
    ] {
        let o = resume_cli(&out, &args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert_eq!(before, fs::read(out.join("summary.json")).unwrap());
        assert_eq!(fields, fs::read(out.join("fields.nc")).unwrap());
    }
    // Without --resume the case argument is required.
    let o = ignis().arg("run").arg("--out").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("<CASE>"));
}

/// The bundled paper cases give their hot spots in metres: on the paper's 21 × 21 grid they
/// are the paper's cells (the centre cell; the bottom-row cell 10; cells 8 and 12), and on
/// 42 × 42 the same squares (four cells each, same centres).
#[test]
fn bundled_hot_spots_are_the_papers_cells_and_stay_put_on_finer_grids() {
    for (file, cells) in [
        ("hotspot-2pct.ron", vec![vec![(10, 10)]]),
        ("hotspot-5pct.ron", vec![vec![(10, 10)]]),
        ("plate-1spot-sliding.ron", vec![vec![(10, 0)]]),
        ("plate-1spot-still.ron", vec![vec![(10, 0)]]),
        ("plate-2spot-sliding.ron", vec![vec![(8, 0)], vec![(12, 0)]]),
        ("plate-2spot-still.ron", vec![vec![(8, 0)], vec![(12, 0)]]),
    ] {
        let path = root().join("cases").join(file);
        let c = load_case(&path, &[] as &[String]).unwrap().case;
        for (k, want) in cells.iter().enumerate() {
            let got: Vec<(usize, usize)> = c
                .hot_spot_cells(k)
                .into_iter()
                .map(|n| (n % 21, n / 21))
                .collect();
            assert_eq!(&got, want, "{file} hot spot {k}");
        }
        let fine = load_case(&path, &["grid.nx=42", "grid.ny=42"])
            .unwrap()
            .case;
        for (k, want) in cells.iter().enumerate() {
            let got: Vec<(usize, usize)> = fine
                .hot_spot_cells(k)
                .into_iter()
                .map(|n| (n % 42, n / 42))
                .collect();
            let (i, j) = want[0];
            let expect = vec![
                (2 * i, 2 * j),
                (2 * i + 1, 2 * j),
                (2 * i, 2 * j + 1),
                (2 * i + 1, 2 * j + 1),
            ];
            assert_eq!(got, expect, "{file} hot spot {k} on 42²");
        }
    }
}

/// Solid mass per cell of field record `rec` of `fields.nc`: (1 − θg) ρs V per unit depth.
fn solid_per_cell(path: &Path, rec: usize, n: usize, dx: f64) -> Vec<f64> {
    let mut r = FileReader::open(path).unwrap();
    let theta = r.read_var_f64("theta_g").unwrap();
    let rho = r.read_var_f64("density_solid").unwrap();
    (0..n * n)
        .map(|c| (1.0 - theta[rec * n * n + c]) * rho[rec * n * n + c] * dx * dx)
        .collect()
}

/// A hot spot holding more than 2 % of the solid is GO with the paper's basis (`total`) by
/// burning on its own, which `check` warns about; with `outside_hot_spots` the run goes on
/// until 2 % of the solid outside the hot spot is consumed. Both measured from `fields.nc`
/// (its last record is the GO state, as the runs stop at GO).
#[test]
fn verdict_basis_outside_hot_spots_ignores_the_hot_spots_own_burning() {
    let tmp = tempfile::tempdir().unwrap();
    let n = 11;
    let dx = 0.0254 / n as f64;
    let mut sets = closed(n, 900.0);
    sets.push("hot_spots.region=Box(centre: (0.0127, 0.0127), size: (0.007, 0.007))".into());
    sets.push("end_time=2e-3".into());
    let c = load_case(&hotspot(), &sets).unwrap().case;
    let hot = c.hot_spot_cells_all();
    assert_eq!(hot.len(), 9);
    assert!(c.warnings().iter().any(|w| w.contains("outside_hot_spots")));
    let o = ignis()
        .arg("check")
        .arg(hotspot())
        .args(sets.iter().flat_map(|s| ["--set", s.as_str()]))
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning: verdict:"));

    let mut outside = sets.clone();
    outside.push("verdict.basis=outside_hot_spots".into());
    assert!(load_case(&hotspot(), &outside)
        .unwrap()
        .case
        .warnings()
        .is_empty());
    let mut burnt = Vec::new();
    for (name, s) in [("total", &sets), ("outside", &outside)] {
        let out = tmp.path().join(name);
        let o = run_cli(&hotspot(), &out, s, &[]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let sum = read_summary(&out.join("summary.json")).unwrap();
        assert_eq!(sum.verdict, Verdict::Go, "{name}");
        let recs = numrecs(&out.join("fields.nc"));
        let m0 = solid_per_cell(&out.join("fields.nc"), 0, n, dx);
        let m1 = solid_per_cell(&out.join("fields.nc"), recs - 1, n, dx);
        let cold = |m: &[f64]| {
            (0..n * n)
                .filter(|c| hot.binary_search(c).is_err())
                .map(|c| m[c])
                .sum::<f64>()
        };
        let total_burnt = 1.0 - m1.iter().sum::<f64>() / m0.iter().sum::<f64>();
        let cold_burnt = 1.0 - cold(&m1) / cold(&m0);
        burnt.push((sum.ignition_time_s.unwrap(), total_burnt, cold_burnt));
    }
    let (t_total, total_at_go, cold_at_total_go) = burnt[0];
    let (t_outside, _, cold_at_outside_go) = burnt[1];
    // Total basis: 2 % of all the solid gone, while outside the hot spot less than 2 %.
    assert!(total_at_go >= 0.02 * (1.0 - 1e-9), "{burnt:?}");
    assert!(cold_at_total_go < 0.02, "{burnt:?}");
    // Outside basis: later, with 2 % of the solid outside the hot spot gone.
    assert!(t_outside > t_total, "{burnt:?}");
    assert!(cold_at_outside_go >= 0.02 * (1.0 - 1e-9), "{burnt:?}");
}

/// A resume that cannot go on (here: `fields.nc` is damaged) leaves the run directory as it
/// was: summary, checkpoints, stored overrides. A restart whose end time is the checkpoint's
/// writes the final outputs there (pictures, summary at that time).
#[test]
fn a_failed_resume_changes_nothing_and_a_restart_to_its_own_time_finishes_there() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = run_cli(&hotspot(), &out, &extendable(2e-3), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = fs::read(out.join("summary.json")).unwrap();
    let overrides = fs::read(out.join("overrides.json")).unwrap();
    let checkpoints = ignis::run::list_checkpoints(&out);
    let fields = fs::read(out.join("fields.nc")).unwrap();
    fs::write(out.join("fields.nc"), b"not a netCDF file").unwrap();
    let o = resume_cli(&out, &["--set", "end_time=3e-3", "--restart-at", "1e-3"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("fields.nc"));
    assert_eq!(fs::read(out.join("summary.json")).unwrap(), summary);
    assert_eq!(fs::read(out.join("overrides.json")).unwrap(), overrides);
    assert_eq!(ignis::run::list_checkpoints(&out), checkpoints);
    fs::write(out.join("fields.nc"), fields).unwrap();

    let o = resume_cli(&out, &["--restart-at", "1e-3", "--set", "end_time=1e-3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read_summary(&out.join("summary.json")).unwrap();
    assert_eq!(s.t_end_s, 1e-3);
    assert!(out.join("particles_1.0000ms.png").is_file());
    assert!(!out.join("particles_2.0000ms.png").exists());
    let times = FileReader::open(out.join("fields.nc"))
        .unwrap()
        .read_var_f64("time")
        .unwrap();
    assert_eq!(times.last(), Some(&1e-3));
}
