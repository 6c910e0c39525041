//! The 1-D vibrating elastic bar, the classic MPM verification problem, run through the
//! crate's own P2G, stress force (24), G2P/strain rate (21)/stress update (22).
//!
//! Bar `0 ≤ x ≤ L`, fixed at `x = 0`, free at `x = L`, realised in the 2-D code as a
//! strip one cell high: the test's stand-in "solver" sets `u*_y = 0` on every node
//! (free slip on the walls `y = 0, h`: only x-motion) and `u*_x = 0` on the nodes at
//! `x = 0`; elsewhere `u* = u + Δt f/m` (explicit, update-stress-last). The grid extends
//! one empty cell beyond `x = L` so that the free end is a free node.
//!
//! Modulus: the particles carry only the 2-D deviatoric stress of (7) (nd = 2).
//! Under uniaxial strain εxx, (22) gives `τxx = 2G (εxx − εxx/2) = G εxx`, so the
//! longitudinal modulus of the strip is `M = G` (in the full model the isotropic part
//! comes from the pressure and the EOS; the 3-D plane-strain value would be B + 4G/3).
//! Exact solution: `v = v0 cos(ωt) sin(πx/2L)`, `ω = (π/2L) √(M/ρ)`, period `T = 4L/c`.
//!
//! Measured: the period from the zero crossings of the mean velocity over five periods,
//! and the largest relative deviation of kinetic + elastic energy from its initial value
//! over the same five periods. Resolution documented: 2 × 2 particles per cell,
//! Δt = 0.1 h/c, FLIP (α = 0); 8, 16 and 32 cells along the bar.

mod common;

use common::walls;
use ignis_grid::Grid;
use ignis_pic::{
    CellSeed, CellSums, NodeFields, NodeUpdate, Particles, SolidParams, Transfer, TransferParams,
};

struct BarResult {
    period_error: f64,
    energy_drift: f64,
}

fn run_bar(ncell: usize) -> BarResult {
    let l = 1.0;
    let h = l / ncell as f64;
    let rho: f64 = 1.0;
    let modulus = 100.0; // G, Pa; M = G (see the module doc)
    let c = (modulus / rho).sqrt();
    let v0 = 1e-3; // m/s: strain amplitude v0/c = 1e-4, geometric effects negligible
    let grid = Grid::new(ncell + 1, 1, l + h, h, [0.0, 0.0]).unwrap();
    let mut p = Particles::seed(&grid, 2, |cell| {
        (grid.cell_ij(cell).0 < ncell).then_some(CellSeed {
            density: rho,
            solid_fraction: 1.0,
            temperature: 300.0,
            velocity: [0.0, 0.0],
        })
    })
    .unwrap();
    let k = std::f64::consts::PI / (2.0 * l);
    for q in 0..p.len() {
        p.vx_mut()[q] = v0 * (k * p.x()[q]).sin();
    }
    let solid = SolidParams {
        shear_modulus: modulus,
        yield_stress: f64::INFINITY,
        bulk_viscosity: 0.0,
        shear_viscosity: 0.0,
    };
    let params = TransferParams {
        pic_blend: 0.0,
        ..Default::default()
    };
    let mut tr = Transfer::new(&grid, &walls(), solid, params).unwrap();
    let mut nodes = NodeFields::new(&grid);
    let mut out = CellSums::new(&grid);
    let nn = grid.n_nodes();
    let (mut ux, uy) = (vec![0.0; nn], vec![0.0; nn]);
    let period = 4.0 * l / c;
    let dt = 0.1 * h / c;
    let steps = (5.6 * period / dt).ceil() as usize;
    let energy = |p: &Particles| -> f64 {
        (0..p.len())
            .map(|q| {
                let tt =
                    p.tau_xx()[q].powi(2) + p.tau_yy()[q].powi(2) + 2.0 * p.tau_xy()[q].powi(2);
                0.5 * p.mass()[q] * (p.vx()[q].powi(2) + p.vy()[q].powi(2))
                    + p.volume()[q] * tt / (4.0 * modulus)
            })
            .sum()
    };
    let mean_v = |p: &Particles| -> f64 {
        let t = p.totals();
        t.momentum[0] / t.mass
    };
    let e0 = energy(&p);
    let mut drift: f64 = 0.0;
    let mut crossings = Vec::new();
    let mut v_prev = mean_v(&p);
    for step in 1..=steps {
        tr.particles_to_grid(&p, &mut nodes);
        for n in 0..nn {
            let (i, _) = grid.node_ij(n);
            let m = nodes.mass[n];
            ux[n] = if m > 0.0 && i > 0 {
                nodes.velocity_x[n] + dt * nodes.force_x[n] / m
            } else {
                0.0
            };
        }
        let info = tr.grid_to_particles(
            &mut p,
            &nodes,
            &NodeUpdate {
                velocity_x: &ux,
                velocity_y: &uy,
                temperature: None,
            },
            dt,
            &mut out,
        );
        assert_eq!(info.removed, 0);
        let t = step as f64 * dt;
        let v = mean_v(&p);
        if v_prev.signum() != v.signum() && crossings.len() < 11 {
            crossings.push(t - dt * v / (v - v_prev));
        }
        v_prev = v;
        if crossings.len() < 11 {
            drift = drift.max((energy(&p) - e0).abs() / e0);
        }
    }
    assert_eq!(crossings.len(), 11, "fewer than five periods seen");
    let measured = (crossings[10] - crossings[0]) / 5.0;
    BarResult {
        period_error: (measured - period).abs() / period,
        energy_drift: drift,
    }
}

#[test]
fn vibrating_bar_period_and_energy_converge() {
    let results: Vec<(usize, BarResult)> =
        [8, 16, 32].into_iter().map(|n| (n, run_bar(n))).collect();
    for (n, r) in &results {
        println!(
            "bar: {n:3} cells: period error {:.3e}, energy drift {:.3e}",
            r.period_error, r.energy_drift
        );
    }
    // Documented resolution: 16 cells (32 particles) along the bar.
    let r16 = &results[1].1;
    assert!(r16.period_error < 0.01, "period error {}", r16.period_error);
    assert!(r16.energy_drift < 0.01, "energy drift {}", r16.energy_drift);
    // The period error and the energy drift fall monotonically with refinement.
    for w in results.windows(2) {
        assert!(
            w[1].1.energy_drift < w[0].1.energy_drift,
            "energy drift did not fall from {} to {} cells: {} -> {}",
            w[0].0,
            w[1].0,
            w[0].1.energy_drift,
            w[1].1.energy_drift
        );
        assert!(
            w[1].1.period_error < w[0].1.period_error,
            "period error did not fall from {} to {} cells: {} -> {}",
            w[0].0,
            w[1].0,
            w[0].1.period_error,
            w[1].1.period_error
        );
    }
}
