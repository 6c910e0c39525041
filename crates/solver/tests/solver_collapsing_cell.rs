//! A cell whose pressure collapses or recovers by orders of magnitude in a step.
//!
//! 1. `a_collapsing_cell_does_not_stall_the_outer_iterations`: the outer (Newton)
//!    iterations keep the pressure positive cell by cell, so that one cell whose pressure
//!    must fall by many orders of magnitude does not hold back the others. In the 42 × 42
//!    hot-spot runs a compacted corner cell needed an ordinary Newton step while, elsewhere,
//!    near-vacuum cells had to drop their pressure from ~1e5 Pa to ~1 Pa. The linearised
//!    step in p overshoots below zero there; the common damping factor used before (no
//!    cell may lose more than half its pressure) then scaled *every* cell's update by ~2⁻ᵏ
//!    in the k-th iteration, the corner cell never converged within
//!    `max_outer_iterations` (30) at any Δt, and the run FAILED just before its verdict.
//!    (This test fails with that rule: residual 0.92 after 30 iterations.)
//! 2. `a_filling_near_vacuum_cell_does_not_cut_the_time_step`: the pressure-change limit
//!    of Δt measures a change against at least `pressure_change_floor` (1e-3) of the
//!    highest pressure.
//!
//! Set-up of 1: a closed gas-only box of 3 × 3 cells at 50.33 MPa, 300 K, stepped once
//! with a Δt of 1e-5 of a cell's acoustic time, so that the cells barely exchange mass
//! (~(Δt c/h)² = 1e-10 of it). A heat source doubles the gas's sensible heat in one
//! corner; a sink takes all but ε = 1e-12 of it from the opposite corner. The pressure
//! iterations must bring the cold corner's pressure down by ~10 orders of magnitude (to
//! where the mass pushed in from its neighbours fills it), while the hot corner needs an
//! ordinary Newton step to p'/p0 = 2 (constant-volume heating; exact up to the ~1e-10
//! exchanged). Not checked: the cold corner's end state beyond p > 0 — a step that removes
//! all of a cell's heat is far outside what the Δt rules allow, and the cell-local exchange
//! (at the start pressure) followed by the pressure work is only first-order accurate in
//! such a change.

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_solver::{GasState, Params, ReactionModel};

#[test]
fn a_collapsing_cell_does_not_stall_the_outer_iterations() {
    let m = material();
    let n = 3;
    let h = 1e-3;
    let grid = Grid::new(n, n, n as f64 * h, n as f64 * h, [0.0, 0.0]).unwrap();
    let (p0, t0) = (50.33e6, 300.0);
    let params = Params {
        reaction: ReactionModel::Inert,
        ..Params::default()
    };
    let max_iterations = params.max_outer_iterations;
    let gas = GasState::uniform(&grid, &m, 1.0, p0, t0, [0.0, 0.0]);
    let mut model = gas_model(
        grid,
        Boundaries::all(BoundaryCondition::Wall),
        m,
        params,
        gas,
    );
    let r_gas = 1.0 / m.eos_bg;
    let gamma = m.cp_gas / (m.cp_gas - r_gas);
    let c0 = (gamma * r_gas * t0).sqrt();
    let dt = 1e-5 * h / c0;
    let rho = m.gas_density(p0, t0);
    let eps = 1e-12;
    let (cold, hot) = (grid.cell(0, 0), grid.cell(n - 1, n - 1));
    // Sensible heat ρ Cpg T per m³ (J/m³), all but ε of it removed / all of it added.
    let heat = rho * m.cp_gas * t0;
    let mut q = vec![0.0; grid.n_cells()];
    q[cold] = -(1.0 - eps) * heat / dt;
    q[hot] = heat / gamma / dt; // ρ Cv T0: doubles T at constant volume
    model.set_heat_sources(&vec![0.0; grid.n_cells()], &q);
    let info = model
        .step(dt)
        .unwrap_or_else(|e| panic!("the step did not converge: {e}"));
    let p = model.pressure();
    eprintln!(
        "{} outer iterations; p'/p0: cold {:.4e}, hot {:.9}",
        info.outer_iterations,
        p[cold] / p0,
        p[hot] / p0,
    );
    assert!(info.outer_iterations < max_iterations);
    // The hot corner: constant-volume heating doubles T and p.
    assert!(
        (p[hot] / p0 - 2.0).abs() < 1e-6,
        "hot corner p'/p0 = {}",
        p[hot] / p0
    );
    // The cold corner really needed more than 30 halvings (else this test would not
    // exercise the failure), and stayed positive.
    assert!(
        p[cold] > 0.0 && p[cold] / p0 < 0.5f64.powi(max_iterations as i32),
        "cold corner p'/p0 = {}",
        p[cold] / p0
    );
}

/// Steps a closed gas-only row of 5 cells at 50.33 MPa, 300 K whose middle cell starts
/// at `ratio` of that pressure (the same temperature, so ratio of the density too), once
/// with Δt = 1e-5 of a cell's acoustic time; returns the Δt the step recommends, the rule
/// that set it and the middle cell's relative pressure rise.
fn near_vacuum_step(ratio: f64, floor: f64) -> (f64, ignis_solver::DtLimit, f64) {
    let m = material();
    let n = 5;
    let h = 1e-3;
    let grid = Grid::new(n, 1, n as f64 * h, h, [0.0, 0.0]).unwrap();
    let (p0, t0) = (50.33e6, 300.0);
    let params = Params {
        reaction: ReactionModel::Inert,
        // The temperature rule off: the rule under test is the pressure-change one.
        max_temperature_change: 1e6,
        pressure_change_floor: floor,
        ..Params::default()
    };
    let mut gas = GasState::uniform(&grid, &m, 1.0, p0, t0, [0.0, 0.0]);
    let mid = grid.cell(2, 0);
    gas.pressure[mid] *= ratio;
    gas.mass[mid] *= ratio;
    let mut model = gas_model(
        grid,
        Boundaries::all(BoundaryCondition::Wall),
        m,
        params,
        gas,
    );
    let c0 = (m.cp_gas / (m.cp_gas - 1.0 / m.eos_bg) * t0 / m.eos_bg).sqrt();
    let dt = 1e-5 * h / c0;
    let info = model.step(dt).unwrap_or_else(|e| panic!("{e}"));
    let rise = model.pressure()[mid] / (ratio * p0) - 1.0;
    (info.dt_next / dt, info.limit, rise)
}

/// A near-vacuum cell beside gas at 50 MPa fills: in a step its pressure rises by a large
/// factor while staying far below every other pressure. With the default
/// `pressure_change_floor` (1e-3 of the highest pressure) that change is measured against
/// 50 kPa and does not cut Δt; with the floor at 0 (the purely relative rule used before)
/// the same step cuts the next Δt by its relative rise — what collapsed Δt to ~1e-15 s in
/// a cavity of the 42 × 42 hot-spot runs (6.4 MPa → 0.05 Pa → 770 Pa in two steps).
#[test]
fn a_filling_near_vacuum_cell_does_not_cut_the_time_step() {
    let ratio = 1e-6;
    let (grow, limit, rise) = near_vacuum_step(ratio, 1e-3);
    eprintln!("floor 1e-3: Δt_next/Δt = {grow}, {limit:?}, pressure rise ×{rise:.3e}");
    // The test needs a rise far above the allowed 0.2 (relative) ...
    assert!(rise > 10.0, "rise {rise}");
    // ... to a pressure that is still small against 1e-3 of 50 MPa: Δt may grow.
    assert!(ratio * (1.0 + rise) < 0.2e-3, "rise {rise}");
    let p = Params::default();
    assert!(
        (grow - p.max_dt_growth).abs() < 1e-12,
        "Δt_next/Δt = {grow} ({limit:?})"
    );
    let (grow0, limit0, rise0) = near_vacuum_step(ratio, 0.0);
    eprintln!("floor 0: Δt_next/Δt = {grow0}, {limit0:?}");
    assert_eq!(rise0, rise, "the floor only changes the recommendation");
    assert_eq!(limit0, ignis_solver::DtLimit::PressureChange);
    assert!(
        (grow0 - p.max_pressure_change / rise).abs() < 1e-9 * grow0,
        "Δt_next/Δt = {grow0}, expected {}",
        p.max_pressure_change / rise
    );
}
