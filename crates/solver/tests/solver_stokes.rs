//! Stokes' first problem: gas at rest above a wall that starts sliding at speed U.
//! Exact: u(y, t) = U erfc(y / (2 √(ν t))), ν = μg/ρg.

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, GasWallCondition, Grid, Phase};
use ignis_laws::special::erfc;
use ignis_solver::{GasState, Params};

#[test]
fn sliding_wall_profile_is_erfc() {
    let m = material();
    let (p, t, u_wall) = (1e5, 300.0, 6.0);
    let (ny, h) = (100, 5e-3);
    let grid = Grid::new(1, ny, h / ny as f64, h, [0.0, 0.0]).unwrap();
    let mut b = Boundaries::all(BoundaryCondition::Wall);
    b.bottom = BoundaryCondition::MovingWall {
        velocity: u_wall,
        phase: Phase::Gas,
        until: None,
        // Pure gas: the viscous layer is resolved, the wall velocity is the face's.
        gas_condition: GasWallCondition::Face,
    };
    let gas = GasState::uniform(&grid, &m, 1.0, p, t, [0.0, 0.0]);
    let mut model = gas_model(grid, b, m, Params::default(), gas);
    let nu = m.mu_gas / m.gas_density(p, t);
    let t_end = 0.01;
    let dy = grid.dy();
    let steps = (t_end / (0.1 * dy * dy / nu)).ceil() as usize;
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        model.step(dt).unwrap();
    }
    let mut worst = 0.0f64;
    for j in 0..ny {
        let y = grid.cell_center(j)[1];
        let exact = u_wall * erfc(y / (2.0 * (nu * t_end).sqrt()));
        worst = worst.max((model.gas().velocity_x[j] - exact).abs());
    }
    eprintln!(
        "Stokes: max |u − U erfc| = {:.3e} U ({steps} steps)",
        worst / u_wall
    );
    // About twice the measured error (1.9e-4 U).
    assert!(worst <= 4e-4 * u_wall, "max error {} of U", worst / u_wall);
}
