//! VTK XML output for ParaView: the particles as `vtk/particles_NNNNNN.vtu` (unstructured
//! grid of `VTK_VERTEX` cells) and, optionally, the cell fields as `vtk/fields_NNNNNN.vti`
//! (image data, one cell thick in z), one file per output record (`NNNNNN` = the record index
//! of `fields.nc`), indexed by the collections `particles.pvd` / `fields.pvd` in the run
//! directory (timestep = simulated time, s).
//!
//! # Encoding
//! Every data array is `Float64` (or `Int64` / `UInt8` for the cell topology) in VTK's inline
//! `binary` format: base64 of a little-endian `UInt64` byte count followed by the values,
//! little-endian. Values therefore read back bit for bit, NaN and infinities included.
//! Geometry attributes (`Origin`, `Spacing`) and the `.pvd` timesteps are decimal text in
//! Rust's shortest round-trip form (`{:e}`), which parses back to the identical `f64`.
//!
//! # Durability and resume
//! Each `.vtu` / `.vti` is written atomically (temporary file, `fsync`, rename), then the
//! `.pvd` is rewritten atomically with the new entry, so a run killed at any moment leaves
//! `.pvd` files that list only complete files. [`VtkWriter::resume`] keeps the leading `.pvd`
//! entries with `time <= t` (the checkpoint's time), deletes the series files after them (and
//! any temporary file a kill left behind) and rewrites the `.pvd`s.

use std::fmt::Write as _;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{atomic_write, FieldSnapshot, ParticleSnapshot, SnapshotError};

/// Subdirectory of the run directory holding the `.vtu` / `.vti` files.
pub const VTK_DIR: &str = "vtk";
/// Collection file of the particle series (in the run directory).
pub const PARTICLES_PVD: &str = "particles.pvd";
/// Collection file of the field series (in the run directory).
pub const FIELDS_PVD: &str = "fields.pvd";
/// `VTK_VERTEX`, the VTK cell type of one particle.
pub const VTK_VERTEX: u8 = 1;

/// Which VTK files a run writes (case option `output.vtk`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VtkOutput {
    /// No VTK files (the default).
    #[default]
    None,
    /// `particles.pvd` and `vtk/particles_NNNNNN.vtu`.
    Particles,
    /// The particles and `fields.pvd` with `vtk/fields_NNNNNN.vti`.
    All,
}

impl VtkOutput {
    /// Whether particle files are written.
    pub fn particles(self) -> bool {
        matches!(self, Self::Particles | Self::All)
    }

    /// Whether field files are written.
    pub fn fields(self) -> bool {
        matches!(self, Self::All)
    }
}

/// Errors of the VTK writer.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    /// Operating-system I/O error.
    #[error("{path}: {source}")]
    Io {
        /// File concerned.
        path: PathBuf,
        /// The error.
        source: io::Error,
    },
    /// The existing series cannot be continued.
    #[error("{path}: cannot resume: {reason}")]
    Resume {
        /// File concerned.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The snapshot itself is malformed.
    #[error(transparent)]
    Snapshot(#[from] SnapshotError),
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> VtkError + '_ {
    move |source| VtkError::Io {
        path: path.to_path_buf(),
        source,
    }
}

// ---------------------------------------------------------------------------------------------
// Encoding helpers
// ---------------------------------------------------------------------------------------------

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 (RFC 4648, with `=` padding) of `bytes`, appended to `out`.
fn base64_into(out: &mut String, bytes: &[u8]) {
    out.reserve(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        let sextet = |k: u32| B64[((n >> (18 - 6 * k)) & 63) as usize] as char;
        out.push(sextet(0));
        out.push(sextet(1));
        out.push(if chunk.len() > 1 { sextet(2) } else { '=' });
        out.push(if chunk.len() > 2 { sextet(3) } else { '=' });
    }
}

/// XML attribute-value escaping.
fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            _ => o.push(c),
        }
    }
    o
}

/// Shortest decimal text that parses back to the same `f64`.
fn num(v: f64) -> String {
    format!("{v:e}")
}

/// Values of one data array.
enum Data<'a> {
    F64(&'a [f64]),
    I64(&'a [i64]),
    U8(&'a [u8]),
}

/// Appends one inline-binary `<DataArray>` element (indented by `indent` spaces).
fn data_array(out: &mut String, indent: usize, name: Option<&str>, components: usize, d: Data) {
    data_array_with(out, indent, name, components, "", d);
}

/// [`data_array`] with `extra` attribute text (starting with a space) in the start tag.
fn data_array_with(
    out: &mut String,
    indent: usize,
    name: Option<&str>,
    components: usize,
    extra: &str,
    d: Data,
) {
    let (ty, bytes): (&str, Vec<u8>) = match d {
        Data::F64(v) => ("Float64", v.iter().flat_map(|x| x.to_le_bytes()).collect()),
        Data::I64(v) => ("Int64", v.iter().flat_map(|x| x.to_le_bytes()).collect()),
        Data::U8(v) => ("UInt8", v.to_vec()),
    };
    let pad = " ".repeat(indent);
    let _ = write!(out, "{pad}<DataArray type=\"{ty}\"");
    if let Some(n) = name {
        let _ = write!(out, " Name=\"{}\"", escape(n));
    }
    if components != 1 {
        let _ = write!(out, " NumberOfComponents=\"{components}\"");
    }
    let _ = writeln!(out, "{extra} format=\"binary\">");
    out.push_str(&pad);
    out.push_str("  ");
    let mut payload = (bytes.len() as u64).to_le_bytes().to_vec();
    payload.extend_from_slice(&bytes);
    base64_into(out, &payload);
    out.push('\n');
    out.push_str(&pad);
    out.push_str("</DataArray>\n");
}

fn header(kind: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"{kind}\" version=\"1.0\" \
         byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
    )
}

fn time_field_data(out: &mut String, time: f64) {
    out.push_str("    <FieldData>\n");
    // Field-data arrays carry their tuple count.
    let tuples = " NumberOfTuples=\"1\"";
    data_array_with(out, 6, Some("TimeValue"), 1, tuples, Data::F64(&[time]));
    out.push_str("    </FieldData>\n");
}

/// `(x, y, 0)` triples.
fn xyz(x: &[f64], y: &[f64]) -> Vec<f64> {
    x.iter().zip(y).flat_map(|(&a, &b)| [a, b, 0.0]).collect()
}

/// The `.vtu` text of one particle snapshot: points `(x, y, 0)`, one `VTK_VERTEX` per
/// particle, point data `x`, `y`, `mass`, `velocity_x`, `velocity_y`, `temperature` (the
/// names of `particles.nc`) and the 3-component `velocity` `(vx, vy, 0)`; field data
/// `TimeValue`.
pub fn particles_vtu(p: &ParticleSnapshot<'_>) -> Result<String, SnapshotError> {
    p.validate()?;
    let n = p.len();
    let mut out = header("UnstructuredGrid");
    out.push_str("  <UnstructuredGrid>\n");
    time_field_data(&mut out, p.time);
    let _ = writeln!(
        out,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
    );
    out.push_str("      <PointData Scalars=\"temperature\" Vectors=\"velocity\">\n");
    for (name, a) in p.arrays() {
        data_array(&mut out, 8, Some(name), 1, Data::F64(a));
    }
    data_array(
        &mut out,
        8,
        Some("velocity"),
        3,
        Data::F64(&xyz(&p.vx, &p.vy)),
    );
    out.push_str("      </PointData>\n      <Points>\n");
    data_array(&mut out, 8, None, 3, Data::F64(&xyz(&p.x, &p.y)));
    out.push_str("      </Points>\n      <Cells>\n");
    let connectivity: Vec<i64> = (0..n as i64).collect();
    let offsets: Vec<i64> = (1..=n as i64).collect();
    data_array(
        &mut out,
        8,
        Some("connectivity"),
        1,
        Data::I64(&connectivity),
    );
    data_array(&mut out, 8, Some("offsets"), 1, Data::I64(&offsets));
    data_array(
        &mut out,
        8,
        Some("types"),
        1,
        Data::U8(&vec![VTK_VERTEX; n]),
    );
    out.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    Ok(out)
}

/// The 3-component vectors `(P_x, P_y, 0)` named `P` for every pair of fields `P_x`, `P_y`
/// of the snapshot, in the order of the `P_x` fields.
fn field_vectors(f: &FieldSnapshot<'_>) -> Vec<(String, Vec<f64>)> {
    f.fields
        .iter()
        .filter_map(|fx| {
            let base = fx.info.name.strip_suffix("_x")?;
            let fy = f.field(&format!("{base}_y"))?;
            Some((base.to_owned(), xyz(&fx.data, &fy.data)))
        })
        .filter(|(base, _)| f.field(base).is_none())
        .collect()
}

/// The `.vti` text of one field snapshot: image data with `nx × ny × 1` cells, origin
/// `(x0, y0, -dz)`, spacing `(dx, dy, dz)` with `dz = min(dx, dy)`, so that the top face is
/// the plane `z = 0` of the particles (ParaView draws points over a coincident surface, not
/// under it); cell data = the snapshot's fields with
/// their names (cell `(i, j)` is VTK cell `i + nx j`, as in `fields.nc`) plus a 3-component
/// vector `P` for every pair `P_x`, `P_y` (`velocity_gas`, `velocity_solid`); field data
/// `TimeValue`.
pub fn fields_vti(f: &FieldSnapshot<'_>) -> Result<String, SnapshotError> {
    f.validate()?;
    let g = &f.grid;
    let extent = format!("0 {} 0 {} 0 1", g.nx, g.ny);
    let dz = g.dx.min(g.dy);
    let mut out = header("ImageData");
    let _ = writeln!(
        out,
        "  <ImageData WholeExtent=\"{extent}\" Origin=\"{} {} {}\" Spacing=\"{} {} {}\">",
        num(g.origin[0]),
        num(g.origin[1]),
        num(-dz),
        num(g.dx),
        num(g.dy),
        num(dz),
    );
    time_field_data(&mut out, f.time);
    let _ = writeln!(out, "    <Piece Extent=\"{extent}\">");
    out.push_str("      <PointData>\n      </PointData>\n");
    match f.fields.first() {
        Some(first) => {
            let _ = writeln!(
                out,
                "      <CellData Scalars=\"{}\">",
                escape(&first.info.name)
            );
        }
        None => out.push_str("      <CellData>\n"),
    }
    for c in &f.fields {
        data_array(&mut out, 8, Some(&c.info.name), 1, Data::F64(&c.data));
    }
    for (name, v) in field_vectors(f) {
        data_array(&mut out, 8, Some(&name), 3, Data::F64(&v));
    }
    out.push_str("      </CellData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n");
    Ok(out)
}

/// The `.pvd` text of a series: `(time, file relative to the .pvd)` entries.
pub fn collection_pvd(entries: &[(f64, String)]) -> String {
    let mut out = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" \
         byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, file) in entries {
        let _ = writeln!(
            out,
            "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>",
            num(*t),
            escape(file)
        );
    }
    out.push_str("  </Collection>\n</VTKFile>\n");
    out
}

/// Value of attribute `name` in the element text `elem` (as [`collection_pvd`] writes it).
fn attribute<'a>(elem: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = elem.find(&key)? + key.len();
    let len = elem[start..].find('"')?;
    Some(&elem[start..start + len])
}

fn unescape(s: &str) -> String {
    s.replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

/// Parses the `(timestep, file)` entries of a `.pvd` written by [`collection_pvd`].
pub fn parse_pvd(text: &str) -> Result<Vec<(f64, String)>, String> {
    let mut entries = Vec::new();
    for (k, piece) in text.split("<DataSet").skip(1).enumerate() {
        let elem = &piece[..piece.find("/>").ok_or(format!("DataSet {k}: no `/>`"))?];
        let t = attribute(elem, "timestep")
            .ok_or(format!("DataSet {k}: no timestep"))?
            .parse::<f64>()
            .map_err(|e| format!("DataSet {k}: timestep: {e}"))?;
        let file = attribute(elem, "file").ok_or(format!("DataSet {k}: no file"))?;
        entries.push((t, unescape(file)));
    }
    Ok(entries)
}

// ---------------------------------------------------------------------------------------------
// The writer
// ---------------------------------------------------------------------------------------------

/// The file a temporary file of [`atomic_write`] (`.<name>.tmp-<pid>`) was to become.
fn temp_target(file_name: &str) -> Option<&str> {
    let (target, pid) = file_name.strip_prefix('.')?.rsplit_once(".tmp-")?;
    (!pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit())).then_some(target)
}

/// One series: a `.pvd` and its files `vtk/<prefix>_NNNNNN.<ext>`.
#[derive(Debug)]
struct Series {
    pvd: PathBuf,
    prefix: &'static str,
    ext: &'static str,
    entries: Vec<(f64, String)>,
}

impl Series {
    fn new(dir: &Path, pvd: &str, prefix: &'static str, ext: &'static str) -> Self {
        Self {
            pvd: dir.join(pvd),
            prefix,
            ext,
            entries: Vec::new(),
        }
    }

    /// Path of record `n` relative to the run directory.
    fn rel(&self, n: usize) -> String {
        format!("{VTK_DIR}/{}_{n:06}.{}", self.prefix, self.ext)
    }

    /// The record index of a file name of this series.
    fn index_of(&self, file_name: &str) -> Option<usize> {
        let digits = file_name
            .strip_prefix(self.prefix)?
            .strip_prefix('_')?
            .strip_suffix(self.ext)?
            .strip_suffix('.')?;
        (digits.len() >= 6 && digits.bytes().all(|b| b.is_ascii_digit()))
            .then(|| digits.parse().ok())
            .flatten()
    }

    /// Deletes the series files with index `>= from`, and the temporary files of this
    /// series (its files' and its `.pvd`'s) that a killed [`atomic_write`] left behind.
    fn remove_from(&self, dir: &Path, from: usize) -> Result<(), VtkError> {
        let pvd_name = self
            .pvd
            .file_name()
            .map(|n| n.to_string_lossy().into_owned());
        let mut doomed = Vec::new();
        if let Ok(list) = fs::read_dir(dir) {
            for e in list.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if temp_target(&name).is_some_and(|t| Some(t) == pvd_name.as_deref()) {
                    doomed.push(e.path());
                }
            }
        }
        if let Ok(list) = fs::read_dir(dir.join(VTK_DIR)) {
            for e in list.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                let stale = self.index_of(&name).is_some_and(|n| n >= from)
                    || temp_target(&name).is_some_and(|t| self.index_of(t).is_some());
                if stale {
                    doomed.push(e.path());
                }
            }
        }
        for path in doomed {
            fs::remove_file(&path).map_err(io_err(&path))?;
        }
        Ok(())
    }

    fn write_pvd(&self) -> Result<(), VtkError> {
        atomic_write(&self.pvd, collection_pvd(&self.entries).as_bytes()).map_err(io_err(&self.pvd))
    }

    fn append(&mut self, dir: &Path, time: f64, text: &str) -> Result<(), VtkError> {
        let rel = self.rel(self.entries.len());
        let path = dir.join(&rel);
        atomic_write(&path, text.as_bytes()).map_err(io_err(&path))?;
        self.entries.push((time, rel));
        self.write_pvd()
    }

    fn resume(&mut self, dir: &Path, keep_up_to: f64, expected: usize) -> Result<(), VtkError> {
        let refuse = |reason: String| VtkError::Resume {
            path: self.pvd.clone(),
            reason,
        };
        let text = fs::read_to_string(&self.pvd).map_err(io_err(&self.pvd))?;
        let mut entries = parse_pvd(&text).map_err(refuse)?;
        let keep = entries.iter().take_while(|e| e.0 <= keep_up_to).count();
        entries.truncate(keep);
        if keep != expected {
            return Err(refuse(format!(
                "{keep} entries up to t = {keep_up_to:e} s, expected {expected} (one per \
                 record of fields.nc)"
            )));
        }
        for (n, (_, file)) in entries.iter().enumerate() {
            if *file != self.rel(n) || !dir.join(file).is_file() {
                return Err(refuse(format!(
                    "entry {n} is `{file}`, expected an existing `{}`",
                    self.rel(n)
                )));
            }
        }
        self.remove_from(dir, keep)?;
        self.entries = entries;
        self.write_pvd()
    }
}

/// Writer of the VTK series of a run (see the module documentation). With
/// [`VtkOutput::None`] it writes and deletes nothing.
#[derive(Debug)]
pub struct VtkWriter {
    dir: PathBuf,
    mode: VtkOutput,
    particles: Series,
    fields: Series,
}

impl VtkWriter {
    fn new(dir: &Path, mode: VtkOutput) -> Self {
        Self {
            dir: dir.to_path_buf(),
            mode,
            particles: Series::new(dir, PARTICLES_PVD, "particles", "vtu"),
            fields: Series::new(dir, FIELDS_PVD, "fields", "vti"),
        }
    }

    fn active(&mut self) -> Vec<&mut Series> {
        let (p, f) = (self.mode.particles(), self.mode.fields());
        let mut v = Vec::new();
        if p {
            v.push(&mut self.particles);
        }
        if f {
            v.push(&mut self.fields);
        }
        v
    }

    /// Starts new series in the run directory `dir` (which must exist): creates `dir/vtk`,
    /// removes series files of an earlier run and writes empty `.pvd`s.
    pub fn create(dir: &Path, mode: VtkOutput) -> Result<Self, VtkError> {
        let mut w = Self::new(dir, mode);
        if mode == VtkOutput::None {
            return Ok(w);
        }
        remove_series(dir)?;
        let vtk = dir.join(VTK_DIR);
        fs::create_dir_all(&vtk).map_err(io_err(&vtk))?;
        for s in w.active() {
            s.write_pvd()?;
        }
        Ok(w)
    }

    /// Continues the series in `dir`: keeps the leading `.pvd` entries with
    /// `time <= keep_up_to` (s), which must be `expected_records` existing files, deletes the
    /// later files and rewrites the `.pvd`s.
    pub fn resume(
        dir: &Path,
        mode: VtkOutput,
        keep_up_to: f64,
        expected_records: usize,
    ) -> Result<Self, VtkError> {
        let mut w = Self::new(dir, mode);
        let d = w.dir.clone();
        for s in w.active() {
            s.resume(&d, keep_up_to, expected_records)?;
        }
        Ok(w)
    }

    /// What this writer writes.
    pub fn mode(&self) -> VtkOutput {
        self.mode
    }

    /// Records in the series (0 with [`VtkOutput::None`]).
    pub fn records(&self) -> usize {
        if self.mode.particles() {
            self.particles.entries.len()
        } else {
            self.fields.entries.len()
        }
    }

    /// Writes one record: the particle file, then (with [`VtkOutput::All`]) the field file,
    /// each followed by its `.pvd`. Returns the record index.
    pub fn write(
        &mut self,
        fields: &FieldSnapshot<'_>,
        particles: &ParticleSnapshot<'_>,
    ) -> Result<usize, VtkError> {
        let n = self.records();
        if self.mode.particles() {
            let text = particles_vtu(particles)?;
            self.particles.append(&self.dir, particles.time, &text)?;
        }
        if self.mode.fields() {
            let text = fields_vti(fields)?;
            self.fields.append(&self.dir, fields.time, &text)?;
        }
        Ok(n)
    }
}

/// Removes the VTK files of a run from `dir` (the two `.pvd`s and the series files in
/// `dir/vtk`, which is removed too if that leaves it empty); for `--force`.
pub fn remove_series(dir: &Path) -> Result<(), VtkError> {
    let w = VtkWriter::new(dir, VtkOutput::All);
    for s in [&w.particles, &w.fields] {
        s.remove_from(dir, 0)?;
        if s.pvd.exists() {
            fs::remove_file(&s.pvd).map_err(io_err(&s.pvd))?;
        }
    }
    let vtk = dir.join(VTK_DIR);
    if fs::read_dir(&vtk).is_ok_and(|mut d| d.next().is_none()) {
        fs::remove_dir(&vtk).map_err(io_err(&vtk))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{GridGeometry, CELL_VARIABLES};

    /// Independent base64 decoder (RFC 4648 alphabet, `=` padding).
    fn b64_decode(s: &str) -> Vec<u8> {
        let val = |c: u8| match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {c}"),
        };
        let clean: Vec<u8> = s.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
        assert_eq!(clean.len() % 4, 0);
        let mut out = Vec::new();
        for q in clean.chunks(4) {
            let pads = q.iter().filter(|&&c| c == b'=').count();
            let mut n = 0u32;
            for &c in q {
                n = (n << 6) | u32::from(if c == b'=' { 0 } else { val(c) });
            }
            let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
            out.extend_from_slice(&bytes[..3 - pads]);
        }
        out
    }

    /// `(attributes text, decoded payload)` of the `<DataArray>` named `name` (or the first
    /// unnamed one for `None`), checking the UInt64 byte-count header.
    fn array<'a>(xml: &'a str, name: Option<&str>) -> (&'a str, Vec<u8>) {
        for piece in xml.split("<DataArray ").skip(1) {
            let open_end = piece.find('>').unwrap();
            let attrs = &piece[..open_end];
            if attribute(&format!(" {attrs}"), "Name") != name {
                continue;
            }
            let body = &piece[open_end + 1..piece.find("</DataArray>").unwrap()];
            let bytes = b64_decode(body.trim());
            let len = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
            assert_eq!(len, bytes.len() - 8, "byte-count header of {name:?}");
            return (attrs, bytes[8..].to_vec());
        }
        panic!("no DataArray {name:?} in\n{xml}");
    }

    fn f64s(bytes: &[u8]) -> Vec<f64> {
        bytes
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }

    fn i64s(bytes: &[u8]) -> Vec<i64> {
        bytes
            .chunks(8)
            .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    fn three() -> ParticleSnapshot<'static> {
        ParticleSnapshot {
            time: 1.0e-4 / 3.0,
            x: vec![0.1, -0.0, 2.5e-3].into(),
            y: vec![5e-324, 1.0 / 3.0, f64::MAX].into(),
            mass: vec![1e-9, 2e-9, 3e-9].into(),
            vx: vec![1.5, f64::NAN, -7.0].into(),
            vy: vec![0.0, f64::INFINITY, 1e300].into(),
            temperature: vec![300.0, 1400.0, 299.999_999_999_9].into(),
        }
    }

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (plain, enc) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            let mut s = String::new();
            base64_into(&mut s, plain.as_bytes());
            assert_eq!(s, enc);
        }
        let all: Vec<u8> = (0..=255).collect();
        let mut s = String::new();
        base64_into(&mut s, &all);
        assert_eq!(b64_decode(&s), all);
    }

    #[test]
    fn three_particle_vtu_parses_back_bit_for_bit() {
        let p = three();
        let xml = particles_vtu(&p).unwrap();
        assert!(xml.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\""));
        assert!(xml.contains("<Piece NumberOfPoints=\"3\" NumberOfCells=\"3\">"));
        for (name, want) in p.arrays() {
            let (attrs, bytes) = array(&xml, Some(name));
            assert!(attrs.contains("type=\"Float64\""), "{attrs}");
            assert!(!attrs.contains("NumberOfComponents"), "{attrs}");
            assert_eq!(bits(&f64s(&bytes)), bits(want), "{name}");
        }
        let (attrs, bytes) = array(&xml, Some("velocity"));
        assert!(attrs.contains("NumberOfComponents=\"3\""));
        let v = f64s(&bytes);
        assert_eq!(v.len(), 9);
        for k in 0..3 {
            assert_eq!(v[3 * k].to_bits(), p.vx[k].to_bits());
            assert_eq!(v[3 * k + 1].to_bits(), p.vy[k].to_bits());
            assert_eq!(v[3 * k + 2], 0.0);
        }
        let (attrs, bytes) = array(&xml, None);
        assert!(attrs.contains("NumberOfComponents=\"3\""));
        let pts = f64s(&bytes);
        for k in 0..3 {
            assert_eq!(pts[3 * k].to_bits(), p.x[k].to_bits());
            assert_eq!(pts[3 * k + 1].to_bits(), p.y[k].to_bits());
            assert_eq!(pts[3 * k + 2], 0.0);
        }
        assert_eq!(i64s(&array(&xml, Some("connectivity")).1), [0, 1, 2]);
        assert_eq!(i64s(&array(&xml, Some("offsets")).1), [1, 2, 3]);
        assert_eq!(array(&xml, Some("types")).1, [VTK_VERTEX; 3]);
        let (attrs, bytes) = array(&xml, Some("TimeValue"));
        assert!(attrs.contains("NumberOfTuples=\"1\""));
        assert_eq!(bits(&f64s(&bytes)), bits(&[p.time]));
        // Well-formed nesting of the elements this writer opens.
        for tag in [
            "VTKFile",
            "UnstructuredGrid",
            "Piece",
            "PointData",
            "Points",
            "Cells",
        ] {
            assert_eq!(
                xml.matches(&format!("<{tag}")).count(),
                xml.matches(&format!("</{tag}>")).count(),
                "{tag}"
            );
        }
    }

    #[test]
    fn empty_particle_snapshot_is_a_valid_empty_grid() {
        let p = ParticleSnapshot {
            time: 2e-3,
            ..ParticleSnapshot::default()
        };
        let xml = particles_vtu(&p).unwrap();
        assert!(xml.contains("NumberOfPoints=\"0\" NumberOfCells=\"0\""));
        assert!(array(&xml, Some("mass")).1.is_empty());
        let bad = ParticleSnapshot {
            mass: vec![1.0].into(),
            ..p
        };
        assert!(particles_vtu(&bad).is_err());
    }

    #[test]
    fn vti_has_geometry_and_every_cell_variable() {
        let grid = GridGeometry {
            nx: 3,
            ny: 2,
            dx: 1.2e-3,
            dy: 2.0 / 3.0 * 1e-3,
            origin: [0.1, -2.0e-3],
        };
        let data: Vec<Vec<f64>> = (0..CELL_VARIABLES.len())
            .map(|v| (0..6).map(|c| (v * 10 + c) as f64 / 7.0).collect())
            .collect();
        let mut snap = FieldSnapshot::new(5e-4, grid);
        for (v, info) in CELL_VARIABLES.iter().enumerate() {
            snap = snap.with(&info.name, &data[v][..]).unwrap();
        }
        let xml = fields_vti(&snap).unwrap();
        let elem = &xml[xml.find("<ImageData ").unwrap()..];
        let elem = &elem[..elem.find('>').unwrap()];
        assert_eq!(attribute(elem, "WholeExtent"), Some("0 3 0 2 0 1"));
        let floats = |name| -> Vec<f64> {
            attribute(elem, name)
                .unwrap()
                .split(' ')
                .map(|s| s.parse().unwrap())
                .collect()
        };
        assert_eq!(bits(&floats("Origin")), bits(&[0.1, -2.0e-3, -grid.dy]));
        assert_eq!(bits(&floats("Spacing")), bits(&[grid.dx, grid.dy, grid.dy]));
        for (v, info) in CELL_VARIABLES.iter().enumerate() {
            assert_eq!(
                bits(&f64s(&array(&xml, Some(&info.name)).1)),
                bits(&data[v])
            );
        }
        for (name, x, y) in [
            ("velocity_gas", "velocity_gas_x", "velocity_gas_y"),
            ("velocity_solid", "velocity_solid_x", "velocity_solid_y"),
        ] {
            let (attrs, bytes) = array(&xml, Some(name));
            assert!(attrs.contains("NumberOfComponents=\"3\""));
            let v = f64s(&bytes);
            let (fx, fy) = (snap.field(x).unwrap(), snap.field(y).unwrap());
            for c in 0..6 {
                assert_eq!(v[3 * c..3 * c + 3], [fx.data[c], fy.data[c], 0.0]);
            }
        }
        assert_eq!(
            xml.matches("<DataArray ").count(),
            CELL_VARIABLES.len() + 2 + 1
        );
    }

    #[test]
    fn pvd_round_trips_times_exactly() {
        let entries: Vec<(f64, String)> = (0..4)
            .map(|n| (n as f64 * 1e-4 / 3.0, format!("vtk/particles_{n:06}.vtu")))
            .collect();
        let parsed = parse_pvd(&collection_pvd(&entries)).unwrap();
        assert_eq!(parsed.len(), 4);
        for (a, b) in parsed.iter().zip(&entries) {
            assert_eq!(a.0.to_bits(), b.0.to_bits());
            assert_eq!(a.1, b.1);
        }
        assert!(parse_pvd("<DataSet timestep=\"x\" file=\"a\"/>").is_err());
    }

    fn snapshots(n: usize) -> (GridGeometry, Vec<Vec<f64>>, Vec<ParticleSnapshot<'static>>) {
        let grid = GridGeometry {
            nx: 2,
            ny: 2,
            dx: 1.0,
            dy: 1.0,
            origin: [0.0, 0.0],
        };
        let data = (0..n).map(|r| vec![r as f64; 4]).collect();
        let parts = (0..n)
            .map(|r| ParticleSnapshot {
                time: r as f64 * 1e-4,
                ..three()
            })
            .collect();
        (grid, data, parts)
    }

    fn pvd_entries(path: &Path) -> Vec<(f64, String)> {
        parse_pvd(&fs::read_to_string(path).unwrap()).unwrap()
    }

    #[test]
    fn series_is_written_and_resume_truncates_it() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let (grid, data, parts) = snapshots(5);
        let mut w = VtkWriter::create(dir, VtkOutput::All).unwrap();
        assert!(pvd_entries(&dir.join(PARTICLES_PVD)).is_empty());
        for r in 0..5 {
            let f = FieldSnapshot::new(parts[r].time, grid)
                .with("pressure", &data[r][..])
                .unwrap();
            assert_eq!(w.write(&f, &parts[r]).unwrap(), r);
            // The collections are valid after every record.
            assert_eq!(pvd_entries(&dir.join(PARTICLES_PVD)).len(), r + 1);
            assert_eq!(pvd_entries(&dir.join(FIELDS_PVD)).len(), r + 1);
        }
        drop(w);
        assert!(dir.join("vtk/particles_000004.vtu").is_file());
        assert!(dir.join("vtk/fields_000004.vti").is_file());

        // A stray later file (as a kill between file and .pvd would leave) is removed too.
        fs::write(dir.join("vtk/particles_000005.vtu"), "torn").unwrap();
        // So are the temporary files of an atomic write cut short by a kill.
        fs::write(dir.join("vtk/.particles_000004.vtu.tmp-123"), "torn").unwrap();
        fs::write(dir.join(".fields.pvd.tmp-77"), "torn").unwrap();
        fs::write(dir.join(".history.csv.tmp-77"), "not ours").unwrap();
        let err = VtkWriter::resume(dir, VtkOutput::All, parts[2].time, 2).unwrap_err();
        assert!(err.to_string().contains("expected 2"), "{err}");
        let w = VtkWriter::resume(dir, VtkOutput::All, parts[2].time, 3).unwrap();
        assert_eq!(w.records(), 3);
        for (pvd, prefix, ext) in [
            (PARTICLES_PVD, "particles", "vtu"),
            (FIELDS_PVD, "fields", "vti"),
        ] {
            let e = pvd_entries(&dir.join(pvd));
            let want: Vec<(f64, String)> = (0..3)
                .map(|r| (parts[r].time, format!("vtk/{prefix}_{r:06}.{ext}")))
                .collect();
            assert_eq!(e, want);
            for r in 0..6 {
                let exists = dir.join(format!("vtk/{prefix}_{r:06}.{ext}")).exists();
                assert_eq!(exists, r < 3, "{prefix} {r}");
            }
        }
        assert!(!dir.join("vtk/.particles_000004.vtu.tmp-123").exists());
        assert!(!dir.join(".fields.pvd.tmp-77").exists());
        assert!(
            dir.join(".history.csv.tmp-77").exists(),
            "only VTK files are removed"
        );

        // A missing file under a kept entry refuses the resume.
        fs::remove_file(dir.join("vtk/fields_000001.vti")).unwrap();
        let err = VtkWriter::resume(dir, VtkOutput::All, parts[2].time, 3).unwrap_err();
        assert!(err.to_string().contains("fields_000001.vti"), "{err}");

        remove_series(dir).unwrap();
        assert!(!dir.join(PARTICLES_PVD).exists() && !dir.join(FIELDS_PVD).exists());
        assert!(!dir.join(VTK_DIR).exists());
    }

    #[test]
    fn particles_mode_writes_no_fields_and_none_writes_nothing() {
        let tmp = tempfile::tempdir().unwrap();
        let (grid, data, parts) = snapshots(1);
        let f = FieldSnapshot::new(0.0, grid)
            .with("pressure", &data[0][..])
            .unwrap();
        let none = tmp.path().join("none");
        fs::create_dir(&none).unwrap();
        let mut w = VtkWriter::create(&none, VtkOutput::None).unwrap();
        w.write(&f, &parts[0]).unwrap();
        assert_eq!(fs::read_dir(&none).unwrap().count(), 0);

        let p = tmp.path().join("p");
        fs::create_dir(&p).unwrap();
        let mut w = VtkWriter::create(&p, VtkOutput::Particles).unwrap();
        w.write(&f, &parts[0]).unwrap();
        assert_eq!(w.records(), 1);
        assert!(p.join(PARTICLES_PVD).is_file() && !p.join(FIELDS_PVD).exists());
        assert_eq!(fs::read_dir(p.join(VTK_DIR)).unwrap().count(), 1);
    }
}
