//! Shared set-up helpers of the solver verification tests.
#![allow(dead_code)]

use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::{Material, PBX9501};
use ignis_pic::{CellSeed, Particles};
use ignis_solver::{GasState, Model, Params, ReactionModel};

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

// The fixed, inert Darcy bed (`darcy_bed`).
pub const DARCY_T: f64 = 290.0;
pub const DARCY_THETA_S: f64 = 0.5;
pub const DARCY_P_L: f64 = 1.1e6;
pub const DARCY_P_R: f64 = 1.0e6;
pub const DARCY_N: usize = 40;
pub const DARCY_L: f64 = 0.01;

/// The fixed, inert Darcy bed of `solver_darcy.rs` and `solver_face_velocity_memory.rs`:
/// `DARCY_N` × 1 cells over `DARCY_L`, solid fraction `DARCY_THETA_S`, pressure sides at
/// `DARCY_P_L` (left) and `DARCY_P_R` (right), walls top and bottom, at `DARCY_T` (290 K:
/// the cold regime of (17), Kgs independent of the slip). Returns the model with
/// `params` (solid fixed, inert), its Kgs and the exact Darcy mass flux
/// `G = θg Bg (pL² − pR²) / (2 T θs Kgs L)`.
pub fn darcy_bed(params: Params) -> (Model, f64, f64) {
    let (t, theta_s, p_l, p_r, n, l) = (
        DARCY_T,
        DARCY_THETA_S,
        DARCY_P_L,
        DARCY_P_R,
        DARCY_N,
        DARCY_L,
    );
    let m = material();
    let grid = Grid::new(n, 1, l, l / n as f64, [0.0, 0.0]).unwrap();
    let mut b = pressure_box(p_r, t);
    b.left = BoundaryCondition::Pressure {
        pressure: p_l,
        temperature: t,
    };
    b.bottom = BoundaryCondition::Wall;
    b.top = BoundaryCondition::Wall;
    let params = Params {
        solid_fixed: true,
        reaction: ReactionModel::Inert,
        ..params
    };
    let model = mixture_model(grid, b, m, params, theta_s, p_r, t, [0.0; 2], [0.0; 2], 2);
    let kgs = m.drag_coefficient(t, 1.0 - theta_s, 1.0, 0.0);
    let g_exact =
        (1.0 - theta_s) * m.eos_bg * (p_l * p_l - p_r * p_r) / (2.0 * t * theta_s * kgs * l);
    (model, kgs, g_exact)
}
