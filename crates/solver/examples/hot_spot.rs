//! The paper's central hot spot (docs/equations.md §8.1) driven by the solver alone, with the
//! run-loop logic a driver needs (follow `dt_next`, halve on a rejected step). Prints a
//! line every `--every` steps. Usage:
//! `cargo run --release -p ignis-solver --example hot_spot -- [T_hot] [theta_g] [t_end]`.

use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::PBX9501;
use ignis_pic::{CellSeed, Particles};
use ignis_solver::{GasState, Model, Params};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let t_hot = args.first().copied().unwrap_or(700.0);
    let theta_g = args.get(1).copied().unwrap_or(0.05);
    let t_end = args.get(2).copied().unwrap_or(1e-3);
    let m = PBX9501;
    let n = 21;
    let grid = Grid::new(n, n, 0.0254, 0.0254, [0.0, 0.0]).unwrap();
    let (p0, t0) = (50.33e6, 300.0);
    let rho_s = m.solid_density(p0, t0);
    let particles = Particles::seed(&grid, 2, |_| {
        Some(CellSeed {
            density: rho_s,
            solid_fraction: 1.0 - theta_g,
            temperature: t0,
            velocity: [0.0; 2],
        })
    })
    .unwrap();
    let gas = GasState::uniform(&grid, &m, theta_g, p0, t0, [0.0; 2]);
    let b = Boundaries::all(BoundaryCondition::Pressure {
        pressure: p0,
        temperature: t0,
    });
    let mut model = Model::new(grid, b, m, Params::default(), gas, particles).unwrap();
    let hot = grid.cell(n / 2, n / 2);
    let t_heat = 1e-4;
    let v = model.cells();
    let qs = (1.0 - theta_g) * v.density_solid[hot] * m.cp_solid * (t_hot - t0) / t_heat;
    let qg = theta_g * v.density_gas[hot] * m.cp_gas * (t_hot - t0) / t_heat;
    let mut q_s = vec![0.0; grid.n_cells()];
    let mut q_g = vec![0.0; grid.n_cells()];
    q_s[hot] = qs;
    q_g[hot] = qg;
    model.set_heat_sources(&q_s, &q_g);
    let ms0 = model.budgets().solid_mass;
    let total0 = ms0 + model.budgets().gas_mass;
    let mut dt: f64 = 1e-8;
    let mut steps = 0u64;
    let mut rejected = 0u64;
    let mut heating = true;
    let mut next_print = 0.0;
    let mut last_imb = 0.0;
    while model.time() < t_end {
        if heating && model.time() >= t_heat {
            model.clear_heat_sources();
            heating = false;
        }
        let mut h = dt.min(t_end - model.time());
        if heating {
            h = h.min(t_heat - model.time()).max(1e-15);
        }
        match model.step(h) {
            Ok(info) => {
                steps += 1;
                let b = model.budgets();
                let imb = b.energy_imbalance();
                if (imb - last_imb).abs() > 1e-9 * b.enthalpy_initial {
                    eprintln!(
                        "energy jump {:.3e} J/m at t = {:.4e} (step {steps}): burn fraction {:.3e}, outer {}, solid {:.6}",
                        imb - last_imb,
                        model.time(),
                        info.max_burn_fraction,
                        info.outer_iterations,
                        b.solid_mass / ms0
                    );
                }
                last_imb = imb;
                dt = info.dt_next;
                if model.time() >= next_print {
                    let b = model.budgets();
                    let tg = model.gas_temperature().iter().cloned().fold(0.0, f64::max);
                    let ts = model
                        .cells()
                        .temperature_solid
                        .iter()
                        .cloned()
                        .fold(0.0, f64::max);
                    let pm = model.pressure().iter().cloned().fold(0.0, f64::max);
                    println!(
                        "t {:.4e} steps {steps} rej {rejected} dt {:.2e} ({:?}) solid {:.4} Tg_max {tg:.1} Ts_max {ts:.1} p_max {pm:.3e} outer {} E_imb {:.2e} M_imb {:.2e}",
                        model.time(),
                        info.dt,
                        info.limit,
                        b.solid_mass / ms0,
                        info.outer_iterations,
                        b.energy_imbalance() / b.enthalpy_initial,
                        (b.solid_mass + b.gas_mass + b.gas_outflow + b.solid_outflow - total0) / total0,
                    );
                    next_print += t_end / 40.0;
                }
            }
            Err(e) => {
                rejected += 1;
                dt = h * 0.5;
                if rejected > 200 {
                    panic!("too many rejections; last: {e}");
                }
                eprintln!("rejected at t = {:.4e}: {e}", model.time());
            }
        }
    }
}
