//! Input errors read `FILE:LINE:COL: message`, for each class of broken input.

use ignis::diagnostics::{locate_path, parse_ron, InputError, ValidationError, Validator};
use serde::Deserialize;

#[allow(dead_code)]
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    grid: Grid,
    hot_spots: Vec<HotSpot>,
    end_time: f64,
}

#[allow(dead_code)]
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Grid {
    nx: usize,
    ny: usize,
}

#[allow(dead_code)]
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct HotSpot {
    cell: (usize, usize),
    temperature: f64,
}

const FILE: &str = "cases/x.ron";

const GOOD: &str = "\
// hot spot
(
    grid: (nx: 21, ny: 21),
    hot_spots: [
        (cell: (10, 10), temperature: 650.0),
        (cell: (3, 4), temperature: -5.0),
    ],
    end_time: 0.01,
)
";

fn err(src: &str) -> InputError {
    parse_ron::<Case>(FILE, src).unwrap_err()
}

/// The line of `src` (1-based) and that line's text.
fn line_of(src: &str, e: &InputError) -> (usize, String) {
    let (line, _) = e.position.unwrap_or_else(|| panic!("no position: {e}"));
    (line, src.lines().nth(line - 1).unwrap_or("").to_owned())
}

#[test]
fn good_input_parses() {
    let c: Case = parse_ron(FILE, GOOD).unwrap();
    assert_eq!(c.hot_spots.len(), 2);
}

#[test]
fn syntax_error_points_at_the_line() {
    let src = GOOD.replace("ny: 21),", "ny: 21)"); // missing comma after grid
    let e = err(&src);
    let text = e.to_string();
    assert!(text.starts_with("cases/x.ron:"), "{text}");
    let (line, _) = line_of(&src, &e);
    // The parser notices at the next field, `hot_spots` on line 4.
    assert_eq!(line, 4, "{text}");
    let (l, c) = e.position.unwrap();
    assert!(
        text.starts_with(&format!("cases/x.ron:{l}:{c}: ")),
        "{text}"
    );
}

#[test]
fn unclosed_paren_is_reported_not_panicked() {
    let e = err("(\n    grid: (nx: 21, ny: 21,\n");
    assert!(e.position.is_some(), "{e}");
    assert!(e.to_string().starts_with("cases/x.ron:"), "{e}");
}

#[test]
fn unknown_field_names_the_field_on_its_line() {
    let src = GOOD.replace("ny: 21)", "ny: 21, nz: 3)");
    let e = err(&src);
    let (line, text) = line_of(&src, &e);
    assert_eq!(line, 3, "{e}");
    assert!(text.contains("nz"));
    assert!(e.message.contains("nz"), "{e}");
    // ron lists what is expected.
    assert!(e.message.contains("nx") && e.message.contains("ny"), "{e}");
}

#[test]
fn wrong_type_points_at_the_value() {
    let src = GOOD.replace("end_time: 0.01", "end_time: \"soon\"");
    let e = err(&src);
    let (line, text) = line_of(&src, &e);
    assert_eq!(line, 8, "{e}");
    assert!(text.contains("soon"));
    let src = GOOD.replace("nx: 21", "nx: -21");
    let e = err(&src);
    assert_eq!(line_of(&src, &e).0, 3, "{e}");
}

#[test]
fn missing_field_is_reported() {
    let src = GOOD.replace("    end_time: 0.01,\n", "");
    let e = err(&src);
    assert!(e.message.contains("end_time"), "{e}");
    assert!(e.position.is_some(), "{e}");
}

#[test]
fn semantic_errors_name_the_path_and_are_located() {
    let c: Case = parse_ron(FILE, GOOD).unwrap();
    let mut v = Validator::new();
    for (k, h) in c.hot_spots.iter().enumerate() {
        v.positive(format!("hot_spots[{k}].temperature"), h.temperature, "K");
    }
    v.positive("end_time", c.end_time, "s");
    let errors = v.finish().unwrap_err();
    assert_eq!(errors.len(), 1);
    let e = InputError::from_validation(FILE, GOOD, &errors[0]);
    assert_eq!(
        e.to_string(),
        "cases/x.ron:6:24: hot_spots[1].temperature: must be > 0 K, got -5"
    );
    // A field left to its default is reported at its nearest written parent.
    let e = InputError::from_validation(
        FILE,
        GOOD,
        &ValidationError::new("grid.dx", "must be > 0 m, got 0"),
    );
    assert_eq!(
        e.to_string(),
        "cases/x.ron:3:5: grid.dx: must be > 0 m, got 0"
    );
    // Not in the file at all: no position, still the path.
    let e = InputError::from_validation(FILE, GOOD, &ValidationError::new("numerics.cfl", "x"));
    assert_eq!(e.to_string(), "cases/x.ron: numerics.cfl: x");
}

#[test]
fn locate_path_never_panics_on_junk() {
    for src in [
        "",
        "(",
        ")))",
        "[[[",
        "\"unterminated",
        "r#\"raw",
        "/* open",
        "a: b: c",
        "'",
    ] {
        let _ = locate_path(src, "a.b[0].c");
    }
    assert_eq!(locate_path("(a: 1)", ""), None);
}
