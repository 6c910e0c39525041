//! The slip the exchange laws see (decision A17) in a manufactured symmetric outflow: a
//! 3 × 3 bed at 600 K between constant-pressure sides whose centre cell holds more gas
//! than its pores take at the side pressure. Its gas streams out through all four faces
//! alike, so the cell-centred relative velocity of the centre cell cancels (to
//! round-off), while every face carries the same outflow slip.
//!
//! Checked in the step after the outflow has started:
//! - `CellView::exchange_slip` of the centre cell is the RMS of its faces' normal slips,
//!   `s² = ½(w_l² + w_r²) + ½(w_b² + w_t²)`, computed here from `Model::face_slip`, and it
//!   (√2 |w| for four equal faces), not the cancelled cell-mean value;
//! - the drag coefficient the momentum update used is Ergun's (17) with that slip in its
//!   inertial term, and the heat-exchange coefficient is (18) with Nu = 0.03 Re′ of
//!   that slip, both recomputed here from the cell's state with ignis-laws;
//! - with `ExchangeSlip::CellMean` the same cell sees ~0 slip, Nu at its floor of 2.

mod common;

use common::*;
use ignis_grid::Grid;
use ignis_pic::{CellSeed, Particles};
use ignis_solver::{ExchangeSlip, GasState, Model, Params, ReactionModel};

const T: f64 = 600.0;
const P: f64 = 50.33e6;

fn bed(slip: ExchangeSlip, heat_exchange: bool) -> Model {
    let m = material();
    let h = 1.2e-3;
    let grid = Grid::new(3, 3, 3.0 * h, 3.0 * h, [0.0, 0.0]).unwrap();
    let theta_s = 0.98;
    let rho_s = m.solid_density(P, T);
    let particles = Particles::seed(&grid, 2, |_| {
        Some(CellSeed {
            density: rho_s,
            solid_fraction: theta_s,
            temperature: T,
            velocity: [0.0; 2],
        })
    })
    .unwrap();
    let mut gas = GasState::uniform(&grid, &m, 1.0 - theta_s, P, T, [0.0; 2]);
    gas.mass[grid.cell(1, 1)] *= 1.5;
    let params = Params {
        exchange_slip: slip,
        heat_exchange,
        reaction: ReactionModel::Inert,
        ..Params::default()
    };
    Model::new(grid, pressure_box(P, T), m, params, gas, particles).unwrap()
}

/// Steps `n` times; returns the model and the state the last step started from:
/// (slip of the view, Ts, Tg, p, gas mass) of the centre cell.
fn advance(mut model: Model, n: usize) -> (Model, [f64; 5]) {
    let c = model.grid().cell(1, 1);
    let mut dt = 1e-9;
    let mut before = [0.0; 5];
    for _ in 0..n {
        before = [
            model.cells().exchange_slip[c],
            model.cells().temperature_solid[c],
            model.gas().temperature[c],
            model.gas().pressure[c],
            model.gas().mass[c],
        ];
        dt = model.step(dt).unwrap().dt_next;
    }
    (model, before)
}

fn face_rms(model: &Model) -> (f64, [f64; 4]) {
    let g = *model.grid();
    let (wx, wy) = model.face_slip();
    let w = [
        wx[g.xface(1, 1)],
        wx[g.xface(2, 1)],
        wy[g.yface(1, 1)],
        wy[g.yface(1, 2)],
    ];
    let s = (0.5 * (w[0] * w[0] + w[1] * w[1]) + 0.5 * (w[2] * w[2] + w[3] * w[3])).sqrt();
    (s, w)
}

fn cell_mean_slip(model: &Model, c: usize) -> f64 {
    let v = model.cells();
    (model.gas().velocity_x[c] - v.velocity_solid_x[c])
        .hypot(model.gas().velocity_y[c] - v.velocity_solid_y[c])
}

#[test]
fn symmetric_outflow_cell_sees_its_face_slip() {
    let (model, _) = advance(bed(ExchangeSlip::Faces, true), 20);
    let c = model.grid().cell(1, 1);
    let (s, w) = face_rms(&model);
    let mean = cell_mean_slip(&model, c);
    eprintln!("faces {w:?}, RMS {s:.6e} m/s, cell-mean {mean:.3e} m/s");
    // An outflow through all four faces, the same on each.
    assert!(
        w[0] < 0.0 && w[1] > 0.0 && w[2] < 0.0 && w[3] > 0.0,
        "{w:?}"
    );
    assert!(((w[1] + w[0]) / w[1]).abs() < 1e-9 && ((w[3] - w[1]) / w[1]).abs() < 1e-9);
    assert!(s > 1e-3, "outflow slip {s} m/s");
    // The cell mean cancels; the exchange slip does not.
    assert!(mean < 1e-9 * s, "cell-mean slip {mean} m/s against {s} m/s");
    let seen = model.cells().exchange_slip[c];
    assert!(((seen - s) / s).abs() < 1e-14, "{seen} vs {s}");
    // Each axis contributes its faces' outflow: s = √2 |w| for four equal faces.
    assert!(((s - 2f64.sqrt() * w[1].abs()) / s).abs() < 1e-9);
}

#[test]
fn drag_and_heat_exchange_use_the_face_slip() {
    let m = material();
    // Drag: without heat exchange and reaction the exchange leaves Ts and Tg as they
    // were, so the drag law's inputs are the state the step started from.
    let (model, [slip, ts, tg, p, mg]) = advance(bed(ExchangeSlip::Faces, false), 20);
    let c = model.grid().cell(1, 1);
    let v = model.grid().cell_volume();
    let rho_g = m.gas_density(p, tg);
    let theta_g = mg / (rho_g * v);
    let t_sel = m.regime_temperature(ts, tg);
    let want = m.drag_coefficient(t_sel, theta_g, rho_g, slip);
    let at_rest = m.drag_coefficient(t_sel, theta_g, rho_g, 0.0);
    let got = model.cells().drag_coefficient[c];
    eprintln!("slip {slip:.4e} m/s: Kgs {got:.6e} (law {want:.6e}; at zero slip {at_rest:.6e})");
    assert!(slip > 1e-3);
    assert!(((got - want) / want).abs() < 1e-12, "{got} vs {want}");
    assert!(got > at_rest * (1.0 + 1e-3), "the inertial term must show");

    // Heat exchange: Ke at the start state of the exchange with the same slip.
    let (model, [slip, ts, tg, p, mg]) = advance(bed(ExchangeSlip::Faces, true), 20);
    let rho_g = m.gas_density(p, tg);
    let theta_g = mg / (rho_g * v);
    let t_sel = m.regime_temperature(ts, tg);
    let want = m.heat_exchange_coefficient(t_sel, theta_g, rho_g, slip);
    let got = model.cells().heat_exchange_coefficient[c];
    let nu = m.nusselt(t_sel, rho_g, slip);
    eprintln!("slip {slip:.4e} m/s: Ke {got:.6e} (law {want:.6e}), Nu {nu:.3}");
    assert!(((got - want) / want).abs() < 1e-12, "{got} vs {want}");
    assert!(
        nu > 2.0,
        "Nu {nu} must be above its floor of 2 at this slip"
    );
}

#[test]
fn cell_mean_rule_sees_no_slip_in_the_same_cell() {
    let m = material();
    let (model, [slip, ts, tg, p, mg]) = advance(bed(ExchangeSlip::CellMean, true), 20);
    let c = model.grid().cell(1, 1);
    let (s_faces, _) = face_rms(&model);
    let rho_g = m.gas_density(p, tg);
    let t_sel = m.regime_temperature(ts, tg);
    eprintln!("cell-mean slip {slip:.3e} m/s, face RMS {s_faces:.4e} m/s");
    assert!(slip < 1e-9 * s_faces, "{slip} vs {s_faces}");
    assert_eq!(m.nusselt(t_sel, rho_g, slip), 2.0);
    let _ = mg;
    assert!(model.cells().heat_exchange_coefficient[c] > 0.0);
}
