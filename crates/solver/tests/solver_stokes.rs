//! Stokes' first problem: gas at rest above a wall that starts sliding at speed U.
//! Exact: u(y, t) = U erfc(y / (2 √(ν t))), ν = μg/ρg.

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, GasWallCondition, Grid, Phase};
use ignis_solver::{GasState, Params};

/// Complementary error function: the Maclaurin series of erf for x < 2, the
/// continued fraction erfc(x) = e^{−x²}/√π · 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + …))))
/// beyond (evaluated bottom-up, 200 levels); both better than 1e-14 relative here.
fn erfc(x: f64) -> f64 {
    let sqrt_pi = std::f64::consts::PI.sqrt();
    if x < 2.0 {
        let mut term = x;
        let mut sum = x;
        let x2 = x * x;
        for n in 1..200 {
            term *= -x2 / n as f64;
            let add = term / (2 * n + 1) as f64;
            sum += add;
            if add.abs() < 1e-17 * sum.abs() {
                break;
            }
        }
        1.0 - 2.0 / sqrt_pi * sum
    } else {
        let mut k = x;
        for n in (1..200).rev() {
            k = x + (n as f64 / 2.0) / k;
        }
        (-x * x).exp() / sqrt_pi / k
    }
}

#[test]
fn erfc_reference_values() {
    // Tabulated: erfc(0.5) = 0.4795001221869535, erfc(1) = 0.15729920705028513,
    // erfc(3.5) = 7.430983723414128e-7.
    assert!((erfc(0.5) - 0.4795001221869535).abs() < 1e-14);
    assert!((erfc(1.0) - 0.15729920705028513).abs() < 1e-14);
    assert!((erfc(3.5) / 7.430983723414128e-7 - 1.0).abs() < 1e-6);
}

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
