//! State handling: bit-exact checkpoints, unchanged state after a rejected step,
//! identical results for 1 and 2 threads, the heat-source hook (A8).

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid, SolidAtPressureSides};
use ignis_solver::{Checkpoint, Model, Params, StepError};

/// A small hot-spot box: pressure sides, θg = 5 %, a heated centre cell.
fn hot_box(params: Params) -> Model {
    let m = material();
    let grid = Grid::new(7, 7, 7e-3, 7e-3, [0.0, 0.0]).unwrap();
    let (p, t) = (50.33e6, 300.0);
    let mut model = mixture_model(
        grid,
        pressure_box(p, t),
        m,
        params,
        0.95,
        p,
        t,
        [0.0; 2],
        [0.0; 2],
        2,
    );
    let mut q = vec![0.0; grid.n_cells()];
    q[grid.cell(3, 3)] = 2e13;
    model.set_heat_sources(&q, &q);
    model
}

fn run(model: &mut Model, steps: usize) {
    let mut dt: f64 = 1e-8;
    for _ in 0..steps {
        dt = model.step(dt).unwrap().dt_next;
    }
}

#[test]
fn checkpoint_round_trip_is_bit_exact() {
    let mut a = hot_box(Params::default());
    run(&mut a, 30);
    let json = serde_json::to_string(&a.checkpoint()).unwrap();
    let ck: Checkpoint = serde_json::from_str(&json).unwrap();
    let m = material();
    let grid = *a.grid();
    let (p, t) = (50.33e6, 300.0);
    let mut b = Model::from_checkpoint(grid, pressure_box(p, t), m, Params::default(), ck).unwrap();
    assert_eq!(a.checkpoint(), b.checkpoint());
    run(&mut a, 30);
    run(&mut b, 30);
    assert_eq!(a.checkpoint(), b.checkpoint(), "continued runs differ");
}

#[test]
fn rejected_step_leaves_the_state_unchanged() {
    let mut model = hot_box(Params {
        max_outer_iterations: 1,
        outer_tolerance: 1e-300,
        ..Params::default()
    });
    let before = model.checkpoint();
    let err = model.step(1e-7).unwrap_err();
    assert!(matches!(err, StepError::OuterIterations { .. }), "{err:?}");
    assert_eq!(model.checkpoint(), before);
    assert!(matches!(
        model.step(-1.0),
        Err(StepError::BadTimeStep { .. })
    ));
    assert_eq!(model.checkpoint(), before);
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let with = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut m = hot_box(Params::default());
            run(&mut m, 40);
            m.checkpoint()
        })
    };
    assert_eq!(with(1), with(2));
}

#[test]
fn heat_source_energy_enters_the_budget() {
    // A closed cell, inert, no flow: the enthalpy rises by q V Δt per step plus the
    // pressure work, and the budget closes to round-off.
    let m = material();
    let grid = Grid::new(1, 1, 1e-3, 1e-3, [0.0, 0.0]).unwrap();
    let params = Params {
        reaction: ignis_solver::ReactionModel::Inert,
        ..Params::default()
    };
    let mut model = mixture_model(
        grid,
        Boundaries::all(BoundaryCondition::Wall),
        m,
        params,
        0.95,
        50.33e6,
        300.0,
        [0.0; 2],
        [0.0; 2],
        2,
    );
    let q = 1e12;
    model.set_heat_sources(&[q], &[0.0]);
    let dt = 1e-7;
    for _ in 0..100 {
        model.step(dt).unwrap();
    }
    let b = model.budgets();
    let want = q * grid.cell_volume() * dt * 100.0;
    // Source energy: the sum of q V Δt (round-off).
    assert!((b.source_energy - want).abs() <= 1e-12 * want);
    assert!(
        b.energy_imbalance().abs() <= 1e-12 * b.enthalpy,
        "{:e}",
        b.energy_imbalance()
    );
    // The solid was heated: ~ q Δt·100/(ρs Cps) ≈ 3.2 K.
    let ts = model.cells().temperature_solid[0];
    assert!(ts > 302.0 && ts < 304.0, "{ts}");
    model.clear_heat_sources();
}

#[test]
fn budgets_close_with_solid_leaving_through_a_pressure_side() {
    // Mixture streaming at 20 m/s (no slip) out through the right side, the solid free to
    // leave (A14 `free`): particles leave and take their mass and enthalpy with them
    // (solid_outflow, enthalpy_outflow).
    let m = material();
    let grid = Grid::new(8, 1, 8e-3, 1e-3, [0.0, 0.0]).unwrap();
    let (p, t) = (1e6, 300.0);
    let mut b = pressure_box(p, t);
    b.bottom = BoundaryCondition::Wall;
    b.top = BoundaryCondition::Wall;
    b.solid_at_pressure_sides = SolidAtPressureSides::Free;
    let params = Params {
        reaction: ignis_solver::ReactionModel::Inert,
        ..Params::default()
    };
    let mut model = mixture_model(grid, b, m, params, 0.5, p, t, [20.0, 0.0], [20.0, 0.0], 2);
    let b0 = model.budgets();
    let mut dt: f64 = 1e-8;
    while model.budgets().solid_outflow < 0.2 * b0.solid_mass {
        dt = model.step(dt).unwrap().dt_next;
        assert!(model.time() < 1e-3, "no outflow");
    }
    let b1 = model.budgets();
    let mass = b1.solid_mass + b1.gas_mass + b1.solid_outflow + b1.gas_outflow;
    let mass_err = (mass - b0.solid_mass - b0.gas_mass).abs() / (b0.solid_mass + b0.gas_mass);
    let energy_err = b1.energy_imbalance().abs() / b0.enthalpy;
    // Round-off budgets (1e-12 relative).
    assert!(mass_err <= 1e-12, "mass {mass_err:e}");
    assert!(energy_err <= 1e-12, "energy {energy_err:e}");
}
