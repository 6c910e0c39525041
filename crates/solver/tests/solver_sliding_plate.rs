//! The sliding-plate set-up of MODEL.md §8.2 on the paper's grid: adiabatic walls, the
//! bottom a plate moving the gas at 6 m/s, reduced coupling (factor 0.1) in the first
//! cell layer, with and without a heated cell next to the plate. A closed box: mass and
//! energy budgets must close to round-off; without heating, the plate must drag the gas
//! of the first layer along +x, more than the second layer.

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid, Phase, ReducedCoupling, Side};
use ignis_solver::Params;

fn run(heated: bool) -> ignis_solver::Model {
    let m = material();
    let n = 21;
    let grid = Grid::new(n, n, 0.0254, 0.0254, [0.0, 0.0]).unwrap();
    let (p, t) = (50.33e6, 300.0);
    let mut b = Boundaries::all(BoundaryCondition::Wall);
    b.bottom = BoundaryCondition::MovingWall {
        velocity: 6.0,
        phase: Phase::Gas,
        until: Some(0.01),
    };
    b.reduced_coupling.push(ReducedCoupling {
        side: Side::Bottom,
        layers: 1,
        factor: 0.1,
    });
    let mut model = mixture_model(
        grid,
        b,
        m,
        Params::default(),
        0.95,
        p,
        t,
        [0.0; 2],
        [0.0; 2],
        2,
    );
    let mut q = vec![0.0; grid.n_cells()];
    if heated {
        q[grid.cell(n / 2, 0)] = 5e12;
    }
    model.set_heat_sources(&q, &q);
    let b0 = model.budgets();
    let mut dt: f64 = 1e-8;
    for _ in 0..300 {
        dt = model.step(dt).unwrap().dt_next;
    }
    let b1 = model.budgets();
    let total0 = b0.solid_mass + b0.gas_mass;
    let mass_err = (b1.solid_mass + b1.gas_mass - total0).abs() / total0;
    let energy_err = b1.energy_imbalance().abs() / b0.enthalpy;
    eprintln!(
        "sliding plate: t = {:.3e} s, mass {mass_err:.1e}, energy {energy_err:.1e}",
        model.time()
    );
    // Closed box: no outflow, budgets to round-off (1e-12 relative).
    assert_eq!(b1.gas_outflow, 0.0);
    assert!(mass_err <= 1e-12, "mass {mass_err:e}");
    assert!(energy_err <= 1e-12, "energy {energy_err:e}");
    model
}

#[test]
fn sliding_plate_with_hot_spot_closes_its_budgets() {
    run(true);
}

#[test]
fn sliding_plate_drags_the_first_layer() {
    let model = run(false);
    let grid = *model.grid();
    for i in 0..grid.nx() {
        let u0 = model.gas().velocity_x[grid.cell(i, 0)];
        let u1 = model.gas().velocity_x[grid.cell(i, 1)];
        assert!(
            u0 > 0.0 && u0 > u1,
            "column {i}: first layer {u0} m/s, second {u1} m/s"
        );
    }
}
