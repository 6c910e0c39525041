//! The material parameter set: every constant of docs/equations.md §7 plus the values the
//! paper leaves open (decisions A2, A3, A5, A6, written up in `docs/model.md`).
//!
//! A case file embeds a [`Material`]; `#[serde(default)]` means a RON case only names the
//! fields it overrides, `deny_unknown_fields` turns a misspelt field into an error.

use serde::{Deserialize, Serialize};

use crate::LawError;

/// Which temperature selects the regime of the drag law (17) and the Nusselt law (18)
/// (decision A3 of docs/model.md: the paper does not say).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum RegimeTemperature {
    /// The solid temperature `Ts` (default): the breakpoints 293/453/473 K describe the
    /// thermal damage of the solid (binder softening, HMX phase change, cracking).
    #[default]
    Solid,
    /// The gas temperature `Tg` (the alternative, for sensitivity studies).
    Gas,
}

/// Which temperature normalises α and β of the φ correction (15) (decision A13 of
/// `docs/model.md`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum PhiNormalization {
    /// As (15) is printed: `α = (Tg − Ts)/Ts`, `β = E (Tg − Ts)/(R0 Ts²)` (default).
    #[default]
    Solid,
    /// As in the large-activation-energy flame-speed correction the formula comes from
    /// (Williams, *Combustion Theory*), normalised by the burnt (gas) temperature:
    /// `α = (Tg − Ts)/Tg`, `β = E (Tg − Ts)/(R0 Tg²)`. For sensitivity studies.
    Gas,
}

/// Parameters of the two-phase explosive model; [`Default`] is PBX 9501 and its product
/// gas (docs/equations.md §7), converted to SI.
///
/// Every field is SI. "Source" names where the default comes from: "paper" is the table of
/// docs/equations.md §7 (the paper's appendix), "A*n*" a documented decision in `docs/model.md`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Material {
    /// Arrhenius pre-exponential factor `Z` of (2), 1/s. Default 5.5788e12 (paper).
    pub arrhenius_z: f64,
    /// Activation energy `E` of (2), J/mol. Default 149 000 (paper).
    pub activation_energy: f64,
    /// Universal gas constant `R0` of (2), J/(mol K). Default 8.31439 (paper).
    pub gas_constant_molar: f64,
    /// Solid specific heat `Cps` of (10), J/(kg K). Default 1717 (paper).
    pub cp_solid: f64,
    /// Gas specific heat `Cpg` of (10), J/(kg K). Default 1507 (paper).
    pub cp_gas: f64,
    /// Formation reference temperature `T^f` of (10), K, both phases. Default 298 (paper).
    pub t_formation: f64,
    /// Solid formation enthalpy `hs^f` of (10), J/kg. Default 1.4e6: the paper prints
    /// "1400" without a unit, read as 1400 kJ/kg (decision A2).
    pub h_formation_solid: f64,
    /// Gas formation enthalpy `hg^f` of (10), J/kg. Default 0 (paper).
    pub h_formation_gas: f64,
    /// Gas dynamic viscosity `μg` of (17), (18), Pa s. Default 2.406e-5 (paper).
    pub mu_gas: f64,
    /// Gas thermal conductivity `Kg` of (18), W/(m K). Default 5.652e-2 (paper).
    pub k_gas: f64,
    /// Particle (grain) diameter `dp` of (17), (18), m. Default 1e-4 (paper).
    pub particle_diameter: f64,
    /// Solid Young's modulus `Es`, Pa. Default 9.575e9 (paper: 9.575e3 MPa).
    pub youngs_modulus: f64,
    /// Solid Poisson ratio `ν`, dimensionless. Default 0.36 (paper).
    pub poisson_ratio: f64,
    /// Solid bulk viscosity `μ2` of (6), Pa s. Default 500 (paper: 5.0e-4 MPa s).
    pub bulk_viscosity: f64,
    /// Solid shear viscosity `μ` of (6), Pa s. Default 500 (paper: 5.0e-4 MPa s).
    pub shear_viscosity: f64,
    /// Solid EOS (11) constant `eosA` (density at zero pressure and `T0`), kg/m³.
    /// Default 1829.984 (paper).
    pub eos_a: f64,
    /// Solid EOS (11) pressure coefficient `eosB`, kg/(m³ Pa). Default 1.60526e-7
    /// (paper: 0.160526 kg/(m³ MPa); equals ρ0/B).
    pub eos_b: f64,
    /// Solid EOS (11) volumetric thermal expansion `βe`, 1/K. Default 1.47e-4 (paper).
    pub thermal_expansion: f64,
    /// Solid EOS (11) reference temperature `T0`, K. Default 300 (paper).
    pub t_reference: f64,
    /// Gas EOS (12) constant `Bg = 1/R_gas`, kg K/(m³ Pa) (= kg K/J). Default 2.9378e-3
    /// (paper: 2937.8 kg K/(m³ MPa); R_gas ≈ 340.4 J/(kg K)).
    pub eos_bg: f64,
    /// Pore radius `a` of the sub-grid burning model (16), m. Default 5e-5 (paper: 50 µm).
    pub pore_radius: f64,
    /// Solid thermal conductivity `Ks`, W/(m K); enters only through `Ds` of (13)–(16).
    /// Default 0.754: `Ds = Ks/(eosA·Cps) = 2.4e-7 m²/s`, the product `w·u_c` of the
    /// paper's 650 K figures (200 µm, 0.12 cm/s) (decision A6).
    pub k_solid: f64,
    /// Yield stress `Y` of the von Mises cap (23) on `|τ| = √(τ:τ)`, Pa. Not given by the
    /// paper; default 40e6, of the order of the room-temperature high-rate compressive
    /// flow stress measured for PBX 9501 (decision A5).
    pub yield_stress: f64,
    /// Dimensionless factor multiplying the drag coefficient `Kgs` of (17). Default 1
    /// (the printed law); other values are for sensitivity studies and reduced coupling.
    pub drag_scale: f64,
    /// Dimensionless factor multiplying the Nusselt number of (18) after its floor of 2.
    /// Default 1 (the printed law); other values are for sensitivity studies and reduced
    /// coupling.
    pub nusselt_scale: f64,
    /// Which temperature selects the regimes of (17) and (18). Default
    /// [`RegimeTemperature::Solid`] (decision A3).
    pub regime_temperature: RegimeTemperature,
    /// Which temperature normalises α and β in the φ correction (15). Default
    /// [`PhiNormalization::Solid`], as printed (decision A13).
    pub phi_normalization: PhiNormalization,
}

/// PBX 9501 with its product gas 4N2 + 4H2O + 4CO: the paper's constants
/// (docs/equations.md §7) in SI and the documented decisions A2, A3, A5, A6.
pub const PBX9501: Material = Material {
    arrhenius_z: 5.5788e12,
    activation_energy: 149_000.0,
    gas_constant_molar: 8.31439,
    cp_solid: 1.717e3,
    cp_gas: 1.507e3,
    t_formation: 298.0,
    h_formation_solid: 1.4e6,
    h_formation_gas: 0.0,
    mu_gas: 2.406e-5,
    k_gas: 5.652e-2,
    particle_diameter: 1e-4,
    youngs_modulus: 9.575e9,
    poisson_ratio: 0.36,
    bulk_viscosity: 500.0,
    shear_viscosity: 500.0,
    eos_a: 1829.984,
    eos_b: 1.60526e-7,
    thermal_expansion: 1.47e-4,
    t_reference: 300.0,
    eos_bg: 2.9378e-3,
    pore_radius: 5e-5,
    k_solid: 0.754,
    yield_stress: 40e6,
    drag_scale: 1.0,
    nusselt_scale: 1.0,
    regime_temperature: RegimeTemperature::Solid,
    phi_normalization: PhiNormalization::Solid,
};

impl Default for Material {
    /// [`PBX9501`].
    fn default() -> Self {
        PBX9501
    }
}

impl Material {
    /// PBX 9501, the same as [`Material::default`] and [`PBX9501`].
    pub const fn pbx9501() -> Self {
        PBX9501
    }

    /// Checks that every parameter lies in its physical range, so that the laws return
    /// finite values on the valid state domain.
    ///
    /// Strictly positive and finite: every field except `h_formation_solid`,
    /// `h_formation_gas` (finite, any sign) and `thermal_expansion`, `drag_scale`,
    /// `nusselt_scale`, `bulk_viscosity`, `shear_viscosity` (finite, ≥ 0).
    /// `poisson_ratio` must lie in (−1, 0.5) so that the bulk and shear moduli are
    /// positive.
    ///
    /// # Errors
    /// [`LawError::InvalidParameter`] naming the first offending field.
    pub fn validate(&self) -> Result<(), LawError> {
        let positive = [
            ("arrhenius_z", self.arrhenius_z),
            ("activation_energy", self.activation_energy),
            ("gas_constant_molar", self.gas_constant_molar),
            ("cp_solid", self.cp_solid),
            ("cp_gas", self.cp_gas),
            ("t_formation", self.t_formation),
            ("mu_gas", self.mu_gas),
            ("k_gas", self.k_gas),
            ("particle_diameter", self.particle_diameter),
            ("youngs_modulus", self.youngs_modulus),
            ("eos_a", self.eos_a),
            ("eos_b", self.eos_b),
            ("t_reference", self.t_reference),
            ("eos_bg", self.eos_bg),
            ("pore_radius", self.pore_radius),
            ("k_solid", self.k_solid),
            ("yield_stress", self.yield_stress),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(LawError::InvalidParameter {
                    field,
                    value,
                    expected: "a finite value > 0",
                });
            }
        }
        let non_negative = [
            ("thermal_expansion", self.thermal_expansion),
            ("drag_scale", self.drag_scale),
            ("nusselt_scale", self.nusselt_scale),
            ("bulk_viscosity", self.bulk_viscosity),
            ("shear_viscosity", self.shear_viscosity),
        ];
        for (field, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(LawError::InvalidParameter {
                    field,
                    value,
                    expected: "a finite value >= 0",
                });
            }
        }
        for (field, value) in [
            ("h_formation_solid", self.h_formation_solid),
            ("h_formation_gas", self.h_formation_gas),
        ] {
            if !value.is_finite() {
                return Err(LawError::InvalidParameter {
                    field,
                    value,
                    expected: "a finite value",
                });
            }
        }
        let nu = self.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(LawError::InvalidParameter {
                field: "poisson_ratio",
                value: nu,
                expected: "a value in (-1, 0.5)",
            });
        }
        Ok(())
    }

    /// Solid bulk modulus `B = Es / (3 (1 − 2ν))`, Pa (docs/equations.md §7). PBX 9501: 1.1399e10.
    #[inline]
    pub fn bulk_modulus(&self) -> f64 {
        self.youngs_modulus / (3.0 * (1.0 - 2.0 * self.poisson_ratio))
    }

    /// Solid shear modulus `G = Es / (2 (1 + ν))`, Pa (docs/equations.md §7). PBX 9501: 3.5202e9.
    #[inline]
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// The temperature that selects the regime of (17) and (18), K, given the solid and
    /// gas temperatures `ts`, `tg` (K), according to [`Material::regime_temperature`]
    /// (decision A3).
    #[inline]
    pub fn regime_temperature(&self, ts: f64, tg: f64) -> f64 {
        match self.regime_temperature {
            RegimeTemperature::Solid => ts,
            RegimeTemperature::Gas => tg,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid() {
        assert_eq!(PBX9501.validate(), Ok(()));
    }

    #[test]
    fn validate_names_the_bad_field() {
        let m = Material {
            mu_gas: -1.0,
            ..PBX9501
        };
        match m.validate() {
            Err(LawError::InvalidParameter { field, .. }) => assert_eq!(field, "mu_gas"),
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
        let m = Material {
            poisson_ratio: 0.5,
            ..PBX9501
        };
        assert!(m.validate().is_err());
        let m = Material {
            drag_scale: f64::NAN,
            ..PBX9501
        };
        assert!(m.validate().is_err());
    }

    #[test]
    fn ron_overrides_one_field_and_rejects_unknown() {
        let m: Material = ron::from_str("(k_solid: 0.5, regime_temperature: Gas)").unwrap();
        assert_eq!(m.k_solid, 0.5);
        assert_eq!(m.regime_temperature, RegimeTemperature::Gas);
        assert_eq!(
            Material {
                k_solid: PBX9501.k_solid,
                regime_temperature: RegimeTemperature::Solid,
                ..m
            },
            PBX9501
        );
        assert!(ron::from_str::<Material>("(k_solids: 0.5)").is_err());
        let empty: Material = ron::from_str("()").unwrap();
        assert_eq!(empty, PBX9501);
    }

    #[test]
    fn json_round_trip() {
        let s = serde_json::to_string(&PBX9501).unwrap();
        let back: Material = serde_json::from_str(&s).unwrap();
        assert_eq!(back, PBX9501);
    }

    #[test]
    fn regime_temperature_selects() {
        assert_eq!(PBX9501.regime_temperature(400.0, 900.0), 400.0);
        let g = Material {
            regime_temperature: RegimeTemperature::Gas,
            ..PBX9501
        };
        assert_eq!(g.regime_temperature(400.0, 900.0), 900.0);
    }
}
