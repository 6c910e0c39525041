//! Regression: a heated cell on a fine grid (Δx = 76 µm, the 336² benchmark's cell)
//! stepped at the elastic CFL blew up in a two-step pressure oscillation (outer
//! iterations failed after 17 steps) because the explicit solid viscous stress (6)
//! (μ2 = μ = 500 Pa s) needs Δt ≤ ~h²ρs/(μ2 + 2μ), seven times below the elastic bound
//! there. The Δt control now includes that limit; following `dt_next` must be stable.
//! With the viscosity implicit (`SolidStress::ImplicitViscous`) the same cell must be
//! stable at the elastic CFL, the viscous limit gone from the Δt rule.

use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::PBX9501;
use ignis_pic::{CellSeed, Particles};
use ignis_solver::{DtLimit, GasState, Model, Params, SolidStress};

/// 60 steps of the heated cell following `dt_next`; the limits that set each step and
/// the last step's length.
fn heated_fine_cell(stress: SolidStress) -> (Vec<DtLimit>, f64) {
    let m = PBX9501;
    let n = 21;
    let l = 0.0254 / 336.0 * n as f64;
    let grid = Grid::new(n, n, l, l, [0.0, 0.0]).unwrap();
    let (p, t, theta_g) = (50.33e6, 300.0, 0.05);
    let rho_s = m.solid_density(p, t);
    let particles = Particles::seed(&grid, 2, |_| {
        Some(CellSeed {
            density: rho_s,
            solid_fraction: 1.0 - theta_g,
            temperature: t,
            velocity: [0.0; 2],
        })
    })
    .unwrap();
    let gas = GasState::uniform(&grid, &m, theta_g, p, t, [0.0; 2]);
    let b = Boundaries::all(BoundaryCondition::Pressure {
        pressure: p,
        temperature: t,
    });
    let params = Params {
        solid_stress: stress,
        ..Params::default()
    };
    let mut model = Model::new(grid, b, m, params, gas, particles).unwrap();
    let hot = grid.cell(n / 2, n / 2);
    let mut q = vec![0.0; grid.n_cells()];
    q[hot] = 5e12;
    model.set_heat_sources(&q, &q);
    let mut dt = 0.4 * grid.dx() / 2960.0;
    let mut prev = p;
    let mut limits = Vec::new();
    let mut last = 0.0;
    for _ in 0..60 {
        let info = model.step(dt).unwrap();
        limits.push(info.limit);
        last = info.dt;
        dt = info.dt_next;
        // The hot cell's pressure rises smoothly: no step-to-step sign flips of size.
        let ph = model.pressure()[hot];
        assert!(
            (ph - prev).abs() < 0.01 * p,
            "pressure jumped {prev} -> {ph}"
        );
        prev = ph;
    }
    (limits, last)
}

#[test]
fn fine_grid_hot_spot_follows_the_viscous_limit_and_stays_stable() {
    let (limits, _) = heated_fine_cell(SolidStress::Explicit);
    assert!(limits.contains(&DtLimit::Viscous), "{limits:?}");
}

#[test]
fn with_the_viscosity_implicit_the_fine_grid_hot_spot_steps_at_the_elastic_cfl() {
    let (explicit, dt_explicit) = heated_fine_cell(SolidStress::Explicit);
    let (limits, dt_implicit) = heated_fine_cell(SolidStress::ImplicitViscous);
    eprintln!(
        "last step: explicit {dt_explicit:.3e} s ({:?} last), viscosity implicit \
         {dt_implicit:.3e} s ({:?} last)",
        explicit.last(),
        limits.last()
    );
    assert!(!limits.contains(&DtLimit::Viscous), "{limits:?}");
    assert_eq!(limits.last(), Some(&DtLimit::ElasticCfl), "{limits:?}");
    // The viscous bound here is ~15× below the elastic one (the first step, 7× above it,
    // does not decide this).
    assert!(
        dt_implicit > 10.0 * dt_explicit,
        "{dt_implicit} vs {dt_explicit}"
    );
}
