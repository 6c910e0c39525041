//! A cell with no particle centre of its own still holds smooth solid mass (the particles
//! of the neighbouring cells reach into it through the shape functions), and that solid's
//! volume enters the cell's pressure equation. Its temperature must be the temperature of
//! the particles it comes from, not the cell's gas temperature.
//!
//! Found in the violent phase of a GO run (`hotspot-2pct` at 953 K, 2.9 ms): with Ts := Tg
//! in such a cell, the gas expanding along a pressure side cooled the smooth solid with it,
//! the solid's thermal contraction gave the gas more room, and gas and "solid" ran away
//! together to 0 K (Δt collapsed, the run failed). The same rule also gave the burnt-out hot
//! cell of every hot-spot run a smooth solid at the flame temperature (~1800 K) instead of
//! the ~440 K of the neighbouring particles.
//!
//! Set-up: a 5 × 5 box at 50.33 MPa with pressure sides, 300 K solid (θs = 0.95,
//! 2 × 2 particles per cell) everywhere except the centre cell, which has no particles; its
//! gas is hot (1500 K) and fills what the smooth solid leaves of it. No reaction, so the
//! centre's smooth solid has nothing to exchange heat with. After a few steps the centre's
//! solid temperature must be the smooth particle temperature (300 K, to the 0.5 K the
//! neighbouring particles can have changed by), and the cell's volume constraint
//! θg + Ms / (ρs(p, Ts) V) = 1 must hold with that temperature to 1 % of the shift of θs
//! that Ts = 1500 K would give (computed in the test; the view's smooth mass is gathered
//! from the moved particles, so the closure is not exact to round-off).

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_pic::{CellSeed, Particles};
use ignis_solver::{GasState, Model, Params, ReactionModel};

const N: usize = 5;
const P: f64 = 50.33e6;
const T0: f64 = 300.0;
const T_HOT: f64 = 1500.0;
const THETA_S: f64 = 0.95;

/// The 5 × 5 box of both tests: 300 K solid (θs = 0.95, 2 × 2 particles per cell) in every
/// cell but the centre, which has no particles; the centre's gas at 1500 K fills what the
/// smooth solid leaves of it. Returns the model and the centre cell.
fn centre_without_particles(b: Boundaries, params: Params) -> (Model, usize) {
    let m = material();
    let grid = Grid::new(N, N, 5e-3, 5e-3, [0.0, 0.0]).unwrap();
    let centre = grid.cell(N / 2, N / 2);
    let rho_s = m.solid_density(P, T0);
    let v = grid.cell_volume();
    let seed = || {
        Particles::seed(&grid, 2, |c| {
            (c != centre).then_some(CellSeed {
                density: rho_s,
                solid_fraction: THETA_S,
                temperature: T0,
                velocity: [0.0; 2],
            })
        })
        .unwrap()
    };
    let gas0 = GasState::uniform(&grid, &m, 1.0 - THETA_S, P, T0, [0.0; 2]);
    // The smooth solid mass the centre receives from its neighbours (a first model, only
    // to read it), then gas filling the rest of the centre at T_HOT.
    let probe = Model::new(grid, b.clone(), m, params, gas0.clone(), seed()).unwrap();
    let ms_centre = probe.cells().solid_mass[centre];
    assert!(
        ms_centre > 0.1 * rho_s * v,
        "the centre should receive smooth solid from its neighbours: {ms_centre:e} kg"
    );
    let mut gas = gas0;
    gas.temperature[centre] = T_HOT;
    gas.mass[centre] = m.gas_density(P, T_HOT) * (1.0 - ms_centre / (rho_s * v)) * v;
    (Model::new(grid, b, m, params, gas, seed()).unwrap(), centre)
}

#[test]
fn smooth_solid_in_a_cell_without_particles_keeps_the_particles_temperature() {
    let m = material();
    let (t0, t_hot) = (T0, T_HOT);
    let params = Params {
        reaction: ReactionModel::Inert,
        ..Params::default()
    };
    let (mut model, centre) = centre_without_particles(pressure_box(P, T0), params);
    let v = model.grid().cell_volume();
    let mut dt = 1e-8;
    for _ in 0..5 {
        dt = model.step(dt).unwrap().dt_next;
    }
    let cells = model.cells();
    let ts = cells.temperature_solid[centre];
    assert!(
        (ts - t0).abs() < 0.5,
        "the centre's smooth solid should be at the particles' {t0} K, got {ts} K (gas {} K)",
        model.gas_temperature()[centre]
    );
    let pc = model.pressure()[centre];
    let ms = cells.solid_mass[centre];
    let closure = cells.theta_g[centre] + ms / (m.solid_density(pc, t0) * v);
    // What the hot reading would change in the solid fraction: the size to resolve.
    let hot_shift = ms / v * (1.0 / m.solid_density(pc, t_hot) - 1.0 / m.solid_density(pc, t0));
    assert!(
        (closure - 1.0).abs() < 0.01 * hot_shift,
        "θg + θs(Ts = {t0} K) = {closure} in the centre (should be 1 within 1 % of the \
         {hot_shift:.3e} the 1500 K reading would move θs)"
    );
    // The gas there is still hot: it kept its own temperature (nothing to exchange with).
    assert!(model.gas_temperature()[centre] > 1000.0);
}

/// With `Params::smooth_solid_exchange` (experimental, off by default) the same centre's hot
/// gas exchanges heat with the smooth solid and the heat goes to the neighbouring
/// particles: after 2 µs (~20 of the exchange's relaxation times here) the gas must be
/// within 1 % of the initial 1200 K difference of the centre's smooth solid temperature,
/// the particles around it must have warmed, and
/// the model's energy budget must close to 1e-10 of its enthalpy (without the transfer to
/// the particles they do not warm: checked by disabling it). Without the option the gas
/// stays hot (no exchange partner).
#[test]
fn smooth_solid_exchange_cools_the_gas_and_conserves_energy() {
    let run = |smooth: bool| {
        let params = Params {
            reaction: ReactionModel::Inert,
            smooth_solid_exchange: smooth,
            ..Params::default()
        };
        let (mut model, centre) =
            centre_without_particles(Boundaries::all(BoundaryCondition::Wall), params);
        let h0 = model.budgets().enthalpy;
        let mut dt = 1e-8;
        while model.time() < 2e-6 {
            dt = model.step(dt).unwrap().dt_next;
        }
        let b = model.budgets();
        let t_max_particle = model
            .particles()
            .columns()
            .temperature
            .iter()
            .fold(0.0f64, |a, &t| a.max(t));
        (
            model.gas_temperature()[centre] - model.cells().temperature_solid[centre],
            t_max_particle,
            b.energy_imbalance().abs() / h0,
        )
    };
    let (t0, t_hot) = (T0, T_HOT);
    let (d_off, tp_off, e_off) = run(false);
    let (d_on, tp_on, e_on) = run(true);
    eprintln!("Tg - Ts in the centre after 2 µs: {d_off} K (off), {d_on} K (on)");
    assert!(
        d_off > 0.5 * (t_hot - t0),
        "without the option the gas keeps its heat: Tg − Ts = {d_off} K"
    );
    assert!(
        d_on.abs() < 0.01 * (t_hot - t0),
        "with the option the gas should relax to the smooth solid: Tg − Ts = {d_on} K"
    );
    assert!(
        tp_on > tp_off,
        "the neighbouring particles should warm: {tp_on} vs {tp_off} K"
    );
    assert!(
        e_off < 1e-10 && e_on < 1e-10,
        "energy imbalance {e_off:e} (off), {e_on:e} (on)"
    );
}
