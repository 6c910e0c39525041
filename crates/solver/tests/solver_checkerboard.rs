//! No checkerboard: a pressure field alternating from cell to cell must decay. A
//! cell-centred gradient alone cannot see this mode; the compact two-point face
//! difference of the face velocities must remove it.

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_solver::{GasState, Params};

fn checkerboard_amplitude(grid: &Grid, p: &[f64]) -> f64 {
    let mean = p.iter().sum::<f64>() / p.len() as f64;
    let mut a = 0.0;
    for c in 0..grid.n_cells() {
        let (i, j) = grid.cell_ij(c);
        let s = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
        a += s * (p[c] - mean);
    }
    (a / p.len() as f64).abs()
}

fn run(theta_s: f64) -> (f64, f64) {
    let m = material();
    let grid = Grid::new(16, 16, 0.016, 0.016, [0.0, 0.0]).unwrap();
    let (p0, t, eps) = (1e6, 300.0, 0.01);
    let v = grid.cell_volume();
    let b = Boundaries::all(BoundaryCondition::Wall);
    let mut model = if theta_s > 0.0 {
        mixture_model(
            grid,
            b,
            m,
            Params::default(),
            theta_s,
            p0,
            t,
            [0.0; 2],
            [0.0; 2],
            2,
        )
    } else {
        gas_model(
            grid,
            b,
            m,
            Params::default(),
            GasState::uniform(&grid, &m, 1.0, p0, t, [0.0; 2]),
        )
    };
    let mut gas = model.gas().clone();
    for c in 0..grid.n_cells() {
        let (i, j) = grid.cell_ij(c);
        let p = p0 * (1.0 + if (i + j) % 2 == 0 { eps } else { -eps });
        gas.pressure[c] = p;
        gas.mass[c] = (1.0 - theta_s) * m.gas_density(p, t) * v;
    }
    let mut ck = model.checkpoint();
    ck.gas = gas;
    model = ignis_solver::Model::from_checkpoint(
        grid,
        Boundaries::all(BoundaryCondition::Wall),
        m,
        Params::default(),
        ck,
    )
    .unwrap();
    let a0 = checkerboard_amplitude(&grid, model.pressure());
    // 200 steps at an acoustic Courant number ~ 1 for the gas (gas only).
    let c = (m.cp_gas / (m.cp_gas - 1.0 / m.eos_bg) * t / m.eos_bg).sqrt();
    let dt = grid.dx() / c;
    if theta_s > 0.0 {
        // Run for 20 cell-crossing times of the mixture (Wood) sound speed, with the
        // model's own Δt control (elastic CFL).
        let rho_s = m.solid_density(p0, t);
        let rho_g = m.gas_density(p0, t);
        let gamma = m.cp_gas / (m.cp_gas - 1.0 / m.eos_bg);
        let rho_mix = theta_s * rho_s + (1.0 - theta_s) * rho_g;
        let compress = (1.0 - theta_s) / (gamma * p0) + theta_s * m.eos_b / rho_s;
        let c_wood = 1.0 / (rho_mix * compress).sqrt();
        let t_end = 20.0 * grid.dx() / c_wood;
        let mut dt: f64 = 1e-8;
        let mut next = t_end / 10.0;
        let mut prev = a0;
        while model.time() < t_end {
            dt = model.step(dt.min(t_end - model.time())).unwrap().dt_next;
            if model.time() >= next {
                // The mode decays monotonically: a persisting mode would not.
                let a = checkerboard_amplitude(&grid, model.pressure());
                assert!(
                    a < prev,
                    "amplitude grew from {prev} to {a} at t = {}",
                    model.time()
                );
                prev = a;
                next += t_end / 10.0;
            }
        }
    } else {
        for _ in 0..200 {
            model.step(dt).unwrap();
        }
    }
    (a0, checkerboard_amplitude(&grid, model.pressure()))
}

#[test]
fn checkerboard_pressure_decays_in_gas() {
    let (a0, a1) = run(0.0);
    eprintln!("gas: checkerboard amplitude {a0:.3e} -> {a1:.3e} Pa");
    // Decay by at least two orders of magnitude (a persisting mode would stay ~a0).
    assert!(a1 < 1e-2 * a0, "{a1} vs {a0}");
}

#[test]
fn checkerboard_pressure_decays_in_mixture() {
    let (a0, a1) = run(0.9);
    eprintln!("mixture: checkerboard amplitude {a0:.3e} -> {a1:.3e} Pa");
    // In the cold mixture the drag (8.6e8 kg m⁻³ s⁻¹) makes the pressure relax by
    // Darcy diffusion rather than by acoustics: it decays monotonically (checked in
    // `run`) and, after 20 cell-crossing times of the Wood speed, below 1/5.
    assert!(a1 < 0.2 * a0, "{a1} vs {a0}");
}
