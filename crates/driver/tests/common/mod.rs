//! Shared by the driver's end-to-end tests that run a bundled case and read its fields.
// Each test crate that includes this module uses only part of it.
#![allow(dead_code)]

use std::path::Path;

use ignis::run::{execute, load_case, RunOptions};
use netcdf3::FileReader;

/// The last record of one cell field of a run.
pub struct LastRecord {
    /// The field, row-major, `nx · ny` values.
    pub field: Vec<f64>,
    /// Cells along x.
    pub nx: usize,
    /// The run's numerical failure, if it ended in one.
    pub failure: Option<String>,
}

/// Runs `cases/CASE` with `overrides` (no pictures, no VTK) in a temporary directory and
/// reads the last record of the cell field `var` from its `fields.nc`.
pub fn last_record(case: &str, overrides: &[String], var: &str) -> LastRecord {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../cases")
        .join(case);
    let mut all = vec![
        "output.pictures=[]".to_owned(),
        "output.vtk=none".to_owned(),
    ];
    all.extend_from_slice(overrides);
    let loaded = load_case(&path, &all).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let opts = RunOptions {
        out_dir: Some(dir.path().join("run")),
        quiet: true,
        ..RunOptions::default()
    };
    let outcome = execute(&loaded, &opts).unwrap();
    let mut r = FileReader::open(dir.path().join("run/fields.nc")).unwrap();
    let nx = r.read_var_f64("x").unwrap().len();
    let ny = r.read_var_f64("y").unwrap().len();
    let all = r.read_var_f64(var).unwrap();
    let last = all.len() / (nx * ny) - 1;
    LastRecord {
        field: all[last * nx * ny..(last + 1) * nx * ny].to_vec(),
        nx,
        failure: outcome.summary.failure.map(|f| format!("{f:?}")),
    }
}
