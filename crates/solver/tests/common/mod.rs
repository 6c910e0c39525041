//! Shared set-up helpers of the solver verification tests.
#![allow(dead_code)]

use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::{Material, PBX9501};
use ignis_pic::{CellSeed, Particles};
use ignis_solver::{GasState, Model, Params};

/// PBX 9501 defaults.
pub fn material() -> Material {
    PBX9501
}

/// Pressure boundaries at `p`, `t` on all sides.
pub fn pressure_box(p: f64, t: f64) -> Boundaries {
    Boundaries::all(BoundaryCondition::Pressure {
        pressure: p,
        temperature: t,
    })
}

/// A gas-only model.
pub fn gas_model(grid: Grid, b: Boundaries, m: Material, params: Params, gas: GasState) -> Model {
    Model::new(grid, b, m, params, gas, Particles::default()).expect("valid set-up")
}

/// A two-phase model: solid fraction `theta_s` in every cell with `per_dir²` particles,
/// gas filling the rest, at `p`, `t`, velocities `us`, `ug`.
#[allow(clippy::too_many_arguments)]
pub fn mixture_model(
    grid: Grid,
    b: Boundaries,
    m: Material,
    params: Params,
    theta_s: f64,
    p: f64,
    t: f64,
    us: [f64; 2],
    ug: [f64; 2],
    per_dir: usize,
) -> Model {
    let rho_s = m.solid_density(p, t);
    let particles = Particles::seed(&grid, per_dir, |_| {
        Some(CellSeed {
            density: rho_s,
            solid_fraction: theta_s,
            temperature: t,
            velocity: us,
        })
    })
    .expect("seed");
    let gas = GasState::uniform(&grid, &m, 1.0 - theta_s, p, t, ug);
    Model::new(grid, b, m, params, gas, particles).expect("valid set-up")
}

/// Particles filling the fraction `theta_s` of every cell (`per_dir²` per cell) at
/// the solid density of `p`, `t`, moving at `us`.
pub fn seed_particles(
    grid: &Grid,
    m: &Material,
    theta_s: f64,
    p: f64,
    t: f64,
    us: [f64; 2],
    per_dir: usize,
) -> Particles {
    let rho_s = m.solid_density(p, t);
    Particles::seed(grid, per_dir, |_| {
        Some(CellSeed {
            density: rho_s,
            solid_fraction: theta_s,
            temperature: t,
            velocity: us,
        })
    })
    .expect("seed")
}

/// Largest relative deviation of `v` from `want`.
pub fn max_rel_dev(v: &[f64], want: f64) -> f64 {
    v.iter()
        .map(|x| ((x - want) / want).abs())
        .fold(0.0, f64::max)
}
