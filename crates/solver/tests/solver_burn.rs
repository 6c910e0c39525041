//! Burn verification: constant-volume burn at a prescribed rate (pressure from the
//! quadratic of (11)/(12)), 0-D adiabatic thermal explosion (induction-time
//! quadrature), and a closed-box burn to completion (mass and energy budgets).

mod common;

use common::*;
use ignis_grid::{Boundaries, BoundaryCondition, Grid};
use ignis_laws::Material;
use ignis_solver::{GasState, Model, Params, ReactionModel};

/// Positive root of V(A + Bp)Bg p = Ms fs Bg p + Mg T (A + Bp), fs = 1 + βe(T − T0):
/// the volume constraint Ms/ρs(p, T) + Mg/ρg(p, T) = V with (11), (12).
fn constant_volume_pressure(m: &Material, v: f64, ms: f64, mg: f64, t: f64) -> f64 {
    let fs = 1.0 + m.thermal_expansion * (t - m.t_reference);
    let (a, b, bg) = (m.eos_a, m.eos_b, m.eos_bg);
    let qa = v * b * bg;
    let qb = v * a * bg - ms * fs * bg - mg * t * b;
    let qc = -mg * t * a;
    // Stable form of the positive root (qc < 0 < qa).
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    if qb >= 0.0 {
        2.0 * qc / (-qb - disc)
    } else {
        (-qb + disc) / (2.0 * qa)
    }
}

#[test]
fn constant_volume_burn_pressure_is_the_quadratic_root() {
    // Fixed temperatures: equal, huge heat capacities and zero formation enthalpies make
    // new gas appear at the solid temperature and the compression heating
    // Δp/(ρg Cp) < 1e-9 K; the remaining temperature drift is < 1e-11 relative.
    let m = Material {
        cp_solid: 1e14,
        cp_gas: 1e14,
        h_formation_solid: 0.0,
        h_formation_gas: 0.0,
        ..material()
    };
    let (p0, t, theta_s, rate) = (50.33e6, 400.0, 0.95, 1e3);
    let grid = Grid::new(1, 1, 1e-3, 1e-3, [0.0, 0.0]).unwrap();
    let params = Params {
        reaction: ReactionModel::Constant(rate),
        ..Params::default()
    };
    let mut model = mixture_model(
        grid,
        Boundaries::all(BoundaryCondition::Wall),
        m,
        params,
        theta_s,
        p0,
        t,
        [0.0; 2],
        [0.0; 2],
        2,
    );
    let v = grid.cell_volume();
    let ms0 = model.budgets().solid_mass;
    let mg0 = model.budgets().gas_mass;
    let dt = 1e-5;
    let mut worst = 0.0f64;
    for n in 1..=100 {
        model.step(dt).unwrap();
        let ms = ms0 * (-rate * dt * n as f64).exp();
        let mg = mg0 + ms0 - ms;
        // The burn is exact: m ← m e^{−RΔt} (1e-12 relative).
        let ms_model = model.budgets().solid_mass;
        assert!(
            (ms_model - ms).abs() <= 1e-12 * ms0,
            "solid mass {ms_model} vs {ms}"
        );
        let p_exact = constant_volume_pressure(&m, v, ms, mg, t);
        let err = (model.pressure()[0] - p_exact).abs() / p_exact;
        worst = worst.max(err);
        // Issue 4: 1e-8 relative.
        assert!(
            err <= 1e-8,
            "step {n}: p = {} vs {p_exact} ({err:e})",
            model.pressure()[0]
        );
    }
    eprintln!(
        "constant-volume burn: p rose {:.4e} -> {:.4e} Pa, worst relative error {worst:.2e}",
        p0,
        model.pressure()[0]
    );
}

#[test]
fn adiabatic_thermal_explosion_time_matches_quadrature() {
    // Arrhenius only, both phases at one temperature (Nusselt ×1e4: exchange time
    // ~30 ns), equal heat capacities so that the heat of reaction is Q = hs^f, and
    // hs^f ×100 so that less than 0.1 % of the solid is consumed before T_run: then
    // c dT/dt = Q Z e^{−E/RT} with c = (Ms Cps + Mg Cpg)/Ms, whose solution is
    // t(T) = (c/QZ) ∫_{T0}^{T} e^{E/RT'} dT'. A single cell with pressure sides holds
    // the pressure (no compression work; outflowing gas takes its own enthalpy).
    let m = Material {
        cp_gas: 1717.0,
        h_formation_solid: 1.4e8,
        nusselt_scale: 1e4,
        ..material()
    };
    let (p0, t0, theta_s) = (50.33e6, 600.0, 0.95);
    let t_run = 660.0;
    let grid = Grid::new(1, 1, 1e-3, 1e-3, [0.0, 0.0]).unwrap();
    let params = Params {
        reaction: ReactionModel::ArrheniusOnly,
        ..Params::default()
    };
    let mut model = mixture_model(
        grid,
        pressure_box(p0, t0),
        m,
        params,
        theta_s,
        p0,
        t0,
        [0.0; 2],
        [0.0; 2],
        2,
    );
    let ms = model.budgets().solid_mass;
    let mg = model.budgets().gas_mass;
    let c = (ms * m.cp_solid + mg * m.cp_gas) / ms;
    let q = m.h_formation_solid - m.h_formation_gas;
    let ea = m.activation_energy / m.gas_constant_molar;
    // Composite Simpson with 20 000 intervals (integrand smooth, error ≪ 1e-8).
    let k = 20_000;
    let h = (t_run - t0) / k as f64;
    let f = |t: f64| (ea / t).exp();
    let mut s = f(t0) + f(t_run);
    for i in 1..k {
        s += f(t0 + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    let t_exact = c / (q * m.arrhenius_z) * s * h / 3.0;
    let dt = t_exact / 2000.0;
    let mut prev = (0.0, t0);
    let t_model = loop {
        model.step(dt).unwrap();
        let ts = model.cells().temperature_solid[0];
        if ts >= t_run {
            // Linear interpolation between the two steps.
            break prev.0 + (t_run - prev.1) / (ts - prev.1) * (model.time() - prev.0);
        }
        prev = (model.time(), ts);
        assert!(
            model.time() < 3.0 * t_exact,
            "no runaway by {} s",
            model.time()
        );
    };
    let err = t_model / t_exact - 1.0;
    eprintln!("thermal explosion: t({t_run} K) quadrature {t_exact:.6e} s, model {t_model:.6e} s ({:+.3} %)", 100.0 * err);
    // About twice the measured error (−0.039 %).
    assert!(err.abs() <= 8e-4, "relative error {err}");
}

#[test]
fn closed_box_burn_to_completion_conserves_mass_and_energy() {
    let m = material();
    let (p0, t, theta_s, rate) = (1e6, 300.0, 0.5, 2e4);
    let grid = Grid::new(2, 2, 2e-3, 2e-3, [0.0, 0.0]).unwrap();
    let params = Params {
        reaction: ReactionModel::Constant(rate),
        ..Params::default()
    };
    let particles = seed_particles(&grid, &m, theta_s, p0, t, [0.0; 2], 2);
    let gas = GasState::uniform(&grid, &m, 1.0 - theta_s, p0, t, [0.0; 2]);
    let mut model = Model::new(
        grid,
        Boundaries::all(BoundaryCondition::Wall),
        m,
        params,
        gas,
        particles,
    )
    .unwrap();
    let b0 = model.budgets();
    let total0 = b0.solid_mass + b0.gas_mass;
    let mut dt: f64 = 1e-7;
    let mut steps = 0;
    while model.budgets().solid_mass > 0.0 {
        dt = model.step(dt).unwrap().dt_next;
        steps += 1;
        assert!(steps < 100_000, "solid not consumed");
    }
    let b = model.budgets();
    let mass_err = (b.solid_mass + b.gas_mass - total0).abs() / total0;
    let energy_err = b.energy_imbalance().abs() / b0.enthalpy;
    eprintln!(
        "burn to completion: {steps} steps, t = {:.3e} s, p = {:.3e} Pa, Tg = {:.1} K, mass error {mass_err:.2e}, energy error {energy_err:.2e}",
        model.time(),
        model.pressure()[0],
        model.gas_temperature()[0]
    );
    // Issue 4: mass 1e-10 relative, energy 1e-6 relative.
    assert!(mass_err <= 1e-10, "mass error {mass_err}");
    assert!(energy_err <= 1e-6, "energy error {energy_err}");
}
