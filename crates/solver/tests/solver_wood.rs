//! Mixture sound speed: a small pressure pulse in a stiffly coupled gas–solid
//! suspension travels at Wood's speed c² = 1 / (ρm Σ θk/(ρk ck²)).
//!
//! Suspension: the solid carries no shear stiffness (Es → 1 Pa, no viscosity), so only
//! its EOS (11) compressibility counts; the gas is adiabatic (heat exchange off),
//! c_g² = γ p/ρg; the drag is the cold regime of (17) (relaxation time ~20 ns, far
//! shorter than the pulse's ~0.1 ms).

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::Material;
use ignis_solver::{GasState, Model, Params, ReactionModel};

#[test]
fn pulse_travels_at_wood_speed() {
    let m = Material {
        youngs_modulus: 1.0,
        bulk_viscosity: 0.0,
        shear_viscosity: 0.0,
        ..material()
    };
    let (p0, t, theta_s) = (1e6, 290.0, 0.5);
    let (n, l) = (400, 0.4);
    let grid = Grid::new(n, 1, l, l / n as f64, [0.0, 0.0]).unwrap();
    let params = Params {
        heat_exchange: false,
        reaction: ReactionModel::Inert,
        gas_viscosity: false,
        ..Params::default()
    };
    let particles = seed_particles(&grid, &m, theta_s, p0, t, [0.0; 2], 2);
    // Pressure pulse, gas filling what the solid leaves at the local pressure.
    let (x0, sigma, amp) = (0.1, 0.008, 1e-3);
    let v = grid.cell_volume();
    let ms = theta_s * m.solid_density(p0, t) * v;
    let mut gas = GasState::uniform(&grid, &m, 1.0 - theta_s, p0, t, [0.0; 2]);
    for c in 0..n {
        let x = grid.cell_center(c)[0];
        let p = p0 * (1.0 + amp * (-(x - x0).powi(2) / (2.0 * sigma * sigma)).exp());
        let th_s = ms / (m.solid_density(p, t) * v);
        gas.pressure[c] = p;
        gas.mass[c] = (1.0 - th_s) * m.gas_density(p, t) * v;
    }
    let mut model = Model::new(
        grid,
        Boundaries::all(BoundaryCondition::Wall),
        m,
        params,
        gas,
        particles,
    )
    .unwrap();
    let gamma = m.cp_gas / (m.cp_gas - 1.0 / m.eos_bg);
    let (rs, rg) = (m.solid_density(p0, t), m.gas_density(p0, t));
    let rho_m = theta_s * rs + (1.0 - theta_s) * rg;
    let compress = (1.0 - theta_s) / (gamma * p0) + theta_s * m.solid_density_dp(t) / rs;
    let c_wood = 1.0 / (rho_m * compress).sqrt();
    let t_end = 0.15 / c_wood;
    let steps = (t_end / (0.5 * grid.dx() / c_wood)).ceil() as usize;
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        model.step(dt).unwrap();
    }
    // Right-going peak: maximum of p beyond x0 + 4σ, refined by a parabola.
    let pr = model.pressure();
    let start = ((x0 + 4.0 * sigma) / grid.dx()) as usize;
    let k = (start..n - 1)
        .max_by(|&a, &b| pr[a].total_cmp(&pr[b]))
        .unwrap();
    let (a, b, c) = (pr[k - 1], pr[k], pr[k + 1]);
    let shift = 0.5 * (a - c) / (a - 2.0 * b + c);
    let x_peak = grid.cell_center(k)[0] + shift * grid.dx();
    let speed = (x_peak - x0) / t_end;
    eprintln!(
        "Wood: c = {c_wood:.3} m/s, measured {speed:.3} m/s ({:+.2} %), {steps} steps",
        100.0 * (speed / c_wood - 1.0)
    );
    // About twice the measured error (−0.93 %).
    assert!(
        (speed / c_wood - 1.0).abs() <= 0.02,
        "speed {speed} vs {c_wood}"
    );
}
