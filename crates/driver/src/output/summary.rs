//! `summary.json`: the result of a run, with exactly the keys of docs/output.md.
//!
//! A finished run (exit 0) writes exactly the twenty keys of [`SUMMARY_KEYS`]. A run that ends
//! in a numerical failure (exit 3) writes the same twenty keys, describing the state reached
//! (`stopped_early: true`, `t_end_s` = time of failure, `verdict` = the verdict of the state
//! reached: `GO` is final because ignition cannot be undone, `NO_GO` only means "not ignited
//! before the failure"), plus one more key, `failure`, an object with the diagnostic
//! ([`Failure`]). Scripts therefore tell a failed run from a finished one by the exit code or
//! by the presence of `failure`; scripts that only read the twenty keys keep working.
//!
//! JSON has no NaN or infinity: a non-finite number among the twenty keys is written as
//! `null` (serde_json's behaviour); [`Failure::value`] is written as a string in that case
//! (`"NaN"`, `"inf"`, `"-inf"`), because a NaN is the typical failure.
//!
//! The file is written atomically ([`super::atomic_write`]).

use std::path::Path;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The keys of `summary.json` of a finished run, in file order (stable interface).
pub const SUMMARY_KEYS: [&str; 20] = [
    "verdict",
    "t_end_s",
    "stopped_early",
    "ignition_time_s",
    "burnout_time_s",
    "solid_mass_initial_kg_per_m",
    "solid_mass_final_kg_per_m",
    "gas_mass_initial_kg_per_m",
    "gas_mass_final_kg_per_m",
    "gas_mass_outflow_kg_per_m",
    "mass_balance_error",
    "max_gas_temperature_k",
    "max_solid_temperature_k",
    "max_pressure_pa",
    "max_pressure_cell",
    "max_pressure_time_s",
    "wave_speed_m_per_s",
    "steps",
    "wall_time_s",
    "case_sha256",
];

/// Fraction of the initial solid consumed by the reaction at which a run has burnt out
/// (`burnout_time_s`): a run past GO stops there with `verdict.stop_on_burnout`.
pub const BURNOUT_CONSUMED: f64 = 0.99;

/// Consumed fractions of the initial solid between which the apparent wave speed is
/// measured (`wave_speed_m_per_s`): after GO (2 % consumed by default) and before a front
/// from a centred or side hot spot reaches the sides of a square domain.
pub const WAVE_WINDOW: (f64, f64) = (0.05, 0.35);

/// The extra key present only after a numerical failure.
pub const FAILURE_KEY: &str = "failure";

/// GO / NO GO.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Verdict {
    /// The hot spot ignited the explosive.
    #[serde(rename = "GO")]
    Go,
    /// No ignition.
    #[serde(rename = "NO_GO")]
    NoGo,
}

/// Contents of `summary.json` (SI units; masses per unit depth of the plane-strain domain).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// GO or NO_GO.
    pub verdict: Verdict,
    /// Simulated time at which the run ended, s.
    pub t_end_s: f64,
    /// Whether the run ended before the case's end time (verdict settled, burn-out, or
    /// failure).
    pub stopped_early: bool,
    /// Time at which the GO criterion was met, s (`null` for NO_GO).
    pub ignition_time_s: Option<f64>,
    /// Time at which the reaction had consumed [`BURNOUT_CONSUMED`] of the initial solid,
    /// s (`null` if not reached); a run past GO stops there with `verdict.stop_on_burnout`.
    #[serde(default)]
    pub burnout_time_s: Option<f64>,
    /// Initial solid mass, kg m-1.
    pub solid_mass_initial_kg_per_m: f64,
    /// Final solid mass, kg m-1.
    pub solid_mass_final_kg_per_m: f64,
    /// Initial gas mass, kg m-1.
    pub gas_mass_initial_kg_per_m: f64,
    /// Final gas mass, kg m-1.
    pub gas_mass_final_kg_per_m: f64,
    /// Cumulative gas mass that left the domain, kg m-1.
    pub gas_mass_outflow_kg_per_m: f64,
    /// Relative mass balance error, |(initial − final − outflow)| / initial total.
    pub mass_balance_error: f64,
    /// Maximum gas temperature over the run, K.
    pub max_gas_temperature_k: f64,
    /// Maximum solid temperature over the run, K.
    pub max_solid_temperature_k: f64,
    /// Largest cell pressure over the run, Pa (`null` in a summary written before it was
    /// kept).
    #[serde(default)]
    pub max_pressure_pa: Option<f64>,
    /// Cell `[i, j]` of that pressure.
    #[serde(default)]
    pub max_pressure_cell: Option<[usize; 2]>,
    /// Time of that pressure, s.
    #[serde(default)]
    pub max_pressure_time_s: Option<f64>,
    /// Apparent combustion-wave speed, m/s: the growth rate of the radius of the burnt
    /// region, taken as a disc (or the half or quarter disc of a hot spot on a side or in
    /// a corner) of the consumed solid's initial area, between the times at which
    /// [`WAVE_WINDOW`]`.0` and `.1` of the solid were consumed (docs/output.md); `null`
    /// when those were not both reached or the case has not exactly one hot spot.
    #[serde(default)]
    pub wave_speed_m_per_s: Option<f64>,
    /// Number of accepted time steps.
    pub steps: u64,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
    /// SHA-256 (hex) of the case text after overrides.
    pub case_sha256: String,
    /// Present only when the run ended in a numerical failure (exit 3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<Failure>,
}

/// Diagnostic of a numerical failure that step rejection could not cure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Failure {
    /// Simulated time of the failure, s.
    pub time_s: f64,
    /// Index of the step that failed (accepted steps before it).
    pub step: u64,
    /// Cell `[i, j]` where the failure was detected, if local.
    pub cell: Option<[usize; 2]>,
    /// Name of the offending quantity (e.g. `pressure`, `theta_g`).
    pub quantity: String,
    /// Its value (a string `"NaN"`, `"inf"`, `"-inf"` in JSON when not finite).
    #[serde(serialize_with = "ser_any_f64", deserialize_with = "de_any_f64")]
    pub value: f64,
    /// Human-readable explanation (what was tried, e.g. the smallest Δt).
    pub message: String,
}

fn ser_any_f64<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else if v.is_nan() {
        s.serialize_str("NaN")
    } else if *v > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

fn de_any_f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum NumOrText {
        Num(f64),
        Text(String),
    }
    match NumOrText::deserialize(d)? {
        NumOrText::Num(v) => Ok(v),
        NumOrText::Text(t) => match t.as_str() {
            "NaN" => Ok(f64::NAN),
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            other => Err(serde::de::Error::custom(format!(
                "expected a number, \"NaN\", \"inf\" or \"-inf\", found \"{other}\""
            ))),
        },
    }
}

/// Errors writing or reading `summary.json`.
#[derive(Debug, thiserror::Error)]
pub enum SummaryError {
    /// Operating-system I/O error.
    #[error("{path}: {source}")]
    Io {
        /// File concerned.
        path: std::path::PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// JSON encoding or decoding error.
    #[error("{path}: {source}")]
    Json {
        /// File concerned.
        path: std::path::PathBuf,
        /// The error.
        source: serde_json::Error,
    },
}

impl Summary {
    /// Pretty JSON text of the summary (with a trailing newline).
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        let mut s = serde_json::to_string_pretty(self)?;
        s.push('\n');
        Ok(s)
    }
}

/// Writes `summary` to `path` atomically (temporary file + rename).
pub fn write_summary(path: &Path, summary: &Summary) -> Result<(), SummaryError> {
    let text = summary.to_json().map_err(|source| SummaryError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    super::atomic_write(path, text.as_bytes()).map_err(|source| SummaryError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads a `summary.json` file.
pub fn read_summary(path: &Path) -> Result<Summary, SummaryError> {
    let text = std::fs::read_to_string(path).map_err(|source| SummaryError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|source| SummaryError::Json {
        path: path.to_path_buf(),
        source,
    })
}
