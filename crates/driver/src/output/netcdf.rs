//! netCDF-3 (64-bit offset, CF-1.8) writers for `fields.nc` and `particles.nc`, record by
//! record, each record durable as soon as [`FieldsWriter::write`] / [`ParticlesWriter::write`]
//! returns, and resumable after a kill.
//!
//! # Why not `netcdf3::FileWriter` for the records
//! `netcdf3::FileWriter` needs the number of records when the header is defined (the unlimited
//! dimension's size is part of its `DataSet`), it cannot flush or sync its (private) output,
//! and its `close()` writes fill values into every record it has not itself written — after a
//! resume that would overwrite the records written before the kill. So the crate is used for
//! what it does well: it encodes the header and the fixed-size variables (the coordinates)
//! into memory, and `netcdf3::FileReader` parses existing files. The records are written here:
//! the record section starts right after the fixed-size variables (netCDF-3 puts all fixed
//! variables first, in definition order, then interleaves the record variables record by
//! record), and one record is `record_size` bytes, big-endian.
//!
//! # Durability protocol (per record)
//! 1. seek to `record_start + n * record_size` and write the record through a `BufWriter`;
//! 2. flush and `fsync` (data);
//! 3. rewrite the record count `numrecs` (big-endian `u32` at byte offset 4) as `n + 1`;
//! 4. flush and `fsync`.
//!
//! The count is never ahead of durable data, so a run killed at any instant leaves a file whose
//! header names only complete records (a partial record beyond them is ignored by readers and
//! cut off on resume).
//!
//! # Resume
//! [`FieldsWriter::resume`] / [`ParticlesWriter::resume`] reopen a file, check that it has the
//! expected layout (same variables, dimensions, coordinates and byte-identical header apart
//! from `numrecs`), keep the records selected by [`Resume`] (all durable records, or those with
//! `time <= t`, e.g. the time of the checkpoint being resumed from), truncate the file after
//! them and append from the next index. `close()` is never called; there is nothing to close:
//! dropping a writer (or a kill) leaves a valid file.

use std::cell::RefCell;
use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Cursor, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::rc::Rc;

use netcdf3::{DataSet, DataType, DataVector, FileReader, FileWriter, Version, NC_FILL_F64};

use super::{
    FieldSnapshot, GridGeometry, ParticleSnapshot, SnapshotError, VariableInfo, CELL_VARIABLES,
};

/// Name of the unlimited (record) dimension and of its coordinate variable.
pub const TIME: &str = "time";
/// Name of the fixed particle-slot dimension of `particles.nc`.
pub const PARTICLE_DIM: &str = "particle";
/// Name of the per-record particle count variable of `particles.nc`.
pub const PARTICLE_COUNT: &str = "particle_count";

/// Errors of the netCDF writers.
#[derive(Debug, thiserror::Error)]
pub enum NcError {
    /// Operating-system I/O error.
    #[error("{path}: {source}")]
    Io {
        /// File concerned.
        path: PathBuf,
        /// The error.
        source: io::Error,
    },
    /// Error reported by the `netcdf3` crate.
    #[error("{path}: netCDF: {message}")]
    NetCdf {
        /// File concerned.
        path: PathBuf,
        /// The crate's error, formatted.
        message: String,
    },
    /// The file to resume does not have the layout this writer would produce.
    #[error("{path}: cannot resume: {reason}")]
    Incompatible {
        /// File concerned.
        path: PathBuf,
        /// What differs.
        reason: String,
    },
    /// The snapshot does not fit the file (missing/extra fields, grid, capacity).
    #[error("{path}: {reason}")]
    Mismatch {
        /// File concerned.
        path: PathBuf,
        /// What does not fit.
        reason: String,
    },
    /// The snapshot itself is malformed.
    #[error(transparent)]
    Snapshot(#[from] SnapshotError),
}

/// Which existing records a resumed writer keeps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Resume {
    /// Keep every record the header counts (everything durable before the kill).
    KeepAll,
    /// Keep the leading records whose `time` is `<=` this value, s (the time of the checkpoint
    /// the run restarts from: later records will be written again, identically).
    KeepUpTo(f64),
}

/// Global attributes of a file (CF-1.8 `Conventions` is always added).
#[derive(Clone, Debug, PartialEq)]
pub struct NcMetadata {
    /// CF `title`.
    pub title: String,
    /// CF `institution` (omitted when empty).
    pub institution: String,
    /// CF `source`.
    pub source: String,
    /// CF `history` (one line per processing step).
    pub history: String,
    /// CF `references`.
    pub references: String,
    /// Further global text attributes, e.g. `("case_sha256", "…")`.
    pub extra: Vec<(String, String)>,
}

impl Default for NcMetadata {
    fn default() -> Self {
        let version = env!("CARGO_PKG_VERSION");
        Self {
            title: "ignis two-phase hot-spot ignition simulation".to_owned(),
            institution: String::new(),
            source: format!("ignis {version} (two-phase particle-in-cell model)"),
            history: format!("{}: created by ignis {version}", super::now_iso8601()),
            references: "D. Z. Zhang, W. B. VanderHeyden et al., Multiphase Flow Simulation of \
                         Ignition of Solid Explosive, Los Alamos National Laboratory"
                .to_owned(),
            extra: Vec::new(),
        }
    }
}

impl NcMetadata {
    fn add_to(&self, ds: &mut DataSet) -> Result<(), netcdf3::InvalidDataSet> {
        ds.add_global_attr_string("Conventions", "CF-1.8")?;
        let mut attrs = vec![
            ("title", self.title.as_str()),
            ("institution", self.institution.as_str()),
            ("source", self.source.as_str()),
            ("history", self.history.as_str()),
            ("references", self.references.as_str()),
        ];
        attrs.extend(self.extra.iter().map(|(k, v)| (k.as_str(), v.as_str())));
        for (k, v) in attrs {
            // netCDF-3 has no use for empty text attributes; leave them out.
            if !v.is_empty() {
                ds.add_global_attr_string(k, v)?;
            }
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Generic record file
// ---------------------------------------------------------------------------------------------

/// A `Write + Seek` sink shared with the caller, so that the bytes `netcdf3::FileWriter` writes
/// can be taken back after the writer is dropped.
#[derive(Clone, Default)]
struct SharedSink(Rc<RefCell<Cursor<Vec<u8>>>>);

impl Write for SharedSink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0.borrow_mut().write(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Seek for SharedSink {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.0.borrow_mut().seek(pos)
    }
}

/// Values of one record variable for one record.
enum Values<'a> {
    F64(&'a [f64]),
    /// `(values, pad_to)`: values followed by fill values up to `pad_to` entries.
    F64Padded(&'a [f64], usize),
    I32(&'a [i32]),
}

#[derive(Debug)]
struct RecordVar {
    name: String,
    data_type: DataType,
    /// Values per record.
    len: usize,
}

#[derive(Debug)]
struct RecordFile {
    path: PathBuf,
    out: BufWriter<File>,
    record_start: u64,
    record_size: u64,
    vars: Vec<RecordVar>,
    num_records: usize,
}

fn nc_err(path: &Path, e: impl std::fmt::Debug) -> NcError {
    NcError::NetCdf {
        path: path.to_path_buf(),
        message: format!("{e:?}"),
    }
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> NcError + '_ {
    move |source| NcError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Header plus fixed-size variables, encoded by `netcdf3` into memory.
fn encode_prefix(
    path: &Path,
    ds: &DataSet,
    fixed: &[(String, DataVector)],
) -> Result<Vec<u8>, NcError> {
    let sink = SharedSink::default();
    {
        let mut w = FileWriter::open_seek_write("memory", Box::new(sink.clone()))
            .map_err(|e| nc_err(path, e))?;
        w.set_def(ds, Version::Offset64Bit, 0)
            .map_err(|e| nc_err(path, e))?;
        for (name, data) in fixed {
            let r = match data {
                DataVector::I8(d) => w.write_var_i8(name, d),
                DataVector::U8(d) => w.write_var_u8(name, d),
                DataVector::I16(d) => w.write_var_i16(name, d),
                DataVector::I32(d) => w.write_var_i32(name, d),
                DataVector::F32(d) => w.write_var_f32(name, d),
                DataVector::F64(d) => w.write_var_f64(name, d),
            };
            r.map_err(|e| nc_err(path, e))?;
        }
        // Deliberately not `close()`: it would append fill values for unwritten records.
    }
    let bytes = sink.0.borrow().get_ref().clone();
    Ok(bytes)
}

fn record_vars(ds: &DataSet) -> Vec<RecordVar> {
    ds.get_vars()
        .into_iter()
        .filter(|v| v.is_record_var())
        .map(|v| RecordVar {
            name: v.name().to_owned(),
            data_type: v.data_type(),
            len: v.chunk_len(),
        })
        .collect()
}

impl RecordFile {
    fn create(path: &Path, ds: &DataSet, fixed: &[(String, DataVector)]) -> Result<Self, NcError> {
        let prefix = encode_prefix(path, ds, fixed)?;
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true)
            .open(path)
            .map_err(io_err(path))?;
        let mut out = BufWriter::new(file);
        out.write_all(&prefix).map_err(io_err(path))?;
        out.flush().map_err(io_err(path))?;
        out.get_ref().sync_all().map_err(io_err(path))?;
        Ok(Self {
            path: path.to_path_buf(),
            out,
            record_start: prefix.len() as u64,
            record_size: ds.record_size().unwrap_or(0) as u64,
            vars: record_vars(ds),
            num_records: 0,
        })
    }

    /// Reopens `path`, checks it against `expected` (same layout as [`Self::create`] with
    /// `expected` would give), keeps the records selected by `keep` and truncates after them.
    fn resume(path: &Path, expected: &DataSet, keep: Resume) -> Result<Self, NcError> {
        let incompatible = |reason: String| NcError::Incompatible {
            path: path.to_path_buf(),
            reason,
        };
        let mut reader = FileReader::open(path).map_err(|e| nc_err(path, e))?;
        check_same_structure(reader.data_set(), expected).map_err(incompatible)?;
        let num_records = reader.data_set().num_records().unwrap_or(0);
        let fixed_names: Vec<String> = reader
            .data_set()
            .get_vars()
            .into_iter()
            .filter(|v| !v.is_record_var())
            .map(|v| v.name().to_owned())
            .collect();
        let mut fixed = Vec::new();
        for name in fixed_names {
            let data = reader.read_var(&name).map_err(|e| nc_err(path, e))?;
            fixed.push((name, data));
        }
        let times = if num_records > 0 {
            reader.read_var_f64(TIME).map_err(|e| nc_err(path, e))?
        } else {
            Vec::new()
        };
        let (ds, _version) = reader.close();

        // The header (and with it every variable's begin offset) must be exactly what this
        // module computes from the parsed data set, or the record offsets would be wrong.
        let prefix = encode_prefix(path, &ds, &fixed)?;
        let mut on_disk = vec![0u8; prefix.len()];
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(io_err(path))?;
        file.read_exact(&mut on_disk).map_err(io_err(path))?;
        if on_disk[..4] != prefix[..4] || on_disk[8..] != prefix[8..] {
            return Err(incompatible(
                "header or coordinate data differ from what ignis writes (not an ignis file?)"
                    .to_owned(),
            ));
        }

        let keep_n = match keep {
            Resume::KeepAll => num_records,
            Resume::KeepUpTo(t) => times.iter().take_while(|&&ti| ti <= t).count(),
        };
        let record_size = ds.record_size().unwrap_or(0) as u64;
        let record_start = prefix.len() as u64;
        let file_len = file.metadata().map_err(io_err(path))?.len();
        if file_len < record_start + num_records as u64 * record_size {
            return Err(incompatible(format!(
                "the header counts {num_records} records but the file is too short for them \
                 (truncated or damaged)"
            )));
        }
        file.set_len(record_start + keep_n as u64 * record_size)
            .map_err(io_err(path))?;
        let mut rf = Self {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            record_start,
            record_size,
            vars: record_vars(&ds),
            num_records: keep_n,
        };
        rf.write_count(keep_n)?;
        Ok(rf)
    }

    fn write_count(&mut self, n: usize) -> Result<(), NcError> {
        let count = u32::try_from(n)
            .ok()
            .filter(|&c| c <= i32::MAX as u32)
            .ok_or_else(|| NcError::Mismatch {
                path: self.path.clone(),
                reason: format!("{n} records exceed the netCDF-3 limit"),
            })?;
        let path = self.path.clone();
        self.out.seek(SeekFrom::Start(4)).map_err(io_err(&path))?;
        self.out
            .write_all(&count.to_be_bytes())
            .map_err(io_err(&path))?;
        self.out.flush().map_err(io_err(&path))?;
        self.out.get_ref().sync_data().map_err(io_err(&path))?;
        Ok(())
    }

    /// Appends one record (values in record-variable order) and makes it durable.
    fn append(&mut self, values: &[Values<'_>]) -> Result<usize, NcError> {
        let path = self.path.clone();
        let mismatch = |reason: String| NcError::Mismatch {
            path: path.clone(),
            reason,
        };
        if values.len() != self.vars.len() {
            return Err(mismatch(format!(
                "{} record variables given, file has {}",
                values.len(),
                self.vars.len()
            )));
        }
        for (var, val) in self.vars.iter().zip(values) {
            let (ty, n) = match val {
                Values::F64(d) => (DataType::F64, d.len()),
                Values::F64Padded(d, pad) if d.len() <= *pad => (DataType::F64, *pad),
                Values::F64Padded(d, pad) => {
                    return Err(mismatch(format!(
                        "`{}`: {} values exceed the capacity {pad}",
                        var.name,
                        d.len()
                    )))
                }
                Values::I32(d) => (DataType::I32, d.len()),
            };
            if ty != var.data_type || n != var.len {
                return Err(mismatch(format!(
                    "`{}`: {n} values of type {ty:?} given, file expects {} of type {:?}",
                    var.name, var.len, var.data_type
                )));
            }
        }
        let n = self.num_records;
        let start = self.record_start + n as u64 * self.record_size;
        let out = &mut self.out;
        out.seek(SeekFrom::Start(start)).map_err(io_err(&path))?;
        for val in values {
            let r = match val {
                Values::F64(d) => d.iter().try_for_each(|v| out.write_all(&v.to_be_bytes())),
                Values::F64Padded(d, pad) => d
                    .iter()
                    .copied()
                    .chain(std::iter::repeat_n(NC_FILL_F64, pad - d.len()))
                    .try_for_each(|v| out.write_all(&v.to_be_bytes())),
                Values::I32(d) => d.iter().try_for_each(|v| out.write_all(&v.to_be_bytes())),
            };
            r.map_err(io_err(&path))?;
        }
        out.flush().map_err(io_err(&path))?;
        out.get_ref().sync_data().map_err(io_err(&path))?;
        self.write_count(n + 1)?;
        self.num_records = n + 1;
        Ok(n)
    }
}

/// Name, type, dimension names and (text) attributes of a variable.
type VarSignature = (String, DataType, Vec<String>, Vec<(String, Option<String>)>);

/// Same dimensions (the unlimited one by name only), same variables (names, types, dims, and
/// text attributes).
fn check_same_structure(found: &DataSet, expected: &DataSet) -> Result<(), String> {
    let dims = |ds: &DataSet| {
        ds.get_dims()
            .iter()
            .map(|d| {
                (
                    d.name(),
                    d.is_unlimited(),
                    if d.is_unlimited() { 0 } else { d.size() },
                )
            })
            .collect::<Vec<_>>()
    };
    if dims(found) != dims(expected) {
        return Err(format!(
            "dimensions {:?}, expected {:?}",
            dims(found),
            dims(expected)
        ));
    }
    let vars = |ds: &DataSet| {
        ds.get_vars()
            .iter()
            .map(|v| {
                let attrs: Vec<(String, Option<String>)> = v
                    .get_attrs()
                    .iter()
                    .map(|a| (a.name().to_owned(), v.get_attr_as_string(a.name())))
                    .collect();
                (v.name().to_owned(), v.data_type(), v.dim_names(), attrs)
            })
            .collect::<Vec<_>>()
    };
    let (f, e) = (vars(found), vars(expected));
    if f != e {
        let names =
            |v: &[VarSignature]| v.iter().map(|x| x.0.clone()).collect::<Vec<_>>().join(", ");
        return Err(format!(
            "variables [{}] (with their types, dimensions and attributes) differ from the \
             expected [{}]",
            names(&f),
            names(&e)
        ));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// fields.nc
// ---------------------------------------------------------------------------------------------

/// Writer of `fields.nc`: dims `time` (unlimited), `y`, `x`; coordinate variables `time`,
/// `y`, `x` (cell centres, m); one `f64` variable `(time, y, x)` per cell field.
#[derive(Debug)]
pub struct FieldsWriter {
    file: RecordFile,
    grid: GridGeometry,
    variables: Vec<VariableInfo>,
}

fn fields_data_set(
    grid: &GridGeometry,
    variables: &[VariableInfo],
    meta: &NcMetadata,
) -> Result<DataSet, netcdf3::InvalidDataSet> {
    let mut ds = DataSet::new();
    ds.set_unlimited_dim(TIME, 0)?;
    ds.add_fixed_dim("y", grid.ny)?;
    ds.add_fixed_dim("x", grid.nx)?;
    meta.add_to(&mut ds)?;
    for (axis, name, long) in [
        ("X", "x", "x coordinate of cell centre"),
        ("Y", "y", "y coordinate of cell centre"),
    ] {
        ds.add_var_f64(name, &[name])?;
        ds.add_var_attr_string(name, "units", "m")?;
        ds.add_var_attr_string(name, "axis", axis)?;
        ds.add_var_attr_string(
            name,
            "standard_name",
            format!("projection_{name}_coordinate"),
        )?;
        ds.add_var_attr_string(name, "long_name", long)?;
    }
    ds.add_var_f64(TIME, &[TIME])?;
    ds.add_var_attr_string(TIME, "units", "s")?;
    ds.add_var_attr_string(TIME, "axis", "T")?;
    ds.add_var_attr_string(TIME, "long_name", "simulated time")?;
    for v in variables {
        ds.add_var_f64(&v.name, &[TIME, "y", "x"])?;
        ds.add_var_attr_string(&v.name, "units", &v.units)?;
        ds.add_var_attr_string(&v.name, "long_name", &v.long_name)?;
    }
    Ok(ds)
}

fn fields_fixed(grid: &GridGeometry) -> Vec<(String, DataVector)> {
    vec![
        ("x".to_owned(), DataVector::F64(grid.x_centres())),
        ("y".to_owned(), DataVector::F64(grid.y_centres())),
    ]
}

impl FieldsWriter {
    /// Creates (or truncates) `path` with the given variables (usually [`CELL_VARIABLES`]) and
    /// zero records.
    pub fn create(
        path: &Path,
        grid: &GridGeometry,
        variables: &[VariableInfo],
        meta: &NcMetadata,
    ) -> Result<Self, NcError> {
        grid.validate()?;
        let ds = fields_data_set(grid, variables, meta).map_err(|e| nc_err(path, e))?;
        let file = RecordFile::create(path, &ds, &fields_fixed(grid))?;
        Ok(Self {
            file,
            grid: *grid,
            variables: variables.to_vec(),
        })
    }

    /// Creates `path` with all of [`CELL_VARIABLES`] and default metadata.
    pub fn create_standard(path: &Path, grid: &GridGeometry) -> Result<Self, NcError> {
        Self::create(path, grid, &CELL_VARIABLES, &NcMetadata::default())
    }

    /// Reopens a file written by [`Self::create`] with the same `grid` and `variables` (global
    /// attributes may differ) and continues after the records selected by `keep`.
    pub fn resume(
        path: &Path,
        grid: &GridGeometry,
        variables: &[VariableInfo],
        keep: Resume,
    ) -> Result<Self, NcError> {
        grid.validate()?;
        let ds = fields_data_set(grid, variables, &NcMetadata::default())
            .map_err(|e| nc_err(path, e))?;
        let file = RecordFile::resume(path, &ds, keep)?;
        // Coordinates are part of the byte-compared prefix only if they match the file's own;
        // check them against this grid as well.
        let mut reader = FileReader::open(path).map_err(|e| nc_err(path, e))?;
        let x = reader.read_var_f64("x").map_err(|e| nc_err(path, e))?;
        let y = reader.read_var_f64("y").map_err(|e| nc_err(path, e))?;
        let same = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits())
        };
        if !same(&x, &grid.x_centres()) || !same(&y, &grid.y_centres()) {
            return Err(NcError::Incompatible {
                path: path.to_path_buf(),
                reason: "cell-centre coordinates differ from the grid of this run".to_owned(),
            });
        }
        Ok(Self {
            file,
            grid: *grid,
            variables: variables.to_vec(),
        })
    }

    /// Number of records in the file (durable).
    pub fn records(&self) -> usize {
        self.file.num_records
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.file.path
    }

    /// Appends `snapshot` as the next record and makes it durable; returns its record index.
    /// The snapshot must hold exactly the file's variables (any order) on the file's grid.
    pub fn write(&mut self, snapshot: &FieldSnapshot<'_>) -> Result<usize, NcError> {
        snapshot.validate()?;
        let mismatch = |reason: String| NcError::Mismatch {
            path: self.file.path.clone(),
            reason,
        };
        if snapshot.grid != self.grid {
            return Err(mismatch(format!(
                "snapshot grid {:?} differs from the file's {:?}",
                snapshot.grid, self.grid
            )));
        }
        if let Some(extra) = snapshot
            .fields
            .iter()
            .find(|f| !self.variables.iter().any(|v| v.name == f.info.name))
        {
            return Err(mismatch(format!(
                "field `{}` is not a variable of this file",
                extra.info.name
            )));
        }
        let time = [snapshot.time];
        let mut values = vec![Values::F64(&time)];
        for v in &self.variables {
            let f = snapshot
                .field(&v.name)
                .ok_or_else(|| mismatch(format!("snapshot lacks field `{}`", v.name)))?;
            values.push(Values::F64(&f.data));
        }
        self.file.append(&values)
    }
}

// ---------------------------------------------------------------------------------------------
// particles.nc
// ---------------------------------------------------------------------------------------------

/// The particle variables of `particles.nc` with units and long names, in file order
/// (matching [`ParticleSnapshot::arrays`]).
pub const PARTICLE_VARIABLES: [(&str, &str, &str); 6] = [
    ("x", "m", "particle x position"),
    ("y", "m", "particle y position"),
    ("mass", "kg m-1", "particle mass per unit depth"),
    ("velocity_x", "m s-1", "particle velocity, x component"),
    ("velocity_y", "m s-1", "particle velocity, y component"),
    ("temperature", "K", "particle temperature"),
];

/// Writer of `particles.nc`: dims `time` (unlimited) and `particle` (fixed, the capacity =
/// initial particle count); `particle_count(time)` (`i32`) tells how many leading slots of each
/// record are live; the six particle variables are `f64 (time, particle)` with `_FillValue`
/// [`NC_FILL_F64`] in the unused slots. Slot order is the solver's order at that time, not a
/// persistent identity (burnt particles are deleted).
#[derive(Debug)]
pub struct ParticlesWriter {
    file: RecordFile,
    capacity: usize,
}

fn particles_data_set(
    capacity: usize,
    meta: &NcMetadata,
) -> Result<DataSet, netcdf3::InvalidDataSet> {
    let mut ds = DataSet::new();
    ds.set_unlimited_dim(TIME, 0)?;
    ds.add_fixed_dim(PARTICLE_DIM, capacity)?;
    meta.add_to(&mut ds)?;
    ds.add_var_f64(TIME, &[TIME])?;
    ds.add_var_attr_string(TIME, "units", "s")?;
    ds.add_var_attr_string(TIME, "axis", "T")?;
    ds.add_var_attr_string(TIME, "long_name", "simulated time")?;
    ds.add_var_i32(PARTICLE_COUNT, &[TIME])?;
    ds.add_var_attr_string(PARTICLE_COUNT, "units", "1")?;
    ds.add_var_attr_string(
        PARTICLE_COUNT,
        "long_name",
        "number of live particles (leading slots of the particle dimension)",
    )?;
    for (name, units, long) in PARTICLE_VARIABLES {
        ds.add_var_f64(name, &[TIME, PARTICLE_DIM])?;
        ds.add_var_attr_string(name, "units", units)?;
        ds.add_var_attr_string(name, "long_name", long)?;
        ds.add_var_attr_f64(name, "_FillValue", vec![NC_FILL_F64])?;
    }
    Ok(ds)
}

impl ParticlesWriter {
    /// Creates (or truncates) `path` for at most `capacity` particles per record (use the
    /// initial count; at least 1 slot is allocated).
    pub fn create(path: &Path, capacity: usize, meta: &NcMetadata) -> Result<Self, NcError> {
        let capacity = capacity.max(1);
        let ds = particles_data_set(capacity, meta).map_err(|e| nc_err(path, e))?;
        let file = RecordFile::create(path, &ds, &[])?;
        Ok(Self { file, capacity })
    }

    /// Reopens a file written by [`Self::create`] with the same `capacity` and continues after
    /// the records selected by `keep`.
    pub fn resume(path: &Path, capacity: usize, keep: Resume) -> Result<Self, NcError> {
        let capacity = capacity.max(1);
        let ds =
            particles_data_set(capacity, &NcMetadata::default()).map_err(|e| nc_err(path, e))?;
        let file = RecordFile::resume(path, &ds, keep)?;
        Ok(Self { file, capacity })
    }

    /// Slots per record.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Number of records in the file (durable).
    pub fn records(&self) -> usize {
        self.file.num_records
    }

    /// Appends `snapshot` as the next record and makes it durable; returns its record index.
    pub fn write(&mut self, snapshot: &ParticleSnapshot<'_>) -> Result<usize, NcError> {
        snapshot.validate()?;
        if snapshot.len() > self.capacity {
            return Err(NcError::Mismatch {
                path: self.file.path.clone(),
                reason: format!(
                    "{} particles exceed the file's capacity of {}",
                    snapshot.len(),
                    self.capacity
                ),
            });
        }
        let time = [snapshot.time];
        let count = [snapshot.len() as i32];
        let mut values = vec![Values::F64(&time), Values::I32(&count)];
        for (_, a) in snapshot.arrays() {
            values.push(Values::F64Padded(a, self.capacity));
        }
        self.file.append(&values)
    }
}

/// Reads record `record` of a `particles.nc` file back as a snapshot (live slots only).
pub fn read_particle_record(
    path: &Path,
    record: usize,
) -> Result<ParticleSnapshot<'static>, NcError> {
    let mut r = FileReader::open(path).map_err(|e| nc_err(path, e))?;
    let time = r
        .read_record_f64(TIME, record)
        .map_err(|e| nc_err(path, e))?;
    let count = r
        .read_record_i32(PARTICLE_COUNT, record)
        .map_err(|e| nc_err(path, e))?;
    let n = usize::try_from(count.first().copied().unwrap_or(0)).unwrap_or(0);
    let mut get = |name: &str| -> Result<Vec<f64>, NcError> {
        let mut v = r
            .read_record_f64(name, record)
            .map_err(|e| nc_err(path, e))?;
        v.truncate(n);
        Ok(v)
    };
    Ok(ParticleSnapshot {
        time: time.first().copied().unwrap_or(f64::NAN),
        x: get("x")?.into(),
        y: get("y")?.into(),
        mass: get("mass")?.into(),
        vx: get("velocity_x")?.into(),
        vy: get("velocity_y")?.into(),
        temperature: get("temperature")?.into(),
    })
}
