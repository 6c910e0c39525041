//! fields.nc / particles.nc: round trip through `netcdf3::FileReader`, CF metadata, per-record
//! durability (a SIGKILLed writer leaves a readable file) and resume.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use ignis::output::netcdf::{
    read_particle_record, FieldsWriter, NcError, NcMetadata, ParticlesWriter, Resume,
};
use ignis::output::{FieldSnapshot, GridGeometry, ParticleSnapshot, VariableInfo, CELL_VARIABLES};
use netcdf3::{FileReader, NC_FILL_F64};

const GRID: GridGeometry = GridGeometry {
    nx: 7,
    ny: 5,
    dx: 1.2e-3,
    dy: 1.3e-3,
    origin: [0.0, -2.0e-3],
};

/// Deterministic, bit-pattern-rich value of variable `v`, cell `c` in record `r`.
fn value(r: usize, v: usize, c: usize) -> f64 {
    match (r + v + c) % 7 {
        0 => -0.0,
        1 => 5e-324 * (c + 1) as f64, // subnormal
        2 => 50.33e6 + r as f64 * 0.1 + c as f64 / 3.0,
        3 => -(v as f64) * 1e-300,
        4 => f64::MAX / (r + 2) as f64,
        5 => 300.0 + 1.0 / (1 + c + v) as f64,
        _ => std::f64::consts::PI * r as f64,
    }
}

fn time_of(r: usize) -> f64 {
    r as f64 * 1.0e-4 / 3.0
}

fn record_data(r: usize) -> Vec<Vec<f64>> {
    (0..CELL_VARIABLES.len())
        .map(|v| (0..GRID.n_cells()).map(|c| value(r, v, c)).collect())
        .collect()
}

fn snapshot(r: usize, data: &[Vec<f64>]) -> FieldSnapshot<'_> {
    let mut s = FieldSnapshot::new(time_of(r), GRID);
    // Deliberately in reverse order: the writer matches fields by name.
    for (v, info) in CELL_VARIABLES.iter().enumerate().rev() {
        s = s.with(&info.name, &data[v][..]).unwrap();
    }
    s
}

fn write_records(w: &mut FieldsWriter, range: std::ops::Range<usize>) {
    for r in range {
        let data = record_data(r);
        assert_eq!(w.write(&snapshot(r, &data)).unwrap(), r);
    }
}

fn header_count(path: &Path) -> u32 {
    let b = std::fs::read(path).unwrap();
    u32::from_be_bytes([b[4], b[5], b[6], b[7]])
}

/// Checks the file holds exactly records `0..n` of [`record_data`], bit for bit.
fn assert_fields_file(path: &Path, n: usize) {
    let mut r = FileReader::open(path).unwrap();
    assert_eq!(r.data_set().num_records(), Some(n));
    let times = r.read_var_f64("time").unwrap();
    assert_eq!(times.len(), n);
    for rec in 0..n {
        assert_eq!(times[rec].to_bits(), time_of(rec).to_bits());
        let want = record_data(rec);
        for (v, info) in CELL_VARIABLES.iter().enumerate() {
            let got = r.read_record_f64(&info.name, rec).unwrap();
            assert_eq!(got.len(), GRID.n_cells());
            for c in 0..GRID.n_cells() {
                assert_eq!(
                    got[c].to_bits(),
                    want[v][c].to_bits(),
                    "record {rec}, {} cell {c}",
                    info.name
                );
            }
        }
    }
}

#[test]
fn fields_round_trip_bit_identical_with_cf_metadata() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fields.nc");
    let mut meta = NcMetadata::default();
    meta.extra.push(("case_sha256".into(), "abc123".into()));
    let mut w = FieldsWriter::create(&path, &GRID, &CELL_VARIABLES, &meta).unwrap();
    assert_eq!(header_count(&path), 0);
    for r in 0..4 {
        write_records(&mut w, r..r + 1);
        // The count in the header follows every record immediately.
        assert_eq!(header_count(&path), r as u32 + 1);
    }
    assert_eq!(w.records(), 4);
    drop(w);
    assert_fields_file(&path, 4);

    let mut r = FileReader::open(&path).unwrap();
    assert_eq!(r.version(), netcdf3::Version::Offset64Bit);
    let ds = r.data_set();
    assert_eq!(
        ds.get_global_attr_as_string("Conventions").as_deref(),
        Some("CF-1.8")
    );
    for a in ["title", "source", "history", "references"] {
        assert!(
            ds.get_global_attr_as_string(a)
                .is_some_and(|s| !s.is_empty()),
            "{a}"
        );
    }
    assert_eq!(
        ds.get_global_attr_as_string("case_sha256").as_deref(),
        Some("abc123")
    );
    assert!(ds.get_unlimited_dim().is_some_and(|d| d.name() == "time"));
    assert_eq!(ds.dim_size("x"), Some(GRID.nx));
    assert_eq!(ds.dim_size("y"), Some(GRID.ny));
    for (name, axis) in [("x", "X"), ("y", "Y"), ("time", "T")] {
        assert_eq!(
            ds.get_var_attr_as_string(name, "axis").as_deref(),
            Some(axis)
        );
    }
    assert_eq!(
        ds.get_var_attr_as_string("x", "units").as_deref(),
        Some("m")
    );
    for info in CELL_VARIABLES.iter() {
        let var = ds.get_var(&info.name).unwrap();
        assert_eq!(var.dim_names(), ["time", "y", "x"]);
        assert_eq!(
            var.get_attr_as_string("units").as_deref(),
            Some(&*info.units)
        );
        assert_eq!(
            var.get_attr_as_string("long_name").as_deref(),
            Some(&*info.long_name)
        );
    }
    let x = r.read_var_f64("x").unwrap();
    let y = r.read_var_f64("y").unwrap();
    assert_eq!(x, GRID.x_centres());
    assert_eq!(y, GRID.y_centres());
    assert!((x[0] - 0.6e-3).abs() < 1e-15 && (y[0] + 1.35e-3).abs() < 1e-15);
}

#[test]
fn forgotten_writer_leaves_every_written_record_readable() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fields.nc");
    let mut w = FieldsWriter::create_standard(&path, &GRID).unwrap();
    write_records(&mut w, 0..3);
    // No drop, no close, no flush: what is on disk now is what a kill would leave.
    std::mem::forget(w);
    assert_fields_file(&path, 3);
}

#[test]
fn resume_appends_after_the_kept_records() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fields.nc");
    let mut w = FieldsWriter::create_standard(&path, &GRID).unwrap();
    write_records(&mut w, 0..6);
    drop(w);

    // Restart from a checkpoint between records 2 and 3: records 3.. are rewritten.
    let t = (time_of(2) + time_of(3)) / 2.0;
    let mut w = FieldsWriter::resume(&path, &GRID, &CELL_VARIABLES, Resume::KeepUpTo(t)).unwrap();
    assert_eq!(w.records(), 3);
    assert_eq!(header_count(&path), 3);
    write_records(&mut w, 3..5);
    drop(w);
    assert_fields_file(&path, 5);

    // Resume keeping everything, twice in a row, then append.
    let w = FieldsWriter::resume(&path, &GRID, &CELL_VARIABLES, Resume::KeepAll).unwrap();
    assert_eq!(w.records(), 5);
    drop(w);
    let mut w = FieldsWriter::resume(&path, &GRID, &CELL_VARIABLES, Resume::KeepAll).unwrap();
    write_records(&mut w, 5..7);
    drop(w);
    assert_fields_file(&path, 7);
}

#[test]
fn resume_cuts_a_torn_partial_record() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fields.nc");
    let mut w = FieldsWriter::create_standard(&path, &GRID).unwrap();
    write_records(&mut w, 0..2);
    drop(w);
    // A kill in the middle of record 2: some bytes of it, count still 2.
    let mut bytes = std::fs::read(&path).unwrap();
    let len = bytes.len();
    bytes.extend(std::iter::repeat_n(0xAB, 100));
    std::fs::write(&path, &bytes).unwrap();
    assert_fields_file(&path, 2);

    let mut w = FieldsWriter::resume(&path, &GRID, &CELL_VARIABLES, Resume::KeepAll).unwrap();
    assert_eq!(std::fs::metadata(&path).unwrap().len() as usize, len);
    write_records(&mut w, 2..3);
    drop(w);
    assert_fields_file(&path, 3);

    // A file shorter than its own record count (damaged, not a kill) is refused, not padded.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 8]).unwrap();
    let e = FieldsWriter::resume(&path, &GRID, &CELL_VARIABLES, Resume::KeepAll).unwrap_err();
    assert!(e.to_string().contains("too short"), "{e}");
    assert_eq!(
        std::fs::metadata(&path).unwrap().len() as usize,
        bytes.len() - 8
    );
}

#[test]
fn resume_rejects_a_different_layout() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fields.nc");
    let mut w = FieldsWriter::create_standard(&path, &GRID).unwrap();
    write_records(&mut w, 0..1);
    drop(w);
    let fewer = &CELL_VARIABLES[..3];
    let e = FieldsWriter::resume(&path, &GRID, fewer, Resume::KeepAll).unwrap_err();
    assert!(matches!(e, NcError::Incompatible { .. }), "{e}");
    let other = GridGeometry { nx: 8, ..GRID };
    let e = FieldsWriter::resume(&path, &other, &CELL_VARIABLES, Resume::KeepAll).unwrap_err();
    assert!(matches!(e, NcError::Incompatible { .. }), "{e}");
    let shifted = GridGeometry {
        origin: [1e-3, -2.0e-3],
        ..GRID
    };
    let e = FieldsWriter::resume(&path, &shifted, &CELL_VARIABLES, Resume::KeepAll).unwrap_err();
    assert!(e.to_string().contains("coordinates"), "{e}");
    // Not a netCDF file at all.
    let junk = dir.path().join("junk.nc");
    std::fs::write(&junk, b"hello").unwrap();
    assert!(FieldsWriter::resume(&junk, &GRID, &CELL_VARIABLES, Resume::KeepAll).is_err());
    // The original is untouched by the failed attempts.
    assert_fields_file(&path, 1);
}

#[test]
fn snapshot_mismatches_are_errors_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fields.nc");
    let vars = [VariableInfo::custom("porosity", "1", "porosity")];
    let mut w = FieldsWriter::create(&path, &GRID, &vars, &NcMetadata::default()).unwrap();
    let data = vec![0.5; GRID.n_cells()];
    let missing = FieldSnapshot::new(0.0, GRID)
        .with("theta_g", &data[..])
        .unwrap();
    assert!(w.write(&missing).is_err());
    let short = FieldSnapshot {
        time: 0.0,
        grid: GRID,
        fields: vec![ignis::output::CellField::new(vars[0].clone(), &data[1..])],
    };
    assert!(w.write(&short).is_err());
    let wrong_grid = FieldSnapshot {
        time: 0.0,
        grid: GridGeometry { dx: 1.0, ..GRID },
        fields: vec![ignis::output::CellField::new(vars[0].clone(), &data[..])],
    };
    assert!(w.write(&wrong_grid).is_err());
    assert_eq!(w.records(), 0);
    let ok = FieldSnapshot {
        time: 0.0,
        grid: GRID,
        fields: vec![ignis::output::CellField::new(vars[0].clone(), &data[..])],
    };
    assert_eq!(w.write(&ok).unwrap(), 0);
    drop(w);
    let mut r = FileReader::open(&path).unwrap();
    assert_eq!(r.data_set().num_records(), Some(1));
    assert_eq!(r.read_record_f64("porosity", 0).unwrap(), data);
}

fn particles(time: f64, n: usize, seed: f64) -> ParticleSnapshot<'static> {
    let f = |k: usize, s: f64| {
        (0..n)
            .map(|i| s + i as f64 * k as f64 * 1e-4)
            .collect::<Vec<_>>()
    };
    ParticleSnapshot {
        time,
        x: f(1, seed).into(),
        y: f(2, seed).into(),
        mass: f(3, 1e-4).into(),
        vx: f(4, -seed).into(),
        vy: f(5, 0.0).into(),
        temperature: f(6, 300.0).into(),
    }
}

#[test]
fn particles_varying_count_with_fill_values_and_resume() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("particles.nc");
    let mut w = ParticlesWriter::create(&path, 10, &NcMetadata::default()).unwrap();
    let snaps = [
        particles(0.0, 10, 0.1),
        particles(1e-3, 7, 0.2),
        particles(2e-3, 0, 0.3),
    ];
    for s in &snaps {
        w.write(s).unwrap();
    }
    assert!(
        w.write(&particles(3e-3, 11, 0.0)).is_err(),
        "capacity exceeded"
    );
    drop(w);

    let mut r = FileReader::open(&path).unwrap();
    assert_eq!(r.data_set().num_records(), Some(3));
    assert_eq!(r.data_set().dim_size("particle"), Some(10));
    assert_eq!(r.read_var_i32("particle_count").unwrap(), [10, 7, 0]);
    let x1 = r.read_record_f64("x", 1).unwrap();
    assert_eq!(&x1[..7], &snaps[1].x[..]);
    assert!(x1[7..].iter().all(|&v| v == NC_FILL_F64));
    assert_eq!(
        r.data_set().get_var_attr_f64("mass", "_FillValue"),
        Some(&[NC_FILL_F64][..])
    );
    drop(r);
    for (k, s) in snaps.iter().enumerate() {
        assert_eq!(&read_particle_record(&path, k).unwrap(), s);
    }

    let mut w = ParticlesWriter::resume(&path, 10, Resume::KeepUpTo(1e-3)).unwrap();
    assert_eq!(w.records(), 2);
    w.write(&particles(1.5e-3, 3, 0.4)).unwrap();
    drop(w);
    assert_eq!(
        read_particle_record(&path, 2).unwrap(),
        particles(1.5e-3, 3, 0.4)
    );
    assert!(ParticlesWriter::resume(&path, 12, Resume::KeepAll).is_err());
}

// ---------------------------------------------------------------------------------------------
// A real kill: a child process writes records until it is SIGKILLed.
// ---------------------------------------------------------------------------------------------

const CHILD_ENV: &str = "IGNIS_TEST_NETCDF_CHILD_PATH";

/// Run only as the child of `sigkilled_writer_leaves_a_valid_file`.
#[test]
#[ignore = "helper process for sigkilled_writer_leaves_a_valid_file"]
fn child_writes_records_forever() {
    let Ok(path) = std::env::var(CHILD_ENV) else {
        return;
    };
    let path = Path::new(&path);
    let mut w = FieldsWriter::create_standard(path, &GRID).unwrap();
    let mut r = 0;
    loop {
        write_records(&mut w, r..r + 1);
        r += 1;
        if r == 1000 {
            panic!("parent did not kill the child");
        }
    }
}

#[test]
fn sigkilled_writer_leaves_a_valid_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fields.nc");
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "child_writes_records_forever",
            "--nocapture",
        ])
        .env(CHILD_ENV, &path)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !(path.exists()
        && std::fs::metadata(&path).unwrap().len() > 8
        && header_count(&path) >= 3)
    {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "child wrote nothing"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    let status = child.wait().unwrap();
    assert!(!status.success());
    let n = header_count(&path) as usize;
    assert!((3..1000).contains(&n), "{n} records");
    assert_fields_file(&path, n);

    let mut w = FieldsWriter::resume(&path, &GRID, &CELL_VARIABLES, Resume::KeepAll).unwrap();
    assert_eq!(w.records(), n);
    write_records(&mut w, n..n + 2);
    drop(w);
    assert_fields_file(&path, n + 2);
}
