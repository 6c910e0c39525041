//! Single material point under monotone pure shear: the deviatoric stress follows the
//! elastic line `τxy = 2G γ̇ t` until `|τ| = √(τ:τ) = √2 |τxy|` reaches `Y`, then stays on
//! the yield surface (23). Driven through `Transfer::grid_to_particles` with the nodal
//! velocity field `u = (γ̇ y, γ̇ x)`, whose strain rate is `ε̇xy = γ̇`, `ε̇xx = ε̇yy = 0`
//! and whose spin is zero, exactly represented by bilinear shape functions.

mod common;

use common::walls;
use ignis_grid::Grid;
use ignis_pic::{
    stress, CellSums, NodeFields, NodeUpdate, Particles, SolidParams, Transfer, TransferParams,
};

#[test]
fn von_mises_shear_follows_elastic_line_then_yield_surface() {
    let grid = Grid::new(3, 3, 3.0, 3.0, [0.0, 0.0]).unwrap();
    let g = 3.5202e9;
    let y_cap = 40e6;
    let solid = SolidParams {
        shear_modulus: g,
        yield_stress: y_cap,
        bulk_viscosity: 0.0,
        shear_viscosity: 0.0,
    };
    let mut tr = Transfer::new(&grid, &walls(), solid, TransferParams::default()).unwrap();
    let mut p = Particles::default();
    p.push([1.4, 1.7], [0.0, 0.0], 1.0, 1.0 / 1800.0, 300.0);
    let gamma_dot = 100.0; // 1/s
    let nn = grid.n_nodes();
    let mut ux = vec![0.0; nn];
    let mut uy = vec![0.0; nn];
    for n in 0..nn {
        let [x, y] = grid.node_position(n);
        ux[n] = gamma_dot * y;
        uy[n] = gamma_dot * x;
    }
    let nodes = NodeFields::new(&grid);
    let mut out = CellSums::new(&grid);
    // Yield at t_y = Y / (√2 · 2G γ̇); run to 3 t_y in 60 steps.
    let t_yield = y_cap / (2f64.sqrt() * 2.0 * g * gamma_dot);
    let dt = 3.0 * t_yield / 60.0;
    let mut elastic_steps = 0;
    let mut plastic_steps = 0;
    for step in 1..=60 {
        tr.grid_to_particles(
            &mut p,
            &nodes,
            &NodeUpdate {
                velocity_x: &ux,
                velocity_y: &uy,
                temperature: None,
            },
            dt,
            &mut out,
        );
        let t = step as f64 * dt;
        let tau = [p.tau_xx()[0], p.tau_xy()[0], p.tau_yy()[0]];
        let elastic = 2.0 * g * gamma_dot * t;
        let expect = elastic.min(y_cap / 2f64.sqrt());
        assert!(
            tau[0].abs() < 1e-9 * y_cap && tau[2].abs() < 1e-9 * y_cap,
            "{tau:?}"
        );
        assert!(
            (tau[1] - expect).abs() < 1e-12 * y_cap,
            "step {step}: tau_xy {} vs {expect}",
            tau[1]
        );
        assert!(stress::norm(tau) <= y_cap * (1.0 + 1e-15));
        if elastic * 2f64.sqrt() < y_cap {
            elastic_steps += 1;
        } else {
            plastic_steps += 1;
            assert!((stress::norm(tau) - y_cap).abs() < 1e-12 * y_cap);
        }
        assert!((p.strain_rate_xy()[0] - gamma_dot).abs() < 1e-12 * gamma_dot);
    }
    // Both branches were exercised.
    assert!(
        elastic_steps >= 15 && plastic_steps >= 30,
        "{elastic_steps} {plastic_steps}"
    );
}
