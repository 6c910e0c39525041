//! The coupled two-phase time step of ignis (docs/numerics.md "The coupled time step"):
//! an MPM-ICE scheme with cell-centred pressure, gas mass, enthalpy and velocity, the
//! solid on ignis-pic material points, an implicit pressure–velocity solve on faer
//! sparse matrices, implicit drag, stiff cell-local exchange and reaction, and
//! time-step control.
//!
//! | item | what |
//! |---|---|
//! | [`Model`] | state + work space; [`Model::step`] advances one coupled step |
//! | [`Params`] | numerical parameters (serde, documented defaults) |
//! | [`StepInfo`], [`StepError`], [`DtLimit`] | step outcome, rejected steps, Δt reason |
//! | [`GasState`], [`Checkpoint`], [`Budgets`], [`CellView`] | state, restart, conservation, output fields |
//! | [`pressure`] | the SPD 5-point pressure system (faer Cholesky / CG) |
//! | [`exchange`] | cell-local implicit heat exchange + reaction integrator |
//!
//! The discrete scheme is written up in docs/numerics.md, "The coupled time step
//! (ignis-solver)".

mod anderson;
pub mod exchange;
mod model;
mod params;
pub mod pressure;
mod solid;
mod solid_momentum;

pub use model::{Budgets, CellView, Checkpoint, GasState, Model, VANISHING_FRACTION};
pub use params::{
    Advection, ContactStress, DtLimit, ExchangeSlip, Params, PressureForceSplit, Quantity,
    ReactionModel, SetupError, SolidCellView, SolidPressureGradient, SolidStress, StageSeconds,
    StepError, StepInfo,
};
pub use pressure::LinearSolver;
