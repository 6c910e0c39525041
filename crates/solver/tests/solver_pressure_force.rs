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
//! 2. `uniform_porosity_gives_the_same_step`: with the same θg in every cell the two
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

/// A closed row of `theta_g.len()` cells of side `H` with the gas fractions and
/// pressures given, at rest, 2 × 2 particles per cell.
fn row(m: Material, split: PressureForceSplit, theta_g: &[f64], p: &[f64]) -> Model {
    let n = theta_g.len();
    let grid = Grid::new(n, 1, n as f64 * H, H, [0.0, 0.0]).unwrap();
    let particles = Particles::seed(&grid, 2, |c| {
        Some(CellSeed {
            density: m.solid_density(p[c], T0),
            solid_fraction: 1.0 - theta_g[c],
            temperature: T0,
            velocity: [0.0; 2],
        })
    })
    .unwrap();
    let mut gas = GasState::uniform(&grid, &m, 1.0, p[0], T0, [0.0; 2]);
    for c in 0..n {
        gas.pressure[c] = p[c];
        gas.mass[c] = theta_g[c] * m.gas_density(p[c], T0) * grid.cell_volume();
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
