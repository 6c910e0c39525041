//! The benchmark's hot-spot box (benches/step.rs) stepped `steps` times at the model's
//! own Δt, for instruction counts:
//! `valgrind --tool=callgrind target/release/examples/step_profile [n] [steps]`.
//! Prints a digest of the final state (to compare optimizations for round-off).

use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::PBX9501;
use ignis_pic::{CellSeed, Particles};
use ignis_solver::{GasState, Model, Params};

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let n = args.first().copied().unwrap_or(21);
    let steps = args.get(1).copied().unwrap_or(200);
    let m = PBX9501;
    let l = 0.0254;
    let grid = Grid::new(n, n, l, l, [0.0, 0.0]).unwrap();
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
    q[grid.cell(n / 2, n / 2)] = 1e11;
    model.set_heat_sources(&q, &q);
    // The model's own Δt control from the elastic CFL on the deviatoric wave speed (until
    // the sixth session: from 0.4 Δx/2960 m/s, only ever decreasing, i.e. the old Δt).
    let mut dt = 0.4 * grid.dx() / m.solid_deviatoric_wave_speed(rho_s);
    let (mut outer, mut lin) = (0, 0);
    for _ in 0..steps {
        let info = model.step(dt).unwrap();
        outer += info.outer_iterations;
        lin += info.linear_iterations;
        dt = info.dt_next;
    }
    let g = model.gas();
    let sum = |v: &[f64]| v.iter().sum::<f64>();
    println!(
        "steps {steps} outer {outer} linear {lin} p {:.15e} tg {:.15e} mg {:.15e} ux {:.6e} ts {:.15e}",
        sum(&g.pressure),
        sum(&g.temperature),
        sum(&g.mass),
        sum(&g.velocity_x),
        sum(&model.cells().temperature_solid),
    );
}
