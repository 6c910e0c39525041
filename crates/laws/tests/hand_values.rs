//! Hand-checked values of every law: both sides of every breakpoint (293 K, 453 K, 473 K,
//! θg = 0.8, Re = 1000), the documented jump at 453 K (decision A4), the derived check
//! values of docs/equations.md §2.6, §7 and the paper's combustion-wave figures (decision A6).
//!
//! Expected values are paper numbers, hand-derived numbers, or the formulas of
//! docs/equations.md written out here with literal constants — never outputs of the crate.

use ignis_laws::{DragRegime, Material, NusseltRegime, RegimeTemperature, PBX9501};

const M: Material = PBX9501;
const P0: f64 = 50.33e6;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[track_caller]
fn close(got: f64, want: f64, tol: f64) {
    assert!(
        rel(got, want) <= tol,
        "got {got:e}, want {want:e} (rel {:e} > {tol:e})",
        rel(got, want)
    );
}

// ------------------------------------ check values of docs/equations.md §2.6, §7

#[test]
fn derived_check_values_of_model_section_7() {
    // Printed to 2 decimals (ρ), 5 significant digits (B, G), 4 digits (c_L).
    let rho_s = M.solid_density(P0, 300.0);
    assert!((rho_s - 1838.06).abs() < 0.005, "rho_s = {rho_s}");
    let rho_g = M.gas_density(P0, 300.0);
    assert!((rho_g - 492.86).abs() < 0.005, "rho_g = {rho_g}");
    assert!((M.bulk_modulus() - 1.1399e10).abs() < 0.00005e10);
    assert!((M.shear_modulus() - 3.5202e9).abs() < 0.00005e9);
    let c = M.solid_longitudinal_wave_speed(rho_s);
    assert!((c - 2959.0).abs() < 0.5, "c_L = {c}");
    assert!(c < 3000.0, "paper: less than 3 km/s");
    // √(3.5202e9 / 1838.06) = 1383.9 m/s.
    let cg = M.solid_deviatoric_wave_speed(rho_s);
    assert!((cg - 1383.9).abs() < 0.05, "c_G = {cg}");
}

#[test]
fn eos_by_hand() {
    // 1829.984 + 0.160526 * 50.33 = 1838.06327 at T0; at 600 K divide by 1 + 1.47e-4*300.
    close(M.solid_density(P0, 300.0), 1838.06327358, 1e-11);
    close(M.solid_density(P0, 600.0), 1838.06327358 / 1.0441, 1e-11);
    // 2.9378e-3 * 50.33e6 = 147859.474 → / 300 K.
    close(M.gas_density(P0, 300.0), 147_859.474 / 300.0, 1e-12);
    close(M.gas_density_dp(300.0), 2.9378e-3 / 300.0, 1e-14);
    close(M.gas_density_dt(P0, 300.0), -147_859.474 / 90_000.0, 1e-12);
    close(M.solid_density_dp(300.0), 1.60526e-7, 1e-14);
    close(
        M.solid_density_dt(P0, 300.0),
        -1.47e-4 * 1838.06327358,
        1e-11,
    );
}

// ---------------------------------------------------------------- drag (17)

#[test]
fn drag_cold_regime_and_293k_breakpoint() {
    for t in [200.0, 250.0, 293.0] {
        assert_eq!(M.drag_regime(t, 0.02), DragRegime::Cold);
        assert_eq!(M.drag_coefficient(t, 0.02, 492.86, 0.0), 8.6276e8);
        assert_eq!(M.drag_coefficient(t, 0.9, 492.86, 50.0), 8.6276e8);
    }
    // Just above 293 K: 8.6276e8 − 5.38163e6 * 0.01 = 862706183.7.
    let k = M.drag_coefficient(293.01, 0.02, 492.86, 0.0);
    close(k, 862_706_183.7, 1e-12);
    // Continuous at 293 K.
    close(k, 8.6276e8, 1e-4);
}

#[test]
fn drag_softening_regime() {
    // 8.6276e8 − 5.38163e6 * 80 = 432229600.
    close(
        M.drag_coefficient(373.0, 0.02, 400.0, 1.0),
        432_229_600.0,
        1e-13,
    );
    // Independent of θg, ρg and slip.
    close(
        M.drag_coefficient(373.0, 0.95, 10.0, 100.0),
        432_229_600.0,
        1e-13,
    );
}

#[test]
fn drag_jump_at_453k_is_as_printed() {
    // Cold side: 8.6276e8 − 5.38163e6 * 160 = 1699200 (A4: "1.70e6").
    assert_eq!(M.drag_regime(453.0, 0.02), DragRegime::Softening);
    close(
        M.drag_coefficient(453.0, 0.02, 300.0, 0.0),
        1_699_200.0,
        1e-10,
    );
    // Hot side, Ergun at θg = 0.02, no slip: 288.26 * 0.98 / 0.02² * 2.406e-5 / 1e-8
    // = 288.26 * 2450 * 2406 = 1699206222 (A4: "≈ 2e9").
    assert_eq!(M.drag_regime(453.001, 0.02), DragRegime::Ergun);
    let hot = M.drag_coefficient(453.001, 0.02, 300.0, 0.0);
    close(hot, 1_699_206_222.0, 1e-9);
    // The jump is a factor ≈ 1000.
    let ratio = hot / 1_699_200.0;
    assert!((ratio - 1000.0).abs() < 1.0, "ratio {ratio}");
    // The two branches agree only near θg ≈ 0.47: the root of (1−θ)/θ² = c,
    // c = 1699200/(288.26*2406), i.e. θ = (√(1 + 4c) − 1)/(2c) = 0.4666.
    let c: f64 = 1_699_200.0 / (288.26 * 2406.0);
    let theta_eq = ((1.0 + 4.0 * c).sqrt() - 1.0) / (2.0 * c);
    assert!((theta_eq - 0.4666).abs() < 1e-4, "{theta_eq}");
    close(
        M.drag_coefficient(453.5, theta_eq, 300.0, 0.0),
        1_699_200.0,
        1e-9,
    );
}

#[test]
fn drag_ergun_with_slip() {
    // 500 K, 50.33 MPa: ρg = 147859.474/500; slip 3 m/s, θg = 0.3.
    let rho_g = 147_859.474 / 500.0;
    let want = 288.26 * 0.7 / 0.09 * 2.406e-5 / 1e-8 + 1.75 * rho_g * 3.0 / (0.3 * 1e-4);
    close(M.drag_coefficient(500.0, 0.3, rho_g, 3.0), want, 1e-13);
    close(M.drag_coefficient(500.0, 0.3, rho_g, -3.0), want, 1e-13);
}

#[test]
fn drag_both_sides_of_theta_08() {
    let rho_g = 100.0;
    let slip = 2.0;
    // θg = 0.8: Ergun.
    let ergun = 288.26 * 0.2 / 0.64 * 2.406e-5 / 1e-8 + 1.75 * rho_g * slip / (0.8 * 1e-4);
    assert_eq!(M.drag_regime(600.0, 0.8), DragRegime::Ergun);
    close(M.drag_coefficient(600.0, 0.8, rho_g, slip), ergun, 1e-13);
    // θg = 0.8 + 1e-9: Wen–Yu, written with cd and Re as printed.
    let th = 0.8 + 1e-9;
    let re = th * rho_g * slip * 1e-4 / 2.406e-5;
    let cd = 24.0 / re * (1.0 + 0.15 * f64::powf(re, 0.687));
    let wen_yu = 0.75 * cd * rho_g * slip / 1e-4 * f64::powf(th, -2.65);
    assert_eq!(M.drag_regime(600.0, th), DragRegime::WenYu);
    close(M.drag_coefficient(600.0, th, rho_g, slip), wen_yu, 1e-12);
    // Documented discontinuity at θg = 0.8 (not a continuous law): ≈ 2.4e5 vs ≈ 6.3e5.
    assert!(rel(ergun, wen_yu) > 0.1);
}

#[test]
fn drag_wen_yu_both_sides_of_re_1000() {
    // Choose the slip so that Re = θg ρg |u| dp / μg is 1000 ± 1e-6.
    let (th, rho_g) = (0.9, 50.0);
    let slip_at = |re: f64| re * 2.406e-5 / (th * rho_g * 1e-4);
    let below = M.drag_coefficient(800.0, th, rho_g, slip_at(1000.0 - 1e-6));
    let above = M.drag_coefficient(800.0, th, rho_g, slip_at(1000.0 + 1e-6));
    // Below: 24/Re (1 + 0.15 Re^0.687) = 0.43829 at Re = 1000; above: 0.44.
    let cd_below: f64 = 24.0 / 1000.0 * (1.0 + 0.15 * f64::powf(1000.0, 0.687));
    assert!((cd_below - 0.43829).abs() < 1e-5, "{cd_below}");
    let k = |cd: f64, re: f64| 0.75 * cd * rho_g * slip_at(re) / 1e-4 * f64::powf(th, -2.65);
    close(below, k(cd_below, 1000.0), 1e-8);
    close(above, k(0.44, 1000.0), 1e-8);
    // Continuous within 1 % (0.39 %).
    assert!(rel(below, above) < 0.01);
    assert!(rel(below, above) > 0.003);
}

#[test]
fn drag_wen_yu_zero_slip_limit() {
    // cd·|u| → 24 μg / (θg ρg dp): Kgs → 0.75 * 24 μg / (θg dp²) θg^−2.65.
    let th = 0.95;
    let want = 0.75 * 24.0 * 2.406e-5 / (th * 1e-8) * f64::powf(th, -2.65);
    let k0 = M.drag_coefficient(700.0, th, 80.0, 0.0);
    assert!(k0.is_finite());
    close(k0, want, 1e-13);
    // And the limit is approached continuously: at 1e-12 m/s, Re = 3.2e-10 and the
    // correction 0.15 Re^0.687 is 4e-8.
    close(M.drag_coefficient(700.0, th, 80.0, 1e-12), want, 1e-7);
}

// ---------------------------------------------------------------- Nusselt and Ke (18)

fn decay(t: f64) -> f64 {
    9999.596 * (1.0 - f64::exp(-0.038376 * (453.0 - t))) + 10.0
}

#[test]
fn nusselt_cold_and_293k_breakpoint() {
    for t in [250.0, 293.0] {
        assert_eq!(M.nusselt_regime(t), NusseltRegime::Cold);
        assert_eq!(M.nusselt(t, 492.86, 5.0), 1e4);
    }
    // Above 293 K: exp(−0.038376 * 160) = 0.0021546 → Nu = 9988.05.
    let above = M.nusselt(293.0 + 1e-9, 492.86, 0.0);
    assert!((above - 9988.05).abs() < 0.01, "{above}");
    close(above, decay(293.0 + 1e-9), 1e-13);
    // The printed coefficients leave a 0.12 % step at 293 K.
    let step = (1e4 - above) / 1e4;
    assert!(step > 1.1e-3 && step < 1.3e-3, "{step}");
}

#[test]
fn nusselt_decay_regime_and_453k_breakpoint() {
    close(M.nusselt(373.0, 300.0, 1.0), decay(373.0), 1e-14);
    close(M.nusselt(300.0, 300.0, 1.0), decay(300.0), 1e-14);
    // At 453 K: 9999.596 * (1 − 1) + 10 = 10 exactly; just above: 10 − 0.4 δ.
    assert_eq!(M.nusselt(453.0, 300.0, 1.0), 10.0);
    close(M.nusselt(453.01, 300.0, 1.0), 10.0 - 0.004, 1e-12);
}

#[test]
fn nusselt_linear_regime_and_473k_breakpoint() {
    close(M.nusselt(463.0, 100.0, 0.0), 6.0, 1e-13);
    close(M.nusselt(473.0, 100.0, 0.0), 2.0, 1e-12);
    // Above 473 K at zero slip: 0.03 * 0 → floor 2.
    assert_eq!(M.nusselt_regime(473.01), NusseltRegime::Convective);
    assert_eq!(M.nusselt(473.01, 100.0, 0.0), 2.0);
    // With slip: Re' = ρg |u| dp / μg; 1000 K, 50.33 MPa, 10 m/s: Re' = 6145.4, Nu = 184.36.
    let rho_g = 147_859.474 / 1000.0;
    let re: f64 = rho_g * 10.0 * 1e-4 / 2.406e-5;
    assert!((re - 6145.4).abs() < 0.1, "{re}");
    close(M.nusselt(1000.0, rho_g, 10.0), 0.03 * re, 1e-13);
    close(M.nusselt(1000.0, rho_g, -10.0), 0.03 * re, 1e-13);
    // Small slip: 0.03 Re' < 2 → floor.
    assert_eq!(M.nusselt(1000.0, rho_g, 0.01), 2.0);
}

#[test]
fn heat_exchange_coefficient_by_hand() {
    // Ke = 6 Kg Nu / (dp² θg) = 6 * 0.05652 * Nu / (1e-8 θg).
    close(
        M.heat_exchange_coefficient(250.0, 0.02, 492.86, 0.0),
        6.0 * 0.05652 * 1e4 / (1e-8 * 0.02),
        1e-14,
    );
    // 1.6924e13 W m⁻³ K⁻¹ at 300 K with θg = 0.02 (docs/equations.md §5: stiff exchange).
    let ke = M.heat_exchange_coefficient(300.0, 0.02, 492.86, 0.0);
    close(ke, 6.0 * 0.05652 * decay(300.0) / (1e-8 * 0.02), 1e-13);
    assert!(ke > 1e13 && ke < 2e13);
    close(
        M.heat_exchange_coefficient(900.0, 0.05, 100.0, 0.0),
        6.0 * 0.05652 * 2.0 / (1e-8 * 0.05),
        1e-14,
    );
}

#[test]
fn regime_temperature_choice_a3() {
    // Cold solid, hot gas: by default the cold-solid regimes apply.
    let (ts, tg) = (290.0, 1500.0);
    let t = M.regime_temperature(ts, tg);
    assert_eq!(M.drag_coefficient(t, 0.02, 100.0, 0.0), 8.6276e8);
    let gas = Material {
        regime_temperature: RegimeTemperature::Gas,
        ..M
    };
    let t = gas.regime_temperature(ts, tg);
    assert_eq!(gas.drag_regime(t, 0.02), DragRegime::Ergun);
    assert_eq!(gas.nusselt(t, 100.0, 0.0), 2.0);
}

// ---------------------------------------------------------------- reaction (2), (13)–(16)

#[test]
fn arrhenius_by_hand() {
    // E/(R0 T) at 650 K = 149000/5404.3535 = 27.57038; R_A = 5.5788e12 e^−27.57038 ≈ 5.93.
    let want: f64 = 5.5788e12 * f64::exp(-149_000.0 / (8.31439 * 650.0));
    close(M.arrhenius_rate(650.0), want, 1e-13);
    assert!((want - 5.93).abs() < 0.005, "{want}");
}

#[test]
fn combustion_wave_at_650k_matches_the_paper_a6() {
    // Paper: w ≈ 200 µm, u_c ≈ 0.12 cm/s at 650 K (two significant digits).
    let ds = M.thermal_diffusivity();
    close(ds, 2.4e-7, 1e-3);
    close(ds, 0.754 / (1829.984 * 1717.0), 1e-14);
    let u = M.combustion_wave_speed(650.0);
    let w = M.front_thickness(650.0);
    close(u, 1.2e-3, 0.025);
    close(w, 200e-6, 0.025);
}

#[test]
fn combustion_wave_at_2000k_differs_from_the_paper_as_documented_a6() {
    // Paper: w ≈ 56 Å, u_c ≈ 4 m/s; with Ds = 2.4e-7 we get ≈ 13 m/s and ≈ 180 Å,
    // i.e. the paper's pair implies Ds = 4 * 56e-10 = 2.24e-8, ten times smaller.
    let u = M.combustion_wave_speed(2000.0);
    let w = M.front_thickness(2000.0);
    assert!(u > 10.0 && u < 16.0, "{u}");
    assert!(w > 150e-10 && w < 220e-10, "{w}");
    let implied = 4.0 * 56e-10;
    assert!(M.thermal_diffusivity() / implied > 9.0);
}

#[test]
fn phi_by_hand() {
    // Ts = 300, Tg = 1200: α = 3, β = 149000 * 900 / (8.31439 * 300²) = 179.21.
    let beta: f64 = 149_000.0 * 900.0 / (8.31439 * 90_000.0);
    assert!((beta - 179.21).abs() < 0.01);
    let want = std::f64::consts::SQRT_2 / beta * (1.0 + (1.344 - 9.0) / beta);
    close(M.phi(300.0, 1200.0), want, 1e-13);
    // Small superheat: β < 2 is clamped to 2; α = 0.01.
    let want = std::f64::consts::SQRT_2 / 2.0 * (1.0 + (1.344 - 0.03) / 2.0);
    close(M.phi(300.0, 303.0), want, 1e-14);
}

#[test]
fn reaction_rate_by_hand() {
    // Ts = 300, Tg = 1200, θg = 0.02, a = 50 µm:
    // R = R_A(300) + 2 θg φ (√(Ds R_A(1200)) − √(Ds R_A(300))) / (θs a).
    let ra = |t: f64| 5.5788e12 * f64::exp(-149_000.0 / (8.31439 * t));
    let ds = 0.754 / (1829.984 * 1717.0);
    let beta: f64 = 149_000.0 * 900.0 / (8.31439 * 90_000.0);
    let phi = std::f64::consts::SQRT_2 / beta * (1.0 + (1.344 - 9.0) / beta);
    let sub =
        2.0 * 0.02 * phi * ((ds * ra(1200.0)).sqrt() - (ds * ra(300.0)).sqrt()) / (0.98 * 5e-5);
    let r = M.reaction_rates(300.0, 1200.0, 0.02);
    close(r.subgrid, sub, 1e-12);
    close(r.total, ra(300.0) + sub, 1e-12);
    close(r.arrhenius, ra(300.0), 1e-13);
    close(r.wave_speed_gas, phi * (ds * ra(1200.0)).sqrt(), 1e-12);
    // The sub-grid term dominates by 13 orders of magnitude at a cold solid (4.08 1/s
    // against 6.4e-14 1/s).
    assert!((r.subgrid - 4.08).abs() < 0.005, "{}", r.subgrid);
    assert!(r.subgrid > 1e13 * r.arrhenius);
}

#[test]
fn subgrid_term_is_clipped_when_gas_is_colder_a7() {
    // Unclipped (16) would give R < 0 here: R_A(700) ≈ 4.9e1 − a large negative term.
    let ra = 5.5788e12 * f64::exp(-149_000.0 / (8.31439 * 700.0));
    assert_eq!(M.reaction_rate(700.0, 400.0, 0.05), ra);
    assert_eq!(M.subgrid_rate(700.0, 400.0, 0.05), 0.0);
}

#[test]
fn printed_phi_makes_rate_dip_above_665k() {
    // Pins a property of the printed φ (15): at Ts = 1000 K, just past the β = 2 clamp
    // (Tg = Ts + 2 R0 Ts²/E = 1111.6 K), R falls by ≈ 0.6 % before rising again.
    let ts = 1000.0;
    let tg_clamp = ts + 2.0 * 8.31439 * ts * ts / 149_000.0;
    let at_clamp = M.reaction_rate(ts, tg_clamp, 0.05);
    let later = M.reaction_rate(ts, 1128.0, 0.05);
    assert!(later < at_clamp);
    assert!((at_clamp - later) / at_clamp < 0.01);
    assert!(M.reaction_rate(ts, 1300.0, 0.05) > at_clamp);
    // At Ts = 600 K the same step does not dip.
    let ts = 600.0;
    let tg_clamp = ts + 2.0 * 8.31439 * ts * ts / 149_000.0;
    assert!(M.reaction_rate(ts, tg_clamp + 15.0, 0.05) > M.reaction_rate(ts, tg_clamp, 0.05));
}

// ---------------------------------------------------------------- enthalpy (10)

#[test]
fn enthalpy_by_hand() {
    close(M.solid_enthalpy(300.0), 1.4e6 + 1717.0 * 2.0, 1e-15);
    close(M.gas_enthalpy(1298.0), 1507.0 * 1000.0, 1e-15);
    close(M.solid_temperature(1.4e6 + 1717.0 * 302.0), 600.0, 1e-15);
    close(M.gas_temperature(1507.0 * 902.0), 1200.0, 1e-15);
}
