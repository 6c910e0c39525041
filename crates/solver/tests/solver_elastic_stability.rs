//! The elastic time-step limit is set by the particles' explicit deviatoric stress alone.
//!
//! The particles carry only the deviatoric stress (22), advanced explicitly; the solid's
//! bulk stiffness B enters through the common pressure and the solid EOS (11), which the
//! pressure equation treats implicitly. With the 2-D deviator of (7) every wave of (22)
//! travels at `c_G = √(G/ρs)` (1384 m/s for PBX 9501), not at the P-wave speed
//! `c_L = √((B + 4G/3)/ρs)` (2959 m/s), so the elastic CFL is `Δt ≤ C·h/c_G`.
//!
//! Set-up: a closed 10 × 10 box of solid (θs = 0.95, 2 × 2 particles per cell) at 50 MPa,
//! no viscosity, no yield (linear elasticity), no reaction, no heat exchange. Every particle
//! starts with a pseudo-random velocity of up to 1 m/s in each direction, which excites every
//! mode the grid holds, the grid-scale ones included. The stress starts at zero, so the
//! energy the solid can ever hold is the initial kinetic energy KE₀: a stable step keeps the
//! particles' kinetic energy below it (drag on the gas and the implicit pressure only take
//! energy out), an unstable one makes it grow exponentially.
//!
//! Checks, each at a fixed Δt = C·h/c_G:
//! - C = 0.5, i.e. Δt = 1.07·h/c_L: stable (KE ≤ 1.2 KE₀ over 600 steps, ~0.22 ms, ~30
//!   crossings of the box by a shear wave). An explicit treatment of the bulk stiffness could
//!   not be stable beyond h/c_L, so this shows the bulk part does not limit Δt;
//! - C = 2: unstable (KE exceeds 100 KE₀, or the step is rejected, within 600 steps). This
//!   shows the deviatoric waves are what the limit must resolve, so the test would catch a
//!   limit that is too lax.
//!
//! Measured with this set-up: stable at C = 0.6 and 0.7, unstable from C = 0.8 on — the
//! bound 1/√2 of explicit bilinear elements with a lumped mass; the default
//! `cfl_elastic` = 0.4 keeps a margin of 1.77.

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::Material;
use ignis_solver::{GasState, Model, Params, ReactionModel};

const N: usize = 10;
const L: f64 = 0.01;
const P: f64 = 50.0e6;
const T0: f64 = 300.0;
const THETA_S: f64 = 0.95;
const STEPS: usize = 600;

fn elastic_solid() -> Material {
    Material {
        bulk_viscosity: 0.0,
        shear_viscosity: 0.0,
        yield_stress: 1e30,
        ..material()
    }
}

/// Kinetic energy of the particles, J/m.
fn particle_kinetic_energy(model: &Model) -> f64 {
    let p = model.particles();
    p.mass()
        .iter()
        .zip(p.vx().iter().zip(p.vy()))
        .map(|(&m, (&u, &v))| 0.5 * m * (u * u + v * v))
        .sum()
}

/// Runs the box at Δt = `c`·h/c_G; returns the largest ratio KE/KE₀ seen and whether every
/// step was accepted.
fn run(c: f64) -> (f64, bool) {
    let m = elastic_solid();
    let grid = Grid::new(N, N, L, L, [0.0, 0.0]).unwrap();
    let params = Params {
        reaction: ReactionModel::Inert,
        heat_exchange: false,
        gas_viscosity: false,
        ..Params::default()
    };
    let mut particles = seed_particles(&grid, &m, THETA_S, P, T0, [0.0; 2], 2);
    // A fixed linear congruential sequence: deterministic, mean-free, all wavelengths.
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for k in 0..particles.len() {
        particles.vx_mut()[k] = next();
        particles.vy_mut()[k] = next();
    }
    let gas = GasState::uniform(&grid, &m, 1.0 - THETA_S, P, T0, [0.0; 2]);
    let mut model = Model::new(
        grid,
        Boundaries::all(BoundaryCondition::Wall),
        m,
        params,
        gas,
        particles,
    )
    .unwrap();
    let c_g = m.solid_deviatoric_wave_speed(m.solid_density(P, T0));
    let dt = c * grid.dx() / c_g;
    let ke0 = particle_kinetic_energy(&model);
    let mut worst = 1.0f64;
    for _ in 0..STEPS {
        if model.step(dt).is_err() {
            return (worst, false);
        }
        let r = particle_kinetic_energy(&model) / ke0;
        if !r.is_finite() {
            return (f64::INFINITY, false);
        }
        worst = worst.max(r);
        if worst > 1e6 {
            break;
        }
    }
    (worst, true)
}

#[test]
fn half_the_deviatoric_cfl_is_stable_beyond_the_p_wave_cfl() {
    let m = elastic_solid();
    let rho = m.solid_density(P, T0);
    let ratio = m.solid_longitudinal_wave_speed(rho) / m.solid_deviatoric_wave_speed(rho);
    // The stable Δt is beyond what an explicit bulk stiffness could take.
    assert!(0.5 * ratio > 1.0, "c_L/c_G = {ratio}");
    let (worst, accepted) = run(0.5);
    eprintln!(
        "Δt = 0.5 h/c_G = {:.2} h/c_L: max KE/KE0 = {worst:.4}",
        0.5 * ratio
    );
    assert!(accepted, "a step was rejected at 0.5 h/c_G");
    assert!(
        worst <= 1.2,
        "kinetic energy grew to {worst} KE0 at 0.5 h/c_G"
    );
}

#[test]
fn twice_the_deviatoric_cfl_is_unstable() {
    let (worst, accepted) = run(2.0);
    eprintln!("Δt = 2 h/c_G: max KE/KE0 = {worst:.3e}, all steps accepted: {accepted}");
    assert!(
        !accepted || worst > 100.0,
        "no instability at 2 h/c_G (KE/KE0 ≤ {worst}): the deviatoric waves would not limit Δt"
    );
}
