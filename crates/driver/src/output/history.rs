//! `history.csv`: one line per time step (or per logged step) with the global diagnostics.
//!
//! Columns (units in the names): [`HISTORY_HEADER`]. Numbers are written with Rust's `{:?}`
//! float formatting, the shortest text that parses back to the identical `f64` (`300.0`,
//! `1.25e-7`; non-finite values as `NaN`, `inf`, `-inf`, which pandas reads). Every line is
//! flushed as it is written, so a killed run leaves all complete lines; a partial last line is
//! dropped on resume.

use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::netcdf::Resume;

/// The header line of `history.csv` (stable interface).
pub const HISTORY_HEADER: &str = "time_s,dt_s,dt_limiter,max_tg_k,max_ts_k,solid_mass_kg_per_m,\
gas_mass_kg_per_m,gas_outflow_kg_per_m,energy_j_per_m";

/// One line of `history.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct HistoryRow {
    /// Simulated time at the end of the step, s.
    pub time_s: f64,
    /// Time step just taken, s.
    pub dt_s: f64,
    /// What limited the time step (e.g. `cfl_solid`, `burn`); no commas or line breaks needed.
    pub dt_limiter: String,
    /// Maximum gas temperature, K.
    pub max_tg_k: f64,
    /// Maximum solid temperature, K.
    pub max_ts_k: f64,
    /// Solid mass in the domain per unit depth, kg m-1.
    pub solid_mass_kg_per_m: f64,
    /// Gas mass in the domain per unit depth, kg m-1.
    pub gas_mass_kg_per_m: f64,
    /// Cumulative gas mass that left through the boundaries per unit depth, kg m-1.
    pub gas_outflow_kg_per_m: f64,
    /// Total energy in the domain per unit depth, J m-1.
    pub energy_j_per_m: f64,
}

/// Errors of the history writer and reader.
#[derive(Debug, thiserror::Error)]
pub enum HistoryError {
    /// Operating-system I/O error.
    #[error("{path}: {source}")]
    Io {
        /// File concerned.
        path: PathBuf,
        /// The error.
        source: io::Error,
    },
    /// The file is not a history file of this format.
    #[error("{path}:{line}: {reason}")]
    Format {
        /// File concerned.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

impl HistoryRow {
    /// The CSV line for this row (without the line break).
    pub fn to_csv_line(&self) -> String {
        format!(
            "{:?},{:?},{},{:?},{:?},{:?},{:?},{:?},{:?}",
            self.time_s,
            self.dt_s,
            csv_field(&self.dt_limiter),
            self.max_tg_k,
            self.max_ts_k,
            self.solid_mass_kg_per_m,
            self.gas_mass_kg_per_m,
            self.gas_outflow_kg_per_m,
            self.energy_j_per_m
        )
    }

    /// Parses a line written by [`Self::to_csv_line`].
    pub fn parse_csv_line(line: &str) -> Result<Self, String> {
        let fields = split_csv(line)?;
        if fields.len() != 9 {
            return Err(format!("expected 9 columns, found {}", fields.len()));
        }
        let num = |k: usize| -> Result<f64, String> {
            fields[k]
                .parse::<f64>()
                .map_err(|_| format!("column {}: `{}` is not a number", k + 1, fields[k]))
        };
        Ok(Self {
            time_s: num(0)?,
            dt_s: num(1)?,
            dt_limiter: fields[2].clone(),
            max_tg_k: num(3)?,
            max_ts_k: num(4)?,
            solid_mass_kg_per_m: num(5)?,
            gas_mass_kg_per_m: num(6)?,
            gas_outflow_kg_per_m: num(7)?,
            energy_j_per_m: num(8)?,
        })
    }
}

fn split_csv(line: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                cur.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => cur.push(c),
            (false, '"') if cur.is_empty() => quoted = true,
            (false, ',') => out.push(std::mem::take(&mut cur)),
            (false, c) => cur.push(c),
        }
    }
    if quoted {
        return Err("unterminated quoted field".to_owned());
    }
    out.push(cur);
    Ok(out)
}

/// Appends rows to `history.csv`, one flushed line at a time.
#[derive(Debug)]
pub struct HistoryWriter {
    path: PathBuf,
    out: BufWriter<File>,
    rows: usize,
}

impl HistoryWriter {
    /// Creates (or truncates) `path` and writes the header line.
    pub fn create(path: &Path) -> Result<Self, HistoryError> {
        let io = |source| HistoryError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = File::create(path).map_err(io)?;
        let mut w = Self {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            rows: 0,
        };
        w.write_line(HISTORY_HEADER)?;
        Ok(w)
    }

    /// Reopens `path`, keeps its complete rows selected by `keep` (rows with `time_s <= t` for
    /// [`Resume::KeepUpTo`]; a partial last line is always dropped), truncates the rest and
    /// appends after them.
    pub fn resume(path: &Path, keep: Resume) -> Result<Self, HistoryError> {
        let io = |source| HistoryError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(io)?;
        let mut text = String::new();
        file.read_to_string(&mut text).map_err(io)?;
        let format = |line: usize, reason: String| HistoryError::Format {
            path: path.to_path_buf(),
            line,
            reason,
        };
        let mut offset = 0usize;
        let mut rows = 0usize;
        for (k, line) in text.split_inclusive('\n').enumerate() {
            if !line.ends_with('\n') {
                break; // torn by a kill
            }
            let content = line.trim_end_matches(['\n', '\r']);
            if k == 0 {
                if content != HISTORY_HEADER {
                    return Err(format(
                        1,
                        format!("header `{content}` is not `{HISTORY_HEADER}`"),
                    ));
                }
            } else {
                let row = HistoryRow::parse_csv_line(content).map_err(|r| format(k + 1, r))?;
                if let Resume::KeepUpTo(t) = keep {
                    if row.time_s > t {
                        break;
                    }
                }
                rows += 1;
            }
            offset += line.len();
        }
        if offset == 0 {
            return Err(format(1, "no complete header line".to_owned()));
        }
        file.set_len(offset as u64).map_err(io)?;
        file.seek(SeekFrom::End(0)).map_err(io)?;
        file.sync_data().map_err(io)?;
        Ok(Self {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            rows,
        })
    }

    fn write_line(&mut self, line: &str) -> Result<(), HistoryError> {
        let io = |source| HistoryError::Io {
            path: self.path.clone(),
            source,
        };
        self.out.write_all(line.as_bytes()).map_err(io)?;
        self.out.write_all(b"\n").map_err(io)?;
        self.out.flush().map_err(io)
    }

    /// Appends one row and flushes it to the operating system.
    pub fn append(&mut self, row: &HistoryRow) -> Result<(), HistoryError> {
        self.write_line(&row.to_csv_line())?;
        self.rows += 1;
        Ok(())
    }

    /// Number of data rows in the file.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Forces the written lines to stable storage (`fsync`); call at checkpoints.
    pub fn sync(&mut self) -> Result<(), HistoryError> {
        self.out
            .flush()
            .and_then(|()| self.out.get_ref().sync_data())
            .map_err(|source| HistoryError::Io {
                path: self.path.clone(),
                source,
            })
    }
}

/// Reads every complete row of a history file.
pub fn read_history(path: &Path) -> Result<Vec<HistoryRow>, HistoryError> {
    let text = std::fs::read_to_string(path).map_err(|source| HistoryError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut rows = Vec::new();
    for (k, line) in text.split_inclusive('\n').enumerate() {
        if !line.ends_with('\n') {
            break;
        }
        let content = line.trim_end_matches(['\n', '\r']);
        if k == 0 {
            if content != HISTORY_HEADER {
                return Err(HistoryError::Format {
                    path: path.to_path_buf(),
                    line: 1,
                    reason: format!("header `{content}` is not `{HISTORY_HEADER}`"),
                });
            }
            continue;
        }
        rows.push(
            HistoryRow::parse_csv_line(content).map_err(|reason| HistoryError::Format {
                path: path.to_path_buf(),
                line: k + 1,
                reason,
            })?,
        );
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_line_round_trips_exactly_including_quoted_limiter() {
        let row = HistoryRow {
            time_s: 1.0e-7 / 3.0,
            dt_s: 5e-324,
            dt_limiter: "odd, \"name\"".to_owned(),
            max_tg_k: 300.0,
            max_ts_k: -0.0,
            solid_mass_kg_per_m: f64::INFINITY,
            gas_mass_kg_per_m: 1.234_567_890_123_456_7e10,
            gas_outflow_kg_per_m: 0.1 + 0.2,
            energy_j_per_m: f64::NAN,
        };
        let back = HistoryRow::parse_csv_line(&row.to_csv_line()).unwrap();
        assert_eq!(back.dt_limiter, row.dt_limiter);
        let bits = |r: &HistoryRow| {
            [
                r.time_s,
                r.dt_s,
                r.max_tg_k,
                r.max_ts_k,
                r.solid_mass_kg_per_m,
                r.gas_mass_kg_per_m,
                r.gas_outflow_kg_per_m,
            ]
            .map(f64::to_bits)
        };
        assert_eq!(bits(&back), bits(&row));
        assert!(back.energy_j_per_m.is_nan());
    }
}
