//! Bit-identical results for 1, 2 and 3 rayon threads: several full particle cycles
//! (P2G, node/particle → cell, burn with deletion, G2P with PIC blend and temperature,
//! outflow through an open side, automatic re-sorting) on a random layout large enough
//! for many chunks.

mod common;

use common::{random_particles, walls, Rng};
use ignis_grid::{BoundaryCondition, Grid, SolidAtPressureSides};
use ignis_pic::{
    BurnRate, CellFields, CellSums, NodeFields, NodeUpdate, Particles, SolidParams, Transfer,
    TransferParams, CHUNK,
};

/// Everything the cycles produce, as bits.
fn run(threads: usize) -> (Vec<u64>, usize, usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let grid = Grid::new(61, 47, 0.061, 0.047, [0.0, 0.0]).unwrap();
        let mut rng = Rng(12345);
        let mut p = random_particles(&grid, 9 * CHUNK + 123, &mut rng);
        let mut bc = walls();
        bc.left = BoundaryCondition::Pressure {
            pressure: 1e5,
            temperature: 300.0,
        };
        bc.solid_at_pressure_sides = SolidAtPressureSides::Free;
        let params = TransferParams {
            pic_blend: 0.05,
            ..Default::default()
        };
        let mut tr = Transfer::new(&grid, &bc, SolidParams::default(), params).unwrap();
        let mut nodes = NodeFields::new(&grid);
        let mut cells_a = CellFields::new(&grid);
        let mut cells_b = CellFields::new(&grid);
        let mut gas = CellSums::new(&grid);
        let nn = grid.n_nodes();
        let (mut ux, mut uy, mut tn) = (vec![0.0; nn], vec![0.0; nn], vec![0.0; nn]);
        let rate: Vec<f64> = (0..grid.n_cells())
            .map(|c| if c % 7 == 0 { 3e4 } else { 10.0 })
            .collect();
        let dt = 1e-5;
        let mut bits = Vec::new();
        let mut removed = 0;
        let mut sorted = 0;
        for cycle in 0..6 {
            tr.particles_to_grid(&p, &mut nodes);
            tr.nodes_to_cells(&nodes, &mut cells_a);
            tr.particles_to_cells(&p, &mut cells_b);
            for n in 0..nn {
                let m = nodes.mass[n];
                let [x, _] = grid.node_position(n);
                // A flow towards the open left side plus the stress acceleration.
                let (ax, ay) = if m > 0.0 {
                    (nodes.force_x[n] / m, nodes.force_y[n] / m)
                } else {
                    (0.0, 0.0)
                };
                ux[n] = nodes.velocity_x[n] + dt * ax - 40.0 * (1.0 + x / 0.061);
                uy[n] = nodes.velocity_y[n] + dt * ay;
                tn[n] = nodes.temperature[n] + 5.0 * (x * 100.0).sin();
            }
            gas.clear();
            let b = tr.burn(&mut p, BurnRate::PerCell(&rate), dt, &mut gas);
            assert!(cycle > 0 || b.deleted == 0);
            // Nodal fields were computed before burning; the increment form is unaffected.
            let info = tr.grid_to_particles(
                &mut p,
                &nodes,
                &NodeUpdate {
                    velocity_x: &ux,
                    velocity_y: &uy,
                    temperature: Some(&tn),
                },
                dt,
                &mut gas,
            );
            removed += info.removed;
            sorted += info.sorted as usize;
            for f in [
                &nodes.mass,
                &nodes.momentum_x,
                &nodes.velocity_y,
                &nodes.temperature,
                &nodes.volume,
                &nodes.force_x,
                &nodes.force_y,
            ] {
                bits.extend(f.iter().map(|v| v.to_bits()));
            }
            for f in [
                &cells_a.mass,
                &cells_a.temperature,
                &cells_b.mass,
                &cells_b.momentum_y,
                &gas.mass,
                &gas.momentum_x,
                &gas.mass_temperature,
                &gas.kinetic_energy,
            ] {
                bits.extend(f.iter().map(|v| v.to_bits()));
            }
        }
        bits.extend(particle_bits(&p));
        (bits, removed, sorted)
    })
}

fn particle_bits(p: &Particles) -> Vec<u64> {
    [
        &p.x(),
        &p.y(),
        &p.vx(),
        &p.vy(),
        &p.mass(),
        &p.volume(),
        &p.temperature(),
        &p.tau_xx(),
        &p.tau_xy(),
        &p.tau_yy(),
        &p.strain_rate_xy(),
    ]
    .iter()
    .flat_map(|a| a.iter().map(|v| v.to_bits()))
    .collect()
}

#[test]
fn identical_bits_for_one_two_and_three_threads() {
    let (one, removed, sorted) = run(1);
    // The run exercised outflow and sorting (otherwise the test would be weaker).
    assert!(removed > 0, "no particle left through the open side");
    assert!(sorted > 0, "no re-sort happened");
    for threads in [2, 3] {
        let (other, r, s) = run(threads);
        assert_eq!((r, s), (removed, sorted));
        assert_eq!(one.len(), other.len());
        let first = one.iter().zip(&other).position(|(a, b)| a != b);
        assert!(
            first.is_none(),
            "{threads} threads differ from 1 at value {first:?}"
        );
    }
}

/// Particles in random order on a large grid: every chunk touches the whole grid, so
/// the scatters fall back to one shared window filled in chunk order (bounded memory).
/// Still deterministic across thread counts, still conservative, and the first
/// grid_to_particles re-sorts them.
#[test]
fn shuffled_layout_on_large_grid() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let grid = Grid::new(300, 300, 0.3, 0.3, [0.0, 0.0]).unwrap();
            let mut rng = Rng(2024);
            let mut p = random_particles(&grid, 10 * CHUNK, &mut rng);
            let mut tr = Transfer::new(
                &grid,
                &walls(),
                SolidParams::default(),
                TransferParams::default(),
            )
            .unwrap();
            let mut nodes = NodeFields::new(&grid);
            let mut gas = CellSums::new(&grid);
            let before = p.totals();
            tr.particles_to_grid(&p, &mut nodes);
            let node_mass: f64 = nodes.mass.iter().sum();
            assert!((node_mass - before.mass).abs() < 1e-12 * before.mass);
            let ux = nodes.velocity_x.to_vec();
            let uy = nodes.velocity_y.to_vec();
            tr.burn(&mut p, BurnRate::Uniform(100.0), 1e-4, &mut gas);
            let info = tr.grid_to_particles(
                &mut p,
                &nodes,
                &NodeUpdate {
                    velocity_x: &ux,
                    velocity_y: &uy,
                    temperature: None,
                },
                1e-6,
                &mut gas,
            );
            assert!(info.sorted);
            tr.particles_to_grid(&p, &mut nodes);
            let mut bits: Vec<u64> = nodes
                .mass
                .iter()
                .chain(nodes.force_x.iter())
                .map(|v| v.to_bits())
                .collect();
            bits.extend(gas.mass.iter().map(|v| v.to_bits()));
            bits.extend(particle_bits(&p));
            bits
        })
    };
    let one = run(1);
    assert!(one == run(2), "2 threads differ from 1");
}
