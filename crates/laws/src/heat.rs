//! Thermal coupling, law (18): the Nusselt number and the heat-exchange coefficient
//! `Ke = 6 Kg Nu / (dp² θg)`, W m⁻³ K⁻¹.
//!
//! The heat exchange is `Ke θs θg (Tg − Ts)`, gained by the solid and lost by the gas
//! (decision A12, see [`crate::exchange`]). Regimes by a temperature `T` (decision A3):
//!
//! | regime | condition | `Nu` |
//! |---|---|---|
//! | [`NusseltRegime::Cold`] | `T ≤ 293 K` | `1e4` |
//! | [`NusseltRegime::Decay`] | `293 < T ≤ 453 K` | `9999.596 [1 − exp(−0.038376 (453 − T))] + 10` |
//! | [`NusseltRegime::Linear`] | `453 < T ≤ 473 K` | `10 − 0.4 (T − 453)` |
//! | [`NusseltRegime::Convective`] | `T > 473 K` | `0.03 Re'`, `Re' = ρg |ug − us| dp / μg` |
//!
//! and `Nu ≥ 2` always. As printed, the law is continuous at 453 K, continuous at 473 K
//! while `0.03 Re' ≤ 2`, and at 293 K continuous only to the precision of its printed
//! coefficients: the decay branch gives 9988.05 there, 0.12 % below 1e4.
//!
//! Source: paper eq. (18), docs/equations.md §5.

use serde::{Deserialize, Serialize};

use crate::drag::{T_COLD, T_SOFT};
use crate::Material;

/// Nusselt number of the cold regime `T ≤ 293 K` (18).
pub const NU_COLD: f64 = 1e4;
/// Amplitude of the decay regime of (18).
pub const NU_DECAY_AMPLITUDE: f64 = 9999.596;
/// Rate of the decay regime of (18), 1/K.
pub const NU_DECAY_RATE: f64 = 0.038376;
/// `Nu` at 453 K, where the decay regime ends and the linear regime starts (18).
pub const NU_AT_SOFT: f64 = 10.0;
/// Slope of the linear regime of (18), 1/K.
pub const NU_LINEAR_SLOPE: f64 = 0.4;
/// Upper end of the linear regime of (18), K.
pub const T_CRACKED: f64 = 473.0;
/// Coefficient of `Re'` in the convective regime of (18).
pub const NU_CONVECTIVE: f64 = 0.03;
/// Floor of the Nusselt number (18): "Nu is never below 2" (the conduction limit of a
/// sphere in still gas).
pub const NU_MIN: f64 = 2.0;

/// Regime of the Nusselt law (18).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NusseltRegime {
    /// `T ≤ 293 K`: `Nu = 1e4`.
    Cold,
    /// `293 < T ≤ 453 K`: exponential decay towards 10.
    Decay,
    /// `453 < T ≤ 473 K`: linear decrease from 10 to 2.
    Linear,
    /// `T > 473 K`: `Nu = 0.03 Re'` (with the floor 2).
    Convective,
}

impl Material {
    /// Reynolds number of the Nusselt law (18): `Re' = ρg |slip| dp / μg` (no θg factor,
    /// unlike the drag Reynolds number), dimensionless; `rho_g` in kg/m³, `slip` in m/s.
    #[inline]
    pub fn nusselt_reynolds(&self, rho_g: f64, slip: f64) -> f64 {
        rho_g * slip.abs() * self.particle_diameter / self.mu_gas
    }

    /// Regime of (18) at the regime temperature `t_select`, K.
    #[inline]
    pub fn nusselt_regime(&self, t_select: f64) -> NusseltRegime {
        if t_select <= T_COLD {
            NusseltRegime::Cold
        } else if t_select <= T_SOFT {
            NusseltRegime::Decay
        } else if t_select <= T_CRACKED {
            NusseltRegime::Linear
        } else {
            NusseltRegime::Convective
        }
    }

    /// Nusselt number of (18), floored at 2, times [`Material::nusselt_scale`]
    /// (dimensionless).
    ///
    /// Arguments: regime temperature `t_select` in K (decision A3), gas density `rho_g`
    /// in kg/m³, slip `ug − us` in m/s (magnitude used). With the default scale 1 the
    /// result is ≥ 2; a scale below 1 (reduced coupling) may take it below on purpose.
    /// Source: paper eq. (18), docs/equations.md §5.
    #[inline]
    pub fn nusselt(&self, t_select: f64, rho_g: f64, slip: f64) -> f64 {
        let nu = match self.nusselt_regime(t_select) {
            NusseltRegime::Cold => NU_COLD,
            NusseltRegime::Decay => {
                NU_DECAY_AMPLITUDE * (1.0 - (-NU_DECAY_RATE * (T_SOFT - t_select)).exp())
                    + NU_AT_SOFT
            }
            NusseltRegime::Linear => NU_AT_SOFT - NU_LINEAR_SLOPE * (t_select - T_SOFT),
            NusseltRegime::Convective => NU_CONVECTIVE * self.nusselt_reynolds(rho_g, slip),
        };
        self.nusselt_scale * nu.max(NU_MIN)
    }

    /// Heat-exchange coefficient `Ke = 6 Kg Nu / (dp² θg)` of (18), W m⁻³ K⁻¹, with `Nu`
    /// from [`Material::nusselt`].
    ///
    /// Arguments: regime temperature `t_select` in K, gas fraction `theta_g` in (0, 1),
    /// gas density `rho_g` in kg/m³, slip in m/s. Grows as 1/θg for θg → 0; the exchange
    /// rate `Ke θs θg ΔT` stays finite. Source: paper eq. (18), docs/equations.md §5.
    #[inline]
    pub fn heat_exchange_coefficient(
        &self,
        t_select: f64,
        theta_g: f64,
        rho_g: f64,
        slip: f64,
    ) -> f64 {
        let d = self.particle_diameter;
        6.0 * self.k_gas * self.nusselt(t_select, rho_g, slip) / (d * d * theta_g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PBX9501;

    #[test]
    fn regimes() {
        let m = PBX9501;
        assert_eq!(m.nusselt_regime(293.0), NusseltRegime::Cold);
        assert_eq!(m.nusselt_regime(293.5), NusseltRegime::Decay);
        assert_eq!(m.nusselt_regime(453.0), NusseltRegime::Decay);
        assert_eq!(m.nusselt_regime(453.5), NusseltRegime::Linear);
        assert_eq!(m.nusselt_regime(473.0), NusseltRegime::Linear);
        assert_eq!(m.nusselt_regime(473.5), NusseltRegime::Convective);
    }

    #[test]
    fn floor_applies_before_scale() {
        let m = crate::Material {
            nusselt_scale: 0.1,
            ..PBX9501
        };
        assert_eq!(m.nusselt(1000.0, 100.0, 0.0), 0.1 * 2.0);
    }
}
