//! One coupled step of ignis-solver on the paper's hot-spot box (PBX 9501 at
//! 50.33 MPa, 300 K, θg = 5 %, pressure sides, 2 × 2 particles per cell) at 21², 84²
//! and 336² cells, and the pressure solve alone (direct Cholesky vs CG).
//!
//! `cargo bench -p ignis-solver --bench step`; set `IGNIS_STAGES=1` to also print the
//! share of each stage (from the solver's own stage timers).
//!
//! Fixed workload: every sample restarts from the same checkpoint (taken after the 10
//! warm-up steps) and times the same `STEPS_PER_SAMPLE` steps at the same Δt, so the
//! figure does not depend on how many iterations criterion runs (until the sixth session
//! each iteration advanced one model further into its heated state: 458 µs with a 3 s
//! measurement, 558 µs with 10 s at 21²). Criterion reports the time of the whole batch;
//! the per-step time is that divided by `STEPS_PER_SAMPLE`.

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion};
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::PBX9501;
use ignis_pic::{CellSeed, Particles};
use ignis_solver::pressure::PressureSystem;
use ignis_solver::{GasState, LinearSolver, Model, Params, ReactionModel, SolidStress};

/// Steps timed per criterion iteration of `step/` (from the same checkpoint every time).
const STEPS_PER_SAMPLE: usize = 20;
/// The box's pressure (Pa) and temperature (K), inside and on its pressure sides.
const P0: f64 = 50.33e6;
const T0: f64 = 300.0;

fn setup(n: usize) -> (Grid, Boundaries) {
    let l = 0.0254;
    let grid = Grid::new(n, n, l, l, [0.0, 0.0]).unwrap();
    let b = Boundaries::all(BoundaryCondition::Pressure {
        pressure: P0,
        temperature: T0,
    });
    (grid, b)
}

fn model(n: usize, params: Params) -> (Model, f64) {
    let m = PBX9501;
    let (grid, b) = setup(n);
    let (p, t, theta_g) = (P0, T0, 0.05);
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
    let mut model = Model::new(grid, b, m, params, gas, particles).unwrap();
    // A heated centre cell so that exchange and reaction do real work (1e11 W/m³: ~25 K
    // over a whole benchmark, a steady load; a 5e12 source left on burns the cell out and
    // then runs away, which is not what a step benchmark should time).
    let mut q = vec![0.0; grid.n_cells()];
    q[grid.cell(n / 2, n / 2)] = 1e11;
    model.set_heat_sources(&q, &q);
    // Follow the model's own Δt control for a few steps (the elastic CFL on the
    // deviatoric wave speed, or the solid viscous limit), then bench at that Δt. (Until the
    // sixth session this started from the P-wave CFL, 0.4 Δx/2960 m/s, and only let Δt
    // fall, so the bench kept the old, 2.1× smaller Δt after the fifth session's rule.)
    let mut dt = 0.4 * grid.dx() / m.solid_deviatoric_wave_speed(rho_s);
    for _ in 0..10 {
        dt = model.step(dt).unwrap().dt_next;
    }
    (model, dt)
}

/// Prints the share of each stage (the solver's own stage timers).
fn stages(sizes: &[usize], reaction: ReactionModel) {
    println!("reaction model {reaction:?}");
    for &n in sizes {
        let params = Params {
            stage_timers: true,
            reaction,
            ..Params::default()
        };
        let (mut m, dt) = model(n, params);
        let steps = if n > 100 { 10 } else { 200 };
        let mut acc = [0.0f64; 8];
        let mut outer = 0;
        for _ in 0..steps {
            let info = m.step(dt).unwrap();
            outer += info.outer_iterations;
            let s = info.stage_seconds;
            for (a, v) in acc.iter_mut().zip([
                s.particles_to_grid,
                s.particle_burn,
                s.exchange,
                s.drag,
                s.pressure_assembly,
                s.pressure_solve,
                s.transport,
                s.grid_to_particles,
            ]) {
                *a += v;
            }
        }
        let total: f64 = acc.iter().sum();
        let names = [
            "p2g",
            "burn",
            "exchange",
            "forces+drag",
            "pressure assembly",
            "pressure solve",
            "transport",
            "g2p",
        ];
        print!(
            "stages {n}x{n} ({:.1} us/step, {:.2} outer iterations/step):",
            1e6 * total / steps as f64,
            outer as f64 / steps as f64
        );
        for (name, a) in names.iter().zip(acc) {
            print!(" {name} {:.1}%", 100.0 * a / total);
        }
        println!();
    }
}

fn bench_step(c: &mut Criterion) {
    if std::env::var_os("IGNIS_STAGES").is_some() {
        stages(&[21, 84, 336], ReactionModel::PoreBurning);
        if std::env::var_os("IGNIS_STAGES_INERT").is_some() {
            stages(&[21], ReactionModel::Inert);
        }
    }
    let mut g = c.benchmark_group("step");
    g.sample_size(10);
    for n in [21usize, 84, 336] {
        let (m, dt) = model(n, Params::default());
        let name = format!("{n}x{n}, {STEPS_PER_SAMPLE} steps");
        bench_steps(&mut g, &name, n, Params::default(), &m.checkpoint(), dt);
    }
    g.finish();
}

/// Times `STEPS_PER_SAMPLE` steps of `dt` with `params`, every sample restarted from
/// `checkpoint` on the `n × n` box.
fn bench_steps(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    n: usize,
    params: Params,
    checkpoint: &ignis_solver::Checkpoint,
    dt: f64,
) {
    let restart = || {
        let (grid, b) = setup(n);
        Model::from_checkpoint(grid, b, PBX9501, params, checkpoint.clone()).unwrap()
    };
    g.bench_with_input(BenchmarkId::from_parameter(name), &n, |b, _| {
        b.iter_batched(
            restart,
            |mut m| {
                for _ in 0..STEPS_PER_SAMPLE {
                    m.step(dt).unwrap();
                }
                m
            },
            BatchSize::PerIteration,
        )
    });
}

/// The implicit solid stress (`SolidStress::Implicit`) on the same box: at the explicit
/// Δt (the cost of the nodal solve on the same work) and at 5× it.
fn bench_step_implicit(c: &mut Criterion) {
    let mut g = c.benchmark_group("step_implicit");
    g.sample_size(10);
    let params = Params {
        solid_stress: SolidStress::Implicit,
        ..Params::default()
    };
    for n in [21usize, 84] {
        let (m, dt) = model(n, Params::default());
        let checkpoint = m.checkpoint();
        for factor in [1.0, 5.0] {
            let name = format!("{n}x{n}, {STEPS_PER_SAMPLE} steps of {factor} x the explicit dt");
            bench_steps(&mut g, &name, n, params, &checkpoint, factor * dt);
        }
    }
    g.finish();
}

fn bench_pressure(c: &mut Criterion) {
    let mut g = c.benchmark_group("pressure_solve");
    for n in [21usize, 84, 336] {
        // Coefficients of the 21² hot-spot box at the elastic-CFL step: diagonal
        // V Σ θk κk ≈ 1e-6 m² × 0.05 / (1.29 × 50 MPa), faces Δt² θ/ρ ≈ 1e-18 m² per Pa.
        let mut s = PressureSystem::new(n, n);
        let h = 0.0254 / n as f64;
        let dt = 0.4 * h / 2960.0;
        let (diag, ax, ay) = s.coefficients_mut();
        for (c, d) in diag.iter_mut().enumerate() {
            *d = h * h * 0.05 / (1.29 * 50.33e6) * (1.0 + 1e-3 * (c % 7) as f64);
        }
        for a in ax.iter_mut().chain(ay.iter_mut()) {
            *a = dt * dt * 0.05 / 490.0;
        }
        let rhs0: Vec<f64> = (0..n * n)
            .map(|c| 1e-12 * ((c * 7919) % 13) as f64)
            .collect();
        let mut rhs = rhs0.clone();
        for (name, method) in [
            ("direct", LinearSolver::Direct),
            ("cg", LinearSolver::ConjugateGradient),
            ("faer_cg", LinearSolver::FaerConjugateGradient),
        ] {
            g.bench_with_input(BenchmarkId::new(name, format!("{n}x{n}")), &n, |b, _| {
                b.iter(|| {
                    rhs.copy_from_slice(&rhs0);
                    s.solve(&mut rhs, method, 1e-12, 1000).unwrap()
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_step, bench_step_implicit, bench_pressure);
criterion_main!(benches);
