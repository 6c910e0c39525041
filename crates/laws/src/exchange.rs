//! Interphase exchange terms and their sign convention (decision A12 of docs/model.md).
//!
//! Every exchange is returned as a [`Transfer`]: the rate gained by the solid and the rate
//! gained by the gas, per unit volume of mixture, with `to_gas = −to_solid` exactly, so
//! whatever one phase loses the other gains (to the last bit). The solver adds
//! `to_solid` to the solid balance and `to_gas` to the gas balance, never re-deriving
//! either side.
//!
//! | exchange | gained by the solid | source |
//! |---|---|---|
//! | heat | `Ke θs θg (Tg − Ts)` | (8), (9) with A12 |
//! | drag (per velocity component) | `θs θg Kgs (ug − us)` | (4), (5) |
//! | burn: mass | `−ṁ`, `ṁ = θs ρs R` | (1) |
//! | burn: momentum | `−ṁ us` (new gas carries the solid's momentum) | (4), (5) |
//! | burn: enthalpy | `−hs ṁ` (new gas carries the solid's enthalpy) | (8), (9) with A12 |
//!
//! The paper prints `+Ke θsθg(Tg − Ts)` in both enthalpy equations and `hg ṁ` in (9);
//! A12 takes the opposite sign in the gas and `hs ṁ`, so that total energy is conserved
//! and the formation enthalpy `hs^f` becomes sensible heat of the gas.

use serde::{Deserialize, Serialize};

/// A rate exchanged between the phases: what the solid gains and what the gas gains,
/// per unit mixture volume (units of the transferred quantity per m³ per s, or per m³
/// for [`relax_temperatures`]). `to_gas == −to_solid` exactly.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Transfer {
    /// Gain of the solid phase (negative: loss).
    pub to_solid: f64,
    /// Gain of the gas phase, exactly `−to_solid`.
    pub to_gas: f64,
}

impl Transfer {
    /// The transfer in which the solid gains `gain` and the gas loses it.
    #[inline]
    pub fn to_solid(gain: f64) -> Self {
        Self {
            to_solid: gain,
            to_gas: -gain,
        }
    }

    /// The transfer in which the gas gains `gain` and the solid loses it.
    #[inline]
    pub fn to_gas(gain: f64) -> Self {
        Self {
            to_solid: -gain,
            to_gas: gain,
        }
    }
}

/// Interphase heat exchange of (8), (9) with decision A12, W/m³: the solid gains
/// `Ke θs θg (Tg − Ts)`, the gas loses it. `ke` in W m⁻³ K⁻¹
/// ([`crate::Material::heat_exchange_coefficient`]), volume fractions dimensionless,
/// temperatures in K.
#[inline]
pub fn heat_exchange(ke: f64, theta_s: f64, theta_g: f64, ts: f64, tg: f64) -> Transfer {
    Transfer::to_solid(ke * theta_s * theta_g * (tg - ts))
}

/// Interphase drag force of (4), (5) along one velocity component, N/m³: the solid gains
/// `θs θg Kgs (ug − us)`, the gas loses it. `k_gs` in kg m⁻³ s⁻¹
/// ([`crate::Material::drag_coefficient`]), velocities in m/s.
#[inline]
pub fn drag_force(k_gs: f64, theta_s: f64, theta_g: f64, us: f64, ug: f64) -> Transfer {
    Transfer::to_solid(k_gs * theta_s * theta_g * (ug - us))
}

/// Mass transfer rate of (1): `ṁ = θs ρs R`, kg m⁻³ s⁻¹, from the solid fraction, the
/// solid density (kg/m³) and the reaction rate `r` (1/s, [`crate::Material::reaction_rate`]).
#[inline]
pub fn mass_transfer_rate(theta_s: f64, rho_s: f64, r: f64) -> f64 {
    theta_s * rho_s * r
}

/// What burning `ṁ` moves from the solid to the gas, per unit volume and time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BurnTransfer {
    /// Mass, kg m⁻³ s⁻¹: the solid loses `ṁ`.
    pub mass: Transfer,
    /// Momentum per velocity component (x, y), N/m³: the solid loses `ṁ us`.
    pub momentum: [Transfer; 2],
    /// Enthalpy, W/m³: the solid loses `hs ṁ` (A12: the gas gains `hs ṁ`, not `hg ṁ`).
    pub enthalpy: Transfer,
}

/// The mass, momentum and enthalpy carried from solid to gas by a burn rate `mdot`
/// (kg m⁻³ s⁻¹, ≥ 0), with solid velocity `us` (m/s) and solid specific enthalpy `hs`
/// (J/kg, [`crate::Material::solid_enthalpy`]): terms of (1), (4), (5), (8), (9) with A12.
#[inline]
pub fn burn_transfer(mdot: f64, us: [f64; 2], hs: f64) -> BurnTransfer {
    BurnTransfer {
        mass: Transfer::to_gas(mdot),
        momentum: [
            Transfer::to_gas(mdot * us[0]),
            Transfer::to_gas(mdot * us[1]),
        ],
        enthalpy: Transfer::to_gas(mdot * hs),
    }
}

/// Heat (J/m³) exchanged over a time `dt` (s) by the exact solution of the two-phase
/// temperature relaxation `Cs dTs/dt = k (Tg − Ts)`, `Cg dTg/dt = −k (Tg − Ts)`, with
/// constant heat capacities per unit volume `cs = θs ρs Cps`, `cg = θg ρg Cpg` (J m⁻³ K⁻¹,
/// both > 0) and `k = Ke θs θg` (W m⁻³ K⁻¹, ≥ 0).
///
/// The solid gains `Q = (Tg − Ts) · cs cg/(cs + cg) · (1 − exp(−λ dt))`,
/// `λ = k (cs + cg)/(cs cg)`: it never overshoots the common temperature
/// `(cs Ts + cg Tg)/(cs + cg)`, however stiff `k` is, and conserves `cs Ts + cg Tg`.
/// For the stiff exchange (docs/exchange.md) when the burn is not coupled in.
#[inline]
pub fn relax_temperatures(cs: f64, cg: f64, k: f64, ts: f64, tg: f64, dt: f64) -> Transfer {
    let reduced = cs * cg / (cs + cg);
    let lambda = k / reduced;
    Transfer::to_solid((tg - ts) * reduced * -(-lambda * dt).exp_m1())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heat_flows_from_hot_to_cold() {
        let t = heat_exchange(1e10, 0.98, 0.02, 300.0, 1200.0);
        assert!(t.to_solid > 0.0 && t.to_gas < 0.0);
        let want = 1e10 * 0.98 * 0.02 * 900.0;
        assert!((t.to_solid - want).abs() < 1e-12 * want);
    }

    #[test]
    fn drag_pulls_solid_towards_gas() {
        let t = drag_force(1e9, 0.98, 0.02, 0.0, 2.0);
        assert!(t.to_solid > 0.0);
        assert_eq!(t.to_gas, -t.to_solid);
    }

    #[test]
    fn relaxation_reaches_mixture_temperature() {
        let (cs, cg) = (3e6, 1e4);
        let q = relax_temperatures(cs, cg, 1e12, 300.0, 1500.0, 1.0);
        let ts = 300.0 + q.to_solid / cs;
        let tg = 1500.0 + q.to_gas / cg;
        let tm = (cs * 300.0 + cg * 1500.0) / (cs + cg);
        assert!((ts - tm).abs() < 1e-9 && (tg - tm).abs() < 1e-9);
    }
}
