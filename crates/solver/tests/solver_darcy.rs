//! Darcy flow through a fixed bed between two pressure boundaries.
//!
//! Steady, inertia-free gas momentum with the solid at rest:
//! 0 = −θg ∂p/∂x − θsθg Kgs ug, so ug = −∂p/∂x/(θs Kgs); with ρg = Bg p/T the mass
//! flux G = θg ρg ug is constant and integrates to
//! G = θg Bg (pL² − pR²) / (2 T θs Kgs L).

mod common;

use common::*;
use ignis_grid::{BoundaryCondition, Grid};
use ignis_solver::{Params, ReactionModel};

#[test]
fn fixed_bed_flux_matches_drag_law() {
    let m = material();
    // 290 K: cold regime of (17), Kgs = 8.6276e8 kg m⁻³ s⁻¹ independent of the slip.
    let (t, theta_s, p_l, p_r) = (290.0, 0.5, 1.1e6, 1.0e6);
    let (n, l) = (40, 0.01);
    let grid = Grid::new(n, 1, l, l / n as f64, [0.0, 0.0]).unwrap();
    let mut b = pressure_box(p_r, t);
    b.left = BoundaryCondition::Pressure {
        pressure: p_l,
        temperature: t,
    };
    b.bottom = BoundaryCondition::Wall;
    b.top = BoundaryCondition::Wall;
    let params = Params {
        solid_fixed: true,
        reaction: ReactionModel::Inert,
        ..Params::default()
    };
    let mut model = mixture_model(grid, b, m, params, theta_s, p_r, t, [0.0; 2], [0.0; 2], 2);
    let kgs = m.drag_coefficient(t, 1.0 - theta_s, 1.0, 0.0);
    let g_exact =
        (1.0 - theta_s) * m.eos_bg * (p_l * p_l - p_r * p_r) / (2.0 * t * theta_s * kgs * l);
    // Run with the model's own Δt control to 10 pressure-diffusion times
    // L² θs Kgs / p (≈ 0.04 s).
    let t_end = 10.0 * l * l * theta_s * kgs / p_r;
    let mut dt: f64 = 1e-6;
    let mut steps = 0;
    while model.time() < t_end {
        dt = model.step(dt.min(t_end - model.time())).unwrap().dt_next;
        steps += 1;
    }
    let (fx, _) = model.gas_mass_flux();
    let area = grid.dy();
    let mut worst = 0.0f64;
    for i in 0..=n {
        let g = fx[grid.xface(i, 0)] / area;
        worst = worst.max((g - g_exact).abs() / g_exact);
    }
    eprintln!(
        "Darcy: G exact {g_exact:.6e} kg/(m² s), worst face error {:.3e} ({steps} steps)",
        worst
    );
    // Issue 4: steady flux within 1 % of the drag-law value, on every face.
    assert!(worst <= 0.01, "worst relative flux error {worst}");
}

/// Throttling through the fixed bed of `fixed_bed_flux_matches_drag_law`: for an ideal gas
/// the flow down the pressure drop is isenthalpic (zero Joule–Thomson coefficient), so at
/// steady state the gas and the bed stay at the inflow temperature. That holds only if
/// the work of the drag force returns to the enthalpy as heat (A16): the `θg ug·∇p` part
/// of `θg Dp/Dt` cools the gas by exactly that work. The heat exchange is off, so that
/// the gas alone carries the effect (the fixed bed would otherwise buffer it), and the
/// run lasts three flow-through times, which flushes the heat of the initial
/// compression. Returns the largest |Tg − T_in| over the cells.
fn throttled_bed_temperature_error(drag_heating: bool) -> f64 {
    let m = material();
    let (t, theta_s, p_l, p_r) = (290.0, 0.5, 1.1e6, 1.0e6);
    let (n, l) = (40, 0.01);
    let grid = Grid::new(n, 1, l, l / n as f64, [0.0, 0.0]).unwrap();
    let mut b = pressure_box(p_r, t);
    b.left = BoundaryCondition::Pressure {
        pressure: p_l,
        temperature: t,
    };
    b.bottom = BoundaryCondition::Wall;
    b.top = BoundaryCondition::Wall;
    let params = Params {
        solid_fixed: true,
        reaction: ReactionModel::Inert,
        heat_exchange: false,
        drag_heating,
        ..Params::default()
    };
    let mut model = mixture_model(grid, b, m, params, theta_s, p_r, t, [0.0; 2], [0.0; 2], 2);
    let kgs = m.drag_coefficient(t, 1.0 - theta_s, 1.0, 0.0);
    let flux = (1.0 - theta_s) * m.eos_bg * (p_l * p_l - p_r * p_r) / (2.0 * t * theta_s * kgs * l);
    let flow_through = (1.0 - theta_s) * m.gas_density(p_r, t) * l / flux;
    let t_end = 3.0 * flow_through;
    let mut dt: f64 = 1e-6;
    while model.time() < t_end {
        dt = model.step(dt.min(t_end - model.time())).unwrap().dt_next;
    }
    let mut worst = 0.0f64;
    for c in 0..grid.n_cells() {
        worst = worst.max((model.gas().temperature[c] - t).abs());
    }
    eprintln!(
        "throttling (drag heat {drag_heating}): {} steps to {t_end:.3} s",
        model.steps()
    );
    worst
}

#[test]
fn throttling_through_the_bed_is_isenthalpic_with_drag_heating() {
    let with = throttled_bed_temperature_error(true);
    let without = throttled_bed_temperature_error(false);
    // The cooling an unheated throttle would give at the outlet, for scale:
    // ΔT = T ln(pL/pR) / (Bg Cpg) (isothermal expansion work taken from the enthalpy).
    let m = material();
    let scale = 290.0 * (1.1f64).ln() / (m.eos_bg * m.cp_gas);
    eprintln!(
        "throttling: max |T − T_in| {with:.3e} K with drag heat, {without:.3e} K without \
         (scale {scale:.3} K)"
    );
    // Exact answer 0: 1e-3 of the scale of the effect.
    assert!(with <= 1e-3 * scale, "with drag heating: {with} K");
    // Without it the bed cools measurably: the test can tell the two apart.
    assert!(without >= 0.1 * scale, "without drag heating: {without} K");
}
