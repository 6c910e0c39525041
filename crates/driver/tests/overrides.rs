//! `--set` overrides on a representative nested case-like struct: deny_unknown_fields,
//! Option, enums of every shape, Vec of structs, maps, tuples.

use std::collections::BTreeMap;

use ignis::overrides::{apply_set_args, list_paths, OverrideError};
use proptest::prelude::*;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    grid: Grid,
    initial: Initial,
    hot_spots: Vec<HotSpot>,
    end_time: f64,
    drag: Drag,
    title: String,
    seed: Option<u64>,
    plate: Option<Plate>,
    coefficients: BTreeMap<String, f64>,
    window: (f64, f64),
    mode: Mode,
    #[serde(default)]
    extra: Extra,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Grid {
    nx: usize,
    ny: usize,
    length: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Initial {
    theta_g: f64,
    temperature: f64,
    pressure: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct HotSpot {
    region: Region,
    temperature: f64,
    heating_time: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
enum Region {
    Cell(usize, usize),
    Rectangle { x0: f64, x1: f64, y0: f64, y1: f64 },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
enum Drag {
    Ergun { factor: f64 },
    Constant(f64),
    WenYu,
    Params(DragParams),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DragParams {
    k: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Plate {
    velocity: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
enum Mode {
    Fast,
    Accurate,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Extra {
    note: Option<String>,
    flags: Vec<bool>,
}

fn case() -> Case {
    Case {
        grid: Grid {
            nx: 21,
            ny: 21,
            length: 0.0254,
        },
        initial: Initial {
            theta_g: 0.02,
            temperature: 300.0,
            pressure: 50.33e6,
        },
        hot_spots: vec![
            HotSpot {
                region: Region::Cell(10, 10),
                temperature: 600.0,
                heating_time: 1e-4,
            },
            HotSpot {
                region: Region::Rectangle {
                    x0: 0.0,
                    x1: 1e-3,
                    y0: 0.0,
                    y1: 1e-3,
                },
                temperature: 610.0,
                heating_time: 1e-4,
            },
        ],
        end_time: 0.01,
        drag: Drag::Ergun { factor: 1.0 },
        title: "hot spot".to_owned(),
        seed: None,
        plate: None,
        coefficients: BTreeMap::from([("a".to_owned(), 1.0), ("b_2".to_owned(), 2.0)]),
        window: (0.0, 1.0),
        mode: Mode::Fast,
        extra: Extra::default(),
    }
}

fn set(sets: &[&str]) -> Result<Case, OverrideError> {
    apply_set_args(&case(), sets)
}

#[test]
fn no_override_round_trips_exactly() {
    let mut c = case();
    c.initial.pressure = 0.1 + 0.2; // not exactly representable in short decimal
    c.grid.length = 5e-324;
    c.end_time = -0.0;
    let back: Case = apply_set_args(&c, &[] as &[&str]).unwrap();
    assert_eq!(back, c);
    assert_eq!(back.end_time.to_bits(), (-0.0f64).to_bits());
}

#[test]
fn scalars_numbers_and_integers() {
    let c = set(&["end_time=1e-3", "initial.temperature=350", "grid.nx=42"]).unwrap();
    assert_eq!(c.end_time, 1e-3);
    assert_eq!(c.initial.temperature, 350.0);
    assert_eq!(c.grid.nx, 42);
    let mut want = case();
    want.end_time = 1e-3;
    want.initial.temperature = 350.0;
    want.grid.nx = 42;
    assert_eq!(c, want, "nothing else changes");
}

#[test]
fn a_name_step_into_a_list_sets_every_element_and_an_index_one() {
    let c = set(&["hot_spots.temperature=700"]).unwrap();
    assert!(c.hot_spots.iter().all(|h| h.temperature == 700.0));
    let c = set(&["hot_spots[1].temperature=800"]).unwrap();
    assert_eq!(c.hot_spots[0].temperature, 600.0);
    assert_eq!(c.hot_spots[1].temperature, 800.0);
    let c = set(&["hot_spots.1.heating_time=2e-4"]).unwrap();
    assert_eq!(c.hot_spots[1].heating_time, 2e-4);
    assert_eq!(c.hot_spots[0].heating_time, 1e-4);
    // Later overrides see earlier ones.
    let c = set(&["hot_spots.temperature=700", "hot_spots[0].temperature=650"]).unwrap();
    assert_eq!(
        c.hot_spots
            .iter()
            .map(|h| h.temperature)
            .collect::<Vec<_>>(),
        [650.0, 700.0]
    );
}

#[test]
fn options_strings_enums_structs_maps_tuples() {
    assert_eq!(set(&["seed=3"]).unwrap().seed, Some(3));
    assert_eq!(set(&["seed=Some(4)"]).unwrap().seed, Some(4));
    assert_eq!(set(&["seed=3", "seed=None"]).unwrap().seed, None);
    assert_eq!(set(&["title=run1"]).unwrap().title, "run1");
    assert_eq!(set(&["title=\"a, b=c\""]).unwrap().title, "a, b=c");
    assert_eq!(set(&["drag=WenYu"]).unwrap().drag, Drag::WenYu);
    assert_eq!(
        set(&["drag=Constant(2.5)"]).unwrap().drag,
        Drag::Constant(2.5)
    );
    assert_eq!(
        set(&["drag.factor=3"]).unwrap().drag,
        Drag::Ergun { factor: 3.0 }
    );
    assert_eq!(
        set(&["drag=Params((k: 1.5))", "drag.k=2"]).unwrap().drag,
        Drag::Params(DragParams { k: 2.0 })
    );
    assert_eq!(set(&["mode=Accurate"]).unwrap().mode, Mode::Accurate);
    assert_eq!(
        set(&["plate=(velocity: 6)"]).unwrap().plate,
        Some(Plate { velocity: 6.0 })
    );
    assert_eq!(
        set(&["plate=(velocity: 6)", "plate.velocity=-1"])
            .unwrap()
            .plate,
        Some(Plate { velocity: -1.0 })
    );
    assert_eq!(
        set(&["coefficients.b_2=7"]).unwrap().coefficients["b_2"],
        7.0
    );
    assert_eq!(set(&["window[1]=2"]).unwrap().window, (0.0, 2.0));
    assert_eq!(
        set(&["grid=(nx: 1, ny: 2, length: 3)"]).unwrap().grid,
        Grid {
            nx: 1,
            ny: 2,
            length: 3.0
        }
    );
    assert_eq!(
        set(&["hot_spots[1].region.x1=2e-3"]).unwrap().hot_spots[1].region,
        Region::Rectangle {
            x0: 0.0,
            x1: 2e-3,
            y0: 0.0,
            y1: 1e-3
        }
    );
    assert_eq!(
        set(&["hot_spots[0].region=Cell(1, 2)"]).unwrap().hot_spots[0].region,
        Region::Cell(1, 2)
    );
    assert_eq!(
        set(&["extra.note=hello"]).unwrap().extra.note.as_deref(),
        Some("hello")
    );
    assert_eq!(
        set(&["extra.flags=[true, false]"]).unwrap().extra.flags,
        [true, false]
    );
}

#[test]
fn unknown_paths_name_the_path_and_list_valid_keys() {
    let e = set(&["grid.nz=3"]).unwrap_err();
    match &e {
        OverrideError::UnknownPath {
            path,
            step,
            at,
            valid,
        } => {
            assert_eq!(path, "grid.nz");
            assert_eq!(step, "nz");
            assert_eq!(at, "grid");
            assert_eq!(valid, &["nx", "ny", "length"]);
        }
        other => panic!("{other:?}"),
    }
    let msg = e.to_string();
    assert!(
        msg.contains("grid.nz") && msg.contains("nx, ny, length"),
        "{msg}"
    );

    let e = set(&["hot_spots.temprature=700"]).unwrap_err();
    assert!(
        matches!(&e, OverrideError::UnknownPath { at, valid, .. }
            if at == "hot_spots[*]" && valid.contains(&"temperature".to_owned())),
        "{e}"
    );
    let e = set(&["nothing=1"]).unwrap_err();
    assert!(e.to_string().contains("<root>"), "{e}");
    assert!(e.to_string().contains("hot_spots"), "{e}");
    // Into a leaf, into None, past the end, into a tuple variant by name.
    assert!(matches!(
        set(&["end_time.x=1"]),
        Err(OverrideError::UnknownPath { .. })
    ));
    assert!(matches!(
        set(&["plate.velocity=1"]),
        Err(OverrideError::Unreachable { .. })
    ));
    assert!(matches!(
        set(&["hot_spots[5].temperature=1"]),
        Err(OverrideError::Unreachable { .. })
    ));
    assert!(matches!(
        set(&["hot_spots.region.x0=1"]),
        Err(OverrideError::UnknownPath { .. })
    ));
    assert!(matches!(
        set(&["extra.flags.x=1"]),
        Err(OverrideError::Unreachable { .. })
    ));
}

#[test]
fn values_that_do_not_fit_are_invalid_value_errors() {
    for bad in [
        "grid.nx=abc",
        "grid.nx=-1",
        "grid.nx=1.5",
        "end_time=\"soon\"",
        "drag=Unknown",
        "drag=Constant(x)",
        "grid=(nx: 1, ny: 2, length: 3, nz: 4)",
        "grid=(nx: 1)",
        "mode=Fast(1)",
        "seed=Some(\"x\")",
        "initial.temperature=(",
    ] {
        match set(&[bad]) {
            Err(OverrideError::InvalidValue { path, .. }) => {
                assert_eq!(path, bad.split_once('=').unwrap().0, "{bad}")
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
}

#[test]
fn syntax_errors() {
    for bad in ["end_time", "=1", "a..b=1", "end_time=", "a[x]=1"] {
        assert!(
            matches!(set(&[bad]), Err(OverrideError::Syntax { .. })),
            "{bad}"
        );
    }
}

#[test]
fn listed_paths_include_list_element_fields() {
    let paths = list_paths(&case()).unwrap();
    for p in [
        "grid.nx",
        "initial.theta_g",
        "hot_spots[*].temperature",
        "drag.factor",
        "end_time",
        "coefficients.b_2",
    ] {
        assert!(paths.iter().any(|q| q == p), "{p} missing from {paths:?}");
    }
}

proptest! {
    #[test]
    fn arbitrary_override_text_never_panics(s in "\\PC{0,40}") {
        let _ = set(&[s.as_str()]);
    }

    #[test]
    fn override_shaped_text_never_panics(
        path in "[a-z_]{1,12}([.][a-z_0-9]{1,12}|\\[[0-9]{1,2}\\]){0,3}",
        value in "[-+0-9.eE()\\[\\]\"a-zA-Z_:, ]{0,20}",
    ) {
        let _ = set(&[format!("{path}={value}").as_str()]);
    }

    #[test]
    fn numbers_set_exactly(t in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO) {
        let c = set(&[format!("hot_spots.temperature={t:?}").as_str()]).unwrap();
        for h in &c.hot_spots {
            prop_assert_eq!(h.temperature.to_bits(), t.to_bits());
        }
    }
}
