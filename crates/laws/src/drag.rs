//! Momentum coupling, law (17): the gas–solid drag coefficient `Kgs`, kg m⁻³ s⁻¹.
//!
//! The momentum exchange is `θs θg Kgs (ug − us)` gained by the solid and lost by the gas
//! (see [`crate::exchange`]). Four regimes, selected by a temperature `T` (decision A3:
//! the solid temperature by default, see [`Material::regime_temperature`]) and by θg:
//!
//! | regime | condition | `Kgs` |
//! |---|---|---|
//! | [`DragRegime::Cold`] | `T ≤ 293 K` | `8.6276e8` |
//! | [`DragRegime::Softening`] | `293 < T ≤ 453 K` | `8.6276e8 − 5.38163e6 (T − 293)` |
//! | [`DragRegime::Ergun`] | `T > 453 K`, `θg ≤ 0.8` | `288.26 (1−θg)/θg² μg/dp² + 1.75 ρg|u|/(θg dp)` |
//! | [`DragRegime::WenYu`] | `T > 453 K`, `θg > 0.8` | `0.75 cd ρg |u| / dp · θg^−2.65` |
//!
//! with `cd = 24/Re (1 + 0.15 Re^0.687)` for `Re ≤ 1000`, `0.44` above, and
//! `Re = θg ρg |ug − us| dp / μg`. The law is continuous at 293 K, and at `Re = 1000`
//! within 0.6 %; it jumps at 453 K (decision A4: 1.70e6 on the cold side, Ergun ≈ 1.70e9
//! at θg = 0.02 on the hot side, kept as printed) and at θg = 0.8.
//!
//! Source: paper eq. (17), docs/equations.md §4.

use serde::{Deserialize, Serialize};

use crate::Material;

/// `Kgs` of the cold regime `T ≤ 293 K`, kg m⁻³ s⁻¹ (17).
pub const KGS_COLD: f64 = 8.6276e8;
/// Slope of `Kgs` in the softening regime `293 < T ≤ 453 K`, kg m⁻³ s⁻¹ K⁻¹ (17).
pub const KGS_SOFTENING_SLOPE: f64 = 5.38163e6;
/// Upper end of the cold regimes of (17) and (18), K.
pub const T_COLD: f64 = 293.0;
/// Upper end of the softening regime of (17) and of the decay regime of (18), K.
pub const T_SOFT: f64 = 453.0;
/// Gas fraction above which (17) uses Wen–Yu instead of Ergun, dimensionless.
pub const THETA_G_WEN_YU: f64 = 0.8;
/// Ergun viscous coefficient of (17), dimensionless.
pub const ERGUN_VISCOUS: f64 = 288.26;
/// Ergun inertial coefficient of (17), dimensionless.
pub const ERGUN_INERTIAL: f64 = 1.75;
/// Reynolds number above which the Wen–Yu drag coefficient is constant (17).
pub const RE_NEWTON: f64 = 1000.0;
/// Newton-regime drag coefficient of (17), `Re > 1000`, dimensionless.
pub const CD_NEWTON: f64 = 0.44;
/// Wen–Yu void exponent of (17): `Kgs ∝ θg^−2.65`.
pub const WEN_YU_EXPONENT: f64 = -2.65;

/// Regime of the drag law (17).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DragRegime {
    /// `T ≤ 293 K`: constant `Kgs = 8.6276e8` (intact explosive).
    Cold,
    /// `293 < T ≤ 453 K`: linear decrease with temperature.
    Softening,
    /// `T > 453 K`, `θg ≤ 0.8`: Ergun packed-bed law.
    Ergun,
    /// `T > 453 K`, `θg > 0.8`: Wen–Yu dilute-suspension law.
    WenYu,
}

/// Wen–Yu drag coefficient `cd(Re)` of (17), dimensionless: `24/Re (1 + 0.15 Re^0.687)`
/// for `Re ≤ 1000`, `0.44` for `Re > 1000`. Infinite at `Re = 0`; the drag law itself
/// uses [`wen_yu_cd_re`] to stay finite there.
#[inline]
pub fn wen_yu_drag_coefficient(re: f64) -> f64 {
    if re <= RE_NEWTON {
        24.0 / re * (1.0 + 0.15 * re.powf(0.687))
    } else {
        CD_NEWTON
    }
}

/// The product `cd(Re)·Re` of (17), dimensionless: `24 (1 + 0.15 Re^0.687)` for
/// `Re ≤ 1000`, `0.44 Re` above. Finite (→ 24) as `Re → 0`, which is how the Wen–Yu drag
/// `0.75 cd ρg |u| / dp = 0.75 (cd Re) μg / (θg dp²)` stays finite at zero slip.
#[inline]
pub fn wen_yu_cd_re(re: f64) -> f64 {
    if re <= RE_NEWTON {
        24.0 * (1.0 + 0.15 * re.powf(0.687))
    } else {
        CD_NEWTON * re
    }
}

impl Material {
    /// Particle Reynolds number of the drag law (17): `Re = θg ρg |slip| dp / μg`,
    /// dimensionless; `theta_g` dimensionless, `rho_g` in kg/m³, `slip = ug − us` in m/s
    /// (only its magnitude matters).
    #[inline]
    pub fn particle_reynolds(&self, theta_g: f64, rho_g: f64, slip: f64) -> f64 {
        theta_g * rho_g * slip.abs() * self.particle_diameter / self.mu_gas
    }

    /// Regime of (17) at the regime temperature `t_select` (K, see
    /// [`Material::regime_temperature`]) and gas fraction `theta_g`.
    #[inline]
    pub fn drag_regime(&self, t_select: f64, theta_g: f64) -> DragRegime {
        if t_select <= T_COLD {
            DragRegime::Cold
        } else if t_select <= T_SOFT {
            DragRegime::Softening
        } else if theta_g <= THETA_G_WEN_YU {
            DragRegime::Ergun
        } else {
            DragRegime::WenYu
        }
    }

    /// Drag coefficient `Kgs` of (17), kg m⁻³ s⁻¹, times [`Material::drag_scale`].
    ///
    /// Arguments: regime temperature `t_select` in K (decision A3: pass
    /// `self.regime_temperature(ts, tg)`), gas fraction `theta_g` in (0, 1), gas density
    /// `rho_g` in kg/m³, slip `ug − us` in m/s (magnitude used). Finite at zero slip
    /// (Re → 0 limit of Wen–Yu taken analytically). Grows as θg⁻² for θg → 0 (Ergun):
    /// the caller caps it for vanishing gas. Source: paper eq. (17), docs/equations.md §4.
    #[inline]
    pub fn drag_coefficient(&self, t_select: f64, theta_g: f64, rho_g: f64, slip: f64) -> f64 {
        let kgs = match self.drag_regime(t_select, theta_g) {
            DragRegime::Cold => KGS_COLD,
            DragRegime::Softening => KGS_COLD - KGS_SOFTENING_SLOPE * (t_select - T_COLD),
            DragRegime::Ergun => {
                let d = self.particle_diameter;
                ERGUN_VISCOUS * (1.0 - theta_g) / (theta_g * theta_g) * self.mu_gas / (d * d)
                    + ERGUN_INERTIAL * rho_g * slip.abs() / (theta_g * d)
            }
            DragRegime::WenYu => {
                let d = self.particle_diameter;
                let re = self.particle_reynolds(theta_g, rho_g, slip);
                0.75 * wen_yu_cd_re(re) * self.mu_gas / (theta_g * d * d)
                    * theta_g.powf(WEN_YU_EXPONENT)
            }
        };
        self.drag_scale * kgs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PBX9501;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn cd_re_matches_cd_times_re() {
        for re in [1e-3, 0.5, 1.0, 10.0, 999.0, 1000.0, 1000.5, 1e5] {
            assert!(rel(wen_yu_cd_re(re), wen_yu_drag_coefficient(re) * re) < 1e-14);
        }
        assert_eq!(wen_yu_cd_re(0.0), 24.0);
    }

    #[test]
    fn regimes() {
        let m = PBX9501;
        assert_eq!(m.drag_regime(293.0, 0.02), DragRegime::Cold);
        assert_eq!(m.drag_regime(293.0001, 0.02), DragRegime::Softening);
        assert_eq!(m.drag_regime(453.0, 0.9), DragRegime::Softening);
        assert_eq!(m.drag_regime(453.0001, 0.8), DragRegime::Ergun);
        assert_eq!(m.drag_regime(453.0001, 0.8001), DragRegime::WenYu);
    }

    #[test]
    fn scale_multiplies() {
        let m = crate::Material {
            drag_scale: 0.25,
            ..PBX9501
        };
        for t in [250.0, 400.0, 600.0] {
            for th in [0.02, 0.9] {
                let want = 0.25 * PBX9501.drag_coefficient(t, th, 100.0, 3.0);
                assert!(rel(m.drag_coefficient(t, th, 100.0, 3.0), want) < 1e-15);
            }
        }
    }
}
