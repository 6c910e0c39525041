//! How a cell's pressure force is shared between its gas and its solid
//! (`Params::pressure_force`, docs/numerics.md "The pressure force on each phase").
//!
//! 1. `a_pocket_beside_a_compacted_cell`: three cells in a row, the left one compacted
//!    (θg = 1e-3) at 1 GPa, the middle one a pocket (θg = 0.05) at 50 MPa. No drag, no
//!    exchange, one step of 1e-12 s (the pressures change by ~1e-6 of themselves). The
//!    pocket's gas, at rest, gains `Δu = −Δt G/Mg` with the force computed here from the
//!    cell pressures: `G = θg V ∇p_c` with `volume_fraction`, and
//!    `G = A Σ_f n min(θg,c, θg,nb)(p_f − p_c)` with `face_fraction`, several times
//!    smaller: the pocket's gas meets the compacted cell's gas over 1e-3 of the face only.
//!    (The force is taken at the pressures the step ends with: the first step also brings
//!    the row onto the volume constraint of its smooth solid.)
//! 2. `the_centre_of_a_cross_with_drag_moves_as_the_two_phase_solve_says`: a 3 × 3 box of
//!    cells H × 1.5 H whose centre has neighbours of other θg and pressure on both x-sides
//!    and below, the drag scaled by 1e4 (so that it is comparable to Mg/Δt in a step of
//!    1e-9 s): the centre's gas velocity is `−β_g ∇p_c − (a/det) δ` of the 2×2 drag solve,
//!    with β_g, det and δ computed here from the step's masses, Kgs and end pressures, to
//!    1e-4 on both axes.
//! 3. `the_energy_budget_closes_with_face_fractions`: 20 steps of the cross; the enthalpy
//!    budget, whose pressure work is booked with the force the gas takes, closes to 1e-12.
//! 4. `uniform_porosity_gives_the_same_step`: with the same θg in every cell the two
//!    splits are the same force: a bed with a pressure drop of 10 MPa across it, one step
//!    of 2e-8 s, the same state to 1e-12 (after that step θg is no longer uniform to the
//!    last digit, and `face_fraction` differs from `volume_fraction` at first order in the
//!    θg differences of neighbours: docs/numerics.md).

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::Material;
use ignis_pic::{CellSeed, Particles};
use ignis_solver::{GasState, Model, Params, PressureForceSplit, ReactionModel};

const T0: f64 = 300.0;
const H: f64 = 1e-3;

fn params(split: PressureForceSplit) -> Params {
    Params {
        reaction: ReactionModel::Inert,
        heat_exchange: false,
        gas_viscosity: false,
        pressure_force: split,
        ..Params::default()
    }
}

/// No drag: the gas of a cell moves by its own pressure force alone.
fn dragless() -> Material {
    Material {
        drag_scale: 0.0,
        ..material()
    }
}

/// A closed box on `grid` at rest, 2 × 2 particles per cell, cell `c` at the gas fraction
/// and pressure `state(c)`.
fn closed_box(
    m: Material,
    split: PressureForceSplit,
    grid: Grid,
    state: impl Fn(usize) -> (f64, f64),
) -> Model {
    let particles = Particles::seed(&grid, 2, |c| {
        let (theta, p) = state(c);
        Some(CellSeed {
            density: m.solid_density(p, T0),
            solid_fraction: 1.0 - theta,
            temperature: T0,
            velocity: [0.0; 2],
        })
    })
    .unwrap();
    let mut gas = GasState::uniform(&grid, &m, 1.0, state(0).1, T0, [0.0; 2]);
    for c in 0..grid.n_cells() {
        let (theta, p) = state(c);
        gas.pressure[c] = p;
        gas.mass[c] = theta * m.gas_density(p, T0) * grid.cell_volume();
    }
    Model::new(
        grid,
        Boundaries::all(BoundaryCondition::Wall),
        m,
        params(split),
        gas,
        particles,
    )
    .expect("valid set-up")
}

/// A closed row of `theta_g.len()` cells of side `H` with the gas fractions and
/// pressures given.
fn row(m: Material, split: PressureForceSplit, theta_g: &[f64], p: &[f64]) -> Model {
    let n = theta_g.len();
    let grid = Grid::new(n, 1, n as f64 * H, H, [0.0, 0.0]).unwrap();
    closed_box(m, split, grid, |c| (theta_g[c], p[c]))
}

const THETA: [f64; 3] = [1e-3, 0.05, 0.05];
const P: [f64; 3] = [1e9, 50e6, 50e6];

#[test]
fn a_pocket_beside_a_compacted_cell() {
    let m = dragless();
    let dt = 1e-12;
    let v = H * H;
    let mg = THETA[1] * m.gas_density(P[1], T0) * v;
    let mut ratio = 1.0;
    for split in [
        PressureForceSplit::VolumeFraction,
        PressureForceSplit::FaceFraction,
    ] {
        let mut model = row(m, split, &THETA, &P);
        model.step(dt).expect("step");
        // The force at the pressures the step ends with (the implicit pressure: the first
        // step also brings the row onto the volume constraint of its smooth solid), on
        // the gas fractions it started from.
        let p = &model.gas().pressure;
        let (pl, pr) = (0.5 * (p[0] + p[1]), 0.5 * (p[1] + p[2]));
        let volume = THETA[1] * v * (pr - pl) / H;
        let faces =
            H * (THETA[2].min(THETA[1]) * (pr - p[1]) - THETA[0].min(THETA[1]) * (pl - p[1]));
        let force = match split {
            PressureForceSplit::VolumeFraction => volume,
            PressureForceSplit::FaceFraction => faces,
        };
        ratio = volume / faces;
        let u = model.gas().velocity_x[1];
        let want = -dt * force / mg;
        assert!(
            ((u - want) / want).abs() < 1e-4,
            "{split:?}: pocket gas velocity {u:e}, want {want:e}"
        );
    }
    // The compacted cell's pressure pushes the pocket's gas through 1e-3 of the face
    // instead of 0.05 of it: a several times smaller force (5.7 at these end pressures).
    assert!(ratio > 2.0, "volume / face force {ratio}");
}

/// A 3 × 3 closed box of cells `H × 1.5 H` around a centre pocket (θg 0.05): the left
/// and the top neighbours compacted (1e-3, 1 GPa), the right one 0.02 at 80 MPa,
/// the rest 0.05 at 50 MPa.
fn cross(m: Material, split: PressureForceSplit) -> Model {
    let nx = 3;
    let grid = Grid::new(nx, 3, 3.0 * H, 4.5 * H, [0.0, 0.0]).unwrap();
    closed_box(m, split, grid, |c| match (c % nx, c / nx) {
        (0, 1) | (1, 2) => (1e-3, 1e9),
        (2, 1) => (0.02, 80e6),
        _ => (0.05, 50e6),
    })
}

#[test]
fn the_centre_of_a_cross_with_drag_moves_as_the_two_phase_solve_says() {
    // The drag scaled up so that D is comparable to Mg/Δt in a step of 1e-9 s.
    let m = Material {
        drag_scale: 1e4,
        ..material()
    };
    let dt = 1e-9;
    let (dx, dy) = (H, 1.5 * H);
    let v = dx * dy;
    let c = 4;
    for split in [
        PressureForceSplit::VolumeFraction,
        PressureForceSplit::FaceFraction,
    ] {
        let mut model = cross(m, split);
        let theta: Vec<f64> = model.cells().theta_g.clone();
        let ms = model.cells().solid_mass[c];
        let theta_s = ms / (model.cells().density_solid[c] * v);
        let mg = model.gas().mass[c];
        model.step(dt).expect("step");
        let p = model.gas().pressure.clone();
        let kgs = model.cells().drag_coefficient[c];
        // The 2×2 backward-Euler drag with both phases at rest before the step.
        let (a, b) = (ms / dt, mg / dt);
        let d = v * theta_s * theta[c] * kgs;
        let det = a * b + d * (a + b);
        let beta_g = v * (d * theta_s + (a + d) * theta[c]) / det;
        let pf = |nb: usize| 0.5 * (p[c] + p[nb]);
        let grad = [(pf(5) - pf(3)) / dx, (pf(7) - pf(1)) / dy];
        let shift =
            |nb: usize, sign: f64| sign * (theta[nb].min(theta[c]) - theta[c]) * (pf(nb) - p[c]);
        let delta = match split {
            PressureForceSplit::VolumeFraction => [0.0, 0.0],
            PressureForceSplit::FaceFraction => [
                dy * (shift(5, 1.0) + shift(3, -1.0)),
                dx * (shift(7, 1.0) + shift(1, -1.0)),
            ],
        };
        assert!(d > 0.3 * b, "drag {d:e} against Mg/Δt {b:e}");
        let u = [model.gas().velocity_x[c], model.gas().velocity_y[c]];
        for k in 0..2 {
            let want = -beta_g * grad[k] - a / det * delta[k];
            assert!(
                ((u[k] - want) / want).abs() < 1e-4,
                "{split:?} axis {k}: gas velocity {:e}, want {want:e}",
                u[k]
            );
        }
        if split == PressureForceSplit::FaceFraction {
            // Both axes' shifts are real: the faces' θg differ on both sides of x and below.
            assert!(delta[0].abs() > 0.1 * (v * theta[c] * grad[0]).abs());
            assert!(
                delta[1].abs() > 0.1 * (v * theta[c] * grad[1]).abs(),
                "{delta:?} {grad:?} {p:?}"
            );
        }
    }
}

#[test]
fn uniform_porosity_gives_the_same_step() {
    let m = material();
    let (n, theta_g) = (5, 0.05);
    let run = |split: PressureForceSplit| {
        let grid = Grid::new(n, n, n as f64 * H, n as f64 * H, [0.0, 0.0]).unwrap();
        let mut b = Boundaries::all(BoundaryCondition::Wall);
        b.left = BoundaryCondition::Pressure {
            pressure: 60e6,
            temperature: T0,
        };
        b.right = BoundaryCondition::Pressure {
            pressure: 50e6,
            temperature: T0,
        };
        let mut model = mixture_model(
            grid,
            b,
            m,
            params(split),
            1.0 - theta_g,
            55e6,
            T0,
            [0.0; 2],
            [0.0; 2],
            2,
        );
        model.step(2e-8).expect("step");
        model
    };
    let (a, b) = (
        run(PressureForceSplit::VolumeFraction),
        run(PressureForceSplit::FaceFraction),
    );
    let dev = |x: &[f64], y: &[f64]| {
        let scale = x.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        assert!(scale > 0.0);
        x.iter()
            .zip(y)
            .fold(0.0f64, |d, (p, q)| d.max((p - q).abs() / scale))
    };
    let (ga, gb) = (a.gas(), b.gas());
    for (name, d) in [
        ("pressure", dev(&ga.pressure, &gb.pressure)),
        ("gas velocity", dev(&ga.velocity_x, &gb.velocity_x)),
        ("gas temperature", dev(&ga.temperature, &gb.temperature)),
        (
            "solid velocity",
            dev(&a.cells().velocity_solid_x, &b.cells().velocity_solid_x),
        ),
    ] {
        assert!(d < 1e-12, "{name}: {d:e}");
    }
    // The bed moves: the comparison is not of two states at rest.
    assert!(ga.velocity_x.iter().any(|u| u.abs() > 1e-3));
}

#[test]
fn the_energy_budget_closes_with_face_fractions() {
    // The pressure work booked is the work of the force the gas takes (δ included): the
    // enthalpy budget closes to round-off over 20 steps of the cross.
    let mut model = cross(material(), PressureForceSplit::FaceFraction);
    for _ in 0..20 {
        model.step(1e-9).expect("step");
    }
    let b = model.budgets();
    assert!(b.pressure_work.abs() > 0.0);
    let imbalance = b.energy_imbalance().abs();
    assert!(
        imbalance < 1e-12 * b.enthalpy.abs(),
        "imbalance {imbalance:e} of enthalpy {:e}",
        b.enthalpy
    );
}
