//! The pressure-change limit of Δt ignores a cell whose gas is vanishing
//! (θg < `VANISHING_FRACTION`): there the pressure is the solid's, whose EOS is linear in p,
//! so the Newton update is exact and nothing about the gas needs a short step. Without
//! that exemption a compacted cell next to a burning one (θg ~ 1e-11, seen next to the
//! sliding plate at 8.6 ms) cut Δt from 1.5e-7 s to 1e-11 s and the run never reached its
//! verdict.
//!
//! Set-up: a 5 × 5 mixture box with pressure sides and the same θg in every cell (a
//! uniform fraction, so that the node-smoothed solid fraction of the cells is the seeded
//! one); the centre cell's solid is heated strongly, and its thermal expansion compresses
//! the centre's gas. With θg = 1e-3 (a gas to protect) the pressure-change rule must set
//! Δt in the centre; with θg = 1e-9 (vanishing) it must not.

mod common;

use common::*;
use ignis_grid::Grid;
use ignis_solver::{DtLimit, Params, ReactionModel, VANISHING_FRACTION};

/// Steps the box 40 times at its recommended Δt; returns the limits seen with their cells
/// and the gas fraction of the limiting cell (of the centre for the global limits).
fn limits(theta_g: f64) -> Vec<(DtLimit, Option<usize>, f64)> {
    let m = material();
    let n = 5;
    let grid = Grid::new(n, n, 5e-3, 5e-3, [0.0, 0.0]).unwrap();
    let (p, t0) = (50.33e6, 300.0);
    let centre = grid.cell(2, 2);
    // The temperature rule is switched off (a huge allowed change) so that the
    // pressure-change rule is the one under test.
    let params = Params {
        reaction: ReactionModel::Inert,
        max_temperature_change: 1e6,
        ..Params::default()
    };
    let mut model = mixture_model(
        grid,
        pressure_box(p, t0),
        m,
        params,
        1.0 - theta_g,
        p,
        t0,
        [0.0; 2],
        [0.0; 2],
        2,
    );
    let mut q = vec![0.0; grid.n_cells()];
    q[centre] = 1e16;
    model.set_heat_sources(&q, &vec![0.0; grid.n_cells()]);
    let mut dt = 1e-8;
    let mut out = Vec::new();
    for _ in 0..40 {
        // A rejected step is retried with half the Δt, as the driver's run loop does
        // (with θg = 1e-9 the centre's last gas, θg ~ 1e-11, is squeezed out at the elastic
        // CFL and a step can overdraw it by round-off of the volume residual).
        let mut tries = 0;
        let info = loop {
            match model.step(dt) {
                Ok(info) => break info,
                Err(e) if tries < 10 => {
                    eprintln!("θg {theta_g}: {e}; retried with Δt/2");
                    tries += 1;
                    dt *= 0.5;
                }
                Err(e) => panic!("θg {theta_g}: {e}"),
            }
        };
        let theta = model.cells().theta_g[info.limit_cell.unwrap_or(centre)];
        out.push((info.limit, info.limit_cell, theta));
        dt = info.dt_next;
    }
    out
}

#[test]
fn a_vanishing_gas_does_not_limit_the_step_by_its_pressure_change() {
    let centre = 2 + 5 * 2;
    const { assert!(1e-9 < VANISHING_FRACTION && 1e-3 > VANISHING_FRACTION) };
    let with_gas = limits(1e-3);
    assert!(
        with_gas
            .iter()
            .any(|(l, c, _)| *l == DtLimit::PressureChange && *c == Some(centre)),
        "with θg = 1e-3 the centre's pressure change should limit Δt: {with_gas:?}"
    );
    let vanishing = limits(1e-9);
    assert!(
        vanishing
            .iter()
            .all(|(l, c, _)| !(*l == DtLimit::PressureChange && *c == Some(centre))),
        "a vanishing gas set the pressure-change limit: {vanishing:?}"
    );
    // Where the pressure-change rule does act in the vanishing run, it is in a cell whose
    // gas is not vanishing (the expanding centre pushes solid out of its diagonal
    // neighbours, whose pores open to θg ~ 5e-3).
    for (l, c, theta) in &vanishing {
        if *l == DtLimit::PressureChange {
            assert!(
                *theta >= VANISHING_FRACTION,
                "cell {c:?} with θg = {theta:e} set the pressure-change limit"
            );
        }
    }
}
