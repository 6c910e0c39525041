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
//!
//! With `SolidStress::Implicit` the same box stays bounded at 2 and 10 h/c_G, and the
//! second part of this file checks the implicit stress against two exact modes.

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::Material;
use ignis_solver::{GasState, Model, Params, ReactionModel, SolidStress};
use std::f64::consts::PI;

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
    run_with(c, SolidStress::Explicit)
}

fn run_with(c: f64, stress: SolidStress) -> (f64, bool) {
    random_box(elastic_solid(), c, stress)
}

fn random_box(m: Material, c: f64, stress: SolidStress) -> (f64, bool) {
    let grid = Grid::new(N, N, L, L, [0.0, 0.0]).unwrap();
    let params = Params {
        reaction: ReactionModel::Inert,
        heat_exchange: false,
        gas_viscosity: false,
        solid_stress: stress,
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

#[test]
fn the_implicit_stress_is_stable_at_ten_times_the_deviatoric_cfl() {
    // SolidStress::Implicit: backward Euler in the stress, no elastic limit; every mode of
    // the random start decays.
    for c in [2.0, 10.0] {
        let (worst, accepted) = run_with(c, SolidStress::Implicit);
        eprintln!("implicit, Δt = {c} h/c_G: max KE/KE0 = {worst:.4}");
        assert!(accepted, "a step was rejected at {c} h/c_G");
        assert!(
            worst <= 1.0 + 1e-9,
            "kinetic energy grew to {worst} KE0 at {c} h/c_G"
        );
    }
}

// ---------------------------------------------------------------------------------------
// The solid's stress implicit (`SolidStress::Implicit`, docs/numerics.md "The solid's
// stress, implicit") against exact solutions, at time steps the explicit stress cannot
// take.
//
// Set-up: a closed L × L box (walls: normal velocity zero, free slip) of solid, θs = 0.95,
// 2 × 2 particles per cell, the gas decoupled (`drag_scale = 0`, no heat exchange, no
// reaction). The particles start with the divergence-free vortex mode
// `u = u0 φ`, `φ = (sin(πx/L) cos(πy/L), −cos(πx/L) sin(πy/L))`: zero normal velocity and
// zero shear traction on every wall, no volume change (the pressure is not involved). For
// the stress `σ = 2G dev ε + μ2 tr ε̇ I + 2μ dev ε̇` (2-D deviator) the force on a
// divergence-free field is `G ∇²u + μ ∇²u̇`-like, and `∇²φ = −k²φ`, `k² = 2π²/L²`, so
// - viscous (G → 0): `u = u0 e^{−ν k² t}`, `ν = μ/ρs`;
// - elastic (μ = μ2 = 0, no yield): `u = u0 cos(c_G k t)`, `c_G = √(G/ρs)`.
//
// The amplitude is measured as the mass-weighted projection of the particle velocities on
// φ. Measured (this file's set-up, 16 × 16 cells):
// - viscous at 20× the explicit viscous limit `0.2 h² ρs/(μ2 + 2μ)` (2 decay times in
//   19 steps): decay rate 7.2 % below `ν k²` (backward Euler in time: each step
//   multiplies by `1/(1 + λΔt)`); at 1× the limit (389 steps) 2.7 % below, the space error
//   of the 16-cell mode;
// - elastic at 5× the explicit elastic CFL `0.4 h/c_G` (11.3 steps per period): stable;
//   period 11.0 % longer than `2π/(c_G k)`, amplitude after one period given below
//   (backward Euler's damping); the explicit stress at the same Δt blows up.

const MODE_N: usize = 16;
const MODE_L: f64 = 0.01;
const U0: f64 = 1e-3;

fn mode(x: f64, y: f64) -> [f64; 2] {
    let (a, b) = (PI * x / MODE_L, PI * y / MODE_L);
    [a.sin() * b.cos(), -a.cos() * b.sin()]
}

fn mode_params(stress: SolidStress) -> Params {
    Params {
        reaction: ReactionModel::Inert,
        heat_exchange: false,
        gas_viscosity: false,
        solid_stress: stress,
        ..Params::default()
    }
}

fn box_model(m: Material, stress: SolidStress) -> Model {
    let grid = Grid::new(MODE_N, MODE_N, MODE_L, MODE_L, [0.0, 0.0]).unwrap();
    let mut particles = seed_particles(&grid, &m, THETA_S, P, T0, [0.0; 2], 2);
    for k in 0..particles.len() {
        let u = mode(particles.x()[k], particles.y()[k]);
        particles.vx_mut()[k] = U0 * u[0];
        particles.vy_mut()[k] = U0 * u[1];
    }
    let gas = GasState::uniform(&grid, &m, 1.0 - THETA_S, P, T0, [0.0; 2]);
    Model::new(
        grid,
        Boundaries::all(BoundaryCondition::Wall),
        m,
        mode_params(stress),
        gas,
        particles,
    )
    .unwrap()
}

/// Mass-weighted projection of the particle velocities on the mode, m/s.
fn amplitude(model: &Model) -> f64 {
    let p = model.particles();
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..p.len() {
        let f = mode(p.x()[k], p.y()[k]);
        let m = p.mass()[k];
        num += m * (p.vx()[k] * f[0] + p.vy()[k] * f[1]);
        den += m * (f[0] * f[0] + f[1] * f[1]);
    }
    num / den
}

fn viscous_solid() -> Material {
    Material {
        youngs_modulus: 1e-6,
        yield_stress: 1e30,
        drag_scale: 0.0,
        ..material()
    }
}

fn elastic_decoupled_solid() -> Material {
    Material {
        drag_scale: 0.0,
        ..elastic_solid()
    }
}

/// Decay rate (1/s) measured over `decays` e-folding times at Δt = `factor` × the explicit
/// viscous limit, and the exact ν k².
fn viscous_decay(stress: SolidStress, factor: f64, decays: f64) -> (f64, f64, usize) {
    let m = viscous_solid();
    let mut model = box_model(m, stress);
    let rho = m.solid_density(P, T0);
    let h = MODE_L / MODE_N as f64;
    let limit = 0.2 * h * h * rho / (m.bulk_viscosity + 2.0 * m.shear_viscosity);
    let rate = m.shear_viscosity / rho * 2.0 * PI * PI / (MODE_L * MODE_L);
    let t_end = decays / rate;
    let steps = (t_end / (factor * limit)).round() as usize;
    let dt = t_end / steps as f64;
    let a0 = amplitude(&model);
    for _ in 0..steps {
        model.step(dt).unwrap();
    }
    let measured = -(amplitude(&model) / a0).ln() / model.time();
    (measured, rate, steps)
}

#[test]
fn viscous_mode_decays_at_the_exact_rate_at_twenty_times_the_explicit_limit() {
    // The whole stress implicit, and the viscosity alone (G ≈ 0 here, so both solve the
    // same viscous problem).
    for stress in [SolidStress::Implicit, SolidStress::ImplicitViscous] {
        let (fine, exact, n_fine) = viscous_decay(stress, 1.0, 2.0);
        let (coarse, _, n_coarse) = viscous_decay(stress, 20.0, 2.0);
        let (e_fine, e_coarse) = ((fine / exact - 1.0).abs(), (coarse / exact - 1.0).abs());
        eprintln!(
            "{stress:?}, viscous mode: exact ν k² = {exact:.6e} 1/s; at 1× the explicit limit \
             ({n_fine} steps) {fine:.6e} (error {e_fine:.3e}), at 20× ({n_coarse} steps) \
             {coarse:.6e} (error {e_coarse:.3e})"
        );
        // About twice the measured errors (docs/numerics.md, the verification table).
        assert!(
            e_fine < 0.05,
            "{stress:?}, 1× the limit: rate error {e_fine}"
        );
        assert!(
            e_coarse < 0.14,
            "{stress:?}, 20× the limit: rate error {e_coarse}"
        );
        // Backward Euler underestimates the decay; the coarse step errs more.
        assert!(coarse < fine, "{stress:?}");
    }
}

/// The mode's amplitude sampled at every step of Δt = `cfl` h/c_G over `periods` periods.
fn elastic_history(stress: SolidStress, cfl: f64, periods: f64) -> (Vec<f64>, f64, f64) {
    let m = elastic_decoupled_solid();
    let mut model = box_model(m, stress);
    let c = m.solid_deviatoric_wave_speed(m.solid_density(P, T0));
    let omega = c * 2.0f64.sqrt() * PI / MODE_L;
    let dt = cfl * (MODE_L / MODE_N as f64) / c;
    let steps = (periods * 2.0 * PI / omega / dt).ceil() as usize;
    let mut a = vec![amplitude(&model)];
    for _ in 0..steps {
        match model.step(dt) {
            Ok(_) => a.push(amplitude(&model)),
            Err(_) => {
                a.push(f64::INFINITY);
                break;
            }
        }
    }
    (a, dt, omega)
}

#[test]
fn elastic_mode_is_stable_at_five_times_the_explicit_cfl() {
    // 5 × the explicit elastic CFL number 0.4.
    let (a, dt, omega) = elastic_history(SolidStress::Implicit, 2.0, 3.0);
    assert!(
        a.iter().all(|v| v.is_finite() && v.abs() <= 1.0001 * a[0]),
        "amplitude left [−a0, a0]: {a:?}"
    );
    let period = period_of(&a, dt);
    let exact = 2.0 * PI / omega;
    let dispersion = period / exact - 1.0;
    // Damping: the amplitude after one (exact) period.
    let one = a[((exact / dt).round() as usize).min(a.len() - 1)];
    eprintln!(
        "elastic mode at 5× the explicit CFL (Δt = {dt:.3e} s, {:.1} steps per period): \
         period {period:.4e} s vs exact {exact:.4e} s (dispersion {:.2} %), a/a0 after one \
         period {:.3}",
        exact / dt,
        100.0 * dispersion,
        one / a[0]
    );
    // Backward Euler lengthens the period: about twice the measured 10.9 %.
    assert!(
        dispersion > 0.0 && dispersion < 0.22,
        "dispersion {dispersion}"
    );
}

#[test]
fn explicit_stress_blows_up_where_the_implicit_is_stable() {
    let (a, _, _) = elastic_history(SolidStress::Explicit, 2.0, 3.0);
    let worst = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        !worst.is_finite() || worst > 10.0 * a[0],
        "explicit at 5× its CFL stayed bounded (|a| ≤ {worst}): the comparison shows nothing"
    );
}

// ---------------------------------------------------------------------------------------
// The viscosity alone implicit (`SolidStress::ImplicitViscous`): the elastic stress stays
// explicit, so its CFL still holds, and the viscous limit is gone.

/// The period of a sampled mode from its zero crossings (linearly interpolated); used by
/// the tests of both implicit modes.
fn period_of(a: &[f64], dt: f64) -> f64 {
    let mut crossings = Vec::new();
    for k in 1..a.len() {
        if a[k - 1] > 0.0 && a[k] <= 0.0 || a[k - 1] < 0.0 && a[k] >= 0.0 {
            let s = a[k - 1] / (a[k - 1] - a[k]);
            crossings.push((k - 1) as f64 * dt + s * dt);
        }
    }
    assert!(crossings.len() >= 3, "{} zero crossings", crossings.len());
    2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

/// The elastic mode with the viscosity implicit: at the explicit elastic CFL it keeps its
/// amplitude and period like the explicit stress (no backward-Euler damping: the elastic
/// stress is not in the stiffness); at 5× that CFL it blows up like the explicit stress.
#[test]
fn with_the_viscosity_implicit_the_elastic_stress_stays_explicit() {
    let (a, dt, omega) = elastic_history(SolidStress::ImplicitViscous, 0.4, 3.0);
    let (b, _, _) = elastic_history(SolidStress::Explicit, 0.4, 3.0);
    let exact = 2.0 * PI / omega;
    let (pa, pb) = (period_of(&a, dt), period_of(&b, dt));
    let peak = |v: &[f64]| {
        v.iter()
            .skip(v.len() / 2)
            .fold(0.0f64, |m, x| m.max(x.abs()))
    };
    let (ka, kb) = (peak(&a) / a[0], peak(&b) / b[0]);
    eprintln!(
        "elastic mode at the explicit CFL over 3 periods: period/exact − 1 = {:.3e} (viscosity \
         implicit), {:.3e} (explicit); largest |a|/a0 in the last 1.5 periods {ka:.5} and {kb:.5}",
        pa / exact - 1.0,
        pb / exact - 1.0
    );
    // The implicit elastic stress lengthens the period by 11 % at 5× this step and damps
    // it; the explicit elastic stress of both keeps both (measured: the same period to
    // 4e-5 and amplitude to 4e-5 as the explicit stress).
    // (A backward-Euler elastic stress would lengthen this period by ~0.4 %.)
    assert!((pa / pb - 1.0).abs() < 1e-3, "period {pa} vs explicit {pb}");
    assert!(
        (ka - kb).abs() < 0.01 && ka > 0.97,
        "amplitude {ka} vs explicit {kb}"
    );
    let (c, _, _) = elastic_history(SolidStress::ImplicitViscous, 2.0, 3.0);
    let worst = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        !worst.is_finite() || worst > 10.0 * c[0],
        "the viscosity-implicit stress stayed bounded at 5× the elastic CFL (|a| ≤ {worst}): \
         its elastic part would not be explicit"
    );
}

/// A very viscous solid (μ2 = μ = 20 000 Pa s: the explicit viscous limit is ~46× below
/// the elastic CFL) with random velocities, at Δt = 0.4 h/c_G: stable with the viscosity
/// implicit, unstable with it explicit.
#[test]
fn with_the_viscosity_implicit_a_very_viscous_solid_is_stable_at_the_elastic_cfl() {
    let m = Material {
        bulk_viscosity: 2.0e4,
        shear_viscosity: 2.0e4,
        ..elastic_solid()
    };
    let rho = m.solid_density(P, T0);
    let h = L / N as f64;
    let viscous_limit = 0.2 * h * h * rho / (m.bulk_viscosity + 2.0 * m.shear_viscosity);
    let dt = 0.4 * h / m.solid_deviatoric_wave_speed(rho);
    assert!(dt > 20.0 * viscous_limit, "{dt} vs {viscous_limit}");
    let (worst, accepted) = random_box(m, 0.4, SolidStress::ImplicitViscous);
    eprintln!(
        "μ = 2e4 Pa s, Δt = 0.4 h/c_G = {:.1} × the viscous limit: viscosity implicit max KE/KE0 = {worst:.4}",
        dt / viscous_limit
    );
    assert!(accepted, "a step was rejected");
    assert!(worst <= 1.0 + 1e-9, "kinetic energy grew to {worst} KE0");
    let (worst, accepted) = random_box(m, 0.4, SolidStress::Explicit);
    eprintln!("explicit: max KE/KE0 = {worst:.3e}, all steps accepted: {accepted}");
    assert!(
        !accepted || worst > 100.0,
        "the explicit viscosity was stable at this step (KE/KE0 ≤ {worst}): the comparison shows nothing"
    );
}
