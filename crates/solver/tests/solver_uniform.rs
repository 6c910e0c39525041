//! Uniform-state preservation with pressure boundaries, and the Galilean check.

mod common;

use common::*;
use ignis_grid::Grid;
use ignis_solver::{GasState, Params};

#[test]
fn gas_only_uniform_state_stays_uniform() {
    let m = material();
    let grid = Grid::new(8, 6, 0.01, 0.0075, [0.0, 0.0]).unwrap();
    let (p, t) = (50.33e6, 300.0);
    let gas = GasState::uniform(&grid, &m, 1.0, p, t, [0.0, 0.0]);
    let mut model = gas_model(grid, pressure_box(p, t), m, Params::default(), gas);
    for _ in 0..1000 {
        model.step(1e-7).unwrap();
    }
    // 1e-12 relative (issue 4): the exact solution is the initial state.
    assert!(
        max_rel_dev(model.pressure(), p) < 1e-12,
        "{:e}",
        max_rel_dev(model.pressure(), p)
    );
    assert!(max_rel_dev(model.gas_temperature(), t) < 1e-12);
    let rho = m.gas_density(p, t);
    assert!(max_rel_dev(&model.cells().density_gas, rho) < 1e-12);
    let umax = model
        .gas()
        .velocity_x
        .iter()
        .chain(&model.gas().velocity_y)
        .fold(0.0f64, |a, u| a.max(u.abs()));
    // Velocities: zero to round-off relative to the sound speed (~ 470 m/s).
    assert!(umax < 1e-12 * 470.0, "{umax:e}");
}

#[test]
fn mixture_uniform_state_stays_uniform() {
    let m = material();
    let grid = Grid::new(6, 6, 0.0072, 0.0072, [0.0, 0.0]).unwrap();
    let (p, t) = (50.33e6, 300.0);
    let mut model = mixture_model(
        grid,
        pressure_box(p, t),
        m,
        Params::default(),
        0.95,
        p,
        t,
        [0.0; 2],
        [0.0; 2],
        2,
    );
    for _ in 0..1000 {
        model.step(2e-8).unwrap();
    }
    assert!(
        max_rel_dev(model.pressure(), p) < 1e-12,
        "{:e}",
        max_rel_dev(model.pressure(), p)
    );
    assert!(max_rel_dev(model.gas_temperature(), t) < 1e-12);
    assert!(
        max_rel_dev(&model.cells().theta_g, 0.05) < 1e-12,
        "{:e}",
        max_rel_dev(&model.cells().theta_g, 0.05)
    );
}

#[test]
fn uniformly_translating_gas_stays_uniform() {
    // Galilean check: the same uniform state moving at (40, −25) m/s through pressure
    // boundaries (inflow at the state's own pressure and temperature).
    let m = material();
    let grid = Grid::new(8, 6, 0.01, 0.0075, [0.0, 0.0]).unwrap();
    let (p, t, u) = (1e6, 400.0, [40.0, -25.0]);
    let gas = GasState::uniform(&grid, &m, 1.0, p, t, u);
    let mut model = gas_model(grid, pressure_box(p, t), m, Params::default(), gas);
    // Advective CFL 0.2.
    let dt = 0.2 * grid.dx() / 47.2;
    for _ in 0..1000 {
        model.step(dt).unwrap();
    }
    assert!(
        max_rel_dev(model.pressure(), p) < 1e-12,
        "{:e}",
        max_rel_dev(model.pressure(), p)
    );
    assert!(max_rel_dev(model.gas_temperature(), t) < 1e-12);
    assert!(
        max_rel_dev(&model.gas().velocity_x, u[0]) < 1e-12,
        "{:e}",
        max_rel_dev(&model.gas().velocity_x, u[0])
    );
    assert!(max_rel_dev(&model.gas().velocity_y, u[1]) < 1e-12);
    // The mass that entered equals the mass that left: net outflow zero to round-off.
    let b = model.budgets();
    assert!(
        b.gas_outflow.abs() < 1e-12 * b.gas_mass,
        "{:e}",
        b.gas_outflow
    );
}
