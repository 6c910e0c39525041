//! Property tests of the particle ↔ grid transfers: conservation of P2G, exactness of
//! G2P for linear fields, rigid translation.

mod common;

use common::{close, walls};
use ignis_grid::Grid;
use ignis_pic::{
    CellFields, CellSums, NodeFields, NodeUpdate, Particles, SolidParams, Transfer, TransferParams,
};
use proptest::prelude::*;

/// A random grid and particle layout: positions anywhere in the closed domain
/// (including exactly on its edges and on grid lines).
fn layout() -> impl Strategy<Value = (Grid, Particles)> {
    let frac = prop_oneof![8 => 0.0..1.0f64, 1 => Just(0.0), 1 => Just(1.0), 1 => Just(0.5)];
    (
        1usize..9,
        1usize..9,
        0.1..3.0f64,
        0.1..3.0f64,
        -2.0..2.0f64,
        -2.0..2.0f64,
        prop::collection::vec(
            (
                frac.clone(),
                frac,
                0.01..10.0f64,
                -10.0..10.0f64,
                -10.0..10.0f64,
                250.0..2000.0f64,
                (-1e7..1e7f64, -1e7..1e7f64, -1e7..1e7f64),
            ),
            1..300,
        ),
    )
        .prop_map(|(nx, ny, lx, ly, ox, oy, ps)| {
            let grid = Grid::new(nx, ny, lx, ly, [ox, oy]).unwrap();
            let mut p = Particles::default();
            for (fx, fy, m, ux, uy, t, (sxx, sxy, syy)) in ps {
                let x = (ox + fx * lx).clamp(ox, ox + lx);
                let y = (oy + fy * ly).clamp(oy, oy + ly);
                p.push([x, y], [ux, uy], m, m / 1800.0, t);
                let k = p.len() - 1;
                p.tau_xx_mut()[k] = sxx;
                p.tau_xy_mut()[k] = sxy;
                p.tau_yy_mut()[k] = syy;
                p.strain_rate_xx_mut()[k] = sxx * 1e-6;
                p.strain_rate_xy_mut()[k] = sxy * 1e-6;
                p.strain_rate_yy_mut()[k] = syy * 1e-6;
            }
            (grid, p)
        })
}

fn transfer(grid: &Grid, params: TransferParams) -> Transfer {
    Transfer::new(grid, &walls(), SolidParams::default(), params).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Σ_g of mass, momentum, m·T, volume equals Σ_p (partition of unity), Σ_g force = 0
    /// (Σ ∇S = 0); node → cell and particle → cell (nearest and overlap) keep the same totals.
    #[test]
    fn p2g_conserves_mass_momentum_energy((grid, p) in layout()) {
        let mut tr = transfer(&grid, TransferParams::default());
        let mut nodes = NodeFields::new(&grid);
        tr.particles_to_grid(&p, &mut nodes);
        let t = p.totals();
        let sum = |f: &[f64]| f.iter().sum::<f64>();
        let abs_p: f64 = (0..p.len()).map(|k| p.mass()[k] * (p.vx()[k].abs() + p.vy()[k].abs())).sum();
        close(sum(&nodes.mass), t.mass, 1e-13, t.mass, "node mass");
        close(sum(&nodes.momentum_x), t.momentum[0], 1e-13, abs_p, "node momentum x");
        close(sum(&nodes.momentum_y), t.momentum[1], 1e-13, abs_p, "node momentum y");
        let mt: f64 = (0..nodes.mass.len()).map(|n| nodes.mass[n] * nodes.temperature[n]).sum();
        close(mt, t.mass_temperature, 1e-13, t.mass_temperature, "node m·T");
        close(sum(&nodes.volume), t.volume, 1e-13, t.volume, "node volume");
        let fscale: f64 = nodes.force_x.iter().chain(nodes.force_y.iter()).map(|f| f.abs()).sum();
        close(sum(&nodes.force_x), 0.0, 1e-13, fscale, "force x");
        close(sum(&nodes.force_y), 0.0, 1e-13, fscale, "force y");
        // Velocity (20) is the mass-weighted average.
        for n in 0..nodes.mass.len() {
            if nodes.mass[n] > 0.0 {
                close(nodes.velocity_x[n] * nodes.mass[n], nodes.momentum_x[n], 1e-14, abs_p, "u = p/m");
            }
        }
        let mut cells = CellFields::new(&grid);
        let mut overlap = transfer(&grid, TransferParams { cell_overlap: true, ..Default::default() });
        for view in 0..3 {
            match view {
                0 => tr.nodes_to_cells(&nodes, &mut cells),
                1 => tr.particles_to_cells(&p, &mut cells),
                _ => overlap.particles_to_cells(&p, &mut cells),
            }
            close(sum(&cells.mass), t.mass, 1e-13, t.mass, "cell mass");
            close(sum(&cells.momentum_x), t.momentum[0], 1e-13, abs_p, "cell momentum x");
            close(sum(&cells.momentum_y), t.momentum[1], 1e-13, abs_p, "cell momentum y");
            let mt: f64 = (0..cells.mass.len()).map(|c| cells.mass[c] * cells.temperature[c]).sum();
            close(mt, t.mass_temperature, 1e-13, t.mass_temperature, "cell m·T");
            close(sum(&cells.volume), t.volume, 1e-13, t.volume, "cell volume");
        }
    }

    /// A linear nodal field `u = a + B x` (and `T = t0 + c·x`) is interpolated exactly:
    /// PIC (α = 1) gives `u_p = a + B x_p`, FLIP (α = 0) from rest gives the same, the
    /// strain rate is `sym B` and the stress `2G dev(sym B) Δt`; the particle moves by
    /// `Δt u(x_p)`.
    #[test]
    fn g2p_is_exact_for_linear_fields(
        (grid, p0) in layout(),
        a in prop::array::uniform2(-5.0..5.0f64),
        bm in prop::array::uniform4(-5.0..5.0f64),
        c in prop::array::uniform3(-100.0..100.0f64),
        alpha in prop_oneof![Just(0.0), Just(1.0), 0.0..1.0f64],
    ) {
        let params = TransferParams { pic_blend: alpha, sort_threshold: 1.0, ..Default::default() };
        let mut tr = transfer(&grid, params);
        let nodes = NodeFields::new(&grid);
        let nn = grid.n_nodes();
        let lin = |q: [f64; 2]| [
            a[0] + bm[0] * q[0] + bm[1] * q[1],
            a[1] + bm[2] * q[0] + bm[3] * q[1],
            c[0] + c[1] * q[0] + c[2] * q[1],
        ];
        let (mut ux, mut uy, mut tn) = (vec![0.0; nn], vec![0.0; nn], vec![0.0; nn]);
        for n in 0..nn {
            let [u, v, t] = lin(grid.node_position(n));
            ux[n] = u; uy[n] = v; tn[n] = t;
        }
        // Particles at rest and at 0 K, old nodal fields 0: FLIP then gives the new field.
        let mut p = p0.clone();
        p.vx_mut().fill(0.0); p.vy_mut().fill(0.0); p.temperature_mut().fill(0.0);
        p.tau_xx_mut().fill(0.0); p.tau_xy_mut().fill(0.0); p.tau_yy_mut().fill(0.0);
        let dt = 1e-7;
        let mut out = CellSums::new(&grid);
        let info = tr.grid_to_particles(
            &mut p,
            &nodes,
            &NodeUpdate { velocity_x: &ux, velocity_y: &uy, temperature: Some(&tn) },
            dt,
            &mut out,
        );
        prop_assert_eq!(info.removed, 0);
        let [x0, y0] = grid.origin();
        let [lx, ly] = grid.extent();
        let scale = 5.0 + 5.0 * (2.0 + x0.abs() + y0.abs() + lx + ly) * 2.0;
        let g = SolidParams::default().shear_modulus;
        let sym = [bm[0], 0.5 * (bm[1] + bm[2]), bm[3]];
        let half_tr = 0.5 * (sym[0] + sym[2]);
        for k in 0..p.len() {
            let q = [p0.x()[k], p0.y()[k]];
            let [u, v, t] = lin(q);
            close(p.vx()[k], u, 1e-13, scale, "u_p x");
            close(p.vy()[k], v, 1e-13, scale, "u_p y");
            close(p.temperature()[k], t, 1e-13, 100.0 * scale, "T_p");
            close(p.strain_rate_xx()[k], sym[0], 1e-12, scale, "strain rate xx");
            close(p.strain_rate_xy()[k], sym[1], 1e-12, scale, "strain rate xy");
            close(p.strain_rate_yy()[k], sym[2], 1e-12, scale, "strain rate yy");
            close(p.tau_xx()[k], 2.0 * g * (sym[0] - half_tr) * dt, 1e-12, 2.0 * g * scale * dt, "tau xx");
            close(p.tau_xy()[k], 2.0 * g * sym[1] * dt, 1e-12, 2.0 * g * scale * dt, "tau xy");
            // Walls clamp a particle that would leave.
            let xe = (q[0] + dt * u).clamp(x0, x0 + lx);
            let ye = (q[1] + dt * v).clamp(y0, y0 + ly);
            close(p.x()[k], xe, 1e-15, q[0].abs() + scale * dt + 1.0, "x");
            close(p.y()[k], ye, 1e-15, q[1].abs() + scale * dt + 1.0, "y");
        }
    }

    /// Rigid translation: every node moves at the same `c`, and `u*_g = u_g + Δu` with a
    /// uniform `Δu`: every particle gains exactly `Δu` (FLIP) and moves by exactly
    /// `Δt c` (to round-off in the coordinate), none is lost, mass is unchanged.
    #[test]
    fn rigid_translation_moves_every_particle_exactly(
        (grid, p0) in layout(),
        cvel in prop::array::uniform2(-10.0..10.0f64),
        duv in prop::array::uniform2(-10.0..10.0f64),
    ) {
        let mut tr = transfer(&grid, TransferParams { sort_threshold: 1.0, ..Default::default() });
        let mut nodes = NodeFields::new(&grid);
        tr.particles_to_grid(&p0, &mut nodes);
        let nn = grid.n_nodes();
        // Old nodal velocity: c − Δu, new: c (so the FLIP increment is Δu everywhere).
        nodes.velocity_x.fill(cvel[0] - duv[0]);
        nodes.velocity_y.fill(cvel[1] - duv[1]);
        let ux = vec![cvel[0]; nn];
        let uy = vec![cvel[1]; nn];
        let [lx, ly] = grid.extent();
        let dt = 1e-3 * lx.min(ly) / 20.0;
        // Keep away from the walls so no clamping is involved.
        let [x0, y0] = grid.origin();
        let mut p = p0.clone();
        for k in 0..p.len() {
            p.x_mut()[k] = x0 + 0.01 * lx + 0.98 * (p.x()[k] - x0);
            p.y_mut()[k] = y0 + 0.01 * ly + 0.98 * (p.y()[k] - y0);
        }
        let before = p.clone();
        let mut out = CellSums::new(&grid);
        let info = tr.grid_to_particles(
            &mut p, &nodes, &NodeUpdate { velocity_x: &ux, velocity_y: &uy, temperature: None }, dt, &mut out);
        prop_assert_eq!(info.removed, 0);
        prop_assert_eq!(p.len(), before.len());
        prop_assert_eq!(&p.mass(), &before.mass());
        for k in 0..p.len() {
            let ex = before.x()[k] + dt * cvel[0];
            let ey = before.y()[k] + dt * cvel[1];
            close(p.x()[k], ex, 4.0 * f64::EPSILON, ex.abs() + dt * cvel[0].abs(), "x");
            close(p.y()[k], ey, 4.0 * f64::EPSILON, ey.abs() + dt * cvel[1].abs(), "y");
            close(p.vx()[k], before.vx()[k] + duv[0], 4.0 * f64::EPSILON, 20.0, "vx");
            close(p.vy()[k], before.vy()[k] + duv[1], 4.0 * f64::EPSILON, 20.0, "vy");
            // A uniform field has no strain rate.
            prop_assert!(p.strain_rate_xx()[k].abs() < 1e-12 * 10.0 / grid.dx());
            prop_assert_eq!(p.temperature()[k], before.temperature()[k]);
        }
    }
}
