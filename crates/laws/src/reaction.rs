//! Reaction: the Arrhenius rate (2), the combustion wave (13)–(14), its composition
//! correction φ (15) and the effective pore-burning rate (16), all in 1/s (mass fraction
//! of the local solid burnt per second: `ṁ = θs ρs R`).
//!
//! Decisions (docs/equations.md §9, `docs/model.md`):
//! - A6: the solid thermal diffusivity `Ds = Ks / (ρs Cps)` is one material constant,
//!   evaluated at the EOS reference density `eosA`; the default `Ks` makes
//!   `Ds = 2.4e-7 m²/s`, which reproduces the paper's 650 K figures.
//! - A7: the sub-grid term of (16) is clipped at zero, so `R ≥ R_A(Ts)`.
//! - (15): β is clamped below at 2, as the paper says ("β is not allowed below 2").
//!
//! Note: with φ as printed, `R` is non-decreasing in `Tg` at fixed `Ts` only for
//! `Ts ≲ 665 K`; above, φ falls faster than `√R_A(Tg)` grows just beyond the β = 2 clamp,
//! and `R` dips slightly (0.6 % at `Ts` = 1000 K) before rising again.

use serde::{Deserialize, Serialize};

use crate::Material;

/// Lower bound of the Zel'dovich-type number β in the φ correction (15).
pub const BETA_MIN: f64 = 2.0;
/// The constant 1.344 of the φ correction (15).
pub const PHI_CONSTANT: f64 = 1.344;

/// All pieces of the effective reaction rate (16) at one state, as returned by
/// [`Material::reaction_rates`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReactionRates {
    /// Bulk Arrhenius rate `R_A(Ts)` of (2), 1/s.
    pub arrhenius: f64,
    /// Composition correction φ of (15), dimensionless.
    pub phi: f64,
    /// Corrected combustion wave speed `u_c = φ √(Ds R_A(Tg))` of (15), m/s.
    pub wave_speed_gas: f64,
    /// Corrected combustion wave speed `u_s = φ √(Ds R_A(Ts))` of (16), m/s.
    pub wave_speed_solid: f64,
    /// Sub-grid pore-burning term `max(0, 2 θg (u_c − u_s) / (θs a))` of (16), 1/s.
    pub subgrid: f64,
    /// Effective rate `R = R_A(Ts) + subgrid` of (16), 1/s.
    pub total: f64,
}

impl Material {
    /// Arrhenius rate (2): `R_A(T) = Z exp(−E / (R0 T))`, 1/s, `t` in K.
    /// Source: paper eq. (2), constants docs/equations.md §7.
    #[inline]
    pub fn arrhenius_rate(&self, t: f64) -> f64 {
        self.arrhenius_z * (-self.activation_energy / (self.gas_constant_molar * t)).exp()
    }

    /// Solid thermal diffusivity `Ds = Ks / (eosA · Cps)`, m²/s, of (13)–(16)
    /// (decision A6: one constant, at the EOS reference density). PBX 9501: 2.4e-7.
    #[inline]
    pub fn thermal_diffusivity(&self) -> f64 {
        self.k_solid / (self.eos_a * self.cp_solid)
    }

    /// Uncorrected combustion wave speed (13): `u_c(T) = √(Ds R_A(T))`, m/s, `t` in K.
    /// PBX 9501 at 650 K: ≈ 0.12 cm/s. Source: paper eq. (13).
    #[inline]
    pub fn combustion_wave_speed(&self, t: f64) -> f64 {
        (self.thermal_diffusivity() * self.arrhenius_rate(t)).sqrt()
    }

    /// Combustion front thickness (14): `w(T) = Ds / u_c(T) = √(Ds exp(E/(R0 T)) / Z)`, m,
    /// `t` in K. PBX 9501 at 650 K: ≈ 200 µm. Overflows to +∞ below about 13 K.
    /// Source: paper eq. (14).
    #[inline]
    pub fn front_thickness(&self, t: f64) -> f64 {
        (self.thermal_diffusivity() / self.arrhenius_z).sqrt()
            * (self.activation_energy / (2.0 * self.gas_constant_molar * t)).exp()
    }

    /// Composition correction (15): `φ = (√2/β)(1 + (1.344 − 3α)/β)` with
    /// `α = (Tg − Ts)/Ts`, `β = max(E (Tg − Ts)/(R0 Ts²), 2)`; dimensionless, `ts`, `tg` in
    /// K. At `Tg = Ts`, φ = (1 + 0.672)/√2 ≈ 1.18. Positive for `Ts < E/(3 R0)` ≈ 5970 K.
    /// Source: paper eq. (15).
    #[inline]
    pub fn phi(&self, ts: f64, tg: f64) -> f64 {
        // Decision A13: the normalising temperature (Ts as printed, or Tg).
        let tn = match self.phi_normalization {
            crate::PhiNormalization::Solid => ts,
            crate::PhiNormalization::Gas => tg,
        };
        let alpha = (tg - ts) / tn;
        let beta = (self.activation_energy * (tg - ts) / (self.gas_constant_molar * tn * tn))
            .max(BETA_MIN);
        std::f64::consts::SQRT_2 / beta * (1.0 + (PHI_CONSTANT - 3.0 * alpha) / beta)
    }

    /// Every piece of the effective reaction rate (16) at solid temperature `ts` (K), gas
    /// temperature `tg` (K) and gas fraction `theta_g` in (0, 1): see [`ReactionRates`].
    ///
    /// `R = R_A(Ts) + max(0, 2 θg (u_c − u_s) / (θs a))`, `θs = 1 − θg`, with `u_c` from
    /// `Tg` and `u_s` from `Ts` and the same φ, so that `R = R_A(Ts)` exactly when
    /// `Tg = Ts` (decision A7 for the clip). Source: paper eqs. (2), (13)–(16).
    #[inline]
    pub fn reaction_rates(&self, ts: f64, tg: f64, theta_g: f64) -> ReactionRates {
        let ds = self.thermal_diffusivity();
        let ra_s = self.arrhenius_rate(ts);
        let ra_g = self.arrhenius_rate(tg);
        let phi = self.phi(ts, tg);
        let u_c0 = (ds * ra_g).sqrt();
        let u_s0 = (ds * ra_s).sqrt();
        let subgrid =
            (2.0 * theta_g * phi * (u_c0 - u_s0) / ((1.0 - theta_g) * self.pore_radius)).max(0.0);
        ReactionRates {
            arrhenius: ra_s,
            phi,
            wave_speed_gas: phi * u_c0,
            wave_speed_solid: phi * u_s0,
            subgrid,
            total: ra_s + subgrid,
        }
    }

    /// Sub-grid pore-burning term of (16) with decision A7:
    /// `max(0, 2 θg (u_c − u_s) / (θs a))`, 1/s; `ts`, `tg` in K, `theta_g` in (0, 1).
    #[inline]
    pub fn subgrid_rate(&self, ts: f64, tg: f64, theta_g: f64) -> f64 {
        self.reaction_rates(ts, tg, theta_g).subgrid
    }

    /// Effective reaction rate (16): `R = R_A(Ts) + max(0, 2 θg (u_c − u_s)/(θs a))`, 1/s;
    /// `ts`, `tg` in K, `theta_g` in (0, 1). The mass transfer is `ṁ = θs ρs R`
    /// ([`crate::exchange::mass_transfer_rate`]). Source: paper eqs. (2), (13)–(16).
    #[inline]
    pub fn reaction_rate(&self, ts: f64, tg: f64, theta_g: f64) -> f64 {
        self.reaction_rates(ts, tg, theta_g).total
    }
}

#[cfg(test)]
mod tests {
    use crate::PBX9501;

    #[test]
    fn phi_at_equal_temperatures() {
        let want = std::f64::consts::SQRT_2 / 2.0 * (1.0 + 1.344 / 2.0);
        assert!((PBX9501.phi(500.0, 500.0) - want).abs() < 1e-15);
    }

    /// A13: with the gas normalisation, φ at (300 K, 1300 K) follows the same formula with
    /// Tg in place of Ts; computed here from the formula, independently of `phi`.
    #[test]
    fn phi_gas_normalisation() {
        let m = crate::Material {
            phi_normalization: crate::PhiNormalization::Gas,
            ..PBX9501
        };
        let (ts, tg) = (300.0_f64, 1300.0_f64);
        let (e, r0) = (149_000.0, 8.31439);
        let beta = (e * (tg - ts) / (r0 * tg * tg)).max(2.0);
        let alpha = (tg - ts) / tg;
        let want = std::f64::consts::SQRT_2 / beta * (1.0 + (1.344 - 3.0 * alpha) / beta);
        assert!((m.phi(ts, tg) - want).abs() <= 1e-15 * want.abs());
        // The printed (solid) normalisation differs by more than an order of magnitude here.
        assert!(m.phi(ts, tg) / PBX9501.phi(ts, tg) > 10.0);
        // At equal temperatures both give the same (β clamped at 2).
        assert_eq!(m.phi(500.0, 500.0), PBX9501.phi(500.0, 500.0));
    }

    #[test]
    fn no_subgrid_when_gas_is_colder() {
        assert_eq!(PBX9501.subgrid_rate(600.0, 400.0, 0.05), 0.0);
    }
}
