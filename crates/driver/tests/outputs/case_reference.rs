//! docs/cases.md documents every field of the case file: checked against the case types.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use serde_reflection::{
    ContainerFormat, Error, Format, Named, Registry, Samples, Tracer, TracerConfig, VariantFormat,
};

/// The enums of the case file, each traced with all its variants.
const ENUMS: &[&str] = &[
    "Region",
    "Side",
    "Phase",
    "BoundaryCondition",
    "GasWallCondition",
    "SolidAtPressureSides",
    "LinearSolver",
    "Advection",
    "ReactionModel",
    "ExchangeSlip",
    "SolidStress",
    "SolidPressureGradient",
    "PressureForceSplit",
    "SolidCellView",
    "RegimeTemperature",
    "PhiNormalization",
    "VerdictBasis",
    "HotSpotSolidMass",
    "VtkOutput",
];

fn trace_enums(tracer: &mut Tracer) {
    tracer.trace_simple_type::<ignis::case::Region>().unwrap();
    tracer.trace_simple_type::<ignis_grid::Side>().unwrap();
    tracer.trace_simple_type::<ignis_grid::Phase>().unwrap();
    tracer
        .trace_simple_type::<ignis_grid::BoundaryCondition>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis_grid::GasWallCondition>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis_grid::SolidAtPressureSides>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis_solver::LinearSolver>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis_solver::Advection>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis_solver::ReactionModel>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis_solver::ExchangeSlip>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis_solver::SolidStress>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis_solver::SolidPressureGradient>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis_solver::PressureForceSplit>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis_solver::SolidCellView>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis_laws::RegimeTemperature>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis_laws::PhiNormalization>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis::case::VerdictBasis>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis::case::HotSpotSolidMass>()
        .unwrap();
    tracer
        .trace_simple_type::<ignis::output::vtk::VtkOutput>()
        .unwrap();
}

/// Every enum of the case file is in [`ENUMS`] (traced on its own, so all its variants are
/// known), and nothing else is.
#[test]
fn every_enum_is_traced_on_its_own() {
    let registry = case_registry();
    let enums: BTreeSet<&str> = registry
        .iter()
        .filter(|(_, f)| matches!(f, ContainerFormat::Enum(_)))
        .map(|(n, _)| n.as_str())
        .collect();
    let listed: BTreeSet<&str> = ENUMS.iter().copied().collect();
    assert_eq!(enums, listed, "add the new enum to ENUMS and trace_enums");
}

/// The formats of every type of a case file, traced from the types' `Deserialize`: every
/// struct with its fields, every enum with its variants.
fn case_registry() -> Registry {
    let samples = Samples::new();
    // Trace until every variant of every enum is explored; the enums are learnt from the
    // tracer's complaints (an enum inside a variant is found only once that variant is).
    let mut enums: Vec<String> = Vec::new();
    for _ in 0..50 {
        let mut tracer = Tracer::new(TracerConfig::default());
        // Tracing `Case` alone explores a nested enum (inside a list element or an enum
        // variant) only partly, so every enum is traced on its own, every variant;
        // `every_enum_is_traced_on_its_own` fails for an enum missing here.
        trace_enums(&mut tracer);
        // Each pass explores one more variant of every enum not yet complete (the flags
        // are cleared between passes, else nested enums stay at their first variant).
        for _ in 0..64 {
            tracer
                .trace_type_once::<ignis::case::Case>(&samples)
                .unwrap();
            for name in &enums {
                tracer.check_incomplete_enum(name);
            }
        }
        tracer
            .trace_type_once::<ignis::case::Case>(&samples)
            .unwrap();
        match tracer.registry() {
            Ok(r) => return r,
            Err(Error::MissingVariants(names)) => enums.extend(names),
            Err(e) => panic!("{e}"),
        }
    }
    panic!("tracing did not complete: {enums:?}");
}

/// A documented row: the name in the first cell and the default cell (backticks removed).
#[derive(Debug)]
struct Row {
    name: String,
    default: String,
    /// The cells of the row after the name (type, unit, default, valid, meaning).
    cells: Vec<String>,
    line: usize,
}

/// The sections `## \`Type\`` of docs/cases.md and their table rows `| \`name\` | …`.
fn documented() -> BTreeMap<String, Vec<Row>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join("docs/cases.md");
    let text = std::fs::read_to_string(&path).expect("docs/cases.md");
    let mut out: BTreeMap<String, Vec<Row>> = BTreeMap::new();
    let mut current: Option<String> = None;
    let tick = |cell: &str| {
        let c = cell.trim();
        c.strip_prefix('`')
            .and_then(|c| c.split_once('`'))
            .map(|(name, _)| name.to_owned())
    };
    for (k, line) in text.lines().enumerate() {
        if let Some(rest) = line.strip_prefix("## ") {
            current = tick(rest);
            if let Some(name) = &current {
                assert!(
                    out.insert(name.clone(), Vec::new()).is_none(),
                    "docs/cases.md:{}: `{name}` documented twice",
                    k + 1
                );
            }
            continue;
        }
        if let (Some(section), Some(cells)) = (&current, line.strip_prefix('|')) {
            let cells: Vec<&str> = cells.split('|').collect();
            if let Some(name) = cells.first().and_then(|c| tick(c)) {
                let default = cells
                    .get(3)
                    .map_or(String::new(), |c| c.trim().trim_matches('`').to_owned());
                out.get_mut(section).unwrap().push(Row {
                    name,
                    default,
                    cells: cells
                        .iter()
                        .skip(1)
                        .map(|c| c.trim().to_owned())
                        .filter(|c| !c.is_empty())
                        .collect(),
                    line: k + 1,
                });
            }
        }
    }
    out
}

/// The names a section must document: a struct's fields; an enum's variants, and
/// `variant.field` for the fields of struct variants.
fn expected_rows(format: &ContainerFormat) -> BTreeSet<String> {
    let fields = |f: &[Named<Format>]| f.iter().map(|n| n.name.clone()).collect::<Vec<_>>();
    match format {
        ContainerFormat::Struct(f) => fields(f).into_iter().collect(),
        ContainerFormat::Enum(variants) => {
            let mut out = BTreeSet::new();
            for v in variants.values() {
                out.insert(v.name.clone());
                if let VariantFormat::Struct(f) = &v.value {
                    for name in fields(f) {
                        out.insert(format!("{}.{name}", v.name));
                    }
                }
            }
            out
        }
        other => panic!("unexpected container {other:?}"),
    }
}

/// Every type of the case file has a section, every field and variant a row, and nothing
/// documented is not in the types (so the reference cannot drift from the code).
#[test]
fn every_case_field_and_variant_is_documented_and_nothing_else() {
    let registry = case_registry();
    let docs = documented();
    let types: BTreeSet<&String> = registry.keys().collect();
    let sections: BTreeSet<&String> = docs.keys().collect();
    let missing: Vec<_> = types.difference(&sections).collect();
    let extra: Vec<_> = sections.difference(&types).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "docs/cases.md: types without a section {missing:?}; sections that are no type {extra:?}"
    );
    let mut problems = Vec::new();
    for (name, format) in &registry {
        let want = expected_rows(format);
        let rows = &docs[name];
        let have: BTreeSet<String> = rows.iter().map(|r| r.name.clone()).collect();
        for m in want.difference(&have) {
            problems.push(format!("`{name}`: `{m}` is not documented"));
        }
        // Every row gives type, unit, default, valid values and meaning (`–` where empty).
        for r in rows.iter().filter(|r| r.cells.len() != 5) {
            problems.push(format!(
                "docs/cases.md:{}: `{name}.{}` needs 6 cells (name, type, unit, default, valid, meaning), has {}",
                r.line,
                r.name,
                r.cells.len() + 1
            ));
        }
        for r in rows.iter().filter(|r| !want.contains(&r.name)) {
            problems.push(format!(
                "docs/cases.md:{}: `{name}` has no `{}`",
                r.line, r.name
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Numeric and boolean defaults in docs/cases.md equal the code's `Default`s.
#[test]
fn documented_defaults_equal_the_code_defaults() {
    let docs = documented();
    let defaults: Vec<(&str, serde_json::Value)> = vec![
        (
            "OutputSpec",
            serde_json::to_value(ignis::case::OutputSpec::default()).unwrap(),
        ),
        (
            "Numerics",
            serde_json::to_value(ignis::case::Numerics::default()).unwrap(),
        ),
        (
            "VerdictSpec",
            serde_json::to_value(ignis::case::VerdictSpec::default()).unwrap(),
        ),
        (
            "Params",
            serde_json::to_value(ignis_solver::Params::default()).unwrap(),
        ),
        (
            "ExchangeParams",
            serde_json::to_value(ignis_solver::exchange::ExchangeParams::default()).unwrap(),
        ),
        (
            "Material",
            serde_json::to_value(ignis_laws::Material::default()).unwrap(),
        ),
    ];
    let mut problems = Vec::new();
    let mut compared = 0;
    for (ty, value) in &defaults {
        let object = value.as_object().expect("a struct");
        for row in docs.get(*ty).map(Vec::as_slice).unwrap_or(&[]) {
            let Some(code) = object.get(&row.name) else {
                continue;
            };
            let ok = match code {
                serde_json::Value::Number(n) => {
                    let c = n.as_f64().unwrap();
                    let d = row
                        .default
                        .trim_start_matches("Some(")
                        .trim_end_matches(')');
                    compared += 1;
                    d.parse::<f64>()
                        .is_ok_and(|d| d == c || (d - c).abs() <= 1e-12 * c.abs())
                }
                serde_json::Value::Bool(b) => {
                    compared += 1;
                    row.default == b.to_string()
                }
                serde_json::Value::Null => {
                    compared += 1;
                    row.default == "None"
                }
                // A unit enum variant (e.g. `upwind`, `none`, `total`).
                serde_json::Value::String(v) => {
                    compared += 1;
                    row.default == *v
                }
                _ => true,
            };
            if !ok {
                problems.push(format!(
                    "docs/cases.md:{}: `{ty}.{}` default `{}`, the code's is {code}",
                    row.line, row.name, row.default
                ));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    assert!(compared > 40, "only {compared} defaults compared");
}

/// The RON examples of docs/cases.md are valid cases.
#[test]
fn the_case_examples_in_the_reference_are_valid() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join("docs/cases.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut examples = Vec::new();
    let mut current: Option<(usize, String)> = None;
    for (k, line) in text.lines().enumerate() {
        match (&mut current, line.trim_start()) {
            (None, l) if l.starts_with("```ron") => current = Some((k + 2, String::new())),
            (Some(_), l) if l.starts_with("```") => examples.push(current.take().unwrap()),
            (Some((_, b)), _) => {
                b.push_str(line);
                b.push('\n');
            }
            _ => {}
        }
    }
    assert!(examples.len() >= 2, "{} RON examples", examples.len());
    for (line, source) in &examples {
        let name = format!("docs/cases.md (example at line {line})");
        if let Err(e) = ignis::run::load_case_str(&name, source, &[] as &[String]) {
            panic!("{e}");
        }
    }
}
