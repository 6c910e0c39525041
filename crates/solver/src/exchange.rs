//! Cell-local implicit heat exchange and reaction (docs/exchange.md; stage 2 of the step in
//! docs/numerics.md): one cell, one call per time step, no flow, pressure held fixed.
//!
//! Owns: the stiff interphase heat exchange `Ke θs θg V (Tg − Ts)` (gained by the solid,
//! lost by the gas, decision A12), the burn `ṁ = R Ms` with the new gas carrying the
//! solid's specific enthalpy `hs` (A12: the formation enthalpy `hs^f` becomes sensible
//! heat of the gas), optional volumetric heat sources (A8), and adaptive sub-stepping
//! where the reaction runs away. It does not own the laws: `Ke` and `R` come through the
//! [`ExchangeLaws`] trait ([`ModelLaws`] calls ignis-laws), enthalpy and the solid EOS
//! come from [`Material`]. It does not own `Dp/Dt` work, transport or the pressure solve;
//! the coupled step re-solves the pressure afterwards.
//!
//! The scheme (derivation, conservation, no-overshoot and positivity arguments) is
//! written up in `docs/exchange.md`. In short, per sub-step `h` with coefficients frozen
//! at a predictor–corrector mid state:
//! - `Ms' = Ms e^{−R h}`, `dm = Ms (1 − e^{−R h})` (positive, `dm ≤ Ms` in floating point);
//! - the mixture temperature `T̄ = (Cs Ts + Cg Tg)/(Cs + Cg)`, `Cs = Ms' Cps`, `Cg = Mg' Cpg`,
//!   gains the reaction heat `dm (hs(Ts) − hg(Tg))` and the sources;
//! - the difference `D = Tg − Ts` follows the exact solution of `dD/dt = −λ D + σ`;
//! - the new temperatures are `T̄' ∓ (C_other/C) D'`.
//!
//! Total enthalpy `Ms hs + Mg hg` changes only by the sources (to round-off), and with
//! exchange alone `D' = D e^{−λ h}` keeps its sign, for any `Ke ≥ 0` and any `h`.
//! Nothing here allocates.

use crate::params::ReactionModel;
use ignis_laws::Material;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The local state handed to [`ExchangeLaws`] when the integrator needs `Ke` or `R`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalState {
    /// Gas pressure, Pa (held fixed over the call).
    pub pressure: f64,
    /// Solid temperature `Ts`, K.
    pub solid_temperature: f64,
    /// Gas temperature `Tg`, K.
    pub gas_temperature: f64,
    /// Solid volume fraction θs, in [0, 1].
    pub theta_s: f64,
    /// Gas volume fraction θg, in [0, 1].
    pub theta_g: f64,
}

/// The two coupling laws the integrator needs: `Ke` of (18) and the effective rate `R`
/// of (16). [`ModelLaws`] is the paper's model; [`ConstantLaws`] and [`FnLaws`] are for
/// verification problems and sensitivity studies.
pub trait ExchangeLaws {
    /// Heat-exchange coefficient `Ke`, W m⁻³ K⁻¹ (finite, ≥ 0). Only called with
    /// `theta_s > 0` and `theta_g > 0`; the exchanged power is `Ke θs θg V (Tg − Ts)`.
    fn heat_exchange_coefficient(&self, state: &LocalState) -> f64;
    /// Effective reaction rate `R`, 1/s (finite, ≥ 0): `ṁ = R Ms`. Only called while
    /// solid is present.
    fn reaction_rate(&self, state: &LocalState) -> f64;
}

/// The closures from ignis-laws, the one implementation the coupled step and the property
/// tests use: `Ke` from the Nusselt law (18) with the regime temperature of decision A3,
/// `ρg` from the gas EOS (12) at the fixed pressure and the cell's coupling factor (or 0
/// without heat exchange), and `R` from the law [`ReactionModel`] chooses (the paper's
/// pore-burning law (16) with decision A7 by default, θg kept below 1 − 1e-12).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelLaws<'a> {
    /// Material parameters (the laws' constants).
    pub material: &'a Material,
    /// Slip speed `|ug − us|`, m/s, held fixed over the call (enters `Re'` of (18)).
    pub slip: f64,
    /// Factor on `Ke` (reduced-coupling layers; 1 elsewhere).
    pub coupling: f64,
    /// The reaction rate law.
    pub reaction: ReactionModel,
    /// Whether the phases exchange heat at all.
    pub heat_exchange: bool,
}

impl<'a> ModelLaws<'a> {
    /// The paper's laws at slip `slip`: full coupling, pore burning, heat exchange on.
    pub fn paper(material: &'a Material, slip: f64) -> Self {
        Self {
            material,
            slip,
            coupling: 1.0,
            reaction: ReactionModel::PoreBurning,
            heat_exchange: true,
        }
    }
}

impl ExchangeLaws for ModelLaws<'_> {
    #[inline]
    fn heat_exchange_coefficient(&self, s: &LocalState) -> f64 {
        if !self.heat_exchange {
            return 0.0;
        }
        let m = self.material;
        let t_select = m.regime_temperature(s.solid_temperature, s.gas_temperature);
        let rho_g = m.gas_density(s.pressure, s.gas_temperature);
        self.coupling * m.heat_exchange_coefficient(t_select, s.theta_g, rho_g, self.slip)
    }

    #[inline]
    fn reaction_rate(&self, s: &LocalState) -> f64 {
        match self.reaction {
            ReactionModel::PoreBurning => {
                let tg = s.theta_g.clamp(0.0, 1.0 - 1e-12);
                self.material
                    .reaction_rate(s.solid_temperature, s.gas_temperature, tg)
            }
            ReactionModel::ArrheniusOnly => self.material.arrhenius_rate(s.solid_temperature),
            ReactionModel::Constant(r) => r,
            ReactionModel::Inert => 0.0,
        }
    }
}

/// Constant `Ke` and `R` (verification problems: linear temperature relaxation, burn at a
/// prescribed rate).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantLaws {
    /// Heat-exchange coefficient `Ke`, W m⁻³ K⁻¹.
    pub ke: f64,
    /// Reaction rate `R`, 1/s.
    pub rate: f64,
}

impl ExchangeLaws for ConstantLaws {
    #[inline]
    fn heat_exchange_coefficient(&self, _: &LocalState) -> f64 {
        self.ke
    }

    #[inline]
    fn reaction_rate(&self, _: &LocalState) -> f64 {
        self.rate
    }
}

/// `Ke` and `R` given as closures of the [`LocalState`] (e.g. a constant `Ke` with the
/// Arrhenius rate alone, for the 0-D thermal explosion).
#[derive(Clone, Copy, Debug)]
pub struct FnLaws<K, R> {
    /// `Ke(state)`, W m⁻³ K⁻¹.
    pub ke: K,
    /// `R(state)`, 1/s.
    pub rate: R,
}

impl<K, R> ExchangeLaws for FnLaws<K, R>
where
    K: Fn(&LocalState) -> f64,
    R: Fn(&LocalState) -> f64,
{
    #[inline]
    fn heat_exchange_coefficient(&self, s: &LocalState) -> f64 {
        (self.ke)(s)
    }

    #[inline]
    fn reaction_rate(&self, s: &LocalState) -> f64 {
        (self.rate)(s)
    }
}

/// Sub-stepping controls of [`integrate_cell`]. Deserialised from a case file with
/// `deny_unknown_fields`; every field has the documented default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExchangeParams {
    /// Largest change of `Ts` or of `Tg` in one sub-step, as a fraction of `R0 T²/E`
    /// (`T` the smaller of the phase's start and end temperatures): `R_A` then changes by
    /// at most a factor `e^{fraction}` per sub-step. Dimensionless, > 0. Default 0.1.
    pub max_temperature_change: f64,
    /// Largest burnt mass in one sub-step, as a fraction of the solid mass at the start
    /// of the call (so that burning out takes a bounded number of sub-steps).
    /// Dimensionless, in (0, 1]. Default 0.05.
    pub max_burn_fraction: f64,
    /// Below this burnt fraction `R h` per sub-step the reaction is negligible (its heat
    /// is below `1e-6 hs^f / Cp ≈ 1e-3 K`) and the temperature limit is not applied, so
    /// that stiff exchange alone never forces sub-steps. Dimensionless, ≥ 0. Default 1e-6.
    pub reaction_activity_threshold: f64,
    /// Largest number of sub-step attempts (accepted and rejected) per call; beyond it
    /// [`ExchangeError::TooManySubsteps`] is returned. Default 4000.
    pub max_substeps: u32,
    /// A burning solid whose mass would fall below this fraction of the cell's mass
    /// `Ms + Mg` burns completely in that sub-step (floor of the vanishing phase: the
    /// pore-burning term (16) diverges as θs → 0). Dimensionless, in [0, 1). Default 1e-12.
    pub vanishing_solid_fraction: f64,
    /// If the predictor changes each temperature by less than this fraction of
    /// `R0 T²/E` and burns less than this fraction of the solid, its result is accepted
    /// without the mid-state corrector (the coefficients then change by ≈ this fraction
    /// over the sub-step): the cheap path of quiet cells, two law evaluations instead of
    /// four. 0 always corrects. Dimensionless, ≥ 0. Default 1e-3.
    pub corrector_threshold: f64,
}

impl Default for ExchangeParams {
    fn default() -> Self {
        Self {
            max_temperature_change: 0.1,
            max_burn_fraction: 0.05,
            reaction_activity_threshold: 1e-6,
            max_substeps: 4000,
            vanishing_solid_fraction: 1e-12,
            corrector_threshold: 1e-3,
        }
    }
}

impl ExchangeParams {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`ExchangeError::InvalidParameter`] naming the first offending field.
    pub fn validate(&self) -> Result<(), ExchangeError> {
        // Fast path (one call per cell and step): the same conditions as below.
        if self.max_temperature_change > 0.0
            && self.max_temperature_change.is_finite()
            && self.max_burn_fraction > 0.0
            && self.max_burn_fraction <= 1.0
            && self.reaction_activity_threshold >= 0.0
            && self.reaction_activity_threshold.is_finite()
            && self.max_substeps >= 1
            && (0.0..1.0).contains(&self.vanishing_solid_fraction)
            && self.corrector_threshold >= 0.0
            && self.corrector_threshold.is_finite()
        {
            return Ok(());
        }
        let checks = [
            (
                "max_temperature_change",
                self.max_temperature_change,
                self.max_temperature_change > 0.0 && self.max_temperature_change.is_finite(),
                "a finite value > 0",
            ),
            (
                "max_burn_fraction",
                self.max_burn_fraction,
                self.max_burn_fraction > 0.0 && self.max_burn_fraction <= 1.0,
                "a value in (0, 1]",
            ),
            (
                "reaction_activity_threshold",
                self.reaction_activity_threshold,
                self.reaction_activity_threshold >= 0.0
                    && self.reaction_activity_threshold.is_finite(),
                "a finite value >= 0",
            ),
            (
                "max_substeps",
                f64::from(self.max_substeps),
                self.max_substeps >= 1,
                "an integer >= 1",
            ),
            (
                "vanishing_solid_fraction",
                self.vanishing_solid_fraction,
                (0.0..1.0).contains(&self.vanishing_solid_fraction),
                "a value in [0, 1)",
            ),
            (
                "corrector_threshold",
                self.corrector_threshold,
                self.corrector_threshold >= 0.0 && self.corrector_threshold.is_finite(),
                "a finite value >= 0",
            ),
        ];
        for (field, value, ok, expected) in checks {
            if !ok {
                return Err(ExchangeError::InvalidParameter {
                    field,
                    value,
                    expected,
                });
            }
        }
        Ok(())
    }
}

/// One cell at the start of the exchange sub-step (per unit depth of the 2-D domain).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExchangeInput {
    /// Cell volume `V` per unit depth, m³/m (= m², > 0).
    pub volume: f64,
    /// Gas pressure, Pa (> 0), held fixed over the call.
    pub pressure: f64,
    /// Solid mass `Ms` per unit depth, kg/m (≥ 0).
    pub solid_mass: f64,
    /// Gas mass `Mg` per unit depth, kg/m (≥ 0; `Ms + Mg > 0`).
    pub gas_mass: f64,
    /// Solid temperature `Ts`, K (> 0).
    pub solid_temperature: f64,
    /// Gas temperature `Tg`, K (> 0).
    pub gas_temperature: f64,
    /// Solid volume fraction θs at the start, in [0, 1].
    pub theta_s: f64,
    /// Gas volume fraction θg at the start, in [0, 1].
    pub theta_g: f64,
    /// Volumetric heat source on the solid phase `q_s` (A8), W per m³ of cell; the solid
    /// gains `q_s V`. A source on a vanished phase heats the other phase.
    pub solid_heating: f64,
    /// Volumetric heat source on the gas phase `q_g` (A8), W per m³ of cell.
    pub gas_heating: f64,
}

/// The cell after [`integrate_cell`], with its energy bookkeeping (per unit depth).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExchangeOutcome {
    /// New solid temperature, K (equal to the gas temperature once the solid is gone).
    pub solid_temperature: f64,
    /// New gas temperature, K.
    pub gas_temperature: f64,
    /// New solid mass, kg/m (≥ 0).
    pub solid_mass: f64,
    /// New gas mass, kg/m; `solid_mass + gas_mass` equals the input sum to round-off.
    pub gas_mass: f64,
    /// Estimate of θs at the end: the solid volume at the fixed pressure, `θs0 (Ms/Ms0)
    /// ρs(p, Ts0)/ρs(p, Ts)` (the coupled step re-solves the pressure).
    pub theta_s: f64,
    /// Estimate of θg at the end: `θg0 + θs0 − θs` (total volume fixed).
    pub theta_g: f64,
    /// Mass burnt (solid → gas), kg/m.
    pub burnt_mass: f64,
    /// Heat exchanged, gained by the solid and lost by the gas, J/m.
    pub heat_to_solid: f64,
    /// Enthalpy carried from solid to gas by the burnt mass, `Σ dm hs(Ts)`, J/m.
    pub enthalpy_carried: f64,
    /// Energy added by the heat sources, `(q_s + q_g) V Δt`, J/m.
    pub source_energy: f64,
    /// Total enthalpy `Ms hs(Ts) + Mg hg(Tg)` at the start, J/m.
    pub enthalpy_initial: f64,
    /// Total enthalpy at the end, J/m.
    pub enthalpy_final: f64,
    /// Accepted sub-steps.
    pub substeps: u32,
    /// Rejected sub-step attempts.
    pub rejected_substeps: u32,
    /// Reaction rate `R` of the last accepted sub-step (mid state), 1/s.
    pub reaction_rate: f64,
    /// The largest sub-step the limits would allow from the end state, s (`+∞` when no
    /// limit is active); a hint for the time-step control.
    pub dt_bound: f64,
}

impl ExchangeOutcome {
    /// `enthalpy_final − enthalpy_initial − source_energy`, J/m: zero to round-off.
    pub fn energy_imbalance(&self) -> f64 {
        self.enthalpy_final - self.enthalpy_initial - self.source_energy
    }
}

/// Failures of [`integrate_cell`]; the coupled step can retry with a smaller Δt.
#[derive(Clone, Copy, Debug, PartialEq, Error)]
pub enum ExchangeError {
    /// An [`ExchangeParams`] field is out of range.
    #[error("exchange parameter `{field}` = {value} is invalid: expected {expected}")]
    InvalidParameter {
        /// Field name, as in a case file.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What would be valid.
        expected: &'static str,
    },
    /// An [`ExchangeInput`] field (or Δt) is out of range.
    #[error("exchange input `{field}` = {value} is invalid: expected {expected}")]
    InvalidInput {
        /// Field name.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What would be valid.
        expected: &'static str,
    },
    /// A law returned a negative or non-finite value.
    #[error("law `{law}` returned {value} at Ts = {ts} K, Tg = {tg} K, θg = {theta_g} (expected a finite value >= 0)")]
    InvalidLaw {
        /// `"heat_exchange_coefficient"` or `"reaction_rate"`.
        law: &'static str,
        /// The offending value.
        value: f64,
        /// Solid temperature, K.
        ts: f64,
        /// Gas temperature, K.
        tg: f64,
        /// Gas volume fraction.
        theta_g: f64,
    },
    /// The sub-step limits needed more than [`ExchangeParams::max_substeps`] attempts.
    #[error("exchange sub-stepping gave up after {attempts} attempts at t = {reached:e} s of Δt = {dt:e} s (Ts = {ts} K, Tg = {tg} K, Ms = {ms:e} kg/m): reduce Δt or raise max_substeps")]
    TooManySubsteps {
        /// Attempts made.
        attempts: u32,
        /// Time reached within the call, s.
        reached: f64,
        /// The requested Δt, s.
        dt: f64,
        /// Solid temperature reached, K.
        ts: f64,
        /// Gas temperature reached, K.
        tg: f64,
        /// Solid mass reached, kg/m.
        ms: f64,
    },
}

/// The state evolved by the sub-steps.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Sub {
    ms: f64,
    mg: f64,
    ts: f64,
    tg: f64,
}

/// Call-constant data.
#[derive(Clone, Copy, Debug)]
struct Frame {
    pressure: f64,
    volume: f64,
    ms0: f64,
    theta_s0: f64,
    theta_g0: f64,
    rho_s0: f64,
    /// Source powers `q V`, W/m.
    power_s: f64,
    power_g: f64,
    /// Solid mass below which a burning solid burns out, kg/m.
    vanishing_mass: f64,
}

/// Coefficients frozen over a sub-step.
#[derive(Clone, Copy, Debug)]
struct Coefficients {
    /// `Ke θs θg V`, W/(m K).
    k: f64,
    /// `R`, 1/s.
    rate: f64,
}

/// The result of one sub-step with frozen coefficients.
#[derive(Clone, Copy, Debug)]
struct Trial {
    end: Sub,
    burnt: f64,
    heat_to_solid: f64,
    carried: f64,
}

impl Frame {
    /// θs, θg at solid mass `ms` and temperature `ts`: the solid volume at the fixed
    /// pressure scaled from the start, the gas takes the rest of the start volume.
    #[inline]
    fn volume_fractions(&self, material: &Material, ms: f64, ts: f64) -> (f64, f64) {
        if self.ms0 <= 0.0 || ms <= 0.0 {
            return (0.0, (self.theta_g0 + self.theta_s0).clamp(0.0, 1.0));
        }
        let ts_frac = self.theta_s0
            * (ms / self.ms0)
            * (self.rho_s0 / material.solid_density(self.pressure, ts));
        let theta_s = ts_frac.clamp(0.0, 1.0);
        let theta_g = (self.theta_g0 + self.theta_s0 - theta_s).clamp(0.0, 1.0);
        (theta_s, theta_g)
    }
}

/// `(1 − e^{−x})/x` for `x ≥ 0`, accurate near 0.
#[inline]
fn phi1(x: f64) -> f64 {
    if x < 1e-8 {
        1.0 - 0.5 * x
    } else {
        -(-x).exp_m1() / x
    }
}

#[inline]
fn coefficients<L: ExchangeLaws + ?Sized>(
    material: &Material,
    laws: &L,
    frame: &Frame,
    s: &Sub,
) -> Result<Coefficients, ExchangeError> {
    let (theta_s, theta_g) = frame.volume_fractions(material, s.ms, s.ts);
    let local = LocalState {
        pressure: frame.pressure,
        solid_temperature: s.ts,
        gas_temperature: s.tg,
        theta_s,
        theta_g,
    };
    let bad = |law, value| ExchangeError::InvalidLaw {
        law,
        value,
        ts: s.ts,
        tg: s.tg,
        theta_g,
    };
    let k = if theta_s > 0.0 && theta_g > 0.0 && s.mg > 0.0 && s.ms > 0.0 {
        let ke = laws.heat_exchange_coefficient(&local);
        if !(ke.is_finite() && ke >= 0.0) {
            return Err(bad("heat_exchange_coefficient", ke));
        }
        ke * theta_s * theta_g * frame.volume
    } else {
        0.0
    };
    let rate = if s.ms > 0.0 {
        let r = laws.reaction_rate(&local);
        if !(r.is_finite() && r >= 0.0) {
            return Err(bad("reaction_rate", r));
        }
        r
    } else {
        0.0
    };
    Ok(Coefficients { k, rate })
}

/// One sub-step of length `h` from `s` with frozen coefficients `c`: exact burn, exact
/// relaxation of the temperature difference with the reaction heat and sources as
/// constant forcing, mixture temperature from energy conservation.
#[inline]
fn advance(material: &Material, frame: &Frame, s: &Sub, c: Coefficients, h: f64) -> Trial {
    let burnt = if c.rate > 0.0 {
        let b = s.ms * -(-c.rate * h).exp_m1();
        if s.ms - b < frame.vanishing_mass {
            s.ms
        } else {
            b
        }
    } else {
        0.0
    };
    // -expm1(-x) <= 1, so fl(ms * it) <= ms: ms1 >= 0.
    let ms1 = s.ms - burnt;
    let mg1 = s.mg + burnt;
    let cs = ms1 * material.cp_solid;
    let cg = mg1 * material.cp_gas;
    let es = frame.power_s * h;
    let eg = frame.power_g * h;
    // The burnt mass leaves the solid with the solid's specific enthalpy (A12).
    let carried = burnt * material.solid_enthalpy(s.ts);
    // What the new gas adds to the gas's sensible heat: dm (hs(Ts) − hg(Tg)).
    let release = carried - burnt * material.gas_enthalpy(s.tg);
    let (ts1, tg1, heat_to_solid) = if cs == 0.0 {
        // No solid left: all heat goes to the gas; Ts follows Tg.
        let tg1 = s.tg + (release + es + eg) / cg;
        (tg1, tg1, -es)
    } else if cg == 0.0 {
        // No gas and no burn: sources heat the solid.
        let ts1 = s.ts + (es + eg) / cs;
        (ts1, ts1, eg)
    } else {
        let ctot = cs + cg;
        let tbar0 = (cs * s.ts + cg * s.tg) / ctot;
        let tbar1 = tbar0 + (release + es + eg) / ctot;
        let d0 = s.tg - s.ts;
        // σ h = (eg + release)/cg − es/cs, written as num/(cs cg).
        let sigma_num = (eg + release) * cs - es * cg;
        let lambda_h = c.k * h * (1.0 / cs + 1.0 / cg);
        // 1 − e^{−λh}
        let relaxed = -(-lambda_h).exp_m1();
        // Forcing part of D' and (cs cg/c)·(d0 − D') without cancellation.
        let (forced, exchanged) = if lambda_h > 1.0 {
            let forced = sigma_num / (c.k * h * ctot) * relaxed;
            (forced, cs * cg / ctot * (d0 * relaxed - forced))
        } else {
            let p1 = phi1(lambda_h);
            let forced = sigma_num / (cs * cg) * p1;
            (
                forced,
                cs * cg / ctot * d0 * relaxed - sigma_num / ctot * p1,
            )
        };
        let d1 = d0 * (-lambda_h).exp() + forced;
        // Same-signed offsets from one mean: Tg' − Ts' has the sign of D' (or is 0).
        (
            tbar1 - (cg / ctot) * d1,
            tbar1 + (cs / ctot) * d1,
            exchanged + sigma_num / ctot,
        )
    };
    Trial {
        end: Sub {
            ms: ms1,
            mg: mg1,
            ts: ts1,
            tg: tg1,
        },
        burnt,
        heat_to_solid,
        carried,
    }
}

#[inline]
fn total_enthalpy(material: &Material, s: &Sub) -> f64 {
    let hs = if s.ms > 0.0 {
        s.ms * material.solid_enthalpy(s.ts)
    } else {
        0.0
    };
    let hg = if s.mg > 0.0 {
        s.mg * material.gas_enthalpy(s.tg)
    } else {
        0.0
    };
    hs + hg
}

fn validate_input(input: &ExchangeInput, dt: f64) -> Result<(), ExchangeError> {
    let fin = |v: f64| v.is_finite();
    // Fast path (one call per cell and step): the same conditions as the table below.
    if fin(input.volume)
        && input.volume > 0.0
        && fin(input.pressure)
        && input.pressure > 0.0
        && fin(input.solid_mass)
        && input.solid_mass >= 0.0
        && fin(input.gas_mass)
        && input.gas_mass >= 0.0
        && input.solid_mass + input.gas_mass > 0.0
        && fin(input.solid_temperature)
        && input.solid_temperature > 0.0
        && fin(input.gas_temperature)
        && input.gas_temperature > 0.0
        && (0.0..=1.0).contains(&input.theta_s)
        && (0.0..=1.0).contains(&input.theta_g)
        && fin(input.solid_heating)
        && fin(input.gas_heating)
        && fin(dt)
        && dt >= 0.0
    {
        return Ok(());
    }
    let checks = [
        (
            "volume",
            input.volume,
            fin(input.volume) && input.volume > 0.0,
            "a finite value > 0",
        ),
        (
            "pressure",
            input.pressure,
            fin(input.pressure) && input.pressure > 0.0,
            "a finite value > 0",
        ),
        (
            "solid_mass",
            input.solid_mass,
            fin(input.solid_mass) && input.solid_mass >= 0.0,
            "a finite value >= 0",
        ),
        (
            "gas_mass",
            input.gas_mass,
            fin(input.gas_mass) && input.gas_mass >= 0.0,
            "a finite value >= 0",
        ),
        (
            "solid_mass + gas_mass",
            input.solid_mass + input.gas_mass,
            input.solid_mass + input.gas_mass > 0.0,
            "a value > 0 (an empty cell has nothing to integrate)",
        ),
        (
            "solid_temperature",
            input.solid_temperature,
            fin(input.solid_temperature) && input.solid_temperature > 0.0,
            "a finite value > 0",
        ),
        (
            "gas_temperature",
            input.gas_temperature,
            fin(input.gas_temperature) && input.gas_temperature > 0.0,
            "a finite value > 0",
        ),
        (
            "theta_s",
            input.theta_s,
            (0.0..=1.0).contains(&input.theta_s),
            "a value in [0, 1]",
        ),
        (
            "theta_g",
            input.theta_g,
            (0.0..=1.0).contains(&input.theta_g),
            "a value in [0, 1]",
        ),
        (
            "solid_heating",
            input.solid_heating,
            fin(input.solid_heating),
            "a finite value",
        ),
        (
            "gas_heating",
            input.gas_heating,
            fin(input.gas_heating),
            "a finite value",
        ),
        ("dt", dt, fin(dt) && dt >= 0.0, "a finite value >= 0"),
    ];
    for (field, value, ok, expected) in checks {
        if !ok {
            return Err(ExchangeError::InvalidInput {
                field,
                value,
                expected,
            });
        }
    }
    Ok(())
}

/// Advances one cell over `dt` (s) through heat exchange, reaction and heat sources,
/// at fixed pressure and without flow; see the module documentation
/// and `docs/exchange.md`.
///
/// `Ke` and `R` come from `laws`, enthalpies (10), heat capacities, the solid EOS (11)
/// (for θ) and `E/R0` (for the temperature limit) from `material`. Sub-steps are taken
/// only where the limits of `params` require them; an unconstrained call is one sub-step
/// with four law evaluations (two of each), or two in a quiet cell
/// ([`ExchangeParams::corrector_threshold`]). Allocates nothing.
///
/// # Errors
/// [`ExchangeError::InvalidParameter`] / [`ExchangeError::InvalidInput`] for parameters
/// or a state outside their documented ranges, [`ExchangeError::InvalidLaw`] if a law
/// returns a negative or non-finite value, [`ExchangeError::TooManySubsteps`] if the
/// limits need more than `params.max_substeps` attempts.
pub fn integrate_cell<L: ExchangeLaws + ?Sized>(
    material: &Material,
    laws: &L,
    params: &ExchangeParams,
    input: &ExchangeInput,
    dt: f64,
) -> Result<ExchangeOutcome, ExchangeError> {
    params.validate()?;
    validate_input(input, dt)?;
    let frame = Frame {
        pressure: input.pressure,
        volume: input.volume,
        ms0: input.solid_mass,
        theta_s0: input.theta_s,
        theta_g0: input.theta_g,
        rho_s0: material.solid_density(input.pressure, input.solid_temperature),
        power_s: input.solid_heating * input.volume,
        power_g: input.gas_heating * input.volume,
        vanishing_mass: params.vanishing_solid_fraction * (input.solid_mass + input.gas_mass),
    };
    let mut s = Sub {
        ms: input.solid_mass,
        mg: input.gas_mass,
        ts: input.solid_temperature,
        tg: input.gas_temperature,
    };
    if s.ms == 0.0 {
        s.ts = s.tg;
    }
    if s.mg == 0.0 {
        s.tg = s.ts;
    }
    let enthalpy_initial = total_enthalpy(material, &s);
    let limit_scale =
        params.max_temperature_change * material.gas_constant_molar / material.activation_energy;
    let burn_cap = params.max_burn_fraction * frame.ms0;
    let skip_scale =
        params.corrector_threshold * material.gas_constant_molar / material.activation_energy;

    let mut out = ExchangeOutcome {
        solid_temperature: s.ts,
        gas_temperature: s.tg,
        solid_mass: s.ms,
        gas_mass: s.mg,
        theta_s: input.theta_s,
        theta_g: input.theta_g,
        burnt_mass: 0.0,
        heat_to_solid: 0.0,
        enthalpy_carried: 0.0,
        source_energy: 0.0,
        enthalpy_initial,
        enthalpy_final: enthalpy_initial,
        substeps: 0,
        rejected_substeps: 0,
        reaction_rate: 0.0,
        dt_bound: f64::INFINITY,
    };

    let mut t = 0.0;
    let mut h = dt;
    let mut attempts = 0u32;
    let mut start = if dt > 0.0 {
        Some(coefficients(material, laws, &frame, &s)?)
    } else {
        None
    };
    while let Some(c0) = start {
        if attempts >= params.max_substeps {
            return Err(ExchangeError::TooManySubsteps {
                attempts,
                reached: t,
                dt,
                ts: s.ts,
                tg: s.tg,
                ms: s.ms,
            });
        }
        attempts += 1;
        let remaining = dt - t;
        let last = h >= remaining;
        if last {
            h = remaining;
        }
        // Predictor with the start coefficients, corrector with the mid-state ones.
        let pred_trial = advance(material, &frame, &s, c0, h);
        let pred = pred_trial.end;
        let valid_pred =
            pred.ts.is_finite() && pred.ts > 0.0 && pred.tg.is_finite() && pred.tg > 0.0;
        let quiet = valid_pred
            && pred_trial.burnt <= params.corrector_threshold * s.ms
            && (pred.ts - s.ts).abs() <= skip_scale * s.ts.min(pred.ts).powi(2)
            && (pred.tg - s.tg).abs() <= skip_scale * s.tg.min(pred.tg).powi(2);
        let (trial, cm) = if quiet {
            (pred_trial, c0)
        } else if valid_pred {
            let mid = Sub {
                ms: 0.5 * (s.ms + pred.ms),
                mg: 0.5 * (s.mg + pred.mg),
                ts: 0.5 * (s.ts + pred.ts),
                tg: 0.5 * (s.tg + pred.tg),
            };
            let cm = coefficients(material, laws, &frame, &mid)?;
            (advance(material, &frame, &s, cm, h), cm)
        } else {
            (pred_trial, c0)
        };
        let e = trial.end;
        let valid = valid_pred && e.ts.is_finite() && e.ts > 0.0 && e.tg.is_finite() && e.tg > 0.0;
        let mut ratio = if burn_cap > 0.0 {
            trial.burnt / burn_cap
        } else {
            0.0
        };
        if c0.rate.max(cm.rate) * h > params.reaction_activity_threshold && valid {
            if s.ms > 0.0 {
                let tmin = s.ts.min(e.ts);
                ratio = ratio.max((e.ts - s.ts).abs() / (limit_scale * tmin * tmin));
            }
            if e.mg > 0.0 {
                let tmin = s.tg.min(e.tg);
                ratio = ratio.max((e.tg - s.tg).abs() / (limit_scale * tmin * tmin));
            }
        }
        if !valid || ratio > 1.0 {
            out.rejected_substeps += 1;
            h *= if valid { (0.9 / ratio).max(0.1) } else { 0.1 };
            continue;
        }
        s = e;
        out.substeps += 1;
        out.burnt_mass += trial.burnt;
        out.heat_to_solid += trial.heat_to_solid;
        out.enthalpy_carried += trial.carried;
        out.source_energy += (frame.power_s + frame.power_g) * h;
        out.reaction_rate = cm.rate;
        out.dt_bound = if ratio > 0.0 {
            h / ratio
        } else {
            f64::INFINITY
        };
        if last {
            break;
        }
        t += h;
        h *= if ratio > 0.0 {
            (0.9 / ratio).min(4.0)
        } else {
            4.0
        };
        start = Some(coefficients(material, laws, &frame, &s)?);
    }
    let (theta_s, theta_g) = frame.volume_fractions(material, s.ms, s.ts);
    out.solid_temperature = s.ts;
    out.gas_temperature = s.tg;
    out.solid_mass = s.ms;
    out.gas_mass = s.mg;
    out.theta_s = theta_s;
    out.theta_g = theta_g;
    out.enthalpy_final = total_enthalpy(material, &s);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ignis_laws::PBX9501;

    #[test]
    fn phi1_matches_series_and_limit() {
        assert_eq!(phi1(0.0), 1.0);
        for x in [1e-12_f64, 1e-9, 1e-7, 1e-4, 0.1, 1.0, 30.0, 1e3] {
            let want = if x < 1e-3 {
                1.0 - x / 2.0 + x * x / 6.0 - x * x * x / 24.0
            } else {
                (1.0 - (-x).exp()) / x
            };
            assert!((phi1(x) - want).abs() <= 1e-15 * want, "x = {x}");
        }
    }

    fn frame(ms: f64) -> Frame {
        Frame {
            pressure: 50.33e6,
            volume: 1e-6,
            ms0: ms,
            theta_s0: 0.95,
            theta_g0: 0.05,
            rho_s0: PBX9501.solid_density(50.33e6, 300.0),
            power_s: 0.0,
            power_g: 0.0,
            vanishing_mass: 0.0,
        }
    }

    #[test]
    fn advance_exchange_only_is_exact_relaxation() {
        let m = PBX9501;
        let f = frame(1.7e-3);
        let s = Sub {
            ms: 1.7e-3,
            mg: 2.5e-5,
            ts: 300.0,
            tg: 900.0,
        };
        let (cs, cg) = (s.ms * m.cp_solid, s.mg * m.cp_gas);
        for (k, h) in [(1e-3, 1e-7), (1e2, 1e-7), (1e6, 1e-9), (1e6, 1e-5)] {
            let tr = advance(&m, &f, &s, Coefficients { k, rate: 0.0 }, h);
            let lambda = k * (1.0 / cs + 1.0 / cg);
            let d = 600.0 * (-lambda * h).exp();
            let mean = (cs * 300.0 + cg * 900.0) / (cs + cg);
            assert!((tr.end.ts - (mean - cg / (cs + cg) * d)).abs() <= 1e-12 * 900.0);
            assert!((tr.end.tg - (mean + cs / (cs + cg) * d)).abs() <= 1e-12 * 900.0);
            assert!(tr.end.tg >= tr.end.ts);
            // The same heat as the law crate's exact relaxation formula.
            let q = ignis_laws::exchange::relax_temperatures(cs, cg, k, 300.0, 900.0, h);
            assert!((tr.heat_to_solid - q.to_solid).abs() <= 1e-10 * q.to_solid.abs().max(1e-30));
        }
    }

    #[test]
    fn volume_fractions_follow_mass_and_keep_the_sum() {
        let m = PBX9501;
        let f = frame(2.0);
        let (ts, tg) = f.volume_fractions(&m, 1.0, 300.0);
        assert!((ts - 0.475).abs() < 1e-15);
        assert!((ts + tg - 1.0).abs() < 1e-15);
        assert_eq!(f.volume_fractions(&m, 0.0, 300.0), (0.0, 1.0));
    }

    #[test]
    fn params_deserialise_with_defaults_and_reject_unknown_fields() {
        use serde::de::value::{Error, MapDeserializer};
        let de = MapDeserializer::<_, Error>::new([("max_temperature_change", 0.2)].into_iter());
        let p = ExchangeParams::deserialize(de).unwrap();
        assert_eq!(
            p,
            ExchangeParams {
                max_temperature_change: 0.2,
                ..Default::default()
            }
        );
        let de = MapDeserializer::<_, Error>::new([("max_temperatur_change", 0.2)].into_iter());
        assert!(ExchangeParams::deserialize(de).is_err());
    }

    #[test]
    fn params_default_valid_and_reject_bad_fields() {
        assert_eq!(ExchangeParams::default().validate(), Ok(()));
        let p = ExchangeParams {
            max_burn_fraction: 1.5,
            ..Default::default()
        };
        assert!(matches!(
            p.validate(),
            Err(ExchangeError::InvalidParameter {
                field: "max_burn_fraction",
                ..
            })
        ));
    }
}
