//! Gas-only shock tube against the exact Riemann solution (issue 4 item 5).
//!
//! Left p = 1 MPa, T = 500 K; right p = 0.1 MPa, T = 400 K; the product gas of
//! docs/equations.md §7 (ideal, γ = Cpg/(Cpg − 1/Bg)); 1 m, diaphragm at 0.5 m,
//! t = 0.5 ms (no wave reaches the walls at the ends).

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_solver::{Advection, GasState, Params};

/// Exact solution of the Riemann problem for an ideal gas (Toro, ch. 4).
struct Riemann {
    g: f64,
    l: [f64; 3],
    r: [f64; 3],
    p_star: f64,
    u_star: f64,
}

impl Riemann {
    fn sound(&self, s: [f64; 3]) -> f64 {
        (self.g * s[2] / s[0]).sqrt()
    }
    fn f(g: f64, p: f64, s: [f64; 3]) -> (f64, f64) {
        let (rho, pk) = (s[0], s[2]);
        let c = (g * pk / rho).sqrt();
        if p > pk {
            let a = 2.0 / ((g + 1.0) * rho);
            let b = (g - 1.0) / (g + 1.0) * pk;
            let q = (a / (p + b)).sqrt();
            ((p - pk) * q, q * (1.0 - 0.5 * (p - pk) / (p + b)))
        } else {
            let e = (g - 1.0) / (2.0 * g);
            let f = 2.0 * c / (g - 1.0) * ((p / pk).powf(e) - 1.0);
            (f, 1.0 / (rho * c) * (p / pk).powf(-(g + 1.0) / (2.0 * g)))
        }
    }
    /// `l`, `r` = (ρ, u, p).
    fn new(g: f64, l: [f64; 3], r: [f64; 3]) -> Self {
        let mut p = 0.5 * (l[2] + r[2]);
        for _ in 0..100 {
            let (fl, dl) = Self::f(g, p, l);
            let (fr, dr) = Self::f(g, p, r);
            let step = (fl + fr + r[1] - l[1]) / (dl + dr);
            p = (p - step).max(1e-6 * p);
            if step.abs() < 1e-15 * p {
                break;
            }
        }
        let u = 0.5 * (l[1] + r[1]) + 0.5 * (Self::f(g, p, r).0 - Self::f(g, p, l).0);
        Self {
            g,
            l,
            r,
            p_star: p,
            u_star: u,
        }
    }
    /// Speed of the right shock (the problem has p* > pR).
    fn shock_speed(&self) -> f64 {
        let g = self.g;
        let cr = self.sound(self.r);
        self.r[1]
            + cr * ((g + 1.0) / (2.0 * g) * self.p_star / self.r[2] + (g - 1.0) / (2.0 * g)).sqrt()
    }
    fn rho_star_right(&self) -> f64 {
        let g = self.g;
        let q = self.p_star / self.r[2];
        let k = (g - 1.0) / (g + 1.0);
        self.r[0] * (q + k) / (k * q + 1.0)
    }
    /// Density at similarity coordinate ξ = x/t (left rarefaction, right shock).
    fn density(&self, xi: f64) -> f64 {
        let g = self.g;
        let cl = self.sound(self.l);
        if xi < self.u_star {
            let rho_sl = self.l[0] * (self.p_star / self.l[2]).powf(1.0 / g);
            let c_sl = cl * (self.p_star / self.l[2]).powf((g - 1.0) / (2.0 * g));
            let head = self.l[1] - cl;
            let tail = self.u_star - c_sl;
            if xi < head {
                self.l[0]
            } else if xi > tail {
                rho_sl
            } else {
                let k = 2.0 / (g + 1.0) + (g - 1.0) / ((g + 1.0) * cl) * (self.l[1] - xi);
                self.l[0] * k.powf(2.0 / (g - 1.0))
            }
        } else if xi < self.shock_speed() {
            self.rho_star_right()
        } else {
            self.r[0]
        }
    }
}

struct Run {
    l1: f64,
    shock_error_cells: f64,
}

fn run(n: usize, advection: Advection) -> Run {
    let m = material();
    let gamma = m.cp_gas / (m.cp_gas - 1.0 / m.eos_bg);
    let grid = Grid::new(n, 1, 1.0, 1.0 / n as f64, [0.0, 0.0]).unwrap();
    let (pl, tl, pr, tr) = (1e6, 500.0, 1e5, 400.0);
    let v = grid.cell_volume();
    let mut gas = GasState::uniform(&grid, &m, 1.0, pr, tr, [0.0, 0.0]);
    for c in 0..n {
        if grid.cell_center(c)[0] < 0.5 {
            gas.pressure[c] = pl;
            gas.temperature[c] = tl;
            gas.mass[c] = m.gas_density(pl, tl) * v;
        }
    }
    let b = Boundaries::all(BoundaryCondition::Wall);
    let params = Params {
        advection,
        ..Params::default()
    };
    let mut model = gas_model(grid, b, m, params, gas);
    let exact = Riemann::new(
        gamma,
        [m.gas_density(pl, tl), 0.0, pl],
        [m.gas_density(pr, tr), 0.0, pr],
    );
    // Acoustic CFL 0.4 on the fastest signal of the exact solution.
    let c_star = (gamma * exact.p_star / exact.rho_star_right()).sqrt();
    let smax = exact
        .shock_speed()
        .max(exact.u_star + c_star)
        .max(exact.sound(exact.l));
    let t_end = 5e-4;
    let steps = (t_end / (0.4 * grid.dx() / smax)).ceil() as usize;
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        model.step(dt).unwrap();
    }
    let rho = &model.cells().density_gas;
    let mut l1 = 0.0;
    for c in 0..n {
        let x = grid.cell_center(c)[0];
        l1 += (rho[c] - exact.density((x - 0.5) / t_end)).abs() * grid.dx();
    }
    // Numerical shock: rightmost cell above the mid density between ρ*R and ρR.
    let mid = 0.5 * (exact.rho_star_right() + exact.r[0]);
    let last = (0..n).rev().find(|&c| rho[c] > mid).unwrap();
    // Linear interpolation of the crossing between cell centres.
    let (x0, x1) = (grid.cell_center(last)[0], grid.cell_center(last + 1)[0]);
    let xs = x0 + (rho[last] - mid) / (rho[last] - rho[last + 1]) * (x1 - x0);
    let xs_exact = 0.5 + exact.shock_speed() * t_end;
    Run {
        l1: l1 / 1.0,
        shock_error_cells: (xs - xs_exact).abs() / grid.dx(),
    }
}

#[test]
fn shock_tube_matches_exact_riemann_solution() {
    let m = material();
    let rho_l = m.gas_density(1e6, 500.0);
    let r = run(400, Advection::Upwind);
    eprintln!(
        "400 cells upwind: L1/ρL = {:.4}, shock off by {:.2} cells",
        r.l1 / rho_l,
        r.shock_error_cells
    );
    // About twice the measured errors (L1 0.64 % of ρL, shock 0.13 cells).
    assert!(r.l1 <= 0.013 * rho_l, "L1 = {} of ρL", r.l1 / rho_l);
    assert!(
        r.shock_error_cells <= 0.3,
        "shock off by {} cells",
        r.shock_error_cells
    );
}

#[test]
fn shock_tube_error_falls_with_refinement() {
    let runs: Vec<Run> = [200, 400, 800]
        .iter()
        .map(|&n| run(n, Advection::Upwind))
        .collect();
    for r in &runs {
        eprintln!("shock off by {:.2} cells", r.shock_error_cells);
    }
    let errs: Vec<f64> = runs.iter().map(|r| r.l1).collect();
    eprintln!("L1 errors 200/400/800: {errs:?}");
    assert!(errs[1] < errs[0] && errs[2] < errs[1], "{errs:?}");
}

#[test]
fn shock_tube_second_order_option() {
    let m = material();
    let rho_l = m.gas_density(1e6, 500.0);
    let r = run(400, Advection::VanLeer);
    let up = run(400, Advection::Upwind);
    eprintln!(
        "400 cells van Leer: L1/ρL = {:.4} (upwind {:.4}), shock off by {:.2} cells",
        r.l1 / rho_l,
        up.l1 / rho_l,
        r.shock_error_cells
    );
    // About twice the measured errors (L1 0.55 % of ρL, shock 0.42 cells).
    assert!(r.l1 <= 0.011 * rho_l, "L1 = {} of ρL", r.l1 / rho_l);
    assert!(
        r.shock_error_cells <= 0.9,
        "shock off by {} cells",
        r.shock_error_cells
    );
    // The limited reconstruction must be at least as accurate as upwind.
    assert!(r.l1 <= up.l1);
}

/// Finer convergence study (not in CI: ~1 min in the dev profile). Run with
/// `cargo test -p ignis-solver --test solver_shock_tube -- --ignored --nocapture`.
#[test]
#[ignore]
fn shock_tube_convergence_study() {
    let m = material();
    let rho_l = m.gas_density(1e6, 500.0);
    let mut prev = f64::INFINITY;
    for n in [400, 800, 1600, 3200] {
        for adv in [Advection::Upwind, Advection::VanLeer] {
            let r = run(n, adv);
            eprintln!(
                "{n} cells {adv:?}: L1/ρL = {:.5}, shock off by {:.2} cells",
                r.l1 / rho_l,
                r.shock_error_cells
            );
            if adv == Advection::Upwind {
                assert!(r.l1 < prev);
                prev = r.l1;
            }
        }
    }
}
