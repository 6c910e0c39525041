//! Specific enthalpy ↔ temperature, law (10): `hk = hk^f + Cpk (T − T^f)`, both phases.
//!
//! The solid formation enthalpy `hs^f` (1.4 MJ/kg, decision A2) is the chemical energy
//! that the reaction turns into sensible heat of the gas (decision A12).

use crate::Material;

impl Material {
    /// Solid specific enthalpy (10): `hs = hs^f + Cps (T − T^f)`, J/kg, `t` in K.
    #[inline]
    pub fn solid_enthalpy(&self, t: f64) -> f64 {
        self.h_formation_solid + self.cp_solid * (t - self.t_formation)
    }

    /// Enthalpy of solid of total mass `mass` (kg, or kg/m) whose mass-weighted
    /// temperature sum is `mass_temperature` = Σ m T (kg K): `Σ m hs(T)` of (10), exact for
    /// the constant Cps, J (or J/m).
    #[inline]
    pub fn solid_enthalpy_of_sums(&self, mass: f64, mass_temperature: f64) -> f64 {
        self.h_formation_solid * mass + self.cp_solid * (mass_temperature - self.t_formation * mass)
    }

    /// Solid temperature from specific enthalpy, inverse of (10):
    /// `T = T^f + (hs − hs^f) / Cps`, K, `h` in J/kg.
    #[inline]
    pub fn solid_temperature(&self, h: f64) -> f64 {
        self.t_formation + (h - self.h_formation_solid) / self.cp_solid
    }

    /// Gas specific enthalpy (10): `hg = hg^f + Cpg (T − T^f)`, J/kg, `t` in K.
    #[inline]
    pub fn gas_enthalpy(&self, t: f64) -> f64 {
        self.h_formation_gas + self.cp_gas * (t - self.t_formation)
    }

    /// Gas temperature from specific enthalpy, inverse of (10):
    /// `T = T^f + (hg − hg^f) / Cpg`, K, `h` in J/kg.
    #[inline]
    pub fn gas_temperature(&self, h: f64) -> f64 {
        self.t_formation + (h - self.h_formation_gas) / self.cp_gas
    }
}

#[cfg(test)]
mod tests {
    use crate::PBX9501;

    #[test]
    fn formation_point() {
        let m = PBX9501;
        assert_eq!(m.solid_enthalpy(298.0), 1.4e6);
        assert_eq!(m.gas_enthalpy(298.0), 0.0);
        assert_eq!(m.solid_temperature(1.4e6), 298.0);
        assert_eq!(m.gas_temperature(0.0), 298.0);
    }

    #[test]
    fn adiabatic_product_temperature_of_a2() {
        // Solid at 300 K burnt to gas carrying the solid's enthalpy (A12): the gas
        // temperature is 298 + (1.4e6 + 1717*2)/1507 = 1229.27 K, the 1200–1600 K of A2.
        let m = PBX9501;
        let tg = m.gas_temperature(m.solid_enthalpy(300.0));
        let want = 298.0 + (1.4e6 + 1717.0 * 2.0) / 1507.0;
        assert!((tg - want).abs() < 1e-9);
        assert!(tg > 1200.0 && tg < 1600.0);
    }

    #[test]
    fn enthalpy_of_sums_is_the_sum_of_enthalpies() {
        let m = crate::PBX9501;
        let (m1, t1, m2, t2) = (0.3, 450.0, 1.7, 900.0);
        let direct = m1 * m.solid_enthalpy(t1) + m2 * m.solid_enthalpy(t2);
        let sums = m.solid_enthalpy_of_sums(m1 + m2, m1 * t1 + m2 * t2);
        assert!((sums - direct).abs() <= 1e-12 * direct.abs());
    }
}
