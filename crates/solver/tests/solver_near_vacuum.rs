//! Expansion into a near vacuum: the symmetric double rarefaction ("123 problem", Toro
//! §4.3.3, test 2) with the product gas of docs/equations.md §7, driven so hard that the exact
//! middle state has p*/p0 = 1e-8 (T* ≈ 0.006 T0).
//!
//! Checked: the run reaches the end at a time step set by the flow (no collapse), the gas
//! temperature stays positive, and the density matches the exact solution (L1 ≤ 4 % of ρ0,
//! the tolerance of the shock-tube test; measured 2.6 % on 200 upwind cells). Not checked,
//! and known to be wrong: the temperature of the near-vacuum cells. The exact middle
//! state is at 2.5 K; the scheme gives 300–1240 K there, because the kinetic energy the
//! upwind transport dissipates is returned to the enthalpy (the total-energy-consistent
//! choice of docs/numerics.md) and the middle cells hold almost no mass — the classical
//! internal-energy error of conservative schemes in this problem.

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_solver::{GasState, Params};

/// Exact symmetric double rarefaction of an ideal gas: left state (ρ0, −U, p0), right
/// (ρ0, +U, p0); u* = 0 and p* from the rarefaction branch.
struct DoubleRarefaction {
    g: f64,
    rho0: f64,
    p0: f64,
    u: f64,
    p_star: f64,
}

impl DoubleRarefaction {
    /// The speed U that gives the middle pressure ratio `ratio` = p*/p0.
    fn speed_for(g: f64, rho0: f64, p0: f64, ratio: f64) -> f64 {
        let c = (g * p0 / rho0).sqrt();
        2.0 * c / (g - 1.0) * (1.0 - ratio.powf((g - 1.0) / (2.0 * g)))
    }
    fn c0(&self) -> f64 {
        (self.g * self.p0 / self.rho0).sqrt()
    }
    /// Density at ξ = (x − x_mid)/t (symmetric).
    fn density(&self, xi: f64) -> f64 {
        let g = self.g;
        let xi = xi.abs();
        let c0 = self.c0();
        let c_star = c0 * (self.p_star / self.p0).powf((g - 1.0) / (2.0 * g));
        let rho_star = self.rho0 * (self.p_star / self.p0).powf(1.0 / g);
        let head = self.u + c0; // right rarefaction head (moves right)
        let tail = c_star; // right rarefaction tail, u* + c* with u* = 0
        if xi >= head {
            self.rho0
        } else if xi <= tail {
            rho_star
        } else {
            // Inside the right-facing fan: ξ = u + c and the Riemann invariant
            // u − 2c/(γ−1) = U − 2c0/(γ−1) give c = (2c0 − (γ−1)U + (γ−1)ξ)/(γ+1).
            let c = (2.0 * c0 - (g - 1.0) * self.u + (g - 1.0) * xi) / (g + 1.0);
            self.rho0 * (c / c0).powf(2.0 / (g - 1.0))
        }
    }
}

#[test]
fn expansion_into_near_vacuum_stays_positive_and_keeps_its_time_step() {
    let m = material();
    let g = m.cp_gas / (m.cp_gas - 1.0 / m.eos_bg);
    let n = 200;
    let grid = Grid::new(n, 1, 1.0, 1.0 / n as f64, [0.0, 0.0]).unwrap();
    let (p0, t0) = (1e6, 400.0);
    let rho0 = m.gas_density(p0, t0);
    let ratio = 1e-8;
    let u = DoubleRarefaction::speed_for(g, rho0, p0, ratio);
    let exact = DoubleRarefaction {
        g,
        rho0,
        p0,
        u,
        p_star: ratio * p0,
    };
    let mut gas = GasState::uniform(&grid, &m, 1.0, p0, t0, [0.0, 0.0]);
    for c in 0..n {
        gas.velocity_x[c] = if grid.cell_center(c)[0] < 0.5 { -u } else { u };
    }
    // The outer gas leaves through pressure sides at its own state (no wave from them);
    // walls above and below (a 1-D problem).
    let side = BoundaryCondition::Pressure {
        pressure: p0,
        temperature: t0,
    };
    let b = Boundaries {
        left: side,
        right: side,
        ..Boundaries::all(BoundaryCondition::Wall)
    };
    let mut model = gas_model(grid, b, m, Params::default(), gas);
    // Until the rarefaction heads are 0.1 m from the sides.
    let t_end = 0.4 / (u + exact.c0());
    let mut dt = 0.2 * grid.dx() / (u + exact.c0());
    let mut steps = 0;
    let mut min_dt = f64::INFINITY;
    let mut min_t = f64::INFINITY;
    while model.time() < t_end * (1.0 - 1e-12) {
        let step = dt.min(t_end - model.time());
        let info = model
            .step(step)
            .unwrap_or_else(|e| panic!("step {steps} at t = {:e} s: {e}", model.time()));
        steps += 1;
        min_dt = min_dt.min(info.dt);
        for &t in model.gas_temperature() {
            min_t = min_t.min(t);
        }
        dt = info.dt_next;
        assert!(
            steps < 20_000,
            "Δt collapsed: {steps} steps to t = {:e} of {t_end:e} s, last Δt = {dt:e} s \
             ({:?} in cell {:?})",
            model.time(),
            info.limit,
            info.limit_cell
        );
    }
    // The flow's own scale: an advective CFL step on the fastest signal.
    let dt_flow = grid.dx() / (u + exact.c0());
    let rho = &model.cells().density_gas;
    let mut l1 = 0.0;
    for c in 0..n {
        let x = grid.cell_center(c)[0];
        l1 += (rho[c] - exact.density((x - 0.5) / t_end)).abs() * grid.dx();
    }
    eprintln!(
        "U = {u:.1} m/s, {steps} steps, smallest Δt = {min_dt:.3e} s ({:.3} of h/(U + c0)), \
         lowest Tg = {min_t:.4e} K, L1(ρ)/ρ0 = {:.4}",
        min_dt / dt_flow,
        l1 / rho0
    );
    assert!(min_t > 0.0, "gas temperature reached {min_t} K");
    // The smallest step stays a fixed fraction of the flow's scale (a collapse gives
    // 1e-6 or less).
    assert!(min_dt > 0.01 * dt_flow, "smallest Δt {min_dt:e} s");
    // First-order upwind on 200 cells: the same 4 % of the shock-tube test.
    assert!(l1 <= 0.04 * rho0, "L1 = {} of ρ0", l1 / rho0);
}
