//! Burning, deletion of spent particles and outflow through open sides: mass, momentum,
//! m·T and kinetic energy of the particles plus what the transfers hand back per cell
//! equal the totals before, to round-off.

mod common;

use common::{close, open, random_particles, walls, Rng};
use ignis_grid::{BoundaryCondition, Grid};
use ignis_pic::{
    BurnRate, CellFields, CellSums, NodeFields, NodeUpdate, Particles, SolidParams, Totals,
    Transfer, TransferParams,
};

fn check(before: Totals, after: Totals, gas: Totals, what: &str) {
    let rel = |a: f64, g: f64, b: f64, s: f64| (a + g - b).abs() / s;
    println!(
        "{what}: relative errors mass {:.1e}, momentum x {:.1e}, y {:.1e}, m T {:.1e}, KE {:.1e}",
        rel(after.mass, gas.mass, before.mass, before.mass),
        rel(
            after.momentum[0],
            gas.momentum[0],
            before.momentum[0],
            before.mass
        ),
        rel(
            after.momentum[1],
            gas.momentum[1],
            before.momentum[1],
            before.mass
        ),
        rel(
            after.mass_temperature,
            gas.mass_temperature,
            before.mass_temperature,
            before.mass_temperature
        ),
        rel(
            after.kinetic_energy,
            gas.kinetic_energy,
            before.kinetic_energy,
            before.kinetic_energy
        ),
    );
    let scale_p = before.mass * 1.0; // |u| ≤ 1 in random_particles, ≤ ~5 after moves
    close(
        after.mass + gas.mass,
        before.mass,
        1e-13,
        before.mass,
        &format!("{what}: mass"),
    );
    close(
        after.momentum[0] + gas.momentum[0],
        before.momentum[0],
        1e-13,
        5.0 * scale_p,
        &format!("{what}: momentum x"),
    );
    close(
        after.momentum[1] + gas.momentum[1],
        before.momentum[1],
        1e-13,
        5.0 * scale_p,
        &format!("{what}: momentum y"),
    );
    close(
        after.mass_temperature + gas.mass_temperature,
        before.mass_temperature,
        1e-13,
        before.mass_temperature,
        &format!("{what}: m T"),
    );
    close(
        after.kinetic_energy + gas.kinetic_energy,
        before.kinetic_energy,
        1e-13,
        before.kinetic_energy,
        &format!("{what}: kinetic energy"),
    );
}

#[test]
fn burn_and_deletion_conserve_everything() {
    let grid = Grid::new(20, 15, 0.02, 0.015, [0.0, 0.0]).unwrap();
    let mut rng = Rng(7);
    let mut p = random_particles(&grid, 20_000, &mut rng);
    let mut tr = Transfer::new(
        &grid,
        &walls(),
        SolidParams::default(),
        TransferParams::default(),
    )
    .unwrap();
    let mut gas = CellSums::new(&grid);
    // Per-cell rates from 0 to very fast (those cells' particles are deleted).
    let rate: Vec<f64> = (0..grid.n_cells())
        .map(|c| [0.0, 50.0, 2e3, 1e7][c % 4])
        .collect();
    let dt = 1e-4;
    let before = p.totals();
    let n0 = p.len();
    let info = tr.burn(&mut p, BurnRate::PerCell(&rate), dt, &mut gas);
    assert!(
        info.deleted > 0 && info.deleted < n0,
        "deleted {}",
        info.deleted
    );
    assert_eq!(p.len(), n0 - info.deleted);
    check(before, p.totals(), gas.totals(), "per-cell burn");
    let mass_lost = gas.totals().mass;
    println!(
        "burn: {} of {n0} particles deleted, {:.3}% of the mass burnt",
        info.deleted,
        100.0 * mass_lost / before.mass
    );
    // Positivity and the mass law on the survivors: m = m0 e^{−R Δt}, V scaled alike.
    for k in 0..p.len() {
        assert!(p.mass()[k] > 0.0);
        assert!(
            (p.volume()[k] / p.mass()[k] - p.volume0()[k] / p.mass0()[k]).abs()
                < 1e-12 * p.volume0()[k] / p.mass0()[k]
        );
    }
    // Per-particle and uniform rates, accumulating into the same sums.
    let before2 = p.totals();
    let gas_before = gas.totals();
    let rates: Vec<f64> = (0..p.len()).map(|k| (k % 5) as f64 * 300.0).collect();
    tr.burn(&mut p, BurnRate::PerParticle(&rates), dt, &mut gas);
    tr.burn(&mut p, BurnRate::Uniform(1e3), dt, &mut gas);
    let mut added = gas.totals();
    added.mass -= gas_before.mass;
    added.momentum[0] -= gas_before.momentum[0];
    added.momentum[1] -= gas_before.momentum[1];
    added.mass_temperature -= gas_before.mass_temperature;
    added.kinetic_energy -= gas_before.kinetic_energy;
    check(before2, p.totals(), added, "per-particle + uniform burn");
    // A uniform burn changes every particle by exactly the factor e^{−RΔt}.
    let m = p.mass().to_vec();
    tr.burn(&mut p, BurnRate::Uniform(2e3), dt, &mut gas);
    let f = (-2e3f64 * dt).exp();
    assert!(m.iter().zip(p.mass()).all(|(a, b)| *b == a * f));
}

#[test]
fn outflow_through_open_sides_is_accounted() {
    let grid = Grid::new(16, 12, 0.016, 0.012, [0.0, 0.0]).unwrap();
    let mut rng = Rng(99);
    let mut p = random_particles(&grid, 12_000, &mut rng);
    let mut tr = Transfer::new(
        &grid,
        &open(),
        SolidParams::default(),
        TransferParams::default(),
    )
    .unwrap();
    let mut nodes = NodeFields::new(&grid);
    let mut gas = CellSums::new(&grid);
    let nn = grid.n_nodes();
    // New nodal velocity = old nodal velocity, so the FLIP increment is exactly zero and
    // the particles keep their own velocities; they move by Δt times the (smooth) nodal
    // field, a flow out of the left and bottom sides.
    tr.particles_to_grid(&p, &mut nodes);
    for n in 0..nn {
        let [x, y] = grid.node_position(n);
        nodes.velocity_x[n] = -300.0 * (1.0 - x / 0.016) - 50.0;
        nodes.velocity_y[n] = -200.0 * y / 0.012;
    }
    let ux = nodes.velocity_x.to_vec();
    let uy = nodes.velocity_y.to_vec();
    let before = p.totals();
    let n0 = p.len();
    let mut removed = 0;
    for _ in 0..5 {
        let info = tr.grid_to_particles(
            &mut p,
            &nodes,
            &NodeUpdate {
                velocity_x: &ux,
                velocity_y: &uy,
                temperature: None,
            },
            2e-6,
            &mut gas,
        );
        removed += info.removed;
    }
    assert!(removed > 0 && removed < n0);
    assert_eq!(p.len(), n0 - removed);
    assert!(p
        .x()
        .iter()
        .zip(p.y())
        .all(|(&x, &y)| grid.contains([x, y])));
    check(before, p.totals(), gas.totals(), "outflow");
    println!("outflow: {removed} of {n0} particles left");
    // Only cells next to the open left or bottom side received outflow.
    for c in 0..grid.n_cells() {
        let (i, j) = grid.cell_ij(c);
        if gas.mass[c] != 0.0 {
            assert!(
                i == 0 || j == 0,
                "outflow recorded in interior cell ({i}, {j})"
            );
        }
    }
}

#[test]
fn walls_keep_every_particle() {
    let grid = Grid::new(8, 8, 1.0, 1.0, [0.0, 0.0]).unwrap();
    let mut rng = Rng(3);
    let mut p = random_particles(&grid, 3000, &mut rng);
    let mut bc = walls();
    bc.top = BoundaryCondition::MovingWall {
        velocity: 6.0,
        phase: ignis_grid::Phase::Gas,
        until: None,
        gas_condition: Default::default(),
    };
    let mut tr = Transfer::new(
        &grid,
        &bc,
        SolidParams::default(),
        TransferParams::default(),
    )
    .unwrap();
    let nodes = NodeFields::new(&grid);
    let mut gas = CellSums::new(&grid);
    let nn = grid.n_nodes();
    // A violent flow into the corner (x, y) = (1, 1): many particles would leave.
    let ux = vec![3.0; nn];
    let uy = vec![2.0; nn];
    let before = p.totals();
    for _ in 0..10 {
        let info = tr.grid_to_particles(
            &mut p,
            &nodes,
            &NodeUpdate {
                velocity_x: &ux,
                velocity_y: &uy,
                temperature: None,
            },
            0.02,
            &mut gas,
        );
        assert_eq!(info.removed, 0);
    }
    assert_eq!(p.len(), 3000);
    // (Particles may have been re-sorted: the sum order differs, hence round-off.)
    close(p.totals().mass, before.mass, 1e-13, before.mass, "mass");
    assert_eq!(gas.totals().mass, 0.0);
    // Clamped onto the walls, inside the closed domain; some sit on the corner walls.
    assert!(p
        .x()
        .iter()
        .zip(p.y())
        .all(|(&x, &y)| grid.contains([x, y])));
    assert!(p.x().iter().filter(|&&x| x == 1.0).count() > 100);
}

/// The cell-overlap view (`TransferParams::cell_overlap`): the cell masses are the
/// particles' overlap shares, a per-cell burn takes exactly `(1 − e^{−R_c Δt}) M_c` from
/// each cell, a per-cell temperature increment gives the particles exactly
/// `Σ_c M_c ΔT_c`, deletion conserves everything, and a particle crossing a cell edge
/// moves its mass over continuously.
#[test]
fn cell_overlap_view_burns_and_heats_what_the_cells_hold() {
    let grid = Grid::new(20, 15, 0.02, 0.015, [0.0, 0.0]).unwrap();
    let h = grid.dx();
    let mut rng = Rng(11);
    let mut p = random_particles(&grid, 20_000, &mut rng);
    // Squares from a twentieth of a cell to wider than a cell (capped at one).
    for k in 0..p.len() {
        let side = rng.range(0.05, 1.3) * h;
        p.volume_mut()[k] = side * side;
        p.volume0_mut()[k] = side * side;
    }
    let params = TransferParams {
        cell_overlap: true,
        sort_threshold: 1.0,
        ..Default::default()
    };
    let mut tr = Transfer::new(&grid, &walls(), SolidParams::default(), params).unwrap();
    let mut cells = CellFields::new(&grid);
    tr.particles_to_cells(&p, &mut cells);
    let total = p.totals();
    let held: f64 = cells.mass.iter().sum();
    close(held, total.mass, 1e-13, total.mass, "overlap cell mass");
    let nearest = {
        let mut t = Transfer::new(
            &grid,
            &walls(),
            SolidParams::default(),
            TransferParams::default(),
        )
        .unwrap();
        let mut c = CellFields::new(&grid);
        t.particles_to_cells(&p, &mut c);
        c.mass.as_slice().to_vec()
    };
    let moved: f64 = cells
        .mass
        .iter()
        .zip(&nearest)
        .map(|(a, b)| (a - b).abs())
        .sum();
    assert!(
        moved > 0.01 * total.mass,
        "the views should differ: {moved}"
    );

    // Heat: Σ_p m_p ΔT_p = Σ_c M_c ΔT_c.
    let delta: Vec<f64> = (0..grid.n_cells())
        .map(|c| ((c * 37) % 11) as f64 - 5.0)
        .collect();
    let t0 = p.temperature().to_vec();
    tr.add_cell_temperature_increment(&mut p, &delta);
    let given: f64 = (0..p.len())
        .map(|k| p.mass()[k] * (p.temperature()[k] - t0[k]))
        .sum();
    let owed: f64 = (0..grid.n_cells()).map(|c| cells.mass[c] * delta[c]).sum();
    let scale: f64 = (0..grid.n_cells())
        .map(|c| (cells.mass[c] * delta[c]).abs())
        .sum();
    close(given, owed, 1e-13, scale, "overlap heat");

    // Cells that do not burn give exactly nothing: a zero rate everywhere leaves every
    // particle's mass unchanged to the bit and the gas sums at zero.
    let m_before = p.mass().to_vec();
    let zero = vec![0.0; grid.n_cells()];
    let mut none = CellSums::new(&grid);
    tr.burn(&mut p, BurnRate::PerCell(&zero), 1e-4, &mut none);
    assert!(p.mass().iter().zip(&m_before).all(|(a, b)| a == b));
    assert!(none.mass.iter().all(|&m| m == 0.0));

    // Burn without deletion: each cell loses exactly its share.
    let rate: Vec<f64> = (0..grid.n_cells())
        .map(|c| [0.0, 50.0, 2e3, 9e3][c % 4])
        .collect();
    let dt = 1e-4;
    tr.particles_to_cells(&p, &mut cells);
    let before = p.totals();
    let mut gas = CellSums::new(&grid);
    let info = tr.burn(&mut p, BurnRate::PerCell(&rate), dt, &mut gas);
    assert_eq!(info.deleted, 0);
    for c in 0..grid.n_cells() {
        let exact = cells.mass[c] * (1.0 - (-rate[c] * dt).exp());
        close(
            gas.mass[c],
            exact,
            1e-12,
            cells.mass[c].max(1e-300),
            &format!("cell {c} burnt"),
        );
    }
    check(before, p.totals(), gas.totals(), "overlap burn");

    // With deletion (fast cells burn their particles' shares to nothing).
    let fast: Vec<f64> = (0..grid.n_cells())
        .map(|c| [0.0, 50.0, 2e3, 1e7][c % 4])
        .collect();
    let before = p.totals();
    let mut gas = CellSums::new(&grid);
    let n0 = p.len();
    let info = tr.burn(&mut p, BurnRate::PerCell(&fast), dt, &mut gas);
    assert!(
        info.deleted > 0 && info.deleted < n0,
        "deleted {}",
        info.deleted
    );
    check(
        before,
        p.totals(),
        gas.totals(),
        "overlap burn with deletion",
    );

    // Continuity: one particle moved across a cell edge by ±1e-9 of a cell.
    let mut one = Particles::default();
    let side = 0.5 * h;
    let mut share = |x: f64| {
        one = Particles::default();
        one.push([x, 0.0075], [0.0, 0.0], 1.0, side * side, 300.0);
        tr.particles_to_cells(&one, &mut cells);
        (cells.mass[grid.cell(4, 7)], cells.mass[grid.cell(5, 7)])
    };
    let (a4, a5) = share(5.0 * h - 1e-9 * h);
    let (b4, b5) = share(5.0 * h + 1e-9 * h);
    assert!(
        (a4 - 0.5).abs() < 1e-8 && (a5 - 0.5).abs() < 1e-8,
        "{a4} {a5}"
    );
    assert!((a4 - b4).abs() < 1e-8 && (a5 - b5).abs() < 1e-8);
    let (c4, c5) = share(5.0 * h - 0.2 * h);
    assert!(
        (c4 - 0.9).abs() < 1e-12 && (c5 - 0.1).abs() < 1e-12,
        "{c4} {c5}"
    );
}
