//! A solid of vanishing volume fraction counts as none in the drag stage.
//!
//! Found in the violent phase (`hotspot-2pct` at 1151 K with
//! `solid_pressure_gradient: faces`, 11.1 ms): a gas-only cell next to a particle sitting at
//! the far edge of its own cell receives a tail of that particle's shape functions, θs ~ 1e-11.
//! Its cell solid velocity is gathered from nodes of almost no mass, whose stress
//! accelerations f_n/m_n are unbounded; taken as a real solid it moved at ~1e9 m/s, and the
//! drag heating Δt D |ug − us|² of that slip heated the cell's gas from 2600 K to 1.6e6 K
//! within 1e-11 s.
//!
//! Set-up: a 5 × 5 box of gas at 50.33 MPa and 1000 K (above 453 K: the drag law's Wen–Yu
//! branch, whose Kgs grows with the slip), no reaction, walls. One particle of a tenth of a
//! cell's solid mass, at 1000 K, with a deviatoric stress of 1 MPa, sits 3e-5 of a cell from
//! the right edge of cell (2, 2), so that cell (1, 2) gets a smooth solid fraction of
//! 0.1 · ¼ · 3e-5 = 7.5e-7 (below `VANISHING_FRACTION`); the gas fills what the smooth solid
//! leaves of each cell. Three steps of 1e-8 s: the gas of (1, 2), which has no heat source,
//! must keep its temperature to 1 K; with the tail taken as a solid it does not.
//!
//! Not covered: with 5 MPa and the particle 1e-6 of a cell from the edge the third step fails
//! even with the rule (the strain rate the particle takes from nodes of almost no mass is
//! unbounded; docs/numerics.md, "Vanishing phases").

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_pic::Particles;
use ignis_solver::{GasState, Model, Params, ReactionModel, SolidStress, VANISHING_FRACTION};

const P: f64 = 50.33e6;
const T: f64 = 1000.0;

#[test]
fn a_shape_function_tail_of_solid_does_not_heat_the_gas() {
    tail_keeps_its_gas_temperature(1e6, 3e-5, SolidStress::Explicit);
}

/// The set-up above with deviatoric stress `tau` (Pa) and the stress treatment `stress`:
/// three steps, the gas of the tail cell within 1 K of its start.
fn tail_keeps_its_gas_temperature(tau: f64, edge: f64, stress: SolidStress) {
    let m = material();
    let n = 5;
    let h = 1e-3;
    let grid = Grid::new(n, n, n as f64 * h, n as f64 * h, [0.0, 0.0]).unwrap();
    let b = Boundaries::all(BoundaryCondition::Wall);
    let rho_s = m.solid_density(P, T);
    let v = grid.cell_volume();
    let mass = 0.1 * rho_s * v;
    let particles = || {
        let mut p = Particles::with_capacity(1);
        p.push(
            [3.0 * h - edge * h, 2.5 * h],
            [0.0, 0.0],
            mass,
            mass / rho_s,
            T,
        );
        p.tau_xx_mut()[0] = tau;
        p.tau_yy_mut()[0] = -tau;
        p
    };
    let params = Params {
        reaction: ReactionModel::Inert,
        solid_stress: stress,
        ..Params::default()
    };
    let gas0 = GasState::uniform(&grid, &m, 1.0, P, T, [0.0; 2]);
    // The gas fills what the smooth solid leaves of each cell (read from a first model).
    let probe = Model::new(grid, b.clone(), m, params, gas0.clone(), particles()).unwrap();
    let mut gas = gas0;
    for c in 0..grid.n_cells() {
        let theta_s = probe.cells().solid_mass[c] / (rho_s * v);
        gas.mass[c] = m.gas_density(P, T) * (1.0 - theta_s) * v;
    }
    let mut model = Model::new(grid, b, m, params, gas, particles()).unwrap();
    let tail = grid.cell(1, 2);
    let theta_s = model.cells().solid_mass[tail] / (rho_s * v);
    assert!(
        theta_s > 0.0 && theta_s < VANISHING_FRACTION,
        "set-up: cell (1, 2) should hold a vanishing smooth solid, θs = {theta_s:e}"
    );
    let tg0 = model.gas().temperature[tail];
    for _ in 0..3 {
        model.step(1e-8).unwrap();
    }
    let tg1 = model.gas().temperature[tail];
    assert!(
        (tg1 - tg0).abs() < 1.0,
        "the gas of the cell with a vanishing solid went from {tg0} K to {tg1} K"
    );
}
