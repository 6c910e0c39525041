//! Decision A14: what a constant-pressure side does to the solid. A mixture moving
//! towards the right-hand pressure side at 20 m/s for 0.2 ms (4 mm, more than the cells
//! next to the side): with `confined` (the default) no solid crosses the side — the solid
//! mass is conserved to round-off and `solid_outflow` stays exactly 0, while the gas still
//! crosses the sides; with `free` the particles that cross are removed and booked as outflow, and the
//! solid budget closes.

mod common;

use common::*;
use ignis_grid::{BoundaryCondition, Grid, SolidAtPressureSides};
use ignis_solver::{Params, ReactionModel};

fn run(solid: SolidAtPressureSides) -> ignis_solver::Budgets {
    let m = material();
    let (p, t) = (1e6, 300.0);
    let grid = Grid::new(20, 1, 20e-3, 1e-3, [0.0, 0.0]).unwrap();
    let mut b = pressure_box(p, t);
    b.bottom = BoundaryCondition::Wall;
    b.top = BoundaryCondition::Wall;
    b.solid_at_pressure_sides = solid;
    let params = Params {
        reaction: ReactionModel::Inert,
        ..Params::default()
    };
    let mut model = mixture_model(grid, b, m, params, 0.5, p, t, [20.0, 0.0], [20.0, 0.0], 2);
    let solid0 = model.budgets().solid_mass;
    // The run loop of the driver: a rejected step is retried with half the Δt.
    let mut dt: f64 = 1e-8;
    let mut retries = 0;
    while model.time() < 2e-4 {
        match model.step(dt.min(2e-4 - model.time())) {
            Ok(info) => dt = info.dt_next,
            Err(e) => {
                retries += 1;
                assert!(retries <= 20, "{solid:?}: {e}");
                dt *= 0.5;
            }
        }
    }
    let b1 = model.budgets();
    // The solid budget closes in both cases: in the domain plus what left.
    let err = (b1.solid_mass + b1.solid_outflow - solid0).abs() / solid0;
    assert!(err <= 1e-12, "{solid:?}: solid budget error {err:e}");
    b1
}

#[test]
fn a_confined_solid_stays_and_a_free_solid_leaves() {
    let confined = run(SolidAtPressureSides::Confined);
    assert_eq!(
        confined.solid_outflow, 0.0,
        "solid crossed a confining side"
    );
    // The gas still crosses the pressure sides (here net inflow: it fills the pores the
    // solid opens behind it at the left side).
    assert!(
        confined.gas_outflow.abs() > 0.0,
        "no gas crossed the pressure sides"
    );
    let free = run(SolidAtPressureSides::Free);
    assert!(
        free.solid_outflow > 0.01 * free.solid_mass,
        "free side kept the solid: outflow {:e}",
        free.solid_outflow
    );
    eprintln!(
        "A14: solid outflow confined {:e}, free {:e} kg/m; gas outflow confined {:e} kg/m",
        confined.solid_outflow, free.solid_outflow, confined.gas_outflow
    );
}

#[test]
fn the_default_is_confined() {
    assert_eq!(
        SolidAtPressureSides::default(),
        SolidAtPressureSides::Confined
    );
    assert_eq!(
        pressure_box(1e6, 300.0).solid_at_pressure_sides,
        SolidAtPressureSides::Confined
    );
}
