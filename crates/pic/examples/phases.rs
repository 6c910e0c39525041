//! Times P2G and G2P of the particle cycle separately (a profiling aid, not a test).
//! `cargo run --release -p ignis-pic --example phases -- [particles] [threads] [dt in ns]`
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
    let dt = *args.get(2).unwrap_or(&1) as f64 * 1e-9;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let side = ((n / 4) as f64).sqrt().round() as usize;
        let l = side as f64 * 1.2095e-3;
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
        let reps = (2e7 / n as f64).max(5.0) as usize;
        let (mut p2g, mut g2p, mut p2g_min, mut g2p_min) = (0.0, 0.0, f64::INFINITY, f64::INFINITY);
        let mut sorts = 0;
        for _ in 0..reps {
            let t0 = Instant::now();
            tr.particles_to_grid(&p, &mut nodes);
            let e = t0.elapsed().as_secs_f64();
            p2g += e;
            p2g_min = e.min(p2g_min);
            let t0 = Instant::now();
            let info = tr.grid_to_particles(
                &mut p,
                &nodes,
                &NodeUpdate { velocity_x: &ux, velocity_y: &uy, temperature: Some(&tn) },
                dt,
                &mut out,
            );
            let e = t0.elapsed().as_secs_f64();
            g2p += e;
            g2p_min = e.min(g2p_min);
            sorts += info.sorted as usize;
        }
        let np = p.len() as f64;
        let ns = |t: f64| t / np * 1e9;
        println!(
            "n={} threads={threads} dt={dt:e}: mean p2g {:.1} g2p {:.1} ns/particle ({:.1} M/s); min p2g {:.1} g2p {:.1} ({:.1} M/s); {sorts} sorts in {reps} steps",
            p.len(),
            ns(p2g / reps as f64),
            ns(g2p / reps as f64),
            np * reps as f64 / (p2g + g2p) / 1e6,
            ns(p2g_min),
            ns(g2p_min),
            np / (p2g_min + g2p_min) / 1e6,
        );
    });
}
