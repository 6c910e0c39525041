//! Physics laws of the ignis model (docs/equations.md §2–5, §7): equations of state,
//! drag, heat exchange and reaction, as pure functions of plain `f64` state on `Copy`
//! parameter structs. No grid, no linear algebra, no I/O.
//!
//! Everything hangs off one parameter set, [`Material`] (default: PBX 9501, [`PBX9501`]),
//! as cheap `#[inline]` methods meant to be called per cell and per time step:
//!
//! | law | paper | methods |
//! |---|---|---|
//! | solid EOS | (11) | [`Material::solid_density`], `_dp`, `_dt`, [`Material::solid_longitudinal_wave_speed`] |
//! | gas EOS | (12) | [`Material::gas_density`], `_dp`, `_dt` |
//! | enthalpy ↔ T | (10) | [`Material::solid_enthalpy`], [`Material::solid_temperature`], gas likewise |
//! | drag | (17) | [`Material::drag_coefficient`], [`Material::drag_regime`], [`Material::particle_reynolds`] |
//! | heat exchange | (18) | [`Material::nusselt`], [`Material::heat_exchange_coefficient`] |
//! | reaction | (2), (13)–(16) | [`Material::arrhenius_rate`], [`Material::phi`], [`Material::reaction_rate`], [`Material::reaction_rates`] |
//! | exchange terms | (1), (4)–(9), A12 | [`exchange`] |
//! | everything at one state | — | [`Material::evaluate`] → [`Evaluation`] |
//!
//! The regime of (17) and (18) is selected by one temperature, chosen by
//! [`Material::regime_temperature`] (decision A3: the solid temperature by default).
//! Decisions A2–A7 and A12 are documented in `docs/model.md`.
//!
//! Domain: temperatures and pressure > 0, θg in (0, 1). Outside it the laws do not panic
//! but may return infinities or NaN; [`State::validate`] and [`Material::validate`] check
//! untrusted input.

pub mod drag;
mod enthalpy;
mod eos;
mod error;
mod evaluate;
pub mod exchange;
pub mod heat;
mod material;
pub mod reaction;
pub mod special;

pub use drag::DragRegime;
pub use error::LawError;
pub use evaluate::{Evaluation, State};
pub use heat::NusseltRegime;
pub use material::{Material, PhiNormalization, RegimeTemperature, PBX9501};
pub use reaction::ReactionRates;
