//! Every law at one state: [`Material::evaluate`] returns an [`Evaluation`] (serde
//! `Serialize`; the JSON of `ignis laws --json`). For users inspecting the closures and for
//! tests; the solver calls the individual laws instead.

use serde::{Deserialize, Serialize};

use crate::drag::DragRegime;
use crate::heat::NusseltRegime;
use crate::{exchange, LawError, Material};

/// A local two-phase state at which to evaluate the laws (SI).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct State {
    /// Solid temperature `Ts`, K. Default 300.
    pub t_solid: f64,
    /// Gas temperature `Tg`, K. Default 300.
    pub t_gas: f64,
    /// Gas volume fraction θg, in (0, 1). Default 0.02.
    pub theta_g: f64,
    /// Slip velocity `ug − us`, m/s (its magnitude enters the laws). Default 0.
    pub slip: f64,
    /// Pressure `p` (shared by both phases), Pa. Default 50.33e6.
    pub pressure: f64,
}

impl Default for State {
    /// The initial state of the paper's experiments: 300 K, θg = 0.02, at rest, 50.33 MPa.
    fn default() -> Self {
        Self {
            t_solid: 300.0,
            t_gas: 300.0,
            theta_g: 0.02,
            slip: 0.0,
            pressure: 50.33e6,
        }
    }
}

impl State {
    /// Checks that the state is in the domain of the laws: finite temperatures and
    /// pressure > 0, θg in the open interval (0, 1), finite slip.
    ///
    /// # Errors
    /// [`LawError::InvalidState`] naming the first offending field.
    pub fn validate(&self) -> Result<(), LawError> {
        for (field, value) in [
            ("t_solid", self.t_solid),
            ("t_gas", self.t_gas),
            ("pressure", self.pressure),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(LawError::InvalidState {
                    field,
                    value,
                    expected: "a finite value > 0",
                });
            }
        }
        if !(self.theta_g > 0.0 && self.theta_g < 1.0) {
            return Err(LawError::InvalidState {
                field: "theta_g",
                value: self.theta_g,
                expected: "a value in the open interval (0, 1)",
            });
        }
        if !self.slip.is_finite() {
            return Err(LawError::InvalidState {
                field: "slip",
                value: self.slip,
                expected: "a finite value",
            });
        }
        Ok(())
    }
}

/// Every law of the model evaluated at one [`State`] (SI units; field names are the JSON
/// keys of `ignis laws --json`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// Input: solid temperature, K.
    pub t_solid: f64,
    /// Input: gas temperature, K.
    pub t_gas: f64,
    /// Input: gas volume fraction.
    pub theta_g: f64,
    /// Input: slip velocity `ug − us`, m/s.
    pub slip: f64,
    /// Input: pressure, Pa.
    pub pressure: f64,
    /// Temperature that selected the regimes of (17), (18) (decision A3), K.
    pub regime_temperature: f64,
    /// Solid density (11), kg/m³.
    pub rho_s: f64,
    /// Gas density (12), kg/m³.
    pub rho_g: f64,
    /// `∂ρs/∂p` (11), kg/(m³ Pa).
    pub drho_s_dp: f64,
    /// `∂ρs/∂T` (11), kg/(m³ K).
    pub drho_s_dt: f64,
    /// `∂ρg/∂p` (12), kg/(m³ Pa).
    pub drho_g_dp: f64,
    /// `∂ρg/∂T` (12), kg/(m³ K).
    pub drho_g_dt: f64,
    /// Solid bulk modulus B, Pa.
    pub bulk_modulus: f64,
    /// Solid shear modulus G, Pa.
    pub shear_modulus: f64,
    /// Solid longitudinal elastic wave speed `√((B + 4G/3)/ρs)`, m/s.
    pub elastic_wave_speed: f64,
    /// Solid specific enthalpy (10), J/kg.
    pub h_s: f64,
    /// Gas specific enthalpy (10), J/kg.
    pub h_g: f64,
    /// Drag Reynolds number `θg ρg |slip| dp / μg` of (17).
    pub re_p: f64,
    /// Nusselt Reynolds number `ρg |slip| dp / μg` of (18).
    pub re_p_nusselt: f64,
    /// Regime of (17).
    pub drag_regime: DragRegime,
    /// Drag coefficient (17), kg m⁻³ s⁻¹.
    pub k_gs: f64,
    /// Regime of (18).
    pub nusselt_regime: NusseltRegime,
    /// Nusselt number (18).
    pub nusselt: f64,
    /// Heat-exchange coefficient (18), W m⁻³ K⁻¹.
    pub k_e: f64,
    /// Heat gained by the solid, `Ke θs θg (Tg − Ts)`, W/m³ (the gas loses it, A12).
    pub heat_exchange_to_solid: f64,
    /// Arrhenius rate (2) at the solid temperature, `R_A(Ts)`, 1/s.
    pub arrhenius_rate: f64,
    /// Arrhenius rate (2) at the gas temperature, `R_A(Tg)`, 1/s.
    pub arrhenius_rate_gas: f64,
    /// Solid thermal diffusivity `Ds` (A6), m²/s.
    pub thermal_diffusivity: f64,
    /// Uncorrected combustion wave speed (13) at the gas temperature, `√(Ds R_A(Tg))`, m/s.
    pub combustion_wave_speed: f64,
    /// Combustion front thickness (14) at the gas temperature, `Ds/√(Ds R_A(Tg))`, m.
    pub front_thickness: f64,
    /// Composition correction φ (15).
    pub phi: f64,
    /// Corrected wave speed `u_c = φ √(Ds R_A(Tg))` (15), m/s.
    pub wave_speed_gas: f64,
    /// Corrected wave speed `u_s = φ √(Ds R_A(Ts))` (16), m/s.
    pub wave_speed_solid: f64,
    /// Sub-grid pore-burning term of (16) with A7, 1/s.
    pub subgrid_rate: f64,
    /// Effective reaction rate (16), 1/s.
    pub reaction_rate: f64,
    /// Mass transfer `ṁ = θs ρs R` (1), kg m⁻³ s⁻¹.
    pub mass_transfer_rate: f64,
}

impl Material {
    /// Evaluates every law at `state`. No validation: call [`State::validate`] first for
    /// untrusted input (outside the domain the results may be infinite or NaN).
    pub fn evaluate(&self, state: &State) -> Evaluation {
        let State {
            t_solid: ts,
            t_gas: tg,
            theta_g,
            slip,
            pressure: p,
        } = *state;
        let theta_s = 1.0 - theta_g;
        let t_sel = self.regime_temperature(ts, tg);
        let rho_s = self.solid_density(p, ts);
        let rho_g = self.gas_density(p, tg);
        let k_e = self.heat_exchange_coefficient(t_sel, theta_g, rho_g, slip);
        let rates = self.reaction_rates(ts, tg, theta_g);
        Evaluation {
            t_solid: ts,
            t_gas: tg,
            theta_g,
            slip,
            pressure: p,
            regime_temperature: t_sel,
            rho_s,
            rho_g,
            drho_s_dp: self.solid_density_dp(ts),
            drho_s_dt: self.solid_density_dt(p, ts),
            drho_g_dp: self.gas_density_dp(tg),
            drho_g_dt: self.gas_density_dt(p, tg),
            bulk_modulus: self.bulk_modulus(),
            shear_modulus: self.shear_modulus(),
            elastic_wave_speed: self.solid_longitudinal_wave_speed(rho_s),
            h_s: self.solid_enthalpy(ts),
            h_g: self.gas_enthalpy(tg),
            re_p: self.particle_reynolds(theta_g, rho_g, slip),
            re_p_nusselt: self.nusselt_reynolds(rho_g, slip),
            drag_regime: self.drag_regime(t_sel, theta_g),
            k_gs: self.drag_coefficient(t_sel, theta_g, rho_g, slip),
            nusselt_regime: self.nusselt_regime(t_sel),
            nusselt: self.nusselt(t_sel, rho_g, slip),
            k_e,
            heat_exchange_to_solid: exchange::heat_exchange(k_e, theta_s, theta_g, ts, tg).to_solid,
            arrhenius_rate: rates.arrhenius,
            arrhenius_rate_gas: self.arrhenius_rate(tg),
            thermal_diffusivity: self.thermal_diffusivity(),
            combustion_wave_speed: self.combustion_wave_speed(tg),
            front_thickness: self.front_thickness(tg),
            phi: rates.phi,
            wave_speed_gas: rates.wave_speed_gas,
            wave_speed_solid: rates.wave_speed_solid,
            subgrid_rate: rates.subgrid,
            reaction_rate: rates.total,
            mass_transfer_rate: exchange::mass_transfer_rate(theta_s, rho_s, rates.total),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PBX9501;

    #[test]
    fn default_state_is_valid_and_bad_ones_are_named() {
        assert_eq!(State::default().validate(), Ok(()));
        let bad = [
            State {
                t_solid: -1.0,
                ..State::default()
            },
            State {
                t_gas: 0.0,
                ..State::default()
            },
            State {
                theta_g: 1.0,
                ..State::default()
            },
            State {
                theta_g: f64::NAN,
                ..State::default()
            },
            State {
                pressure: f64::INFINITY,
                ..State::default()
            },
            State {
                slip: f64::NAN,
                ..State::default()
            },
        ];
        let fields = ["t_solid", "t_gas", "theta_g", "theta_g", "pressure", "slip"];
        for (s, f) in bad.iter().zip(fields) {
            match s.validate() {
                Err(LawError::InvalidState { field, .. }) => assert_eq!(field, f),
                other => panic!("{s:?}: expected InvalidState, got {other:?}"),
            }
        }
    }

    #[test]
    fn evaluation_serializes_with_the_documented_keys() {
        let e = PBX9501.evaluate(&State::default());
        let v = serde_json::to_value(e).unwrap();
        for key in [
            "k_gs",
            "nusselt",
            "k_e",
            "arrhenius_rate",
            "reaction_rate",
            "phi",
            "wave_speed_gas",
            "wave_speed_solid",
            "front_thickness",
            "thermal_diffusivity",
            "rho_s",
            "rho_g",
            "re_p",
        ] {
            assert!(v[key].is_number(), "{key} missing or not a number");
        }
        assert_eq!(v["drag_regime"], "softening");
        assert_eq!(v["nusselt_regime"], "decay");
    }
}
