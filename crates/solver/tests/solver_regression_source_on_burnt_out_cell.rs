//! Regression: a cell heated without pause (5e12 W/m³ on both phases, the benchmark's
//! hot spot) burns out (at t ≈ 1.7e-4 s with the default exchange slip, ≈ 3e-4 s with the
//! cell-mean one); its heat source then met a cell with no particles of its own, the smooth
//! solid mass was scaled by 0/0 and the NaN reached the pressure matrix (CG:
//! "non-positive-definite operator"). A run loop that follows `dt_next` (and halves Δt on a
//! rejected step, as the driver does) must get through the burn-out — the step at which the
//! cell is left without particle centres, seen as its heat-exchange coefficient dropping to
//! zero — and 200 steps beyond it with closed budgets, which also pinned a 1.4e-8 energy
//! loss: spent particles deleted in the burn had not yet received the step's temperature
//! increment. (Heating a burnt-out cell on drives its gas to 4e4 K and more within 1e-4 s,
//! where the outer iterations stagnate and Δt collapses — the physics of that input, not
//! tested here.)

use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::PBX9501;
use ignis_pic::{CellSeed, Particles};
use ignis_solver::{GasState, Model, Params, StepError};

#[test]
fn heat_source_on_a_burnt_out_cell_runs_through() {
    let m = PBX9501;
    let n = 21;
    let grid = Grid::new(n, n, 0.0254, 0.0254, [0.0, 0.0]).unwrap();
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
    let mut model = Model::new(grid, b, m, Params::default(), gas, particles).unwrap();
    let mut q = vec![0.0; grid.n_cells()];
    q[grid.cell(n / 2, n / 2)] = 5e12;
    model.set_heat_sources(&q, &q);
    let b0 = model.budgets();
    let mut dt: f64 = 1e-8;
    let mut rejected = 0;
    let c = grid.cell(n / 2, n / 2);
    let mut had_particles = false;
    let mut steps_after = None;
    while steps_after.is_none_or(|k| k < 200) {
        assert!(model.time() < 4e-4, "no burn-out by {} s", model.time());
        match model.step(dt) {
            Ok(info) => {
                dt = info.dt_next;
                let ke = model.cells().heat_exchange_coefficient[c];
                had_particles |= ke > 0.0;
                steps_after = match steps_after {
                    Some(k) => Some(k + 1),
                    None if had_particles && ke == 0.0 => Some(0),
                    None => None,
                };
            }
            Err(StepError::LinearSolver { source, .. }) => panic!("linear solver failed: {source}"),
            Err(e) => {
                eprintln!("rejected at t = {:.4e}: {e}", model.time());
                rejected += 1;
                dt *= 0.5;
                assert!(rejected < 20, "too many rejected steps");
            }
        }
    }
    let b1 = model.budgets();
    let total0 = b0.solid_mass + b0.gas_mass;
    let mass = b1.solid_mass + b1.gas_mass + b1.gas_outflow + b1.solid_outflow;
    assert!((mass - total0).abs() <= 1e-12 * total0);
    // Energy: round-off plus the outer-iteration tolerance over thousands of steps.
    assert!(
        b1.energy_imbalance().abs() <= 1e-10 * b0.enthalpy,
        "{:e}",
        b1.energy_imbalance() / b0.enthalpy
    );
}
