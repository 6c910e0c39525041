//! Diagnosis of the central hot spot of docs/equations.md §8.1 (docs/ignition-diagnosis.md): the solver driven
//! like `ignis run` (A8 source on the centre cell, off at 1e-4 s), printing the budgets that
//! separate *burnt* solid from solid *pushed out* through the open sides, and the state of the
//! hot cell and its neighbours.
//!
//! `cargo run --release -p ignis --example diagnose_hotspot -- [T_hot] [theta_g] [t_end] [n_print]`
//! Environment switches (sensitivity variants, all off by default):
//! `REGIME=gas` (A3 with the gas temperature), `SOLID_FIXED=1` (the solid cannot move),
//! `YIELD=<Pa>` (von Mises cap), `DRAG=<factor>` (drag_scale), `NU=<factor>` (nusselt_scale),
//! `SOURCE=solid` (all of the A8 energy into the solid), `NX=<cells>` (grid),
//! `SMOOTH_EXCHANGE=1` (`Params::smooth_solid_exchange`),
//! `TSF=<factor>` (`Params::time_step_factor`), `GRADIENT=faces`
//! (`Params::solid_pressure_gradient`),
//! `WATCH=<i>,<j>` with `WATCH_FROM=<s>`: one line per step from that time on for cell (i, j)
//! (its state and the step's Δt limit, to see what collapses Δt in a failing run; `dMs`, the
//! cell's smooth solid mass after the step minus the mass its volume constraint assumed,
//! `Model::constraint_solid_mass`).

use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::{RegimeTemperature, PBX9501};
use ignis_pic::{CellSeed, Particles};
use ignis_solver::{GasState, Model, Params};

fn env_f(name: &str) -> Option<f64> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let t_hot = args.first().copied().unwrap_or(1000.0);
    let theta_g = args.get(1).copied().unwrap_or(0.05);
    let t_end = args.get(2).copied().unwrap_or(1e-3);
    let n_print = args.get(3).copied().unwrap_or(50.0);
    let mut m = PBX9501;
    if std::env::var("REGIME").map(|v| v == "gas").unwrap_or(false) {
        m.regime_temperature = RegimeTemperature::Gas;
    }
    if let Some(y) = env_f("YIELD") {
        m.yield_stress = y;
    }
    if let Some(d) = env_f("DRAG") {
        m.drag_scale = d;
    }
    if let Some(d) = env_f("NU") {
        m.nusselt_scale = d;
    }
    let mut params = Params::default();
    if std::env::var("SOLID_FIXED").is_ok() {
        params.solid_fixed = true;
    }
    if std::env::var("GRADIENT")
        .map(|v| v == "faces")
        .unwrap_or(false)
    {
        params.solid_pressure_gradient = ignis_solver::SolidPressureGradient::Faces;
    }
    if let Some(f) = env_f("TSF") {
        params.time_step_factor = f;
    }
    if std::env::var("SMOOTH_EXCHANGE").is_ok() {
        params.smooth_solid_exchange = true;
    }
    let source_solid_only = std::env::var("SOURCE")
        .map(|v| v == "solid")
        .unwrap_or(false);
    let n = env_f("NX").map(|v| v as usize).unwrap_or(21);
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
    let mut model = Model::new(grid, b, m, params, gas, particles).unwrap();
    let (ic, jc) = (n / 2, n / 2);
    let hot = grid.cell(ic, jc);
    let nb = [
        grid.cell(ic + 1, jc),
        grid.cell(ic + 2, jc),
        grid.cell(ic + 3, jc),
        grid.cell(ic + 1, jc + 1),
    ];
    let t_heat = 1e-4;
    let v = model.cells();
    let mut qs = (1.0 - theta_g) * v.density_solid[hot] * m.cp_solid * (t_hot - t0) / t_heat;
    let mut qg = theta_g * v.density_gas[hot] * m.cp_gas * (t_hot - t0) / t_heat;
    if source_solid_only {
        qs += qg;
        qg = 0.0;
    }
    let mut q_s = vec![0.0; grid.n_cells()];
    let mut q_g = vec![0.0; grid.n_cells()];
    q_s[hot] = qs;
    q_g[hot] = qg;
    model.set_heat_sources(&q_s, &q_g);
    let b0 = model.budgets();
    let (ms0, mg0) = (b0.solid_mass, b0.gas_mass);
    let watch: Option<usize> = std::env::var("WATCH").ok().map(|w| {
        let ij: Vec<usize> = w.split(',').map(|v| v.trim().parse().unwrap()).collect();
        grid.cell(ij[0], ij[1])
    });
    let watch_from = env_f("WATCH_FROM").unwrap_or(0.0);
    let mut dt: f64 = 1e-8;
    let mut steps = 0u64;
    let mut rejected = 0u64;
    let mut heating = true;
    let mut next_print = 0.0;
    let dprint = t_end / n_print;
    println!(
        "# T_hot {t_hot} theta_g {theta_g}; burnt = Ms0 - Ms - solid_out (fractions of Ms0); \
         hot cell (i,j)=({ic},{jc}); nb = (i+1,j) (i+2,j) (i+3,j) (i+1,j+1)"
    );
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
                dt = info.dt_next;
                let t = model.time();
                if let Some(k) = watch.filter(|_| t >= watch_from) {
                    let c = model.cells();
                    let gs = model.gas();
                    println!(
                        "W t {t:.9e} dt {:.3e} next {:.3e} {:?} {:?} | dMs {:.4e} | p {:.6e} thg {:.6e} Mg {:.4e} Ms {:.6e} Tg {:.1} Ts {:.1} ug ({:.2}, {:.2}) us ({:.3}, {:.3}) R {:.3e} dp {:.3e} outer {} | Eimb {:.4e} H {:.6e} KE {:.4e} W {:.4e}",
                        info.dt,
                        info.dt_next,
                        info.limit,
                        info.limit_cell.map(|q| (q % grid.nx(), q / grid.nx())),
                        c.solid_mass[k] - model.constraint_solid_mass()[k],
                        gs.pressure[k],
                        c.theta_g[k],
                        gs.mass[k],
                        c.solid_mass[k],
                        gs.temperature[k],
                        c.temperature_solid[k],
                        gs.velocity_x[k],
                        gs.velocity_y[k],
                        c.velocity_solid_x[k],
                        c.velocity_solid_y[k],
                        c.reaction_rate[k],
                        info.max_pressure_change,
                        info.outer_iterations,
                        model.budgets().energy_imbalance(),
                        model.budgets().enthalpy,
                        model.budgets().kinetic_energy,
                        model.budgets().pressure_work,
                    );
                }
                if t >= next_print || (heating && (t - t_heat).abs() < 1e-15) {
                    let b = model.budgets();
                    let c = model.cells();
                    let tg = model.gas_temperature();
                    let p = model.pressure();
                    let burnt = (ms0 - b.solid_mass - b.solid_outflow) / ms0;
                    let pmax = p.iter().cloned().fold(0.0, f64::max);
                    let mut s = String::new();
                    for &k in std::iter::once(&hot).chain(nb.iter()) {
                        s += &format!(
                            " | Ts {:.0} Tg {:.0} thg {:.3} R {:.2e} Ms {:.2e}",
                            c.temperature_solid[k],
                            tg[k],
                            c.theta_g[k],
                            c.reaction_rate[k],
                            c.solid_mass[k]
                        );
                    }
                    let vsmax = (0..grid.n_cells())
                        .map(|k| c.velocity_solid_x[k].hypot(c.velocity_solid_y[k]))
                        .fold(0.0, f64::max);
                    let vg = model.gas();
                    let vgmax = (0..grid.n_cells())
                        .map(|k| vg.velocity_x[k].hypot(vg.velocity_y[k]))
                        .fold(0.0, f64::max);
                    println!(
                        "t {t:.4e} dt {:.1e} solid_left {:.4} burnt {:.4} pushed_out {:.4} gas_prod/Ms0 {:.4} \
                         p_hot {:.2}MPa p_max {:.2}MPa |us|max {vsmax:.1} |ug|max {vgmax:.1} Eimb {:.1e}{s}",
                        info.dt,
                        b.solid_mass / ms0,
                        burnt,
                        b.solid_outflow / ms0,
                        (b.gas_mass + b.gas_outflow - mg0) / ms0,
                        p[hot] / 1e6,
                        pmax / 1e6,
                        b.energy_imbalance() / b.enthalpy_initial,
                    );
                    if t >= next_print {
                        next_print += dprint;
                    }
                }
            }
            Err(e) => {
                if watch.is_some() && model.time() >= watch_from {
                    println!("E t {:.9e} h {h:.3e}: {e}", model.time());
                }
                rejected += 1;
                dt = h * 0.5;
                if rejected > 2000 {
                    panic!("too many rejections; last: {e}");
                }
            }
        }
    }
    eprintln!("steps {steps} rejected {rejected}");
}
