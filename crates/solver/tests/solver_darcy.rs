//! Darcy flow through a fixed bed between two pressure boundaries.
//!
//! Steady, inertia-free gas momentum with the solid at rest:
//! 0 = −θg ∂p/∂x − θsθg Kgs ug, so ug = −∂p/∂x/(θs Kgs); with ρg = Bg p/T the mass
//! flux G = θg ρg ug is constant and integrates to
//! G = θg Bg (pL² − pR²) / (2 T θs Kgs L).

mod common;

use common::*;
use ignis_solver::Params;

// The bed of `common::darcy_bed`, in this file's names.
const T: f64 = DARCY_T;
const THETA_S: f64 = DARCY_THETA_S;
const N: usize = DARCY_N;
const L: f64 = DARCY_L;
const P_R: f64 = DARCY_P_R;

#[test]
fn fixed_bed_flux_matches_drag_law() {
    let (mut model, kgs, g_exact) = darcy_bed(Params::default());
    let grid = *model.grid();
    // Run with the model's own Δt control to 10 pressure-diffusion times
    // L² θs Kgs / p (≈ 0.04 s).
    let t_end = 10.0 * L * L * THETA_S * kgs / P_R;
    let mut dt: f64 = 1e-6;
    let mut steps = 0;
    while model.time() < t_end {
        dt = model.step(dt.min(t_end - model.time())).unwrap().dt_next;
        steps += 1;
    }
    let (fx, _) = model.gas_mass_flux();
    let area = grid.dy();
    let mut worst = 0.0f64;
    for i in 0..=N {
        let g = fx[grid.xface(i, 0)] / area;
        worst = worst.max((g - g_exact).abs() / g_exact);
    }
    eprintln!(
        "Darcy: G exact {g_exact:.6e} kg/(m² s), worst face error {:.3e} ({steps} steps)",
        worst
    );
    // Steady flux of the drag law on every face, within about twice the measured error
    // (0.114 %).
    assert!(worst <= 2.5e-3, "worst relative flux error {worst}");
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
    let (mut model, _, flux) = darcy_bed(Params {
        heat_exchange: false,
        drag_heating,
        ..Params::default()
    });
    let flow_through = (1.0 - THETA_S) * material().gas_density(P_R, T) * L / flux;
    let t_end = 3.0 * flow_through;
    let mut dt: f64 = 1e-6;
    while model.time() < t_end {
        dt = model.step(dt.min(t_end - model.time())).unwrap().dt_next;
    }
    let worst = model
        .gas()
        .temperature
        .iter()
        .fold(0.0f64, |w, &tg| w.max((tg - T).abs()));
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
