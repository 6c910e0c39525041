//! Property tests of the laws over the physically valid domain:
//! temperatures 200–3000 K, θg in [1e-6, 1 − 1e-6], pressures 0.1 MPa – 1 GPa,
//! slips up to ±300 m/s (gas densities follow from the EOS).

use ignis_laws::exchange::{burn_transfer, drag_force, heat_exchange, relax_temperatures};
use ignis_laws::{Material, PBX9501};
use proptest::prelude::*;

const M: Material = PBX9501;

fn temperature() -> impl Strategy<Value = f64> {
    200.0..3000.0f64
}
fn theta_g() -> impl Strategy<Value = f64> {
    prop_oneof![1e-6..1e-2f64, 1e-2..0.8f64, 0.8..(1.0 - 1e-6f64)]
}
fn pressure() -> impl Strategy<Value = f64> {
    1e5..1e9f64
}
fn slip() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), -1e-3..1e-3f64, -300.0..300.0f64]
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn drag_and_heat_coefficients_are_positive(
        t in temperature(), tg in temperature(), th in theta_g(), p in pressure(), u in slip()
    ) {
        let rho_g = M.gas_density(p, tg);
        let k = M.drag_coefficient(t, th, rho_g, u);
        prop_assert!(k.is_finite() && k > 0.0, "Kgs = {k}");
        let ke = M.heat_exchange_coefficient(t, th, rho_g, u);
        prop_assert!(ke.is_finite() && ke > 0.0, "Ke = {ke}");
        let nu = M.nusselt(t, rho_g, u);
        prop_assert!(nu >= 2.0, "Nu = {nu}");
    }

    #[test]
    fn drag_is_continuous_at_293k(th in theta_g(), rho_g in 0.1..1000.0f64, u in slip(),
                                 eps in 1e-9..1e-3f64) {
        // Lipschitz with the softening slope across the breakpoint: no jump.
        let lo = M.drag_coefficient(293.0 - eps, th, rho_g, u);
        let hi = M.drag_coefficient(293.0 + eps, th, rho_g, u);
        let bound = 5.38163e6 * 2.0 * eps + 4.0 * f64::EPSILON * lo;
        prop_assert!((lo - hi).abs() <= bound, "{lo} vs {hi}");
    }

    #[test]
    fn nusselt_is_continuous_at_293k_to_its_printed_precision(rho_g in 0.1..1000.0f64,
                                                             u in slip(), eps in 1e-9..1e-3f64) {
        // The printed coefficients give 9988.05 on the decay side against 1e4: the step is
        // 1e4 − (9999.596 (1 − e^{−0.038376·160}) + 10) = 11.95, i.e. 0.12 %.
        let lo = M.nusselt(293.0 - eps, rho_g, u);
        let hi = M.nusselt(293.0 + eps, rho_g, u);
        let step = 1e4 - (9999.596 * (1.0 - f64::exp(-0.038376 * 160.0)) + 10.0);
        let slope = 9999.596 * 0.038376; // |dNu/dT| bound on the decay side
        prop_assert!(((lo - hi) - step).abs() <= slope * eps + 1e-9, "{lo} vs {hi}");
        prop_assert!(rel(lo, hi) < 1.3e-3);
    }

    #[test]
    fn nusselt_is_continuous_at_453k_and_at_473k_below_the_convective_value(
        rho_g in 0.1..1000.0f64, eps in 1e-9..1e-3f64
    ) {
        // Lipschitz across 453 K with the one-sided slopes 9999.596·0.038376 and 0.4.
        let lo = M.nusselt(453.0 - eps, rho_g, 0.0);
        let hi = M.nusselt(453.0 + eps, rho_g, 0.0);
        prop_assert!((lo - hi).abs() <= (9999.596 * 0.038376 + 0.4) * eps + 1e-9);
        // At 473 K the linear branch reaches 2; with 0.03 Re' ≤ 2 the floor continues it.
        let u_max = 2.0 / 0.03 * 2.406e-5 / (rho_g * 1e-4);
        let lo = M.nusselt(473.0 - eps, rho_g, 0.5 * u_max);
        let hi = M.nusselt(473.0 + eps, rho_g, 0.5 * u_max);
        prop_assert!((lo - hi).abs() <= 0.4 * eps + 1e-12);
    }

    #[test]
    fn wen_yu_drag_is_continuous_at_re_1000_within_one_percent(
        t in 453.5..3000.0f64, th in 0.8001..0.999999f64, rho_g in 0.1..1000.0f64
    ) {
        let u_at = |re: f64| re * 2.406e-5 / (th * rho_g * 1e-4);
        let lo = M.drag_coefficient(t, th, rho_g, u_at(1000.0 * (1.0 - 1e-12)));
        let hi = M.drag_coefficient(t, th, rho_g, u_at(1000.0 * (1.0 + 1e-12)));
        prop_assert!(rel(lo, hi) < 0.01, "{lo} vs {hi}");
    }

    #[test]
    fn reaction_rate_bounds(ts in temperature(), tg in temperature(), th in theta_g()) {
        let ra = M.arrhenius_rate(ts);
        let r = M.reaction_rate(ts, tg, th);
        prop_assert!(ra >= 0.0);
        prop_assert!(r >= ra, "R = {r} < R_A = {ra}");
        prop_assert!(r.is_finite());
    }

    #[test]
    fn reaction_rate_equals_arrhenius_at_equal_temperatures(t in temperature(), th in theta_g()) {
        prop_assert_eq!(M.reaction_rate(t, t, th), M.arrhenius_rate(t));
    }

    /// Holds for Ts ≤ 665 K only: above, the printed φ makes R dip just beyond the β = 2
    /// clamp (pinned by `printed_phi_makes_rate_dip_above_665k` in hand_values.rs). The
    /// sub-grid model matters for a cold solid under hot gas, which is this domain.
    #[test]
    fn reaction_rate_is_non_decreasing_in_gas_temperature(
        ts in 200.0..650.0f64, tg1 in 150.0..4000.0f64, dt in 0.0..500.0f64, th in theta_g()
    ) {
        let tg2 = tg1 + dt;
        let r1 = M.reaction_rate(ts, tg1, th);
        let r2 = M.reaction_rate(ts, tg2, th);
        prop_assert!(r2 >= r1 * (1.0 - 1e-13), "R({tg1}) = {r1} > R({tg2}) = {r2}");
    }

    #[test]
    fn front_thickness_times_wave_speed_is_diffusivity(t in 100.0..5000.0f64) {
        let w = M.front_thickness(t);
        let u = M.combustion_wave_speed(t);
        prop_assert!(rel(w * u, M.thermal_diffusivity()) < 1e-13);
    }

    #[test]
    fn heat_and_drag_exchange_conserve_exactly(
        ke in 0.0..1e14f64, k_gs in 0.0..1e10f64, th in theta_g(),
        ts in temperature(), tg in temperature(), us in -100.0..100.0f64, ug in -100.0..100.0f64
    ) {
        let ths = 1.0 - th;
        let q = heat_exchange(ke, ths, th, ts, tg);
        prop_assert_eq!(q.to_solid + q.to_gas, 0.0);
        prop_assert!(rel(q.to_solid, ke * ths * th * (tg - ts)) < 1e-14 || q.to_solid == 0.0);
        // Heat flows from hot to cold.
        prop_assert!(q.to_solid * (tg - ts) >= 0.0);
        let f = drag_force(k_gs, ths, th, us, ug);
        prop_assert_eq!(f.to_solid + f.to_gas, 0.0);
        prop_assert!(f.to_solid * (ug - us) >= 0.0);
    }

    #[test]
    fn burn_transfer_conserves_exactly(mdot in 0.0..1e8f64, ux in -100.0..100.0f64,
                                       uy in -100.0..100.0f64, t in temperature()) {
        let hs = M.solid_enthalpy(t);
        let b = burn_transfer(mdot, [ux, uy], hs);
        prop_assert_eq!(b.mass.to_solid + b.mass.to_gas, 0.0);
        prop_assert_eq!(b.mass.to_gas, mdot);
        for (m, u) in b.momentum.iter().zip([ux, uy]) {
            prop_assert_eq!(m.to_solid + m.to_gas, 0.0);
            prop_assert_eq!(m.to_gas, mdot * u);
        }
        prop_assert_eq!(b.enthalpy.to_solid + b.enthalpy.to_gas, 0.0);
        prop_assert_eq!(b.enthalpy.to_gas, mdot * hs);
    }

    #[test]
    fn temperature_relaxation_conserves_energy_and_never_overshoots(
        cs in 1e2..1e7f64, cg in 1e0..1e7f64, k in 0.0..1e14f64,
        ts in temperature(), tg in temperature(), dt in 0.0..1e-2f64
    ) {
        let q = relax_temperatures(cs, cg, k, ts, tg, dt);
        prop_assert_eq!(q.to_solid + q.to_gas, 0.0);
        let ts1 = ts + q.to_solid / cs;
        let tg1 = tg + q.to_gas / cg;
        let e0 = cs * ts + cg * tg;
        prop_assert!(rel(cs * ts1 + cg * tg1, e0) < 1e-13);
        // Same ordering as before (or equal), and the gap never grows.
        let slack = 1e-9 * (ts.abs() + tg.abs());
        prop_assert!((ts1 - tg1) * (ts - tg) >= 0.0 || (ts1 - tg1).abs() <= slack);
        prop_assert!((ts1 - tg1).abs() <= (ts - tg).abs() + slack);
        // Exact solution: the gap decays as exp(−k (1/cs + 1/cg) dt).
        let gap = (tg - ts) * f64::exp(-k * (1.0 / cs + 1.0 / cg) * dt);
        prop_assert!(((tg1 - ts1) - gap).abs() <= slack);
    }

    #[test]
    fn solid_eos_derivatives_match_central_differences(p in pressure(), t in temperature()) {
        let hp = 1e-3 * p;
        let fd_p = (M.solid_density(p + hp, t) - M.solid_density(p - hp, t)) / (2.0 * hp);
        prop_assert!(rel(M.solid_density_dp(t), fd_p) < 1e-6, "{} vs {fd_p}", M.solid_density_dp(t));
        let ht = 1e-4 * t;
        let fd_t = (M.solid_density(p, t + ht) - M.solid_density(p, t - ht)) / (2.0 * ht);
        prop_assert!(rel(M.solid_density_dt(p, t), fd_t) < 1e-6, "{} vs {fd_t}", M.solid_density_dt(p, t));
    }

    #[test]
    fn gas_eos_derivatives_match_central_differences(p in pressure(), t in temperature()) {
        let hp = 1e-3 * p;
        let fd_p = (M.gas_density(p + hp, t) - M.gas_density(p - hp, t)) / (2.0 * hp);
        prop_assert!(rel(M.gas_density_dp(t), fd_p) < 1e-6);
        let ht = 1e-4 * t;
        let fd_t = (M.gas_density(p, t + ht) - M.gas_density(p, t - ht)) / (2.0 * ht);
        prop_assert!(rel(M.gas_density_dt(p, t), fd_t) < 1e-6);
    }

    #[test]
    fn enthalpy_round_trips(t in temperature()) {
        prop_assert!(rel(M.solid_temperature(M.solid_enthalpy(t)), t) < 1e-12);
        prop_assert!(rel(M.gas_temperature(M.gas_enthalpy(t)), t) < 1e-12);
    }

    #[test]
    fn wave_speed_satisfies_its_definition(p in pressure(), t in temperature()) {
        // ρs c_L² = B + 4G/3 with B, G from Es = 9.575e9 Pa, ν = 0.36.
        let rho = M.solid_density(p, t);
        let c = M.solid_longitudinal_wave_speed(rho);
        let modulus = 9.575e9 / (3.0 * (1.0 - 0.72)) + 4.0 / 3.0 * 9.575e9 / (2.0 * 1.36);
        prop_assert!(c > 0.0 && rel(rho * c * c, modulus) < 1e-13, "{c}");
    }
}
