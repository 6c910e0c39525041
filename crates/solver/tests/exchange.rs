//! Verification of the cell-local exchange + reaction integrator
//! (`ignis_solver::exchange`, docs/exchange.md). Every expected value is computed here
//! from the model equations; tolerances are stated where they are used.

use ignis_laws::{Material, PBX9501};
use ignis_solver::exchange::{
    integrate_cell, ConstantLaws, ExchangeError, ExchangeInput, ExchangeLaws, ExchangeOutcome,
    ExchangeParams, FnLaws, LocalState, ModelLaws,
};
use proptest::prelude::*;

/// Pressure of the paper's experiments, Pa.
const P0: f64 = 50.33e6;
/// Cell size of the 21 × 21 grid of docs/equations.md §8.1, m.
const DX: f64 = 0.0254 / 21.0;

/// A cell of volume DX² at pressure `p` with the EOS masses for `theta_g`.
fn cell(m: &Material, p: f64, ts: f64, tg: f64, theta_g: f64) -> ExchangeInput {
    let v = DX * DX;
    let theta_s = 1.0 - theta_g;
    ExchangeInput {
        volume: v,
        pressure: p,
        solid_mass: theta_s * m.solid_density(p, ts) * v,
        gas_mass: theta_g * m.gas_density(p, tg) * v,
        solid_temperature: ts,
        gas_temperature: tg,
        theta_s,
        theta_g,
        solid_heating: 0.0,
        gas_heating: 0.0,
    }
}

/// The input of the next call: the outcome's state, same volume, pressure and sources.
fn next(input: &ExchangeInput, out: &ExchangeOutcome) -> ExchangeInput {
    ExchangeInput {
        solid_mass: out.solid_mass,
        gas_mass: out.gas_mass,
        solid_temperature: out.solid_temperature,
        gas_temperature: out.gas_temperature,
        theta_s: out.theta_s,
        theta_g: out.theta_g,
        ..*input
    }
}

/// Total enthalpy `Ms hs(Ts) + Mg hg(Tg)`, J/m, from the law crate's (10).
fn enthalpy(m: &Material, ms: f64, mg: f64, ts: f64, tg: f64) -> f64 {
    ms * m.solid_enthalpy(ts) + mg * m.gas_enthalpy(tg)
}

/// Exact two-temperature linear relaxation with constant `k = Ke θs θg V` and constant
/// heat capacities: `D(t) = D0 e^{−λt}`, `λ = k (1/(Ms Cps) + 1/(Mg Cpg))`, about the
/// conserved heat-capacity-weighted mean. Returns `(Ts, Tg)` at `t`.
fn exact_relaxation(m: &Material, c: &ExchangeInput, ke: f64, t: f64) -> (f64, f64) {
    let cs = c.solid_mass * m.cp_solid;
    let cg = c.gas_mass * m.cp_gas;
    let k = ke * c.theta_s * c.theta_g * c.volume;
    let lambda = k * (1.0 / cs + 1.0 / cg);
    let mean = (cs * c.solid_temperature + cg * c.gas_temperature) / (cs + cg);
    let d = (c.gas_temperature - c.solid_temperature) * (-lambda * t).exp();
    (mean - cg / (cs + cg) * d, mean + cs / (cs + cg) * d)
}

/// Material without thermal expansion: then θ does not change without reaction and the
/// exchange coefficient `Ke θs θg V` is exactly constant (the linear test configuration).
fn rigid() -> Material {
    Material {
        thermal_expansion: 0.0,
        ..PBX9501
    }
}

#[test]
fn temperature_relaxation_matches_exact_exponential() {
    // The scheme is the exact exponential of the linear system for frozen coefficients,
    // so the exact solution and the scheme's own solution coincide: both to 1e-12
    // relative to the temperature scale, energy to 1e-12 relative, no overshoot.
    let m = rigid();
    let params = ExchangeParams::default();
    let mut worst_t = 0.0_f64;
    let mut worst_e = 0.0_f64;
    for ke in [1e3, 1e9, 1e11, 1e13] {
        for dt in [1e-9, 1e-7, 1e-5] {
            let c0 = cell(&m, P0, 300.0, 900.0, 0.05);
            let h0 = enthalpy(&m, c0.solid_mass, c0.gas_mass, 300.0, 900.0);
            let laws = ConstantLaws { ke, rate: 0.0 };
            let mut c = c0;
            for n in 1..=40 {
                let out = integrate_cell(&m, &laws, &params, &c, dt).unwrap();
                assert_eq!(out.substeps, 1, "exchange alone never sub-steps");
                let (ts, tg) = exact_relaxation(&m, &c0, ke, n as f64 * dt);
                let err = (out.solid_temperature - ts)
                    .abs()
                    .max((out.gas_temperature - tg).abs())
                    / 900.0;
                worst_t = worst_t.max(err);
                assert!(err <= 1e-12, "Ke {ke:e}, dt {dt:e}, n {n}: {err:e}");
                assert!(out.gas_temperature >= out.solid_temperature, "overshoot");
                assert!(out.gas_temperature <= c.gas_temperature);
                assert!(out.solid_temperature >= c.solid_temperature);
                let h = enthalpy(
                    &m,
                    out.solid_mass,
                    out.gas_mass,
                    out.solid_temperature,
                    out.gas_temperature,
                );
                let e = ((h - h0) / h0).abs();
                worst_e = worst_e.max(e);
                assert!(e <= 1e-12, "energy {e:e}");
                assert_eq!(out.burnt_mass, 0.0);
                c = next(&c, &out);
            }
        }
    }
    println!("relaxation: max |T - T_exact|/900 K = {worst_t:e}, max energy error {worst_e:e}");
}

#[test]
fn heat_exchanged_is_the_law_crate_exact_relaxation() {
    // Cross-check of the bookkeeping against ignis_laws::exchange::relax_temperatures.
    let m = rigid();
    let c = cell(&m, P0, 350.0, 1200.0, 0.02);
    for (ke, dt) in [(1e6, 1e-7), (1e11, 1e-7), (1e13, 1e-5)] {
        let out = integrate_cell(
            &m,
            &ConstantLaws { ke, rate: 0.0 },
            &Default::default(),
            &c,
            dt,
        )
        .unwrap();
        let v = c.volume;
        let q = ignis_laws::exchange::relax_temperatures(
            c.solid_mass * m.cp_solid / v,
            c.gas_mass * m.cp_gas / v,
            ke * c.theta_s * c.theta_g,
            350.0,
            1200.0,
            dt,
        );
        let want = q.to_solid * v;
        assert!(
            (out.heat_to_solid - want).abs() <= 1e-12 * want.abs(),
            "{} vs {want}",
            out.heat_to_solid
        );
    }
}

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.log10()..hi.log10()).prop_map(|e| 10f64.powf(e))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Exchange alone, Ke 1e3–1e13 W m⁻³ K⁻¹, Δt 1e-9–1e-5 s: exact solution to 1e-12 of
    /// the temperature scale, energy to 1e-12 relative, the difference keeps its sign and
    /// shrinks.
    #[test]
    fn relaxation_exact_conservative_no_overshoot(
        ke in log_uniform(1e3, 1e13),
        dt in log_uniform(1e-9, 1e-5),
        ts in 250.0..2500.0_f64,
        tg in 250.0..2500.0_f64,
        theta_g in 0.01..0.99_f64,
        p in log_uniform(1e5, 1e8),
    ) {
        let m = rigid();
        let c = cell(&m, p, ts, tg, theta_g);
        let out = integrate_cell(&m, &ConstantLaws { ke, rate: 0.0 }, &Default::default(), &c, dt)
            .unwrap();
        let (ts_x, tg_x) = exact_relaxation(&m, &c, ke, dt);
        let scale = ts.max(tg);
        prop_assert!((out.solid_temperature - ts_x).abs() <= 1e-12 * scale);
        prop_assert!((out.gas_temperature - tg_x).abs() <= 1e-12 * scale);
        let d0 = tg - ts;
        let d1 = out.gas_temperature - out.solid_temperature;
        prop_assert!(d0 * d1 >= 0.0, "sign change {d0} -> {d1}");
        prop_assert!(d1.abs() <= d0.abs());
        let h0 = enthalpy(&m, c.solid_mass, c.gas_mass, ts, tg);
        let h1 = enthalpy(&m, out.solid_mass, out.gas_mass, out.solid_temperature, out.gas_temperature);
        prop_assert!(((h1 - h0) / h0).abs() <= 1e-12);
        prop_assert_eq!(out.substeps, 1);
    }

    /// The paper's laws (Nusselt Ke, pore-burning R, thermal expansion on) with hot-spot
    /// sources up to 1e13 W/m³: energy balance to 1e-12 relative, mass to round-off,
    /// Ms ≥ 0, temperatures finite and positive.
    #[test]
    fn model_laws_conserve_and_stay_positive(
        dt in log_uniform(1e-9, 1e-5),
        ts in 250.0..1500.0_f64,
        tg in 250.0..2500.0_f64,
        theta_g in 0.01..0.5_f64,
        slip in 0.0..10.0_f64,
        qs in 0.0..1e13_f64,
        qg in 0.0..1e13_f64,
    ) {
        let m = PBX9501;
        let mut c = cell(&m, P0, ts, tg, theta_g);
        c.solid_heating = qs;
        c.gas_heating = qg;
        let laws = ModelLaws::paper(&m, slip);
        let out = integrate_cell(&m, &laws, &Default::default(), &c, dt).unwrap();
        let h0 = enthalpy(&m, c.solid_mass, c.gas_mass, ts, tg);
        let h1 = enthalpy(&m, out.solid_mass, out.gas_mass, out.solid_temperature, out.gas_temperature);
        prop_assert!(((h1 - h0 - out.source_energy) / (h0 + out.source_energy)).abs() <= 1e-12);
        prop_assert!((out.source_energy - (qs + qg) * c.volume * dt).abs() <= 1e-12 * out.source_energy.max(1e-300));
        prop_assert!(out.energy_imbalance().abs() <= 1e-12 * h0);
        // Mass moves as Ms − dm, Mg + dm: at most 2 roundings per accepted sub-step.
        let m0 = c.solid_mass + c.gas_mass;
        let round_off = 2.0 * f64::EPSILON * m0 * f64::from(out.substeps.max(1));
        prop_assert!((out.solid_mass + out.gas_mass - m0).abs() <= round_off);
        prop_assert!(out.solid_mass >= 0.0 && out.solid_mass <= c.solid_mass);
        prop_assert!((c.solid_mass - out.solid_mass - out.burnt_mass).abs() <= round_off);
        prop_assert!(out.solid_temperature.is_finite() && out.solid_temperature > 0.0);
        prop_assert!(out.gas_temperature.is_finite() && out.gas_temperature > 0.0);
    }
}

#[test]
fn closed_box_burn_at_prescribed_rate_follows_exponential() {
    // Constant R with no heat release (hs^f = hg^f, Cps = Cpg, Ts = Tg): temperatures stay
    // fixed and Ms(t) = Ms0 e^{−Rt} to 1e-12 relative, whatever the sub-stepping.
    let m = Material {
        h_formation_solid: 0.0,
        cp_gas: PBX9501.cp_solid,
        ..PBX9501
    };
    let rate = 2.0e4;
    let laws = ConstantLaws { ke: 1e11, rate };
    let c0 = cell(&m, P0, 500.0, 500.0, 0.05);
    let m0 = c0.solid_mass + c0.gas_mass;
    let mut c = c0;
    let dt = 1e-5;
    let mut worst = 0.0_f64;
    let mut substeps = 0;
    for n in 1..=70 {
        let out = integrate_cell(&m, &laws, &Default::default(), &c, dt).unwrap();
        substeps += out.substeps;
        let want = c0.solid_mass * (-rate * n as f64 * dt).exp();
        let err = ((out.solid_mass - want) / want).abs();
        worst = worst.max(err);
        assert!(err <= 1e-12, "n {n}: {err:e}");
        assert!((out.solid_mass + out.gas_mass - m0).abs() <= 1e-15 * m0);
        assert!((out.solid_temperature - 500.0).abs() <= 1e-12 * 500.0);
        assert!((out.gas_temperature - 500.0).abs() <= 1e-12 * 500.0);
        c = next(&c, &out);
    }
    // R Δt = 0.2 per call > the 5 % burn limit: the sub-steps do not spoil the exponential.
    assert!(substeps > 70);
    println!("closed box: max rel error of Ms vs Ms0 e^(-Rt) = {worst:e} over {substeps} sub-steps (Ms down to e^-14)");

    // With the PBX 9501 heat release the mass still follows e^{−Rt} exactly.
    let m = PBX9501;
    let c0 = cell(&m, P0, 500.0, 500.0, 0.05);
    let mut c = c0;
    for n in 1..=20 {
        let out = integrate_cell(&m, &laws, &Default::default(), &c, dt).unwrap();
        let want = c0.solid_mass * (-rate * n as f64 * dt).exp();
        assert!(((out.solid_mass - want) / want).abs() <= 1e-12);
        c = next(&c, &out);
    }
}

/// Composite 5-point Gauss–Legendre quadrature of `f` over [a, b] with `panels` panels.
fn gauss_legendre(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    const X: [f64; 5] = [
        0.0,
        -0.538_469_310_105_683,
        0.538_469_310_105_683,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    const W: [f64; 5] = [
        0.568_888_888_888_889,
        0.478_628_670_499_366,
        0.478_628_670_499_366,
        0.236_926_885_056_189,
        0.236_926_885_056_189,
    ];
    let w = (b - a) / panels as f64;
    let mut sum = 0.0;
    for i in 0..panels {
        let mid = a + (i as f64 + 0.5) * w;
        for j in 0..5 {
            sum += W[j] * f(mid + 0.5 * w * X[j]);
        }
    }
    0.5 * w * sum
}

/// Exact time for the 0-D adiabatic single-temperature explosion to go from `t0` to `t1`.
///
/// With Ts = Tg = T, energy `H = y hs(T) + (M − y) hg(T)` is conserved (`y` = solid mass,
/// `M` total), so `y(T) = (H − M hg(T)) / (hs(T) − hg(T))`, and
/// `dT/dt = R_A(T) y (hs − hg) / (y Cps + (M − y) Cpg)`: `t = ∫ dT / (dT/dt)`.
/// This includes fuel depletion and the variable heat capacity exactly.
fn explosion_time_exact(m: &Material, h: f64, mass: f64, t0: f64, t1: f64) -> f64 {
    let inv_rate = |t: f64| {
        let q = m.solid_enthalpy(t) - m.gas_enthalpy(t);
        let y = (h - mass * m.gas_enthalpy(t)) / q;
        (y * m.cp_solid + (mass - y) * m.cp_gas) / (m.arrhenius_rate(t) * y * q)
    };
    let a = gauss_legendre(inv_rate, t0, t1, 400);
    let b = gauss_legendre(inv_rate, t0, t1, 800);
    assert!(((a - b) / b).abs() < 1e-12, "quadrature not converged");
    b
}

/// The classical induction-time quadrature `t(T) = (c/(Q Z)) ∫ e^{E/(R0 T')} dT'` with the
/// initial mixture heat capacity per kg of solid `c` and heat of reaction `Q = hs − hg` at
/// `T0` (no depletion).
fn explosion_time_classical(m: &Material, c: &ExchangeInput, t1: f64) -> f64 {
    let t0 = c.solid_temperature;
    let cap = (c.solid_mass * m.cp_solid + c.gas_mass * m.cp_gas) / c.solid_mass;
    let q = m.solid_enthalpy(t0) - m.gas_enthalpy(t0);
    let e_over_r = m.activation_energy / m.gas_constant_molar;
    cap / (q * m.arrhenius_z) * gauss_legendre(|t| (e_over_r / t).exp(), t0, t1, 800)
}

/// Arrhenius only (2), with a constant, very strong exchange so that Ts ≈ Tg: the solid
/// lags the gas (which receives the reaction heat, A12) by `D ≈ ρs Cps Ṫ/(Ke θg)`; with
/// Ke = 1e15 that is ≈ 1e-3 K at Ṫ = 1e4 K/s, a rate error ≈ 1e-4 relative.
fn arrhenius_only(m: Material) -> impl ExchangeLaws {
    FnLaws {
        ke: |_: &LocalState| 1e15,
        rate: move |s: &LocalState| m.arrhenius_rate(s.solid_temperature),
    }
}

/// Runs the 0-D explosion from `t0` with calls of `dt` until Ts ≥ `t_run`; returns the
/// (time, Ts) samples and the largest number of sub-steps of one call.
fn run_explosion(m: &Material, c0: &ExchangeInput, dt: f64, t_run: f64) -> (Vec<(f64, f64)>, u32) {
    let laws = arrhenius_only(*m);
    let params = ExchangeParams::default();
    let h0 = enthalpy(
        m,
        c0.solid_mass,
        c0.gas_mass,
        c0.solid_temperature,
        c0.gas_temperature,
    );
    let mut c = *c0;
    let mut samples = Vec::new();
    let mut max_sub = 0;
    let mut n = 0u32;
    loop {
        let out = integrate_cell(m, &laws, &params, &c, dt).unwrap();
        n += 1;
        max_sub = max_sub.max(out.substeps);
        let h = enthalpy(
            m,
            out.solid_mass,
            out.gas_mass,
            out.solid_temperature,
            out.gas_temperature,
        );
        assert!(((h - h0) / h0).abs() <= 1e-12);
        samples.push((f64::from(n) * dt, out.solid_temperature));
        c = next(&c, &out);
        if out.solid_temperature >= t_run || n > 100_000 {
            break;
        }
    }
    (samples, max_sub)
}

#[test]
fn adiabatic_thermal_explosion_time_matches_quadrature() {
    // T0 = 680 K, 50.33 MPa, θg = 5 %: induction time ≈ 1.5 ms. Runaway is defined as Ts
    // reaching T0 + 200 K (≈ 8 R0 T0²/E; the remaining time to blow-up is < 0.1 %).
    // Expected error of the integrator: O(f²) of the sub-step limits (second order, see
    // the self-convergence test) plus the effect of the Ts–Tg lag of the finite coupling
    // (≈ 1e-4 relative), well below the 1 % tolerance. The classical no-depletion
    // formula differs from the exact quadrature by ≈ c R0 T0²/(Q E) ≈ 3 % here (fuel
    // depletion is not negligible for PBX 9501 at ms-scale induction): printed only.
    let m = PBX9501;
    let t0 = 680.0;
    let t_run = t0 + 200.0;
    let c0 = cell(&m, P0, t0, t0, 0.05);
    let h0 = enthalpy(&m, c0.solid_mass, c0.gas_mass, t0, t0);
    let mass = c0.solid_mass + c0.gas_mass;
    let t_ind = explosion_time_exact(&m, h0, mass, t0, t_run);
    let t_classical = explosion_time_classical(&m, &c0, t_run);
    println!(
        "induction: exact quadrature {t_ind:.6e} s, classical no-depletion formula {t_classical:.6e} s ({:+.2} %)",
        100.0 * (t_classical / t_ind - 1.0)
    );
    assert!(t_ind > 1e-3 && t_ind < 3e-3, "ms-scale induction time");
    for dt in [1e-7, 1e-5] {
        let (samples, max_sub) = run_explosion(&m, &c0, dt, t_run);
        // Compare the time of every sample with the exact time to reach its temperature.
        let mut worst = 0.0_f64;
        for &(t, ts) in &samples {
            if ts <= t_run && ts > t0 {
                worst = worst.max((t - explosion_time_exact(&m, h0, mass, t0, ts)).abs());
            }
        }
        let rel = worst / t_ind;
        // Crossing of T_run: between the last two samples.
        let n = samples.len();
        let (t_before, t_after) = (samples[n - 2].0, samples[n - 1].0);
        println!(
            "dt {dt:e}: max |t_n - t(T_n)| / t_ind = {rel:.3e}, T_run crossed in [{t_before:.6e}, {t_after:.6e}] s, max sub-steps per call {max_sub}"
        );
        assert!(rel <= 0.01, "induction-time error {rel:e}");
        assert!(t_before <= t_ind * 1.01 && t_after >= t_ind * 0.99);
        if dt == 1e-5 {
            assert!(max_sub > 1, "sub-stepping must engage in the runaway");
        }
    }
}

#[test]
fn substepping_engages_in_runaway_and_converges() {
    // One call over the whole induction up to Ts ≈ T0 + 50 K (from the quadrature), with
    // the sub-step limits (temperature and burn fraction) tightened by factors of 2: the
    // end temperature converges (self-convergence against the tightest run).
    let m = PBX9501;
    let t0 = 680.0;
    let c0 = cell(&m, P0, t0, t0, 0.05);
    let h0 = enthalpy(&m, c0.solid_mass, c0.gas_mass, t0, t0);
    let mass = c0.solid_mass + c0.gas_mass;
    let dt = explosion_time_exact(&m, h0, mass, t0, t0 + 50.0);
    let laws = arrhenius_only(m);
    let run = |f: f64| {
        let params = ExchangeParams {
            max_temperature_change: 0.1 * f,
            max_burn_fraction: 0.05 * f,
            max_substeps: 100_000,
            ..Default::default()
        };
        integrate_cell(&m, &laws, &params, &c0, dt).unwrap()
    };
    let reference = run(1.0 / 64.0);
    let factors = [2.0, 1.0, 0.5, 0.25];
    let mut errors = Vec::new();
    let mut subs = Vec::new();
    for f in factors {
        let out = run(f);
        errors.push((out.solid_temperature - reference.solid_temperature).abs());
        subs.push(out.substeps);
    }
    println!(
        "self-convergence: T_ref = {:.6} K (exact {:.1} K), errors {errors:?} K, sub-steps {subs:?}",
        reference.solid_temperature,
        t0 + 50.0
    );
    assert!(subs[0] > 1, "sub-stepping engages");
    for i in 1..factors.len() {
        assert!(subs[i] > subs[i - 1]);
        assert!(
            errors[i] < 0.5 * errors[i - 1],
            "halving the limits at least halves the error"
        );
    }
    // And the converged run reaches the exact temperature (Ts–Tg lag aside) within 0.1 K.
    assert!((reference.solid_temperature - (t0 + 50.0)).abs() < 0.1);

    // Without reaction activity (300 K) one sub-step, even at Δt = 1e-5 s and Ke = 1e13.
    let cold = cell(&m, P0, 300.0, 310.0, 0.05);
    let out = integrate_cell(&m, &laws, &Default::default(), &cold, 1e-5).unwrap();
    assert_eq!(out.substeps, 1);
}

#[test]
fn burn_to_completion_is_positive_and_conservative() {
    // The paper's laws from 700 K: the solid ignites and burns out; Ms never goes
    // negative, mass is conserved to round-off, energy to 1e-12 relative, and the end
    // state is the adiabatic product gas: Tg = T^f + (H0/M − hg^f)/Cpg.
    let m = PBX9501;
    let laws = ModelLaws::paper(&m, 0.0);
    let c0 = cell(&m, P0, 700.0, 700.0, 0.05);
    let h0 = enthalpy(&m, c0.solid_mass, c0.gas_mass, 700.0, 700.0);
    let m0 = c0.solid_mass + c0.gas_mass;
    let mut c = c0;
    let mut t = 0.0;
    let dt = 1e-5;
    let mut total_sub = 0;
    while c.solid_mass > 0.0 && t < 5e-3 {
        let out = integrate_cell(&m, &laws, &Default::default(), &c, dt).unwrap();
        assert!(out.solid_mass >= 0.0 && out.solid_mass <= c.solid_mass);
        assert!((out.solid_mass + out.gas_mass - m0).abs() <= 1e-14 * m0);
        let h = enthalpy(
            &m,
            out.solid_mass,
            out.gas_mass,
            out.solid_temperature,
            out.gas_temperature,
        );
        assert!(((h - h0) / h0).abs() <= 1e-12, "energy {:e}", (h - h0) / h0);
        total_sub += out.substeps;
        t += dt;
        c = next(&c, &out);
    }
    assert_eq!(c.solid_mass, 0.0, "burnt out by t = {t:e} s");
    let t_adiabatic = m.t_formation + (h0 / m0 - m.h_formation_gas) / m.cp_gas;
    let err = (c.gas_temperature - t_adiabatic).abs() / t_adiabatic;
    println!("burn-out at t = {t:.3e} s after {total_sub} sub-steps: Tg = {:.4} K, adiabatic {t_adiabatic:.4} K (rel {err:.1e})", c.gas_temperature);
    assert!(err <= 1e-12);
    assert_eq!(c.theta_s, 0.0);
}

#[test]
fn sub_step_budget_exceeded_is_an_error() {
    let m = PBX9501;
    let c = cell(&m, P0, 900.0, 900.0, 0.05);
    let params = ExchangeParams {
        max_substeps: 3,
        ..Default::default()
    };
    let err = integrate_cell(&m, &arrhenius_only(m), &params, &c, 1e-5).unwrap_err();
    assert!(
        matches!(err, ExchangeError::TooManySubsteps { attempts: 3, .. }),
        "{err}"
    );
}

#[test]
fn zero_step_and_invalid_input() {
    let m = PBX9501;
    let c = cell(&m, P0, 400.0, 500.0, 0.05);
    let laws = ModelLaws::paper(&m, 1.0);
    let out = integrate_cell(&m, &laws, &Default::default(), &c, 0.0).unwrap();
    assert_eq!((out.solid_temperature, out.gas_temperature), (400.0, 500.0));
    assert_eq!(out.substeps, 0);
    let bad = ExchangeInput {
        solid_mass: -1.0,
        ..c
    };
    let err = integrate_cell(&m, &laws, &Default::default(), &bad, 1e-7).unwrap_err();
    assert!(matches!(
        err,
        ExchangeError::InvalidInput {
            field: "solid_mass",
            ..
        }
    ));
    let nan_law = FnLaws {
        ke: |_: &LocalState| 1e9,
        rate: |_: &LocalState| f64::NAN,
    };
    let err = integrate_cell(&m, &nan_law, &Default::default(), &c, 1e-7).unwrap_err();
    assert!(matches!(
        err,
        ExchangeError::InvalidLaw {
            law: "reaction_rate",
            ..
        }
    ));
}

#[test]
fn hot_spot_heating_at_production_step() {
    // A8 sources q_k = θk ρk Cpk (T_hot − T0)/t_heat heat both phases at the same rate, so
    // with the paper's laws and Δt = 1e-7 s both reach T_hot = 600 K at t_heat = 1e-4 s,
    // plus the reaction heat: the burnt fraction over the heating is
    // ≈ R_A(600 K)·t_heat·(R0 T²/E)/ΔT ≈ 4e-6. That heat goes to the gas (A12); above
    // 473 K the Nusselt law gives Nu = 2 at zero slip (Ke ≈ 3e6 W m⁻³ K⁻¹), so the gas
    // keeps part of it: Ts stays at T_hot (to < 0.01 K), Tg lies between T_hot and the
    // no-exchange bound T_hot + dm (hs(T_hot) − hg(T0))/(Mg Cpg). One sub-step per call.
    let m = PBX9501;
    let laws = ModelLaws::paper(&m, 0.0);
    let (t0, t_hot, t_heat, dt) = (300.0, 600.0, 1e-4, 1e-7);
    let mut c = cell(&m, P0, t0, t0, 0.02);
    c.solid_heating = c.theta_s * m.solid_density(P0, t0) * m.cp_solid * (t_hot - t0) / t_heat;
    c.gas_heating = c.theta_g * m.gas_density(P0, t0) * m.cp_gas * (t_hot - t0) / t_heat;
    let ms0 = c.solid_mass;
    for _ in 0..1000 {
        let out = integrate_cell(&m, &laws, &Default::default(), &c, dt).unwrap();
        assert_eq!(out.substeps, 1);
        assert!(out.energy_imbalance().abs() <= 1e-12 * out.enthalpy_initial);
        c = next(&c, &out);
    }
    let dm = ms0 - c.solid_mass;
    let tg_bound =
        t_hot + dm * (m.solid_enthalpy(t_hot) - m.gas_enthalpy(t0)) / (c.gas_mass * m.cp_gas);
    println!(
        "hot spot: Ts = {:.5} K, Tg = {:.5} K (no-exchange bound {tg_bound:.5} K), burnt fraction {:.2e}",
        c.solid_temperature,
        c.gas_temperature,
        dm / ms0
    );
    assert!(dm > 0.0 && dm / ms0 < 1e-5);
    assert!(c.solid_temperature >= t_hot - 1e-6 && c.solid_temperature <= t_hot + 0.01);
    assert!(c.gas_temperature > c.solid_temperature && c.gas_temperature < tg_bound);
}
