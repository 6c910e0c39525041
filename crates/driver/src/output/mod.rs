//! Output of a run: solver-independent snapshot types and the writers of every output file.
//!
//! This module owns the *file formats* (see `docs/output.md`): `fields.nc` and `particles.nc`
//! ([`netcdf`]), `history.csv` ([`history`]), `summary.json` ([`summary`]) and the PNG pictures
//! ([`pictures`]). It does not own the run loop, the schedule of outputs or the solver state:
//! the run loop copies (or borrows) what it wants written into a [`FieldSnapshot`] or a
//! [`ParticleSnapshot`], so nothing here depends on the grid, pic or solver crates.
//!
//! Cell data layout everywhere: one value per cell, row-major with `x` fastest, i.e. the
//! value of cell `(i, j)` (column `i` in `0..nx`, row `j` in `0..ny`, row 0 at the bottom,
//! `y = origin[1]`) sits at index `j * nx + i`. This is exactly netCDF's `(y, x)` order.

pub mod history;
pub mod netcdf;
pub mod pictures;
pub mod summary;
pub mod vtk;

use std::borrow::Cow;
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Geometry of the uniform cell grid of a snapshot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridGeometry {
    /// Number of cells along x.
    pub nx: usize,
    /// Number of cells along y.
    pub ny: usize,
    /// Cell width along x, m.
    pub dx: f64,
    /// Cell height along y, m.
    pub dy: f64,
    /// Position of the lower-left corner of the domain (cell (0, 0)'s corner), m.
    pub origin: [f64; 2],
}

impl GridGeometry {
    /// Number of cells, `nx * ny`.
    pub fn n_cells(&self) -> usize {
        self.nx * self.ny
    }

    /// x coordinates of the cell centres, m (length `nx`).
    pub fn x_centres(&self) -> Vec<f64> {
        (0..self.nx)
            .map(|i| self.origin[0] + (i as f64 + 0.5) * self.dx)
            .collect()
    }

    /// y coordinates of the cell centres, m (length `ny`).
    pub fn y_centres(&self) -> Vec<f64> {
        (0..self.ny)
            .map(|j| self.origin[1] + (j as f64 + 0.5) * self.dy)
            .collect()
    }

    /// Domain extent `[x_min, x_max, y_min, y_max]`, m.
    pub fn extent(&self) -> [f64; 4] {
        [
            self.origin[0],
            self.origin[0] + self.nx as f64 * self.dx,
            self.origin[1],
            self.origin[1] + self.ny as f64 * self.dy,
        ]
    }

    /// Checks that the geometry is usable for output: at least one cell, finite positive
    /// spacings, finite origin.
    pub fn validate(&self) -> Result<(), SnapshotError> {
        let ok = self.nx > 0
            && self.ny > 0
            && self.dx.is_finite()
            && self.dx > 0.0
            && self.dy.is_finite()
            && self.dy > 0.0
            && self.origin.iter().all(|v| v.is_finite());
        if ok {
            Ok(())
        } else {
            Err(SnapshotError::BadGrid(*self))
        }
    }
}

/// Name and metadata of one cell variable (a netCDF variable of `fields.nc`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VariableInfo {
    /// Variable name in the file (stable interface: scripts use it).
    pub name: Cow<'static, str>,
    /// UDUNITS-compatible units string (`"1"` for dimensionless).
    pub units: Cow<'static, str>,
    /// Human-readable description (CF `long_name`).
    pub long_name: Cow<'static, str>,
}

impl VariableInfo {
    /// A variable with caller-chosen metadata (for fields beyond [`CELL_VARIABLES`]).
    pub fn custom(
        name: impl Into<String>,
        units: impl Into<String>,
        long_name: impl Into<String>,
    ) -> Self {
        Self {
            name: Cow::Owned(name.into()),
            units: Cow::Owned(units.into()),
            long_name: Cow::Owned(long_name.into()),
        }
    }

    const fn fixed(name: &'static str, units: &'static str, long_name: &'static str) -> Self {
        Self {
            name: Cow::Borrowed(name),
            units: Cow::Borrowed(units),
            long_name: Cow::Borrowed(long_name),
        }
    }
}

/// The stable cell variables of docs/output.md with their units and long names, in file order.
pub static CELL_VARIABLES: [VariableInfo; 14] = [
    VariableInfo::fixed("theta_g", "1", "gas volume fraction"),
    VariableInfo::fixed("pressure", "Pa", "gas pressure"),
    VariableInfo::fixed("temperature_gas", "K", "gas temperature"),
    VariableInfo::fixed("temperature_solid", "K", "solid temperature"),
    VariableInfo::fixed("density_gas", "kg m-3", "gas material density"),
    VariableInfo::fixed("density_solid", "kg m-3", "solid material density"),
    VariableInfo::fixed(
        "reaction_rate",
        "s-1",
        "effective solid reaction rate R (fraction of solid mass burnt per second)",
    ),
    VariableInfo::fixed("velocity_gas_x", "m s-1", "gas velocity, x component"),
    VariableInfo::fixed("velocity_gas_y", "m s-1", "gas velocity, y component"),
    VariableInfo::fixed("velocity_solid_x", "m s-1", "solid velocity, x component"),
    VariableInfo::fixed("velocity_solid_y", "m s-1", "solid velocity, y component"),
    VariableInfo::fixed(
        "exchange_slip",
        "m s-1",
        "relative gas-solid velocity seen by the drag and heat-exchange laws (decision A17)",
    ),
    VariableInfo::fixed(
        "drag_coefficient",
        "kg m-3 s-1",
        "drag coefficient Kgs (17) of the last step, times the cell's coupling factor",
    ),
    VariableInfo::fixed(
        "heat_exchange_coefficient",
        "W m-3 K-1",
        "heat-exchange coefficient Ke (18) at the start of the last step, times the cell's coupling factor",
    ),
];

/// Looks up one of the stable [`CELL_VARIABLES`] by name.
pub fn cell_variable(name: &str) -> Option<&'static VariableInfo> {
    CELL_VARIABLES.iter().find(|v| v.name == name)
}

/// One named cell field of a snapshot (borrowed from the solver or owned).
#[derive(Clone, Debug, PartialEq)]
pub struct CellField<'a> {
    /// Name and metadata.
    pub info: VariableInfo,
    /// One value per cell, index `j * nx + i` (see the module documentation).
    pub data: Cow<'a, [f64]>,
}

impl<'a> CellField<'a> {
    /// A field of one of the stable [`CELL_VARIABLES`], metadata taken from the table.
    pub fn standard(name: &str, data: impl Into<Cow<'a, [f64]>>) -> Result<Self, SnapshotError> {
        let info = cell_variable(name)
            .ok_or_else(|| SnapshotError::UnknownVariable(name.to_owned()))?
            .clone();
        Ok(Self {
            info,
            data: data.into(),
        })
    }

    /// A field with caller-chosen metadata.
    pub fn new(info: VariableInfo, data: impl Into<Cow<'a, [f64]>>) -> Self {
        Self {
            info,
            data: data.into(),
        }
    }
}

/// The cell fields at one output time, independent of the solver's data structures.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldSnapshot<'a> {
    /// Simulated time, s.
    pub time: f64,
    /// Grid geometry.
    pub grid: GridGeometry,
    /// The fields (any order; each of length `nx * ny`).
    pub fields: Vec<CellField<'a>>,
}

impl<'a> FieldSnapshot<'a> {
    /// An empty snapshot at `time`.
    pub fn new(time: f64, grid: GridGeometry) -> Self {
        Self {
            time,
            grid,
            fields: Vec::new(),
        }
    }

    /// Adds one of the stable [`CELL_VARIABLES`] (builder style).
    pub fn with(
        mut self,
        name: &str,
        data: impl Into<Cow<'a, [f64]>>,
    ) -> Result<Self, SnapshotError> {
        self.fields.push(CellField::standard(name, data)?);
        Ok(self)
    }

    /// The field called `name`, if present.
    pub fn field(&self, name: &str) -> Option<&CellField<'a>> {
        self.fields.iter().find(|f| f.info.name == name)
    }

    /// Checks the time, the grid, unique names and every field's length.
    pub fn validate(&self) -> Result<(), SnapshotError> {
        if !self.time.is_finite() {
            return Err(SnapshotError::BadTime(self.time));
        }
        self.grid.validate()?;
        for (k, f) in self.fields.iter().enumerate() {
            if f.data.len() != self.grid.n_cells() {
                return Err(SnapshotError::Length {
                    name: f.info.name.to_string(),
                    expected: self.grid.n_cells(),
                    got: f.data.len(),
                });
            }
            if self.fields[..k].iter().any(|g| g.info.name == f.info.name) {
                return Err(SnapshotError::Duplicate(f.info.name.to_string()));
            }
        }
        Ok(())
    }
}

/// The solid particles at one output time (struct of arrays; all arrays equally long).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ParticleSnapshot<'a> {
    /// Simulated time, s.
    pub time: f64,
    /// x positions, m.
    pub x: Cow<'a, [f64]>,
    /// y positions, m.
    pub y: Cow<'a, [f64]>,
    /// Particle masses per unit depth, kg m-1 (plane strain).
    pub mass: Cow<'a, [f64]>,
    /// x velocities, m s-1.
    pub vx: Cow<'a, [f64]>,
    /// y velocities, m s-1.
    pub vy: Cow<'a, [f64]>,
    /// Temperatures, K.
    pub temperature: Cow<'a, [f64]>,
}

impl ParticleSnapshot<'_> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles (all burnt).
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The arrays with their netCDF names, in file order.
    pub fn arrays(&self) -> [(&'static str, &[f64]); 6] {
        [
            ("x", &self.x),
            ("y", &self.y),
            ("mass", &self.mass),
            ("velocity_x", &self.vx),
            ("velocity_y", &self.vy),
            ("temperature", &self.temperature),
        ]
    }

    /// Checks the time and that all arrays have the same length.
    pub fn validate(&self) -> Result<(), SnapshotError> {
        if !self.time.is_finite() {
            return Err(SnapshotError::BadTime(self.time));
        }
        let n = self.len();
        for (name, a) in self.arrays() {
            if a.len() != n {
                return Err(SnapshotError::Length {
                    name: name.to_owned(),
                    expected: n,
                    got: a.len(),
                });
            }
        }
        Ok(())
    }
}

/// A snapshot that cannot be written as given.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SnapshotError {
    /// A name that is not one of [`CELL_VARIABLES`] was used with [`CellField::standard`].
    #[error("unknown cell variable `{0}` (known: {names})", names = CELL_VARIABLES.iter().map(|v| v.name.as_ref()).collect::<Vec<_>>().join(", "))]
    UnknownVariable(String),
    /// An array has the wrong length.
    #[error("field `{name}` has {got} values, expected {expected}")]
    Length {
        /// Field name.
        name: String,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// The same field appears twice.
    #[error("field `{0}` appears twice in the snapshot")]
    Duplicate(String),
    /// The time is NaN or infinite.
    #[error("snapshot time {0} is not finite")]
    BadTime(f64),
    /// Grid with no cells or non-positive / non-finite spacing.
    #[error("unusable grid geometry {0:?}")]
    BadGrid(GridGeometry),
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory is written,
/// synced, and renamed over `path`, then the directory is synced. A reader sees either the old
/// file or the new one, never a torn one.
pub fn atomic_write(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let file_name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(file_name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    let result = (|| {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        fs::rename(&tmp, path)?;
        // Make the rename itself durable (best effort: not every platform can open a dir).
        if let Ok(d) = File::open(&dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Formats a Unix time (seconds) as an ISO 8601 UTC timestamp, e.g. `2024-05-01T12:00:00Z`.
pub fn iso8601_utc(unix_seconds: u64) -> String {
    let days = (unix_seconds / 86_400) as i64;
    let secs = unix_seconds % 86_400;
    // Civil-from-days (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = if m <= 2 { y + 1 } else { y };
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        secs / 3600,
        (secs / 60) % 60,
        secs % 60
    )
}

/// The current time as [`iso8601_utc`] (the Unix epoch if the clock is before it).
pub fn now_iso8601() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    iso8601_utc(secs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso8601_known_dates() {
        assert_eq!(iso8601_utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso8601_utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(iso8601_utc(1_700_000_000), "2023-11-14T22:13:20Z");
    }

    #[test]
    fn table_names_are_the_design_names() {
        let names: Vec<&str> = CELL_VARIABLES.iter().map(|v| v.name.as_ref()).collect();
        assert_eq!(
            names,
            [
                "theta_g",
                "pressure",
                "temperature_gas",
                "temperature_solid",
                "density_gas",
                "density_solid",
                "reaction_rate",
                "velocity_gas_x",
                "velocity_gas_y",
                "velocity_solid_x",
                "velocity_solid_y",
                "exchange_slip",
                "drag_coefficient",
                "heat_exchange_coefficient"
            ]
        );
    }

    #[test]
    fn snapshot_validation_catches_bad_lengths_and_duplicates() {
        let g = GridGeometry {
            nx: 2,
            ny: 3,
            dx: 1.0,
            dy: 1.0,
            origin: [0.0, 0.0],
        };
        let s = FieldSnapshot::new(0.0, g)
            .with("pressure", vec![1.0; 5])
            .unwrap();
        assert!(matches!(s.validate(), Err(SnapshotError::Length { .. })));
        let s = FieldSnapshot::new(0.0, g)
            .with("pressure", vec![1.0; 6])
            .unwrap()
            .with("pressure", vec![1.0; 6])
            .unwrap();
        assert!(matches!(s.validate(), Err(SnapshotError::Duplicate(_))));
        assert!(CellField::standard("presure", vec![]).is_err());
        assert_eq!(g.x_centres(), [0.5, 1.5]);
        assert_eq!(g.extent(), [0.0, 2.0, 0.0, 3.0]);
    }
}
