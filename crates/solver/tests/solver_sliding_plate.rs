//! The sliding plate of docs/equations.md §8.2 (decision A9): the tangential gas velocity of the
//! first cell layer is the plate's.
//!
//! 1. The paper's set-up (21 × 21 cells, adiabatic walls, the bottom a plate moving the
//!    gas at 6 m/s, coupling factor 0.1 in the first layer), with and without a heated
//!    cell next to the plate: a closed box whose mass and energy budgets close to
//!    round-off, and whose first-layer gas moves at the plate velocity in every column.
//! 2. A Brinkman channel: a fixed bed between two constant-pressure sides at the same
//!    pressure, the plate below and a free-slip wall above. The flow is uniform along x,
//!    and the steady gas velocity of the layers above the plate solves the discrete
//!    momentum balance of the step, `μ (Δx/Δy)(u_{j−1} − 2u_j + u_{j+1}) = V θs Kgs u_j`
//!    (free slip on top: no viscous flux there), with `u_0` the plate velocity. The
//!    test solves that tridiagonal system itself and compares layer by layer.

mod common;

use common::*;
use ignis_grid::{
    Boundaries, BoundaryCondition, GasWallCondition, Grid, Phase, ReducedCoupling, Side,
};
use ignis_solver::Params;

const U_PLATE: f64 = 6.0;

fn plate() -> BoundaryCondition {
    BoundaryCondition::MovingWall {
        velocity: U_PLATE,
        phase: Phase::Gas,
        until: Some(0.01),
        gas_condition: GasWallCondition::Layer,
    }
}

fn run(heated: bool) -> ignis_solver::Model {
    let m = material();
    let n = 21;
    let grid = Grid::new(n, n, 0.0254, 0.0254, [0.0, 0.0]).unwrap();
    let (p, t) = (50.33e6, 300.0);
    let mut b = Boundaries::all(BoundaryCondition::Wall);
    b.bottom = plate();
    b.reduced_coupling.push(ReducedCoupling {
        side: Side::Bottom,
        layers: 1,
        factor: 0.1,
    });
    let mut model = mixture_model(
        grid,
        b,
        m,
        Params::default(),
        0.98,
        p,
        t,
        [0.0; 2],
        [0.0; 2],
        2,
    );
    let mut q = vec![0.0; grid.n_cells()];
    if heated {
        q[grid.cell(n / 2, 0)] = 5e12;
    }
    model.set_heat_sources(&q, &q);
    let b0 = model.budgets();
    let mut dt: f64 = 1e-8;
    for _ in 0..300 {
        dt = model.step(dt).unwrap().dt_next;
    }
    let b1 = model.budgets();
    let total0 = b0.solid_mass + b0.gas_mass;
    let mass_err = (b1.solid_mass + b1.gas_mass - total0).abs() / total0;
    let energy_err = b1.energy_imbalance().abs() / b0.enthalpy;
    eprintln!(
        "sliding plate: t = {:.3e} s, mass {mass_err:.1e}, energy {energy_err:.1e}",
        model.time()
    );
    // Closed box: no outflow, budgets to round-off (1e-12 relative).
    assert_eq!(b1.gas_outflow, 0.0);
    assert!(mass_err <= 1e-12, "mass {mass_err:e}");
    assert!(energy_err <= 1e-12, "energy {energy_err:e}");
    model
}

#[test]
fn sliding_plate_with_hot_spot_closes_its_budgets() {
    let model = run(true);
    let g = *model.grid();
    // The heated cell's gas is carried along the plate too.
    let u = model.gas().velocity_x[g.cell(g.nx() / 2, 0)];
    assert_eq!(u, U_PLATE);
}

#[test]
fn sliding_plate_carries_the_first_layer_gas() {
    let model = run(false);
    let grid = *model.grid();
    for i in 0..grid.nx() {
        let u0 = model.gas().velocity_x[grid.cell(i, 0)];
        let u1 = model.gas().velocity_x[grid.cell(i, 1)];
        eprintln!("column {i:2}: first layer {u0:.6} m/s, second {u1:.3e} m/s");
        assert_eq!(u0, U_PLATE, "column {i}");
    }
}

#[test]
fn brinkman_channel_matches_the_discrete_steady_profile() {
    let mut m = material();
    // A viscous, lightly dragged gas so that the plate's motion reaches a few layers
    // (κ = Δy² θs Kgs / μ of order one) and the profile settles in a few ms.
    m.mu_gas = 1e-2;
    m.drag_scale = 1e-5;
    let (nx, ny, h) = (3, 12, 1e-3);
    let grid = Grid::new(nx, ny, nx as f64 * h, ny as f64 * h, [0.0, 0.0]).unwrap();
    let (p, t) = (1e5, 300.0);
    let side = BoundaryCondition::Pressure {
        pressure: p,
        temperature: t,
    };
    let b = Boundaries {
        left: side,
        right: side,
        bottom: BoundaryCondition::MovingWall {
            velocity: U_PLATE,
            phase: Phase::Gas,
            until: None,
            gas_condition: GasWallCondition::Layer,
        },
        top: BoundaryCondition::Wall,
        reduced_coupling: vec![],
        solid_at_pressure_sides: Default::default(),
    };
    let params = Params {
        solid_fixed: true,
        heat_exchange: false,
        drag_heating: false,
        ..Params::default()
    };
    let mut model = mixture_model(grid, b, m, params, 0.6, p, t, [0.0; 2], [0.0; 2], 2);
    let mut dt: f64 = 1e-6;
    let column = |model: &ignis_solver::Model, i: usize| -> Vec<f64> {
        (0..ny)
            .map(|j| model.gas().velocity_x[grid.cell(i, j)])
            .collect()
    };
    let mut last = column(&model, 1);
    loop {
        for _ in 0..50 {
            dt = model.step(dt).unwrap().dt_next;
        }
        let now = column(&model, 1);
        let change = now
            .iter()
            .zip(&last)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        last = now;
        if change < 1e-13 * U_PLATE || model.time() > 0.5 {
            break;
        }
    }
    // The exact steady state of the discrete balance, from the model's own θs and Kgs.
    let c = grid.cell(1, 1);
    let theta_s = 1.0 - model.cells().theta_g[c];
    let rho_g = model.cells().density_gas[c];
    let kgs = m.drag_coefficient(t, model.cells().theta_g[c], rho_g, 0.0);
    let kappa = h * h * theta_s * kgs / m.mu_gas;
    // Unknowns u_1..u_{ny−1}: −u_{j−1} + (2 + κ) u_j − u_{j+1} = 0, u_0 = U, and the top
    // row −u_{ny−2} + (1 + κ) u_{ny−1} = 0. Thomas algorithm.
    let k = ny - 1;
    let (mut cp, mut dp) = (vec![0.0; k], vec![0.0; k]);
    for r in 0..k {
        let diag = if r == k - 1 { 1.0 + kappa } else { 2.0 + kappa };
        let rhs = if r == 0 { U_PLATE } else { 0.0 };
        let (prev_c, prev_d) = if r == 0 {
            (0.0, 0.0)
        } else {
            (cp[r - 1], dp[r - 1])
        };
        let den = diag + prev_c; // sub-diagonal −1 times c'_{r−1} = −1
        cp[r] = -1.0 / den;
        dp[r] = (rhs + prev_d) / den;
    }
    let mut exact = vec![0.0; k];
    exact[k - 1] = dp[k - 1];
    for r in (0..k - 1).rev() {
        exact[r] = dp[r] - cp[r] * exact[r + 1];
    }
    eprintln!("κ = {kappa:.4}, t = {:.3e} s", model.time());
    for i in 0..nx {
        let u = column(&model, i);
        assert_eq!(u[0], U_PLATE, "column {i}: the first layer is the plate's");
        for j in 1..ny {
            let err = (u[j] - exact[j - 1]).abs() / exact[j - 1];
            if i == 1 {
                eprintln!(
                    "layer {j:2}: {:.9e} m/s, exact {:.9e}, rel {err:.1e}",
                    u[j],
                    exact[j - 1]
                );
            }
            assert!(
                err < 1e-9,
                "column {i} layer {j}: {} vs {}",
                u[j],
                exact[j - 1]
            );
        }
    }
}
