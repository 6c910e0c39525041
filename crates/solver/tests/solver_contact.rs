//! The contact stress of the solid (`Params::contact`, docs/numerics.md "The contact
//! stress (experimental)") in the coupled step.
//!
//! 1. `a_uniform_contact_stress_in_a_closed_box_moves_nothing_and_bounds_dt`: a closed box
//!    compacted below the threshold everywhere. A uniform Π pushes only the edge nodes,
//!    which the walls hold: the state stays at rest (to round-off), and the recommended Δt
//!    is the contact CFL, `cfl_elastic · h/c_Π` with `c_Π² = P_c θ*/(θg² ρs)` computed here.
//! 2. `a_compacted_column_pushes_its_solid_outward`: one column compacted below the
//!    threshold in a bed above it. After one step the contact stress has moved the solid
//!    beside the column away from it, symmetrically, by a fraction of the free impulse of
//!    its force (the pressure resists the opening of the column's pores).
//! 3. `a_threshold_below_every_cell_changes_nothing`: on but never acting, the run is
//!    bit-identical to the run with the option off.

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_pic::{CellSeed, Particles};
use ignis_solver::{ContactStress, DtLimit, GasState, Model, Params, ReactionModel};

const P0: f64 = 50.33e6;
const T0: f64 = 300.0;

fn params(contact: ContactStress) -> Params {
    Params {
        reaction: ReactionModel::Inert,
        contact,
        ..Params::default()
    }
}

/// A closed box of `n × n` cells of side `h`, solid fraction `theta_s(i, j)`, at rest.
fn bed(n: usize, h: f64, contact: ContactStress, theta_s: impl Fn(usize, usize) -> f64) -> Model {
    let m = material();
    let grid = Grid::new(n, n, n as f64 * h, n as f64 * h, [0.0, 0.0]).unwrap();
    let rho_s = m.solid_density(P0, T0);
    let particles = Particles::seed(&grid, 2, |c| {
        Some(CellSeed {
            density: rho_s,
            solid_fraction: theta_s(c % n, c / n),
            temperature: T0,
            velocity: [0.0; 2],
        })
    })
    .unwrap();
    let mut gas = GasState::uniform(&grid, &m, 1.0, P0, T0, [0.0; 2]);
    let rho_g = m.gas_density(P0, T0);
    for c in 0..grid.n_cells() {
        gas.mass[c] = (1.0 - theta_s(c % n, c / n)) * rho_g * grid.cell_volume();
    }
    Model::new(
        grid,
        Boundaries::all(BoundaryCondition::Wall),
        m,
        params(contact),
        gas,
        particles,
    )
    .expect("valid set-up")
}

const CONTACT: ContactStress = ContactStress {
    gas_fraction: 0.005,
    stress: 4e8,
};

#[test]
fn a_uniform_contact_stress_in_a_closed_box_moves_nothing_and_bounds_dt() {
    let (n, h, theta_g) = (6, 1e-3, 0.002);
    let mut model = bed(n, h, CONTACT, |_, _| 1.0 - theta_g);
    let m = material();
    let (dt_limit, why) = model.state_dt_limit().expect("a limit");
    assert_eq!(why, DtLimit::ContactCfl);
    let theta = model.cells().theta_g[0];
    let rho_s = model.cells().density_solid[0];
    assert!((theta - theta_g).abs() < 1e-12, "{theta}");
    let c = (CONTACT.stress * CONTACT.gas_fraction / (theta * theta * rho_s)).sqrt();
    let want = Params::default().cfl_elastic * h / c;
    assert!(
        (dt_limit - want).abs() <= 1e-12 * want,
        "{dt_limit:e} {want:e}"
    );
    // Well below the elastic limit, which would otherwise set Δt.
    assert!(want < 0.2 * Params::default().cfl_elastic * h / m.solid_deviatoric_wave_speed(rho_s));
    for _ in 0..20 {
        let info = model.step(want).unwrap();
        assert_eq!(info.limit, DtLimit::ContactCfl);
    }
    let v = model.cells();
    let us = v
        .velocity_solid_x
        .iter()
        .chain(&v.velocity_solid_y)
        .fold(0.0f64, |a, u| a.max(u.abs()));
    assert!(us < 1e-9, "solid moves at {us:e} m/s");
    assert!(max_rel_dev(model.pressure(), P0) < 1e-9);
}

#[test]
fn a_compacted_column_pushes_its_solid_outward() {
    let (n, h, dt) = (7, 1e-3, 1e-9);
    let centre = n / 2;
    let theta_s = |i: usize, _j: usize| if i == centre { 0.998 } else { 0.98 };
    let mut on = bed(n, h, CONTACT, theta_s);
    let mut off = bed(n, h, ContactStress::default(), theta_s);
    on.step(dt).unwrap();
    off.step(dt).unwrap();
    let row = n / 2;
    let (left, right) = (row * n + centre - 1, row * n + centre + 1);
    let u_on = (
        on.cells().velocity_solid_x[left],
        on.cells().velocity_solid_x[right],
    );
    let u_off = (
        off.cells().velocity_solid_x[left],
        off.cells().velocity_solid_x[right],
    );
    // The impulse of the contact force on the column's edge nodes, Π Δy per node (two
    // cells above each other, half an edge each), over the nodal mass ρs θs h²; a cell
    // beside the column has two such nodes of four: of order Δt Π / (ρs θs h).
    let pi = CONTACT.stress * (CONTACT.gas_fraction / 0.002 - 1.0);
    let rho_s = on.cells().density_solid[left];
    let scale = dt * pi / (rho_s * 0.98 * h);
    // What the contact stress adds: outward on both sides, mirror-symmetric, of that order
    // (the pressure resists the opening of the column's pores: less than the free value).
    let du = (u_on.0 - u_off.0, u_on.1 - u_off.1);
    assert!(
        du.0 < -0.05 * scale && du.1 > 0.05 * scale,
        "{du:?}, scale {scale:e}"
    );
    assert!(
        du.0.abs() < scale && du.1.abs() < scale,
        "{du:?}, scale {scale:e}"
    );
    assert!((du.0 + du.1).abs() <= 1e-9 * du.1.abs(), "{du:?}");
    // Without it the neighbours move towards the column (the set-up's smooth solid is not
    // quite in volume equilibrium), far less.
    assert!(
        u_off.1 < 0.0 && u_off.1.abs() < 0.1 * du.1,
        "{u_off:?} {du:?}"
    );
}

#[test]
fn a_threshold_below_every_cell_changes_nothing() {
    let (n, h) = (5, 1e-3);
    let theta_s = |i: usize, j: usize| 0.97 + 0.002 * ((i * 3 + j * 7) % 5) as f64;
    let never = ContactStress {
        gas_fraction: 1e-4,
        stress: 4e8,
    };
    let mut on = bed(n, h, never, theta_s);
    let mut off = bed(n, h, ContactStress::default(), theta_s);
    for _ in 0..30 {
        let a = on.step_within_limits(2e-8).unwrap();
        let b = off.step_within_limits(2e-8).unwrap();
        assert_eq!(a.dt_next.to_bits(), b.dt_next.to_bits());
    }
    assert_eq!(on.pressure(), off.pressure());
    assert_eq!(on.cells(), off.cells());
}
