//! Regression: the solid temperature increments of a heated cell went back to the
//! particles through the nodes, which smeared every increment over 3 × 3 cells each
//! step (a hot spot heated towards 800 K reached 383 K). Temperature increments now go
//! to the particles of the cell (nearest-cell gather and scatter), so a heated cell keeps
//! its heat: with the exchange off, the solid of the cell gains exactly q V t.

mod common;

use common::*;
use ignis_grid::Grid;
use ignis_solver::{Params, ReactionModel};

#[test]
fn heated_cell_keeps_its_heat() {
    let m = material();
    let n = 7;
    let grid = Grid::new(n, n, 7e-3, 7e-3, [0.0, 0.0]).unwrap();
    let (p, t0, theta_s) = (50.33e6, 300.0, 0.95);
    let params = Params {
        heat_exchange: false,
        reaction: ReactionModel::Inert,
        ..Params::default()
    };
    let mut model = mixture_model(
        grid,
        pressure_box(p, t0),
        m,
        params,
        theta_s,
        p,
        t0,
        [0.0; 2],
        [0.0; 2],
        2,
    );
    let hot = grid.cell(3, 3);
    let ms_hot = model.particles().totals().mass / (n * n) as f64;
    let mut q = vec![0.0; grid.n_cells()];
    q[hot] = 1e12;
    model.set_heat_sources(&q, &vec![0.0; grid.n_cells()]);
    let dt = 1e-7;
    let steps = 200;
    for _ in 0..steps {
        model.step(dt).unwrap();
    }
    // Exact: ΔT = q V t / (Ms Cps) for the particles of the cell (≈ 1.6 K here); the
    // particles move by < 1e-6 of a cell, so none changes cell. 1e-9 relative.
    let want = t0 + q[hot] * grid.cell_volume() * dt * steps as f64 / (ms_hot * m.cp_solid);
    let ts = model.cells().temperature_solid[hot];
    assert!(
        (ts - want).abs() <= 1e-9 * want,
        "hot cell {ts} K, want {want} K"
    );
    // Its neighbours are not heated (round-off).
    let nb = model.cells().temperature_solid[grid.cell(2, 3)];
    assert!((nb - t0).abs() < 1e-9, "neighbour {nb}");
}
