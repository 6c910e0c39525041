//! history.csv, summary.json and the checkpoint container.

use std::collections::BTreeMap;
use std::io::Write;

use ignis::checkpoint::{self, read_checkpoint, write_checkpoint, CheckpointError};
use ignis::output::history::{read_history, HistoryRow, HistoryWriter, HISTORY_HEADER};
use ignis::output::netcdf::Resume;
use ignis::output::summary::{
    read_summary, write_summary, Failure, Summary, Verdict, FAILURE_KEY, SUMMARY_KEYS,
};
use proptest::prelude::*;
use serde::{Deserialize, Serialize};

fn row(k: usize) -> HistoryRow {
    HistoryRow {
        time_s: k as f64 * 1e-6 / 3.0,
        dt_s: 1e-6 / 3.0,
        dt_limiter: if k.is_multiple_of(2) {
            "cfl_solid"
        } else {
            "burn"
        }
        .to_owned(),
        max_tg_k: 300.0 + k as f64 * 0.1,
        max_ts_k: 300.0 + k as f64 * 0.05,
        solid_mass_kg_per_m: 1.2 - k as f64 * 1e-9,
        gas_mass_kg_per_m: 1e-3 + k as f64 * 1e-9,
        gas_outflow_kg_per_m: k as f64 * 1e-12,
        energy_j_per_m: 1.0e6 / 7.0,
    }
}

#[test]
fn history_header_has_units_in_the_names() {
    assert_eq!(
        HISTORY_HEADER,
        "time_s,dt_s,dt_limiter,max_tg_k,max_ts_k,solid_mass_kg_per_m,gas_mass_kg_per_m,\
         gas_outflow_kg_per_m,energy_j_per_m"
    );
}

#[test]
fn history_lines_are_on_disk_as_written_and_resume_drops_torn_and_later_lines() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("history.csv");
    let mut w = HistoryWriter::create(&path).unwrap();
    for k in 0..5 {
        w.append(&row(k)).unwrap();
        // Flushed per line: a reader sees it at once.
        assert_eq!(read_history(&path).unwrap().len(), k + 1);
    }
    std::mem::forget(w); // as if killed
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with(HISTORY_HEADER));
    assert_eq!(
        read_history(&path).unwrap(),
        (0..5).map(row).collect::<Vec<_>>()
    );

    // Kill in the middle of a line.
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .unwrap();
    f.write_all(b"1.5e-6,3e-7,bu").unwrap();
    drop(f);
    assert_eq!(read_history(&path).unwrap().len(), 5);
    let mut w = HistoryWriter::resume(&path, Resume::KeepAll).unwrap();
    assert_eq!(w.rows(), 5);
    w.append(&row(5)).unwrap();
    drop(w);
    assert_eq!(
        read_history(&path).unwrap(),
        (0..6).map(row).collect::<Vec<_>>()
    );

    // Restart from a checkpoint at row 2's time: rows 3.. are dropped.
    let mut w = HistoryWriter::resume(&path, Resume::KeepUpTo(row(2).time_s)).unwrap();
    assert_eq!(w.rows(), 3);
    w.append(&row(3)).unwrap();
    drop(w);
    assert_eq!(
        read_history(&path).unwrap(),
        (0..4).map(row).collect::<Vec<_>>()
    );

    // Not a history file.
    let other = dir.path().join("other.csv");
    std::fs::write(&other, "a,b\n1,2\n").unwrap();
    assert!(HistoryWriter::resume(&other, Resume::KeepAll).is_err());
}

fn summary(verdict: Verdict) -> Summary {
    Summary {
        verdict,
        t_end_s: 0.01,
        stopped_early: false,
        ignition_time_s: (verdict == Verdict::Go).then_some(4.2e-3),
        burnout_time_s: (verdict == Verdict::Go).then_some(4.3e-3),
        solid_mass_initial_kg_per_m: 1.2,
        solid_mass_final_kg_per_m: 1.1,
        gas_mass_initial_kg_per_m: 1e-3,
        gas_mass_final_kg_per_m: 0.1,
        gas_mass_outflow_kg_per_m: 0.001,
        mass_balance_error: 1e-13,
        max_gas_temperature_k: 1100.0,
        max_solid_temperature_k: 900.0,
        max_pressure_pa: Some(2.5e8),
        max_pressure_cell: Some([10, 11]),
        max_pressure_time_s: Some(4.25e-3),
        wave_speed_m_per_s: (verdict == Verdict::Go).then_some(120.0),
        steps: 12345,
        wall_time_s: 3.5,
        case_sha256: "ab".repeat(32),
        failure: None,
    }
}

fn keys_of(path: &std::path::Path) -> Vec<String> {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v.as_object().unwrap().keys().cloned().collect()
}

#[test]
fn summary_has_exactly_the_design_keys() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("summary.json");
    for verdict in [Verdict::Go, Verdict::NoGo] {
        let s = summary(verdict);
        write_summary(&path, &s).unwrap();
        let mut keys = keys_of(&path);
        keys.sort();
        let mut want: Vec<String> = SUMMARY_KEYS.iter().map(|k| k.to_string()).collect();
        want.sort();
        assert_eq!(keys, want);
        assert_eq!(read_summary(&path).unwrap(), s);
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v["verdict"], "NO_GO");
    assert!(v["ignition_time_s"].is_null());
    write_summary(&path, &summary(Verdict::Go)).unwrap();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v["verdict"], "GO");
    assert_eq!(v["ignition_time_s"], 4.2e-3);
    // Atomic write leaves no temporary file behind.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, ["summary.json"]);
}

#[test]
fn failure_summary_adds_one_failure_object() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("summary.json");
    let mut s = summary(Verdict::NoGo);
    s.stopped_early = true;
    s.failure = Some(Failure {
        time_s: 1.5e-3,
        step: 77,
        cell: Some([10, 11]),
        quantity: "pressure".to_owned(),
        value: f64::NAN,
        message: "pressure iteration diverged at dt = 1e-12 s".to_owned(),
    });
    write_summary(&path, &s).unwrap();
    let keys = keys_of(&path);
    assert_eq!(keys.len(), SUMMARY_KEYS.len() + 1);
    assert!(keys.iter().any(|k| k == FAILURE_KEY));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v["failure"]["value"], "NaN");
    assert_eq!(v["failure"]["cell"], serde_json::json!([10, 11]));
    let back = read_summary(&path).unwrap();
    let f = back.failure.unwrap();
    assert!(f.value.is_nan());
    assert_eq!(f.step, 77);
    // An unexpected key is refused (the struct denies unknown fields).
    std::fs::write(
        &path,
        std::fs::read_to_string(&path)
            .unwrap()
            .replacen('{', "{\"extra\": 1,", 1),
    )
    .unwrap();
    assert!(read_summary(&path).is_err());
}

// ---------------------------------------------------------------------------------------------
// Checkpoints
// ---------------------------------------------------------------------------------------------

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct State {
    time: f64,
    step: u64,
    fields: Vec<f64>,
    particles: Vec<[f64; 3]>,
    limiter: Option<Limiter>,
    named: BTreeMap<String, f64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
enum Limiter {
    Cfl,
    Burn { fraction: f64 },
}

fn bits(s: &State) -> Vec<u64> {
    let mut v = vec![s.time.to_bits()];
    v.extend(s.fields.iter().map(|x| x.to_bits()));
    v.extend(s.particles.iter().flatten().map(|x| x.to_bits()));
    if let Some(Limiter::Burn { fraction }) = s.limiter {
        v.push(fraction.to_bits());
    }
    v.extend(s.named.values().map(|x| x.to_bits()));
    v
}

fn special_state() -> State {
    State {
        time: 0.1 + 0.2,
        step: u64::MAX,
        fields: vec![
            -0.0,
            0.0,
            5e-324,
            -5e-324,
            2.225_073_858_507_201e-308, // largest subnormal
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            1.0 / 3.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            50.33e6,
        ],
        particles: vec![[1e-300, -1e300, 123_456_789.123_456_79]],
        limiter: Some(Limiter::Burn { fraction: 0.05 }),
        named: BTreeMap::from([("a".to_owned(), -0.0)]),
    }
}

#[test]
fn checkpoint_round_trip_is_bit_exact_for_special_values() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("checkpoint.bin");
    let s = special_state();
    write_checkpoint(&path, 3, &s).unwrap();
    let back: State = read_checkpoint(&path, 3).unwrap();
    assert_eq!(bits(&back), bits(&s));
    assert_eq!(back.step, s.step);
    assert_eq!(back.limiter, s.limiter);
    assert!(std::fs::read(&path)
        .unwrap()
        .starts_with(checkpoint::CHECKPOINT_MAGIC));
}

#[test]
fn checkpoint_rejects_corruption_versions_and_truncation() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("checkpoint.bin");
    write_checkpoint(&path, 3, &special_state()).unwrap();
    assert!(matches!(
        read_checkpoint::<State>(&path, 4),
        Err(CheckpointError::Version { what: "state", .. })
    ));
    let good = std::fs::read(&path).unwrap();
    let mut flipped = good.clone();
    let last = flipped.len() - 3;
    flipped[last] ^= 0x01;
    std::fs::write(&path, &flipped).unwrap();
    assert!(matches!(
        read_checkpoint::<State>(&path, 3),
        Err(CheckpointError::Corrupt { .. })
    ));
    std::fs::write(&path, &good[..good.len() - 1]).unwrap();
    assert!(matches!(
        read_checkpoint::<State>(&path, 3),
        Err(CheckpointError::Corrupt { .. })
    ));
    std::fs::write(&path, &good[..10]).unwrap();
    assert!(matches!(
        read_checkpoint::<State>(&path, 3),
        Err(CheckpointError::Corrupt { .. })
    ));
    let mut other_format = good.clone();
    other_format[8] = 9;
    std::fs::write(&path, &other_format).unwrap();
    assert!(matches!(
        read_checkpoint::<State>(&path, 3),
        Err(CheckpointError::Version { what: "format", .. })
    ));
    // A state of another type fails to deserialize instead of panicking.
    std::fs::write(&path, &good).unwrap();
    assert!(matches!(
        read_checkpoint::<Vec<String>>(&path, 3),
        Err(CheckpointError::Serde { .. })
    ));
    // Overwriting is atomic: only the checkpoint remains in the directory.
    write_checkpoint(&path, 3, &special_state()).unwrap();
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

proptest! {
    #[test]
    fn checkpoint_is_bit_exact_for_any_non_nan_f64(raw in proptest::collection::vec(any::<u64>(), 1..50)) {
        let fields: Vec<f64> = raw.iter().map(|&b| f64::from_bits(b)).filter(|x| !x.is_nan()).collect();
        let s = State {
            time: fields.first().copied().unwrap_or(0.0),
            step: raw[0],
            fields: fields.clone(),
            particles: fields.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            limiter: fields.last().map(|&f| Limiter::Burn { fraction: f }),
            named: BTreeMap::new(),
        };
        let bytes = checkpoint::encode(1, &s).unwrap();
        let back: State = checkpoint::decode(std::path::Path::new("mem"), &bytes, 1).unwrap();
        prop_assert_eq!(bits(&back), bits(&s));
    }
}
