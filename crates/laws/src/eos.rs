//! Equations of state (11), (12), their derivatives for the pressure solver, the elastic
//! moduli and the solid longitudinal wave speed.
//!
//! Both phases share one pressure `p` (decision A1 of docs/model.md): the solid EOS is
//! evaluated at the gas pressure.

use crate::Material;

impl Material {
    /// Solid density, EOS (11): `ρs = (eosA + eosB·p) / (1 + βe (T − T0))`.
    ///
    /// `p` in Pa, `t` in K, result in kg/m³. Source: paper eq. (11), constants
    /// docs/equations.md §7.
    /// PBX 9501 at 50.33 MPa, 300 K: 1838.06 kg/m³.
    #[inline]
    pub fn solid_density(&self, p: f64, t: f64) -> f64 {
        (self.eos_a + self.eos_b * p) / self.solid_expansion_factor(t)
    }

    /// `∂ρs/∂p` at fixed `T` of EOS (11): `eosB / (1 + βe (T − T0))`, kg/(m³ Pa), with `t`
    /// in K (independent of `p`: the law is linear in `p`).
    #[inline]
    pub fn solid_density_dp(&self, t: f64) -> f64 {
        self.eos_b / self.solid_expansion_factor(t)
    }

    /// `∂ρs/∂T` at fixed `p` of EOS (11): `−βe (eosA + eosB·p) / (1 + βe (T − T0))²`,
    /// kg/(m³ K), with `p` in Pa and `t` in K.
    #[inline]
    pub fn solid_density_dt(&self, p: f64, t: f64) -> f64 {
        let f = self.solid_expansion_factor(t);
        -self.thermal_expansion * (self.eos_a + self.eos_b * p) / (f * f)
    }

    /// Thermal expansion denominator `1 + βe (T − T0)` of (11), dimensionless, `t` in K.
    #[inline]
    fn solid_expansion_factor(&self, t: f64) -> f64 {
        1.0 + self.thermal_expansion * (t - self.t_reference)
    }

    /// Gas density, EOS (12), ideal gas: `ρg = Bg·p / T`.
    ///
    /// `p` in Pa, `t` in K, result in kg/m³. Source: paper eq. (12), `Bg` docs/equations.md §7.
    /// At 50.33 MPa, 300 K: 492.86 kg/m³.
    #[inline]
    pub fn gas_density(&self, p: f64, t: f64) -> f64 {
        self.eos_bg * p / t
    }

    /// `∂ρg/∂p` at fixed `T` of EOS (12): `Bg / T`, kg/(m³ Pa), `t` in K.
    #[inline]
    pub fn gas_density_dp(&self, t: f64) -> f64 {
        self.eos_bg / t
    }

    /// Isentropic `∂ρg/∂p` of EOS (12) with the enthalpy (10): `(1 − 1/(Bg Cpg)) ∂ρg/∂p`
    /// (the isothermal value over γ; 0 if `Bg Cpg < 1`), kg/(m³ Pa), `t` in K.
    #[inline]
    pub fn gas_density_dp_adiabatic(&self, t: f64) -> f64 {
        (1.0 - 1.0 / (self.eos_bg * self.cp_gas)).max(0.0) * self.gas_density_dp(t)
    }

    /// `∂ρg/∂T` at fixed `p` of EOS (12): `−Bg·p / T²`, kg/(m³ K), `p` in Pa, `t` in K.
    #[inline]
    pub fn gas_density_dt(&self, p: f64, t: f64) -> f64 {
        -self.eos_bg * p / (t * t)
    }

    /// Solid longitudinal (P-wave) elastic speed `c_L = √((B + 4G/3) / ρs)`, m/s, for a
    /// solid density `rho_s` in kg/m³ (docs/equations.md §7; B and G from `Es`, `ν`).
    /// PBX 9501 at 1838.06 kg/m³: ≈ 2959 m/s (the physical P-wave speed; the solver's
    /// elastic CFL uses [`Material::solid_deviatoric_wave_speed`]).
    #[inline]
    pub fn solid_longitudinal_wave_speed(&self, rho_s: f64) -> f64 {
        ((self.bulk_modulus() + 4.0 / 3.0 * self.shear_modulus()) / rho_s).sqrt()
    }

    /// Speed of the waves carried by the particles' explicit deviatoric stress (22) alone,
    /// `c_G = √(G / ρs)`, m/s, for a solid density `rho_s` in kg/m³.
    ///
    /// With the 2-D deviator of (7) (`ε̇ − ½ tr ε̇ I₂`) the acoustic tensor of (22) is
    /// `G δik` in every direction, so longitudinal and shear waves of that stress both
    /// travel at `c_G`; the bulk stiffness B of the solid enters only through the pressure
    /// and the EOS (11), which the solver treats implicitly. PBX 9501 at 1838.06 kg/m³:
    /// ≈ 1384 m/s. Used by the elastic CFL limit.
    #[inline]
    pub fn solid_deviatoric_wave_speed(&self, rho_s: f64) -> f64 {
        (self.shear_modulus() / rho_s).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use crate::PBX9501;

    #[test]
    fn solid_density_at_reference_temperature_is_linear_in_p() {
        // At T = T0 the denominator is exactly 1.
        let m = PBX9501;
        assert_eq!(m.solid_density(0.0, 300.0), 1829.984);
        let p = 1e8;
        let want = 1829.984 + 1.60526e-7 * p;
        assert!((m.solid_density(p, 300.0) - want).abs() <= 1e-12 * want);
    }

    #[test]
    fn hot_solid_is_lighter() {
        // 1 + 1.47e-4 * 100 = 1.0147
        let m = PBX9501;
        let want = 1829.984 / 1.0147;
        assert!((m.solid_density(0.0, 400.0) - want).abs() <= 1e-12 * want);
    }

    #[test]
    fn adiabatic_density_derivative_is_the_isothermal_one_over_gamma() {
        let m = crate::PBX9501;
        let t = 1200.0;
        // γ = Cp/Cv with Cv = Cp − R, R = 1/Bg for EOS (12).
        let gamma = m.cp_gas / (m.cp_gas - 1.0 / m.eos_bg);
        let want = m.gas_density_dp(t) / gamma;
        assert!((m.gas_density_dp_adiabatic(t) - want).abs() <= 1e-12 * want);
    }
}
