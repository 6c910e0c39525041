//! The cell-overlap view of the particles (`Params::solid_cell_view = Overlap`): each
//! particle is a square of its own area and belongs to the cells it overlaps in proportion
//! to the overlap area, for the exchange, the reaction, the temperature increments and the
//! burn.
//!
//! Set-up: a closed 5 × 5 box at 50.33 MPa, 300 K gas and solid (θs = 0.95, 2 × 2
//! particles per cell) shifted by 0.15 of a cell in x and y so that half of the particles'
//! squares straddle a cell edge, the particles of the centre cell at 1500 K, a constant
//! burn rate R = 2000 /s in every cell holding solid.
//! - At the start, the solid temperature that cell (3, 2) right of the centre shows its
//!   exchange is 300 K with the nearest-cell view and, with the overlap view, the
//!   overlap-weighted mean over every particle square reaching into it — the centre's right
//!   column reaches ~30 % into it — computed here from the particles' positions and areas
//!   (an independent implementation of the overlap), to 1e-12.
//! - After 2 µs the solid mass is `M0 e^{−R t}` (every share of every particle burns at R:
//!   exact for either view) to 1e-9, and the energy budget closes to 1e-10 of the
//!   enthalpy and the mass to 1e-12, in both views.

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_solver::{GasState, Model, Params, ReactionModel, SolidCellView};

const N: usize = 5;
const P: f64 = 50.33e6;
const T0: f64 = 300.0;
const T_HOT: f64 = 1500.0;
const RATE: f64 = 2000.0;

struct Outcome {
    solid_ratio: f64,
    energy: f64,
    mass: f64,
    /// The exchange's solid temperature of cell (3, 2) at the start, and the overlap-weighted
    /// particle mean computed here.
    ts_right: f64,
    ts_right_overlap: f64,
}

/// Length of `[lo, hi]` inside cell `i` of `n` along one axis (cell size `h`), the part
/// outside the domain counted for the edge cell.
fn inside(lo: f64, hi: f64, i: usize, n: usize, h: f64) -> f64 {
    let l = if i == 0 {
        f64::NEG_INFINITY
    } else {
        i as f64 * h
    };
    let r = if i == n - 1 {
        f64::INFINITY
    } else {
        (i + 1) as f64 * h
    };
    (hi.min(r) - lo.max(l)).max(0.0)
}

fn run(view: SolidCellView) -> Outcome {
    let m = material();
    let grid = Grid::new(N, N, 5e-3, 5e-3, [0.0, 0.0]).unwrap();
    let h = grid.dx();
    let mut particles = seed_particles(&grid, &m, 0.95, P, T0, [0.0; 2], 2);
    for k in 0..particles.len() {
        particles.x_mut()[k] += 0.15 * h;
        particles.y_mut()[k] += 0.15 * h;
        let (x, y) = (particles.x()[k], particles.y()[k]);
        if (2.0 * h..3.0 * h).contains(&x) && (2.0 * h..3.0 * h).contains(&y) {
            particles.temperature_mut()[k] = T_HOT;
        }
    }
    let gas = GasState::uniform(&grid, &m, 0.05, P, T0, [0.0; 2]);
    let params = Params {
        reaction: ReactionModel::Constant(RATE),
        solid_cell_view: view,
        ..Params::default()
    };
    let b = Boundaries::all(BoundaryCondition::Wall);
    let mut model = Model::new(grid, b, m, params, gas, particles).unwrap();
    let right = grid.cell(3, 2);
    let ts_right = model.cells().temperature_solid[right];
    let p = model.particles();
    let (mut wm, mut wmt) = (0.0, 0.0);
    for k in 0..p.len() {
        let a = 0.5 * p.volume()[k].sqrt();
        let (x, y) = (p.x()[k], p.y()[k]);
        let w = inside(x - a, x + a, 3, N, h) * inside(y - a, y + a, 2, N, h) / (4.0 * a * a);
        wm += w * p.mass()[k];
        wmt += w * p.mass()[k] * p.temperature()[k];
    }
    let ts_right_overlap = wmt / wm;
    let b0 = model.budgets();
    let (ms0, mg0, h0) = (b0.solid_mass, b0.gas_mass, b0.enthalpy);
    let mut dt = 1e-8;
    while model.time() < 2e-6 {
        dt = model.step(dt).unwrap().dt_next;
    }
    let b = model.budgets();
    Outcome {
        solid_ratio: b.solid_mass / ms0 / (-RATE * model.time()).exp(),
        energy: b.energy_imbalance().abs() / h0,
        mass: ((b.solid_mass + b.gas_mass) - (ms0 + mg0)).abs() / (ms0 + mg0),
        ts_right,
        ts_right_overlap,
    }
}

#[test]
fn overlap_view_sees_the_squares_burns_exactly_and_conserves() {
    let near = run(SolidCellView::Nearest);
    let over = run(SolidCellView::Overlap);
    for (name, o) in [("nearest", &near), ("overlap", &over)] {
        eprintln!(
            "{name}: Ts of cell (3, 2) {:.6} K (overlap mean {:.6} K); M/(M0 e^(-Rt)) - 1 = \
             {:.2e}, energy {:.2e}, mass {:.2e}",
            o.ts_right,
            o.ts_right_overlap,
            o.solid_ratio - 1.0,
            o.energy,
            o.mass
        );
        assert!(
            (o.solid_ratio - 1.0).abs() < 1e-9,
            "{name}: solid mass off e^(-Rt)"
        );
        assert!(o.energy < 1e-10, "{name}: energy imbalance {:e}", o.energy);
        assert!(o.mass < 1e-12, "{name}: mass imbalance {:e}", o.mass);
    }
    assert_eq!(near.ts_right, T0, "nearest: the cell's own particles only");
    assert!(
        over.ts_right_overlap > T0 + 10.0,
        "the set-up must straddle"
    );
    assert!(
        (over.ts_right - over.ts_right_overlap).abs() < 1e-12 * T_HOT,
        "overlap: {} K, expected {} K",
        over.ts_right,
        over.ts_right_overlap
    );
}
