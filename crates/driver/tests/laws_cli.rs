//! End-to-end tests of `ignis laws`: the JSON output against the formulas of
//! docs/equations.md written out here (independently of ignis-laws), the table, the sweep
//! CSV, the PNG plot, and exit code 2 with a clear message on bad arguments.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_ignis");

fn ignis(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("cannot start ignis")
}

fn laws_json(ts: f64, tg: f64, th: f64, u: f64, p: f64) -> Value {
    let (ts, tg, th, u, p) = (
        format!("{ts:e}"),
        format!("{tg:e}"),
        format!("{th:e}"),
        format!("{u:e}"),
        format!("{p:e}"),
    );
    let out = ignis(&[
        "laws",
        "--json",
        "--t-solid",
        &ts,
        "--t-gas",
        &tg,
        "--theta-g",
        &th,
        "--slip",
        &u,
        "--pressure",
        &p,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is not one JSON object")
}

/// docs/equations.md §2–5, §7 with the decisions of docs/model.md (A2 hs^f = 1.4e6 J/kg,
/// A3 solid temperature selects the regimes, A6 Ds = Ks/(eosA Cps) with Ks = 0.754 W/(m K), A7
/// max(0, ·), β ≥ 2), written out from the text: returns (key, value) pairs.
fn model(ts: f64, tg: f64, th: f64, u: f64, p: f64) -> Vec<(&'static str, f64)> {
    let (z, e, r0, cps) = (5.5788e12, 149_000.0, 8.31439, 1717.0);
    let (mug, kg, dp) = (2.406e-5, 5.652e-2, 1e-4);
    let (eos_a, eos_b, bg, beta_e) = (1829.984, 0.160526e-6, 2937.8e-6, 1.47e-4);
    let rho_s = (eos_a + eos_b * p) / (1.0 + beta_e * (ts - 300.0));
    let rho_g = bg * p / tg;
    let t = ts; // A3
    let speed = u.abs();
    let re = th * rho_g * speed * dp / mug;
    let k_gs = if t <= 293.0 {
        8.6276e8
    } else if t <= 453.0 {
        8.6276e8 - 5.38163e6 * (t - 293.0)
    } else if th <= 0.8 {
        288.26 * (1.0 - th) / (th * th) * mug / (dp * dp) + 1.75 * rho_g * speed / (th * dp)
    } else {
        // cd·|u|, with its limit 24 μg/(θg ρg dp) at zero slip.
        let cd_u = if re == 0.0 {
            24.0 * mug / (th * rho_g * dp)
        } else if re <= 1000.0 {
            24.0 / re * (1.0 + 0.15 * re.powf(0.687)) * speed
        } else {
            0.44 * speed
        };
        0.75 * cd_u * rho_g / dp * th.powf(-2.65)
    };
    let nu = if t <= 293.0 {
        1e4
    } else if t <= 453.0 {
        9999.596 * (1.0 - (-0.038376 * (453.0 - t)).exp()) + 10.0
    } else if t <= 473.0 {
        10.0 - 0.4 * (t - 453.0)
    } else {
        0.03 * rho_g * speed * dp / mug
    }
    .max(2.0);
    let k_e = 6.0 * kg * nu / (dp * dp * th);
    let ds = 0.754 / (eos_a * cps);
    let ra = |t: f64| z * (-e / (r0 * t)).exp();
    let alpha = (tg - ts) / ts;
    let beta = (e * (tg - ts) / (r0 * ts * ts)).max(2.0);
    let phi = 2f64.sqrt() / beta * (1.0 + (1.344 - 3.0 * alpha) / beta);
    let u_c = phi * (ds * ra(tg)).sqrt();
    let u_s = phi * (ds * ra(ts)).sqrt();
    let sub = (2.0 * th * (u_c - u_s) / ((1.0 - th) * 50e-6)).max(0.0);
    let r = ra(ts) + sub;
    vec![
        ("rho_s", rho_s),
        ("rho_g", rho_g),
        ("re_p", re),
        ("k_gs", k_gs),
        ("nusselt", nu),
        ("k_e", k_e),
        ("arrhenius_rate", ra(ts)),
        ("thermal_diffusivity", ds),
        ("front_thickness", (ds * (e / (r0 * tg)).exp() / z).sqrt()),
        ("phi", phi),
        ("wave_speed_gas", u_c),
        ("wave_speed_solid", u_s),
        ("subgrid_rate", sub),
        ("reaction_rate", r),
        ("heat_exchange_to_solid", k_e * (1.0 - th) * th * (tg - ts)),
        ("mass_transfer_rate", (1.0 - th) * rho_s * r),
    ]
}

const P0: f64 = 50.33e6;

/// (Ts, Tg, θg, slip, p): every regime of (17), (18), both sides of each breakpoint,
/// hot and cold gas for (16).
const STATES: &[(f64, f64, f64, f64, f64)] = &[
    (300.0, 300.0, 0.02, 0.0, P0),
    (250.0, 250.0, 0.02, 0.0, P0),
    (293.0, 293.0, 0.05, 1.0, P0),
    (293.001, 293.001, 0.05, 1.0, P0),
    (400.0, 1200.0, 0.02, 0.5, P0),
    (453.0, 453.0, 0.02, 0.0, P0),
    (453.001, 453.001, 0.02, 0.0, P0),
    (463.0, 900.0, 0.3, 2.0, 1e7),
    (473.0, 473.0, 0.5, 5.0, P0),
    (473.001, 473.001, 0.5, 5.0, P0),
    (600.0, 1500.0, 0.8, 3.0, P0),
    (600.0, 1500.0, 0.800001, 3.0, P0),
    (700.0, 700.0, 0.9, 0.0, P0),
    (800.0, 1600.0, 0.9, 2.89, P0),
    (800.0, 1600.0, 0.9, 2.90, P0),
    (800.0, 1600.0, 0.9, 100.0, P0),
    (1000.0, 1000.0, 0.95, -20.0, P0),
    (700.0, 400.0, 0.05, 0.0, P0),
    (300.0, 305.0, 0.02, 0.0, P0),
];

#[test]
fn json_matches_model_formulas_to_1e_9() {
    let mut worst = 0.0f64;
    for &(ts, tg, th, u, p) in STATES {
        let got = laws_json(ts, tg, th, u, p);
        for (key, want) in model(ts, tg, th, u, p) {
            let g = got[key]
                .as_f64()
                .unwrap_or_else(|| panic!("{key} missing at {ts} {tg} {th} {u} {p}"));
            let d = if g == want {
                0.0
            } else {
                (g - want).abs() / want.abs().max(g.abs())
            };
            worst = worst.max(d);
            assert!(
                d <= 1e-9,
                "{key} at ({ts}, {tg}, {th}, {u}, {p}): ignis {g:e}, model {want:e}, rel {d:e}"
            );
        }
    }
    eprintln!("max relative difference {worst:e}");
}

#[test]
fn json_has_the_required_keys_and_the_default_state() {
    let out = ignis(&["laws", "--json"]);
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "k_gs",
        "nusselt",
        "k_e",
        "arrhenius_rate",
        "reaction_rate",
        "phi",
        "wave_speed_gas",
        "wave_speed_solid",
        "front_thickness",
        "thermal_diffusivity",
        "rho_s",
        "rho_g",
        "re_p",
    ] {
        assert!(v[key].is_number(), "{key}");
    }
    // Defaults: T = 300 K, θg = 0.02, slip 0, p = 50.33 MPa.
    assert_eq!(v["t_solid"], 300.0);
    assert_eq!(v["t_gas"], 300.0);
    assert_eq!(v["theta_g"], 0.02);
    assert_eq!(v["slip"], 0.0);
    assert_eq!(v["pressure"], 50.33e6);
    // Check values of docs/equations.md §2.6.
    assert!((v["rho_s"].as_f64().unwrap() - 1838.06).abs() < 0.005);
    assert!((v["rho_g"].as_f64().unwrap() - 492.86).abs() < 0.005);
    assert!((v["elastic_wave_speed"].as_f64().unwrap() - 2959.0).abs() < 0.5);
}

#[test]
fn table_lists_quantities_with_units() {
    let out = ignis(&["laws", "--t-solid", "500", "--t-gas", "1200"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "k_gs",
        "kg/(m^3 s)",
        "k_e",
        "W/(m^3 K)",
        "reaction_rate",
        "1/s",
        "rho_s",
        "kg/m^3",
        "front_thickness",
        "ergun",
        "convective",
    ] {
        assert!(text.contains(needle), "table lacks `{needle}`:\n{text}");
    }
}

#[track_caller]
fn assert_usage_error(args: &[&str], needle: &str) {
    let out = ignis(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(
        err.to_lowercase().contains(&needle.to_lowercase()),
        "{args:?}: message `{err}` lacks `{needle}`"
    );
    assert!(out.stdout.is_empty(), "{args:?} printed to stdout");
}

#[test]
fn bad_arguments_exit_2_with_a_clear_message() {
    assert_usage_error(&["laws", "--t-solid", "-5"], "--t-solid");
    assert_usage_error(&["laws", "--t-solid", "0"], "> 0");
    assert_usage_error(&["laws", "--t-gas", "-300", "--json"], "--t-gas");
    assert_usage_error(&["laws", "--t-gas", "nan"], "--t-gas");
    assert_usage_error(&["laws", "--theta-g", "0"], "(0, 1)");
    assert_usage_error(&["laws", "--theta-g", "1"], "(0, 1)");
    assert_usage_error(&["laws", "--theta-g", "1.5"], "(0, 1)");
    assert_usage_error(&["laws", "--theta-g", "-0.1"], "(0, 1)");
    assert_usage_error(&["laws", "--pressure", "0"], "--pressure");
    assert_usage_error(&["laws", "--pressure", "inf"], "--pressure");
    assert_usage_error(&["laws", "--slip", "abc"], "abc");
    assert_usage_error(&["laws", "--slip", "inf"], "--slip");
    assert_usage_error(&["laws", "--t-solid", "3OO"], "3OO");
    assert_usage_error(&["laws", "--bogus"], "--bogus");
    assert_usage_error(&["laws", "--sweep", "250:2500"], "START:STOP:STEP");
    assert_usage_error(&["laws", "--sweep", "250:2500:0"], "STEP");
    assert_usage_error(&["laws", "--sweep", "2500:250:10"], "STOP");
    assert_usage_error(&["laws", "--sweep", "-10:250:10"], "START");
    assert_usage_error(&["laws", "--sweep", "a:b:c"], "not a number");
    assert_usage_error(&["laws", "--sweep", "1:1e12:1"], "at most");
    assert_usage_error(&["laws", "--json", "--sweep", "250:300:10"], "--json");
    assert_usage_error(&["laws", "--plot", "out.jpg"], ".png");
    assert_usage_error(&["bogus"], "bogus");
}

#[test]
fn bad_material_file_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.ron");
    assert_usage_error(
        &["laws", "--material", missing.to_str().unwrap()],
        "cannot read",
    );
    let bad = dir.path().join("bad.ron");
    std::fs::write(&bad, "(k_solids: 0.5)").unwrap();
    assert_usage_error(&["laws", "--material", bad.to_str().unwrap()], "k_solids");
    let invalid = dir.path().join("invalid.ron");
    std::fs::write(&invalid, "(mu_gas: -1.0)").unwrap();
    assert_usage_error(&["laws", "--material", invalid.to_str().unwrap()], "mu_gas");
}

#[test]
fn material_file_and_regime_flag_override() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("m.ron");
    std::fs::write(&file, "(k_solid: 0.5, drag_scale: 0.25)").unwrap();
    let out = ignis(&["laws", "--json", "--material", file.to_str().unwrap()]);
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let ds = 0.5 / (1829.984 * 1717.0);
    assert!((v["thermal_diffusivity"].as_f64().unwrap() - ds).abs() < 1e-12 * ds);
    let k = 0.25 * (8.6276e8 - 5.38163e6 * 7.0);
    assert!((v["k_gs"].as_f64().unwrap() - k).abs() < 1e-9 * k);

    // A3 alternative: the hot gas selects the regime (Ergun, Nu floor 2).
    let out = ignis(&[
        "laws",
        "--json",
        "--t-gas",
        "1200",
        "--regime-temperature",
        "gas",
    ]);
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["drag_regime"], "ergun");
    assert_eq!(v["nusselt"], 2.0);
    assert_eq!(v["regime_temperature"], 1200.0);
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

#[test]
fn sweep_csv_tabulates_the_laws() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("laws.csv");
    let out = ignis(&[
        "laws",
        "--sweep",
        "250:2500:10",
        "--csv",
        csv.to_str().unwrap(),
        "--t-solid",
        "350",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (header, rows) = read_csv(&csv);
    assert_eq!(rows.len(), 226);
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let num = |row: &Vec<String>, name: &str| -> f64 { row[col(name)].parse().unwrap() };
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), header.len());
        let t = num(row, "temperature");
        assert_eq!(t, 250.0 + 10.0 * i as f64);
        // Unsuffixed columns at Ts = Tg = T, suffixed at Ts = 350 K, Tg = T.
        let want = model(t, t, 0.02, 0.0, P0);
        for (key, w) in &want {
            if let Some(j) = header.iter().position(|h| h == key) {
                let g: f64 = row[j].parse().unwrap();
                assert!((g - w).abs() <= 1e-9 * w.abs(), "{key} at {t}: {g} vs {w}");
            }
        }
        let hot = model(350.0, t, 0.02, 0.0, P0);
        for (key, w) in &hot {
            if let Some(j) = header.iter().position(|h| *h == format!("{key}_hot_gas")) {
                let g: f64 = row[j].parse().unwrap();
                assert!(
                    (g - w).abs() <= 1e-9 * w.abs(),
                    "{key}_hot_gas at {t}: {g} vs {w}"
                );
            }
        }
        assert_eq!(num(row, "t_solid_hot_gas"), 350.0);
        assert_eq!(num(row, "reaction_rate"), num(row, "arrhenius_rate"));
    }
    assert!(header.contains(&"reaction_rate_hot_gas".to_string()));

    // Without --csv the sweep goes to stdout.
    let out = ignis(&["laws", "--sweep", "300:320:10"]);
    assert!(out.status.success());
    assert_eq!(String::from_utf8(out.stdout).unwrap().lines().count(), 4);
}

#[test]
fn plot_writes_a_png() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("laws.png");
    let out = ignis(&[
        "laws",
        "--sweep",
        "250:2500:25",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty(), "--plot alone prints no CSV");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(bytes.len() > 20_000, "suspiciously small PNG");
}

#[test]
fn unwritable_output_is_an_error_not_a_panic() {
    let out = ignis(&["laws", "--csv", "/nonexistent-dir/x.csv"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot create CSV file"), "{err}");
    assert!(!err.contains("panicked"));
}
