//! The laws of ignis-laws against an independent reference implementation:
//! `tests/reference/laws_reference.py`, written in Python from docs/equations.md §2–5, §7 with
//! the decisions of docs/model.md, and sharing no code with ignis.
//!
//! The script prints its values at 21 states that cover every regime of (17) and (18), both
//! sides of every breakpoint, hot and cold gas for the reaction, the A7 clip and the β ≥ 2
//! clamp (`--emit-json`). The test evaluates ignis-laws at the same states with
//! `Material::evaluate`, the function behind `ignis laws --json`, and compares every key.
//!
//! Tolerance: 1e-9 relative. Both sides evaluate the same formulas in double precision, so
//! only rounding and libm differences remain (measured: 4e-16). A wrong constant or formula
//! shows up far above that: the printed constants carry at least four significant digits,
//! so a one-digit error gives ≥ 1e-4. The test is skipped, with a message, when `python3` is
//! not installed (and fails instead if `IGNIS_REQUIRE_EXTERNAL` is set, as `.ci/run` does).

use std::path::Path;
use std::process::Command;

use ignis_laws::{Material, State};
use serde_json::Value;

/// Relative tolerance of the comparison (see the module documentation).
const TOL: f64 = 1e-9;

fn relative(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

/// The reference values, or `None` (with a message) when python3 is missing.
fn reference_values() -> Option<Vec<(State, serde_json::Map<String, Value>)>> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/laws_reference.py");
    let out = match Command::new("python3")
        .arg(&script)
        .arg("--emit-json")
        .output()
    {
        Ok(out) => out,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // CI sets IGNIS_REQUIRE_EXTERNAL=1: there a skip would hide the check.
            assert!(
                std::env::var_os("IGNIS_REQUIRE_EXTERNAL").is_none(),
                "python3 is not installed and IGNIS_REQUIRE_EXTERNAL is set"
            );
            eprintln!(
                "SKIPPED: python3 is not installed ({e}); the laws are not compared with {}",
                script.display()
            );
            return None;
        }
        Err(e) => panic!("cannot run python3 {}: {e}", script.display()),
    };
    assert!(
        out.status.success(),
        "python3 {} --emit-json failed ({}):\n{}",
        script.display(),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let entries: Vec<Value> = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("the reference output is not a JSON list: {e}"));
    Some(
        entries
            .into_iter()
            .map(|entry| {
                let state: State = serde_json::from_value(entry["state"].clone())
                    .unwrap_or_else(|e| panic!("bad state {}: {e}", entry["state"]));
                state
                    .validate()
                    .unwrap_or_else(|e| panic!("reference state {state:?} is invalid: {e}"));
                let values = entry["values"]
                    .as_object()
                    .unwrap_or_else(|| panic!("no values for {state:?}"))
                    .clone();
                (state, values)
            })
            .collect(),
    )
}

/// Every disagreement between `material` and the reference, as readable lines, and the
/// number of values compared.
fn disagreements(
    material: &Material,
    reference: &[(State, serde_json::Map<String, Value>)],
) -> (Vec<String>, usize) {
    let mut bad = Vec::new();
    let mut compared = 0;
    for (state, want) in reference {
        let got = serde_json::to_value(material.evaluate(state)).unwrap();
        for (key, w) in want {
            compared += 1;
            let g = &got[key.as_str()];
            match (w, g) {
                (Value::String(w), Value::String(g)) => {
                    if w != g {
                        bad.push(format!("{key} at {state:?}: ignis {g}, reference {w}"));
                    }
                }
                (Value::Number(w), Value::Number(g)) => {
                    let (w, g) = (w.as_f64().unwrap(), g.as_f64().unwrap());
                    let d = relative(g, w);
                    if d > TOL {
                        bad.push(format!(
                            "{key} at {state:?}: ignis {g:e}, reference {w:e}, relative {d:.2e}"
                        ));
                    }
                }
                _ => bad.push(format!(
                    "{key} at {state:?}: ignis {g}, reference {w} (missing or not comparable)"
                )),
            }
        }
    }
    (bad, compared)
}

#[test]
fn every_law_matches_the_independent_python_reference() {
    let Some(reference) = reference_values() else {
        return;
    };
    assert!(
        reference.len() >= 20,
        "expected the reference's 21 states, got {}",
        reference.len()
    );
    let (bad, compared) = disagreements(&Material::default(), &reference);
    // 31 keys per state: a shrunken reference would silently test less.
    assert!(
        compared >= 31 * reference.len(),
        "only {compared} values compared for {} states",
        reference.len()
    );
    assert!(
        bad.is_empty(),
        "{} of {compared} values differ from tests/reference/laws_reference.py by more than \
         {TOL:e}:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

/// The comparison can fail: a material whose solid conductivity is 0.1 % off (the kind of
/// slip a mistyped constant makes) disagrees with the reference in the reaction keys.
#[test]
fn a_slightly_wrong_constant_is_caught() {
    let Some(reference) = reference_values() else {
        return;
    };
    let wrong = Material {
        k_solid: Material::default().k_solid * 1.001,
        ..Material::default()
    };
    let (bad, _) = disagreements(&wrong, &reference);
    assert!(
        bad.iter().any(|l| l.starts_with("thermal_diffusivity")),
        "a 0.1 % error in k_solid went unnoticed: {bad:?}"
    );
}
