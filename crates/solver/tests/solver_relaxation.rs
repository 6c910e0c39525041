//! Drag relaxation and temperature relaxation at Model level (issue 4 item 5).

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::Material;
use ignis_solver::{Params, ReactionModel};

/// Uniform mixture streaming through pressure sides (walls top/bottom), 64 cells long.
/// The open ends disturb the uniform state (no solid flows in at the inflow side), but
/// within 40 steps the disturbance spreads over fewer than 32 cells with binomially
/// small weights: cells 31 and 32 are the 0-D drag problem (checked to 1e-13).
/// T = 290 K: cold regime of (17), constant Kgs (scaled by 1e-2: λ ≈ 4e5 1/s).
fn drag_case(dt: f64, steps: usize) -> (Vec<f64>, f64, f64, f64) {
    let m = Material {
        drag_scale: 1e-2,
        ..material()
    };
    let (p, t, theta_s, u0) = (1e6, 290.0, 0.5, 2.0);
    let grid = Grid::new(64, 1, 64e-3, 1e-3, [0.0, 0.0]).unwrap();
    let mut b = pressure_box(p, t);
    b.bottom = BoundaryCondition::Wall;
    b.top = BoundaryCondition::Wall;
    // Outer iterations to 1e-14 so that the pressure error does not show at 1e-12.
    // The 0-D problem is the momentum exchange alone: the drag heat (A16) would warm
    // the gas and move the pressure (it is checked in solver_drag_heating.rs).
    let params = Params {
        reaction: ReactionModel::Inert,
        outer_tolerance: 1e-14,
        drag_heating: false,
        ..Params::default()
    };
    let mut model = mixture_model(grid, b, m, params, theta_s, p, t, [0.0; 2], [u0, 0.0], 2);
    let kgs = m.drag_coefficient(t, 1.0 - theta_s, m.gas_density(p, t), u0);
    let (rs, rg) = (m.solid_density(p, t), m.gas_density(p, t));
    let lambda =
        theta_s * (1.0 - theta_s) * kgs * (1.0 / (theta_s * rs) + 1.0 / ((1.0 - theta_s) * rg));
    let c = 31;
    let momentum = |model: &ignis_solver::Model| {
        let v = model.cells();
        v.solid_mass[c] * v.velocity_solid_x[c] + model.gas().mass[c] * model.gas().velocity_x[c]
    };
    let p0 = momentum(&model);
    let mut slips = vec![u0];
    for _ in 0..steps {
        model.step(dt).unwrap();
        let v = model.cells();
        let w5 = model.gas().velocity_x[c] - v.velocity_solid_x[c];
        let w6 = model.gas().velocity_x[c + 1] - v.velocity_solid_x[c + 1];
        assert!(
            (w5 - w6).abs() <= 1e-13 * u0,
            "middle cells differ: {w5} vs {w6}"
        );
        slips.push(w5);
    }
    (slips, lambda, p0, momentum(&model))
}

#[test]
fn drag_relaxation_is_backward_euler_and_conserves_momentum() {
    let dt = 1e-7;
    let (slips, lambda, p0, p1) = drag_case(dt, 20);
    eprintln!("drag: λΔt = {:.4}", lambda * dt);
    for (n, w) in slips.iter().enumerate() {
        let exact = 2.0 / (1.0 + lambda * dt).powi(n as i32);
        // Discrete backward-Euler solution: 1e-12 relative to the initial slip (issue 4).
        assert!((w - exact).abs() <= 1e-12 * 2.0, "step {n}: {w} vs {exact}");
    }
    // Mixture momentum of the cell (solid + gas): round-off, 1e-12 relative.
    assert!((p1 - p0).abs() <= 1e-12 * p0.abs(), "{p0} -> {p1}");
}

#[test]
fn drag_relaxation_converges_to_exponential_at_first_order() {
    // Error against 2 exp(−λt) at t = 2 µs with Δt and Δt/2: O(Δt), ratio ≈ 2.
    let err = |dt: f64, steps: usize| {
        let (slips, lambda, _, _) = drag_case(dt, steps);
        (slips[steps] - 2.0 * (-lambda * dt * steps as f64).exp()).abs()
    };
    let e1 = err(1e-7, 20);
    let e2 = err(5e-8, 40);
    let ratio = e1 / e2;
    eprintln!("drag: error vs exp(−λt) {e1:.3e} -> {e2:.3e}, ratio {ratio:.3}");
    assert!((1.8..2.2).contains(&ratio), "ratio {ratio}");
}

/// One closed cell (walls): the 0-D exchange problem with the pressure following the
/// volume constraint. T ≤ 293 K keeps Nu = 1e4 (18); `nusselt_scale` sets Ke θsθg.
fn temperature_case(ke_target: f64) {
    let base = material();
    let theta_s = 0.95;
    let ke0 = base.heat_exchange_coefficient(250.0, 1.0 - theta_s, 1.0, 0.0);
    let m = Material {
        nusselt_scale: ke_target / (ke0 * theta_s * (1.0 - theta_s)),
        ..base
    };
    let (p, ts0, tg0) = (50.33e6, 250.0, 290.0);
    let grid = Grid::new(1, 1, 1e-3, 1e-3, [0.0, 0.0]).unwrap();
    let params = Params {
        reaction: ReactionModel::Inert,
        ..Params::default()
    };
    let particles = seed_particles(&grid, &m, theta_s, p, ts0, [0.0; 2], 2);
    // The gas at 290 K and the same pressure.
    let gas = ignis_solver::GasState::uniform(&grid, &m, 1.0 - theta_s, p, tg0, [0.0; 2]);
    let mut model = ignis_solver::Model::new(
        grid,
        Boundaries::all(BoundaryCondition::Wall),
        m,
        params,
        gas,
        particles,
    )
    .unwrap();
    let e0 = model.budgets().enthalpy;
    // Production time step: the elastic CFL at this cell size, ~1.3e-7 s.
    let dt = 0.4 * 1e-3 / 2960.0;
    let mut prev = tg0 - ts0;
    for _ in 0..200 {
        model.step(dt).unwrap();
        let (ts, tg) = (
            model.cells().temperature_solid[0],
            model.gas_temperature()[0],
        );
        let d = tg - ts;
        // No overshoot: the difference keeps its sign and never grows.
        assert!(
            d >= -1e-9 && d <= prev + 1e-9,
            "Ke θsθg = {ke_target:e}: Tg − Ts = {d} after {prev}"
        );
        prev = d;
        let b = model.budgets();
        // Energy (enthalpy minus pressure work, A10): 1e-12 relative (issue 4).
        assert!(
            b.energy_imbalance().abs() <= 1e-12 * e0,
            "imbalance {:e} of {e0:e}",
            b.energy_imbalance()
        );
    }
}

#[test]
fn temperature_relaxation_conserves_energy_without_overshoot() {
    for k in [1e6, 1e9, 1e11, 1e13] {
        temperature_case(k);
    }
}
