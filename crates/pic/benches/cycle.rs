//! One full particle cycle of ignis-pic — P2G (mass, momentum, m·T, volume, stress
//! force (24) with the viscous part), G2P (FLIP velocity and temperature increments,
//! strain rate, deviatoric stress with the von Mises cap, position, boundary
//! treatment, sort check) — for
//! 1e4, 1e5 and 1e6 particles (2 × 2 per cell), on 1 and on 2 threads. The grid update
//! between P2G and G2P is the solver's and is not timed: the new nodal velocity and
//! temperature are an explicit update `u + Δt f/m` computed once at set-up. Plus the
//! machine's copy bandwidth (256 MB `copy_from_slice`), measured in the same run.
//!
//! `cargo bench -p ignis-pic --bench cycle -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_pic::{
    CellSeed, CellSums, NodeFields, NodeUpdate, Particles, SolidParams, Transfer, TransferParams,
};
use std::hint::black_box;

struct Case {
    grid: Grid,
    particles: Particles,
    pic: Transfer,
    nodes: NodeFields,
    out: CellSums,
    ux: Vec<f64>,
    uy: Vec<f64>,
    tn: Vec<f64>,
    dt: f64,
}

impl Case {
    fn new(n_particles: usize) -> Self {
        let side = ((n_particles / 4) as f64).sqrt().round() as usize;
        let l = side as f64 * 1.2095e-3;
        let grid = Grid::new(side, side, l, l, [0.0, 0.0]).unwrap();
        let seed = CellSeed {
            density: 1838.0,
            solid_fraction: 0.98,
            temperature: 300.0,
            velocity: [0.0, 0.0],
        };
        let mut particles = Particles::seed_rect(&grid, 2, [0.0, 0.0], [l, l], seed).unwrap();
        // A slow solid-body rotation, so that particles cross cells and the stress is
        // not zero.
        let c = 0.5 * l;
        for k in 0..particles.len() {
            particles.vx_mut()[k] = -(particles.y()[k] - c) * 100.0;
            particles.vy_mut()[k] = (particles.x()[k] - c) * 100.0;
        }
        let pic = Transfer::new(
            &grid,
            &Boundaries::all(BoundaryCondition::Wall),
            SolidParams::default(),
            TransferParams::default(),
        )
        .unwrap();
        let nn = grid.n_nodes();
        Self {
            nodes: NodeFields::new(&grid),
            out: CellSums::new(&grid),
            ux: vec![0.0; nn],
            uy: vec![0.0; nn],
            tn: vec![0.0; nn],
            dt: 1e-7,
            grid,
            particles,
            pic,
        }
    }

    /// The solver's stand-in, once: explicit nodal update.
    fn grid_update(&mut self) {
        self.pic.particles_to_grid(&self.particles, &mut self.nodes);
        let nd = &self.nodes;
        let dt = self.dt;
        for n in 0..self.grid.n_nodes() {
            let m = nd.mass[n];
            let inv = if m > 0.0 { dt / m } else { 0.0 };
            self.ux[n] = nd.velocity_x[n] + inv * nd.force_x[n];
            self.uy[n] = nd.velocity_y[n] + inv * nd.force_y[n];
            self.tn[n] = nd.temperature[n] + 1e-3;
        }
    }

    fn cycle(&mut self) {
        self.pic.particles_to_grid(&self.particles, &mut self.nodes);
        self.pic.grid_to_particles(
            &mut self.particles,
            &self.nodes,
            &NodeUpdate {
                velocity_x: &self.ux,
                velocity_y: &self.uy,
                temperature: Some(&self.tn),
            },
            self.dt,
            &mut self.out,
        );
    }
}

fn cycle(c: &mut Criterion) {
    let mut group = c.benchmark_group("particle_cycle");
    group.sample_size(10);
    for n in [10_000usize, 100_000, 1_000_000] {
        let mut case = Case::new(n);
        case.grid_update();
        // Warm the buffers to their high-water mark.
        case.cycle();
        group.throughput(Throughput::Elements(case.particles.len() as u64));
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            group.bench_with_input(
                BenchmarkId::new(format!("{threads}_thread"), n),
                &n,
                |b, _| pool.install(|| b.iter(|| case.cycle())),
            );
        }
        black_box(&case.particles);
    }
    group.finish();
}

fn copy_bandwidth(c: &mut Criterion) {
    let n = 256 * 1024 * 1024 / 8;
    let src: Vec<f64> = (0..n).map(|k| k as f64).collect();
    let mut dst = vec![0.0f64; n];
    let mut group = c.benchmark_group("copy_bandwidth");
    group.sample_size(10);
    // Bytes read + written.
    group.throughput(Throughput::Bytes(2 * 8 * n as u64));
    group.bench_function("copy_from_slice_256MB", |b| {
        b.iter(|| {
            dst.copy_from_slice(black_box(&src));
            black_box(&dst);
        })
    });
    // The same copy split over two threads (two halves), for the two-core figure.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    group.bench_function("copy_from_slice_256MB_2_threads", |b| {
        pool.install(|| {
            b.iter(|| {
                use rayon::prelude::*;
                dst.par_chunks_mut(n / 2)
                    .zip(src.par_chunks(n / 2))
                    .for_each(|(d, s)| d.copy_from_slice(black_box(s)));
                black_box(&dst);
            })
        })
    });
    group.finish();
}

criterion_group!(benches, copy_bandwidth, cycle);
criterion_main!(benches);
