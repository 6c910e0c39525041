//! Times the phases of the particle cycle separately (a profiling aid, not a test).
//! `cargo run --release -p ignis-pic --example phases -- [particles] [threads]`
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_pic::{
    CellSeed, CellSums, NodeFields, NodeUpdate, Particles, SolidParams, Transfer, TransferParams,
};
use std::time::Instant;

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let n = *args.first().unwrap_or(&100_000);
    let threads = *args.get(1).unwrap_or(&1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let side = ((n / 4) as f64).sqrt().round() as usize;
        let l = side as f64 * 1.2e-3;
        let grid = Grid::new(side, side, l, l, [0.0, 0.0]).unwrap();
        let seed = CellSeed {
            density: 1838.0,
            solid_fraction: 0.98,
            temperature: 300.0,
            velocity: [0.0, 0.0],
        };
        let mut p = Particles::seed_rect(&grid, 2, [0.0, 0.0], [l, l], seed).unwrap();
        let c = p.columns_mut();
        for k in 0..c.x.len() {
            c.vx[k] = -(c.y[k] - 0.5 * l) * 100.0;
            c.vy[k] = (c.x[k] - 0.5 * l) * 100.0;
        }
        let mut tr = Transfer::new(
            &grid,
            &Boundaries::all(BoundaryCondition::Wall),
            SolidParams::default(),
            TransferParams::default(),
        )
        .unwrap();
        let mut nodes = NodeFields::new(&grid);
        let mut out = CellSums::new(&grid);
        tr.particles_to_grid(&p, &mut nodes);
        let ux = nodes.velocity_x.to_vec();
        let uy = nodes.velocity_y.to_vec();
        let tn = nodes.temperature.to_vec();
        let reps = (2e7 / n as f64).max(3.0) as usize;
        let t0 = Instant::now();
        for _ in 0..reps {
            tr.particles_to_grid(&p, &mut nodes);
        }
        let p2g = t0.elapsed().as_secs_f64() / reps as f64;
        let t0 = Instant::now();
        for _ in 0..reps {
            tr.grid_to_particles(
                &mut p,
                &nodes,
                &NodeUpdate {
                    velocity_x: &ux,
                    velocity_y: &uy,
                    temperature: Some(&tn),
                },
                1e-9,
                &mut out,
            );
        }
        let g2p = t0.elapsed().as_secs_f64() / reps as f64;
        let np = p.len() as f64;
        println!(
            "n={} threads={threads}: p2g {:.1} ns/particle, g2p {:.1} ns/particle, cycle {:.1} M/s",
            p.len(),
            p2g / np * 1e9,
            g2p / np * 1e9,
            np / (p2g + g2p) / 1e6
        );
    });
}
