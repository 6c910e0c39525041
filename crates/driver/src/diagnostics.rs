//! User-facing input errors: `FILE:LINE:COL: message`.
//!
//! Two classes of error reach the user of `ignis check` / `ignis run`:
//! - **parse errors** of the RON case (syntax, unknown field, wrong type, missing field):
//!   [`parse_ron`] turns ron's [`ron::error::SpannedError`] into an [`InputError`] at ron's
//!   position;
//! - **semantic errors** found by validation after parsing ([`ValidationError`]: a field path
//!   and what is allowed, e.g. `hot_spots[0].temperature: must be > 0 K, got -5`):
//!   [`InputError::from_validation`] finds the field in the source text ([`locate_path`], best
//!   effort: the deepest part of the path that is written in the file) to give it a line and
//!   column too.
//!
//! This module does not know the case schema; the case module produces the validation errors.

use std::fmt;

use serde::de::DeserializeOwned;

/// An input error with its location, displayed as `FILE:LINE:COL: message` (or
/// `FILE: message` when no position is known).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    /// File name as the user gave it.
    pub file: String,
    /// 1-based line and column, if known.
    pub position: Option<(usize, usize)>,
    /// The message (for semantic errors it starts with the field path).
    pub message: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.position {
            Some((line, col)) => write!(f, "{}:{line}:{col}: {}", self.file, self.message),
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for InputError {}

impl InputError {
    /// From ron's error: position = start of ron's span.
    pub fn from_ron(file: &str, err: &ron::error::SpannedError) -> Self {
        let p = err.span.start;
        Self {
            file: file.to_owned(),
            position: (p.line > 0).then_some((p.line, p.col.max(1))),
            message: err.code.to_string(),
        }
    }

    /// From a semantic error, located in `source` by its path when possible.
    pub fn from_validation(file: &str, source: &str, err: &ValidationError) -> Self {
        Self {
            file: file.to_owned(),
            position: locate_path(source, &err.path),
            message: err.to_string(),
        }
    }
}

/// Parses RON text into `T`, reporting errors as [`InputError`] at ron's position, with the
/// field being read there and what a valid value looks like.
pub fn parse_ron<T: DeserializeOwned>(file: &str, source: &str) -> Result<T, InputError> {
    ron::from_str(source).map_err(|e| {
        let mut ie = InputError::from_ron(file, &e);
        let p = e.span.start;
        if let Some(path) = path_at(source, p.line, p.col.max(1)) {
            ie.message = format!("{path}: {}", ie.message);
        }
        if let Some(hint) = value_hint(&e.code) {
            ie.message = format!("{}; valid: {hint}", ie.message);
        }
        ie
    })
}

/// What a valid value looks like, for ron's type errors that do not say it themselves.
fn value_hint(code: &ron::Error) -> Option<&'static str> {
    use ron::Error as E;
    Some(match code {
        E::IntegerOutOfBounds => "a whole number >= 0 that fits the field, e.g. `21`",
        E::ExpectedInteger => "a whole number, e.g. `21`",
        E::ExpectedFloat => "a number, e.g. `650.0` or `1e-4`",
        E::ExpectedBoolean => "`true` or `false`",
        E::ExpectedString | E::ExpectedStringEnd => "a string in double quotes",
        E::ExpectedArray | E::ExpectedArrayEnd => "a list `[ ... ]`",
        E::ExpectedOption => "`Some(value)` or `None`, e.g. `Some(1e-6)`",
        _ => return None,
    })
}

/// A semantic error of an input value: which field and what would be valid.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ValidationError {
    /// Dotted field path with indices, e.g. `hot_spots[0].temperature`.
    pub path: String,
    /// What is allowed and what was found, e.g. `must be > 0 K, got -5`.
    pub message: String,
}

impl ValidationError {
    /// A new error for `path`.
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for ValidationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

impl std::error::Error for ValidationError {}

/// Collects validation errors (so that `ignis check` reports all of them at once).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Validator {
    /// The errors found so far, in order.
    pub errors: Vec<ValidationError>,
}

impl Validator {
    /// An empty collection.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records an error at `path` unless `ok`.
    pub fn check(&mut self, ok: bool, path: impl Into<String>, message: impl FnOnce() -> String) {
        if !ok {
            self.errors.push(ValidationError::new(path, message()));
        }
    }

    /// Requires `value > 0` and finite; the message names the unit.
    pub fn positive(&mut self, path: impl Into<String>, value: f64, unit: &str) {
        self.check(value.is_finite() && value > 0.0, path, || {
            format!("must be > 0{}, got {value}", unit_suffix(unit))
        });
    }

    /// Requires `lo < value < hi` (open interval).
    pub fn in_open_range(
        &mut self,
        path: impl Into<String>,
        value: f64,
        lo: f64,
        hi: f64,
        unit: &str,
    ) {
        self.check(value > lo && value < hi, path, || {
            format!("must be in ({lo}, {hi}){}, got {value}", unit_suffix(unit))
        });
    }

    /// `Ok(())` if no error was recorded.
    pub fn finish(self) -> Result<(), Vec<ValidationError>> {
        if self.errors.is_empty() {
            Ok(())
        } else {
            Err(self.errors)
        }
    }
}

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

// ---------------------------------------------------------------------------------------------
// Locating a field path in RON text
// ---------------------------------------------------------------------------------------------

#[derive(Clone, Debug, PartialEq)]
enum Seg {
    Field(String),
    Index(usize),
}

fn parse_segments(path: &str) -> Vec<Seg> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(k) => (&part[..k], &part[k..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            match name.parse::<usize>() {
                Ok(i) => out.push(Seg::Index(i)),
                Err(_) => out.push(Seg::Field(name.to_owned())),
            }
        }
        while let (Some(open), Some(close)) = (rest.find('['), rest.find(']')) {
            if close < open {
                break;
            }
            if let Ok(i) = rest[open + 1..close].trim().parse::<usize>() {
                out.push(Seg::Index(i));
            }
            rest = &rest[close + 1..];
        }
    }
    out
}

#[derive(Debug)]
enum Frame {
    /// `(`…`)` or `{`…`}`: fields/keys; `key` is the segment of the current entry.
    Fields {
        key: Option<String>,
        depth_path: usize,
    },
    /// `[`…`]`: elements; `index` of the current one.
    Seq { index: usize, depth_path: usize },
}

/// Line and column (1-based, columns in characters) of the field `path` (e.g.
/// `hot_spots[0].temperature`) in RON `source`: the position of the deepest path prefix that
/// is written in the file (a field name, or the first character of a list element). Best
/// effort: `None` if not even the first step is found. Understands comments, strings, raw
/// strings, chars, enum variants `Name(..)`, `Some(..)` and tuples (which add no path step).
pub fn locate_path(source: &str, path: &str) -> Option<(usize, usize)> {
    let target = parse_segments(path);
    if target.is_empty() {
        return None;
    }
    let mut best: Option<(usize, usize)> = None; // (matched length, char index)
    let line_col = walk(source, &mut |cur: &[Seg], at: usize| {
        let n = cur.len();
        if n <= target.len() && cur == &target[..n] && best.is_none_or(|(m, _)| n > m) {
            best = Some((n, at));
        }
    });
    best.map(|(_, at)| line_col[at])
}

/// The field path (e.g. `grid.nx`, `hot_spots[0].temperature`) whose value is being read at
/// 1-based `line`, `col` of RON `source`: the innermost field key or list element that starts
/// before that position. `None` before the first key.
pub fn path_at(source: &str, line: usize, col: usize) -> Option<String> {
    // Every key and element start with its path; the last one before the position.
    let mut starts: Vec<(usize, Vec<Seg>)> = Vec::new();
    let line_col = walk(source, &mut |cur: &[Seg], at: usize| {
        starts.push((at, cur.to_vec()))
    });
    let target = line_col.iter().position(|&lc| lc >= (line, col))?;
    let segs = starts
        .into_iter()
        .take_while(|(at, _)| *at < target)
        .last()
        .map(|(_, segs)| segs)
        .filter(|s| !s.is_empty())?;
    let mut out = String::new();
    for s in segs {
        match s {
            Seg::Field(name) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(&name);
            }
            Seg::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    Some(out)
}

/// Scans RON `source`, calling `visit(path, char_index)` at every field key and every list
/// element start with the path there; returns the (line, column) of every char index.
fn walk(source: &str, visit: &mut dyn FnMut(&[Seg], usize)) -> Vec<(usize, usize)> {
    let chars: Vec<char> = source.chars().collect();
    let mut line_col = Vec::with_capacity(chars.len() + 1);
    let (mut line, mut col) = (1usize, 1usize);
    for &c in &chars {
        line_col.push((line, col));
        if c == '\n' {
            line += 1;
            col = 1;
        } else {
            col += 1;
        }
    }
    line_col.push((line, col));

    // Current path (segments) and, per frame, how long the path was at its opening.
    let mut cur: Vec<Seg> = Vec::new();
    let mut frames: Vec<Frame> = Vec::new();
    // Whether an element of the innermost list is about to start.
    let mut element_pending = false;

    let mut i = 0usize;
    while i < chars.len() {
        let c = chars[i];
        // Comments.
        if c == '/' && chars.get(i + 1) == Some(&'/') {
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
            continue;
        }
        if c == '/' && chars.get(i + 1) == Some(&'*') {
            let mut depth = 1;
            i += 2;
            while i < chars.len() && depth > 0 {
                if chars[i] == '/' && chars.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                } else {
                    i += 1;
                }
            }
            continue;
        }
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if element_pending {
            element_pending = false;
            if c != ']' {
                visit(&cur, i);
            }
        }
        match c {
            '"' => {
                i += 1;
                while i < chars.len() && chars[i] != '"' {
                    if chars[i] == '\\' {
                        i += 1;
                    }
                    i += 1;
                }
                i += 1;
            }
            'r' if matches!(chars.get(i + 1), Some('"') | Some('#')) => {
                let mut j = i + 1;
                let mut hashes = 0;
                while chars.get(j) == Some(&'#') {
                    hashes += 1;
                    j += 1;
                }
                if chars.get(j) != Some(&'"') {
                    // `r#ident`: a raw identifier.
                    let start = i;
                    i = j;
                    while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                        i += 1;
                    }
                    let name: String = chars[j..i].iter().collect();
                    key_candidate(
                        &chars,
                        &mut i,
                        &name,
                        start,
                        &mut cur,
                        &mut frames,
                        &mut *visit,
                    );
                    continue;
                }
                j += 1;
                'scan: while j < chars.len() {
                    if chars[j] == '"' && (0..hashes).all(|h| chars.get(j + 1 + h) == Some(&'#')) {
                        j += 1 + hashes;
                        break 'scan;
                    }
                    j += 1;
                }
                i = j;
            }
            '\'' => {
                i += 1;
                while i < chars.len() && chars[i] != '\'' {
                    if chars[i] == '\\' {
                        i += 1;
                    }
                    i += 1;
                }
                i += 1;
            }
            '(' | '{' => {
                frames.push(Frame::Fields {
                    key: None,
                    depth_path: cur.len(),
                });
                i += 1;
            }
            '[' => {
                frames.push(Frame::Seq {
                    index: 0,
                    depth_path: cur.len(),
                });
                cur.push(Seg::Index(0));
                element_pending = true;
                i += 1;
            }
            ')' | '}' | ']' => {
                if let Some(Frame::Fields { depth_path, .. } | Frame::Seq { depth_path, .. }) =
                    frames.pop()
                {
                    cur.truncate(depth_path);
                }
                i += 1;
            }
            ',' => {
                match frames.last_mut() {
                    Some(Frame::Seq { index, depth_path }) => {
                        *index += 1;
                        cur.truncate(*depth_path);
                        cur.push(Seg::Index(*index));
                        element_pending = true;
                    }
                    Some(Frame::Fields { key, depth_path }) => {
                        *key = None;
                        cur.truncate(*depth_path);
                    }
                    None => {}
                }
                i += 1;
            }
            c if c.is_alphabetic() || c == '_' => {
                let start = i;
                while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                    i += 1;
                }
                let name: String = chars[start..i].iter().collect();
                key_candidate(
                    &chars,
                    &mut i,
                    &name,
                    start,
                    &mut cur,
                    &mut frames,
                    &mut *visit,
                );
            }
            _ => i += 1,
        }
    }
    line_col
}

/// After an identifier at `start..*i`: if a `:` follows (skipping blanks) and we are directly
/// in a fields frame, it is a field key: the current path gets it.
fn key_candidate(
    chars: &[char],
    i: &mut usize,
    name: &str,
    start: usize,
    cur: &mut Vec<Seg>,
    frames: &mut [Frame],
    record: &mut dyn FnMut(&[Seg], usize),
) {
    let mut j = *i;
    while j < chars.len() && chars[j].is_whitespace() && chars[j] != '\n' {
        j += 1;
    }
    let is_key = chars.get(j) == Some(&':') && chars.get(j + 1) != Some(&':');
    if let (true, Some(Frame::Fields { key, depth_path })) = (is_key, frames.last_mut()) {
        cur.truncate(*depth_path);
        cur.push(Seg::Field(name.to_owned()));
        *key = Some(name.to_owned());
        record(cur, start);
        *i = j + 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str = "// a case\n(\n    grid: (nx: 21, ny: 21),\n    name: \"x: y\",\n    hot_spots: [\n        (cell: (10, 10), temperature: 650.0),\n        /* second */ (cell: (3, 4),\n         temperature: -5.0),\n    ],\n    model: Ergun(k: 2.0),\n)\n";

    #[test]
    fn locates_nested_fields_list_elements_and_variant_fields() {
        assert_eq!(locate_path(SRC, "grid.ny"), Some((3, 20)));
        assert_eq!(locate_path(SRC, "hot_spots[0].temperature"), Some((6, 26)));
        assert_eq!(locate_path(SRC, "hot_spots[1].temperature"), Some((8, 10)));
        assert_eq!(locate_path(SRC, "hot_spots[1]"), Some((7, 22)));
        assert_eq!(locate_path(SRC, "model.k"), Some((10, 18)));
        // Not written in the file: the deepest prefix that is.
        assert_eq!(locate_path(SRC, "grid.dx"), Some((3, 5)));
        assert_eq!(locate_path(SRC, "end_time"), None);
        // `x` inside the string is not a key.
        assert_eq!(locate_path(SRC, "x"), None);
    }

    #[test]
    fn path_at_names_the_field_being_read() {
        assert_eq!(path_at(SRC, 3, 16).as_deref(), Some("grid.nx"));
        assert_eq!(
            path_at(SRC, 6, 40).as_deref(),
            Some("hot_spots[0].temperature")
        );
        assert_eq!(path_at(SRC, 7, 30).as_deref(), Some("hot_spots[1].cell"));
        assert_eq!(path_at(SRC, 1, 3), None);
    }

    #[test]
    fn ron_type_errors_name_the_field_and_a_valid_value() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct G {
            nx: usize,
            lx: f64,
        }
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct C {
            grid: G,
        }
        let e = parse_ron::<C>("c.ron", "(\n grid: (nx: -5, lx: 1.0),\n)").unwrap_err();
        assert_eq!(e.position.map(|(line, _)| line), Some(2));
        assert!(e.message.starts_with("grid.nx: "), "{e}");
        assert!(e.message.contains("whole number"), "{e}");
        let e = parse_ron::<C>("c.ron", "(grid: (nx: 5, lx: \"a\"))").unwrap_err();
        assert!(e.message.starts_with("grid.lx: "), "{e}");
        assert!(e.message.contains("valid: a number"), "{e}");
    }
}
