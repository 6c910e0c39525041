//! Numerical parameters of the coupled step ([`Params`]) and the set-up/step result
//! types ([`StepInfo`], [`StepError`], [`SetupError`]).

use serde::{Deserialize, Serialize};

use crate::exchange::ExchangeParams;
use crate::pressure::{LinearError, LinearSolver};

/// Reconstruction of the face densities in the gas (and predicted solid) mass fluxes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Advection {
    /// First-order upwind (default: monotone, the most robust).
    #[default]
    Upwind,
    /// Second-order MUSCL reconstruction with the van Leer limiter (first order in
    /// the cells next to the boundary).
    VanLeer,
}

/// A prescribed reaction rate replacing the law (16) — a verification hook.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ReactionModel {
    /// The paper's rate (16): Arrhenius plus pore burning (default).
    #[default]
    PoreBurning,
    /// Arrhenius (2) at the solid temperature only, no pore-burning term.
    ArrheniusOnly,
    /// A constant rate `R` (1/s) in every cell holding solid.
    Constant(f64),
    /// No reaction.
    Inert,
}

/// Which relative velocity |ug − us| of a cell the exchange laws see (decision A17,
/// docs/model.md): the inertial term of the drag coefficient (17) and the Reynolds
/// number of the Nusselt number (18).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExchangeSlip {
    /// The root mean square of the face-normal relative velocities of the cell's four
    /// faces (the transport velocities of the last step), per axis the mean of its two
    /// faces: `s² = ½(w_l² + w_r²) + ½(w_b² + w_t²)`. Equal to |ug − us| of a uniform
    /// flow; not zero where the gas streams out of a cell symmetrically. Default.
    #[default]
    Faces,
    /// The magnitude of the cell-centred relative velocity |ūg − ūs| (cancels where
    /// the outflow of a cell is symmetric).
    CellMean,
}

/// How the solid's stress enters the nodal momentum update (docs/numerics.md, "The
/// solid's stress, implicit").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolidStress {
    /// The stress of the start of the step as an explicit force, with the elastic CFL
    /// ([`Params::cfl_elastic`]) and the solid's explicit viscous limit
    /// ([`Params::viscous_number`]) on Δt. Default.
    #[default]
    Explicit,
    /// Experimental: the stress the particles carry at the end of the step — deviatoric
    /// elastic (22) with the tangent of the cap (23), and viscous (6) — linearised in the
    /// new nodal velocity and solved for it (backward Euler in the stress; no elastic or
    /// viscous limit on Δt). Verified on a viscous layer and an elastic shear mode; on the
    /// hot-spot cases it over-fills the corner cells once Δt exceeds the explicit limit
    /// several times (docs/numerics.md, "The solid's stress, implicit").
    Implicit,
    /// The viscous stress (6) implicit, the deviatoric elastic stress (22)–(23) explicit:
    /// the P2G force is that of the elastic stress τⁿ, the viscous stress is taken at the
    /// new nodal velocity through the same nodal solve as [`SolidStress::Implicit`] with
    /// G = 0 in its stiffness, and the particles' τ is updated from the final velocity as
    /// with [`SolidStress::Explicit`]. Δt keeps the elastic CFL ([`Params::cfl_elastic`],
    /// ∝ Δx) and the explicit contact limit, and loses the solid's viscous limit
    /// (∝ Δx², the one that sets Δt from 42 × 42 cells of the paper's box on;
    /// docs/numerics.md, "The solid's viscosity implicit").
    ImplicitViscous,
}

impl SolidStress {
    /// Whether the solid's viscous stress is taken at the new velocity (no viscous limit
    /// on Δt).
    pub fn viscous_implicit(self) -> bool {
        matches!(self, SolidStress::Implicit | SolidStress::ImplicitViscous)
    }

    /// Whether the deviatoric elastic stress (and the contact stress) is taken at the new
    /// velocity (no elastic or contact CFL on Δt).
    pub fn elastic_implicit(self) -> bool {
        self == SolidStress::Implicit
    }
}

/// Which particles a cell's exchange, reaction and heat sources see, and which
/// particles take that cell's temperature increment and burn (docs/numerics.md,
/// "Layout and unknowns").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolidCellView {
    /// The particles whose centres lie in the cell. Default. A particle crossing a cell
    /// edge moves its whole mass to the neighbour in one step.
    #[default]
    Nearest,
    /// Each particle is a square of its own area (side `√V_p`, at most one cell) and
    /// belongs to the cells it overlaps in proportion to the overlap area: a particle
    /// crossing an edge moves its share over continuously.
    Overlap,
}

/// How the pressure gradient reaches the solid's nodes (docs/numerics.md, stage 8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolidPressureGradient {
    /// Each node takes, per axis, the mean of the two-point pressure differences
    /// `−β_f,s (p_R − p_L)/d` of the faces on the grid line through it — the differences
    /// that move the solid in the face fluxes of the pressure equation — so that the
    /// particles move the way the pressure equation predicted.
    Faces,
    /// The cell-centred gradient `−β_s ∇p_c` of the cells' solid velocities, shared to the
    /// nodes (a stencil two cells wide per axis, blind to a pressure that alternates
    /// along a row: the solid the face fluxes move out of such a cell stays in it).
    /// Default.
    #[default]
    Cells,
}

/// How the pressure force of a cell is shared between its gas and its solid
/// (docs/numerics.md, "The pressure force on each phase").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureForceSplit {
    /// Each phase takes its volume fraction of the cell's force: `−θk V ∇p_c`. Default.
    #[default]
    VolumeFraction,
    /// The gas takes the face pressures over the part of each face where it meets the
    /// neighbour's gas, `θg,f = min(θg,c, θg,nb)`, and its own pressure where it meets the
    /// neighbour's solid: `−Σ_f A n θg,f (p_f − p_c)`; the solid takes the rest of the
    /// cell's force `−V ∇p_c`. The same as `volume_fraction` where θg is uniform; where it
    /// varies they differ at first order in the θg difference of neighbours. Beside a
    /// compacted cell, whose pressure is its solid's, the gas of an open cell is then not
    /// driven by that pressure through the face area its neighbour's solid fills.
    FaceFraction,
}

/// A contact (skeleton) stress of the solid that resists pore collapse apart from the
/// shared pressure (docs/numerics.md, "The contact stress"; not in the paper): in a cell
/// whose gas fraction θg at the start of the step is below `gas_fraction` the solid
/// carries the isotropic stress `Π = stress · (gas_fraction / θg − 1)`, θg floored at
/// `gas_fraction / 1000` (Π ≤ 999 `stress`); the gas does not see Π. With
/// [`SolidStress::Explicit`] or [`SolidStress::ImplicitViscous`] it is an explicit nodal
/// force and bounds Δt ([`DtLimit::ContactCfl`]); with [`SolidStress::Implicit`] its change over the step is
/// in the solid's stiffness too (backward Euler) and it sets no Δt limit. Off when
/// `gas_fraction` is 0 (default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContactStress {
    /// Gas fraction below which the contact stress acts, in [0, 1); 0 turns it off.
    /// Default 0.
    pub gas_fraction: f64,
    /// Its scale, Pa (`Π` at θg = `gas_fraction`/2). Default 4e7 (PBX 9501's yield
    /// stress Y).
    pub stress: f64,
}

impl Default for ContactStress {
    fn default() -> Self {
        Self {
            gas_fraction: 0.0,
            stress: 4e7,
        }
    }
}

impl ContactStress {
    /// Smallest θg the law evaluates, as a fraction of `gas_fraction`.
    const FLOOR: f64 = 1e-3;

    /// Whether the contact stress acts at all.
    pub fn is_on(&self) -> bool {
        self.gas_fraction > 0.0
    }

    /// `(Π, dΠ/dθs)` at gas fraction `theta_g`, Pa (zero above `gas_fraction`).
    pub fn at(&self, theta_g: f64) -> (f64, f64) {
        let a = self.gas_fraction;
        if theta_g.is_nan() || theta_g >= a {
            return (0.0, 0.0);
        }
        let t = theta_g.max(a * Self::FLOOR);
        let slope = if theta_g >= a * Self::FLOOR {
            self.stress * a / (t * t)
        } else {
            0.0
        };
        (self.stress * (a / t - 1.0), slope)
    }
}

/// Numerical parameters of [`crate::Model`]. A RON case names only the fields it
/// changes (`#[serde(default)]`); unknown fields are errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// Linear solver of the pressure correction. Default [`LinearSolver::Auto`]
    /// (conjugate gradient when the system is strongly diagonally dominant or the grid has
    /// more than 20 000 cells, sparse Cholesky otherwise).
    pub linear_solver: LinearSolver,
    /// Relative residual tolerance of CG, dimensionless. Default 1e-12.
    pub cg_tolerance: f64,
    /// Largest number of CG iterations per solve. Default 1000.
    pub cg_max_iterations: usize,
    /// Convergence of the outer (Newton) iterations on the volume constraint: the
    /// largest `|V − Σ Mk/ρk(p, Tk)| / V` over the cells, dimensionless. Default 1e-12.
    pub outer_tolerance: f64,
    /// Largest number of outer iterations; more is reported as
    /// [`StepError::OuterIterations`]. Default 30.
    pub max_outer_iterations: usize,
    /// Face-density reconstruction of the mass fluxes. Default [`Advection::Upwind`].
    pub advection: Advection,
    /// Reaction model. Default [`ReactionModel::PoreBurning`] (16).
    pub reaction: ReactionModel,
    /// Sub-stepping of the cell-local exchange and reaction integrator.
    pub exchange: ExchangeParams,
    /// Include the gas viscous stress `θg ∇·τg` (explicit). Default true.
    pub gas_viscosity: bool,
    /// Return the work of the drag force, `θsθg Kgs |ug − us|²` per volume, to the
    /// enthalpy as heat (decision A16; absent from (8), (9) as printed). Without it an
    /// ideal gas throttled through the bed cools by `Δp/(ρg Cpg)`. Default true.
    pub drag_heating: bool,
    /// Let the gas of a cell without particle centres exchange heat with the cell's smooth
    /// solid (the particles of the neighbouring cells that reach into it), the heat going
    /// to those particles through the shape functions (energy-conservative; nothing burns
    /// there). Off by default (the exchange partner is the nearest-cell solid only): an
    /// experimental cure of the violent-phase collapse of docs/numerics.md, whose effect
    /// on Tc is measured there before it can become a default.
    pub smooth_solid_exchange: bool,
    /// The slip the exchange laws see (decision A17). Default [`ExchangeSlip::Faces`].
    pub exchange_slip: ExchangeSlip,
    /// Let each interior face's gas velocity remember its own last value
    /// (docs/numerics.md, "The face velocity's memory"). The predicted face velocity `û_f`
    /// is the mean of its two cells' `û`, in which the old velocity enters with the
    /// weight `c = (a + d) b / det` of the 2×2 drag solve (and in the solid's `û` with
    /// `d b / det`); with this option that part is taken at the face's own last gas
    /// velocity, `û_f += c̄ (u_f − ū_c)` of the last step, so that a steady flow through
    /// the bed no longer depends on Δt (the Δt-consistent momentum interpolation of
    /// collocated grids). It moves Tc(2 %) of `hotspot-2pct` from 1145.7 K to about
    /// 1363 K at the default Δt, and its Tc is not Δt-consistent either (1396.6 K at a
    /// quarter of Δt, 1431.7 K at 1/16). Default false (experimental).
    pub face_velocity_memory: bool,
    /// Hold the solid at rest (a fixed bed, for verification): the solid velocity is
    /// zero after every step. Default false.
    pub solid_fixed: bool,
    /// With [`SolidStress::Implicit`]: the solid's nodal increments from the cell solve
    /// (pressure and drag) also see the stiffness of the step, `(M/Δt + K) δu' =
    /// (M/Δt) δu` (the same CG, [`Params::solid_tolerance`]), instead of being added to
    /// u* as they are; without it the corner cells of the hot-spot box over-fill once Δt
    /// is several times the elastic CFL (docs/numerics.md, "The solid's stress,
    /// implicit"). No effect with the other stresses. Default false (experimental).
    pub stiff_increments: bool,
    /// Include the interphase heat exchange (18). Default true (false only for tests).
    pub heat_exchange: bool,
    /// How the solid's stress enters the momentum update. Default
    /// [`SolidStress::Explicit`].
    pub solid_stress: SolidStress,
    /// How the pressure gradient reaches the solid's nodes. Default
    /// [`SolidPressureGradient::Cells`].
    pub solid_pressure_gradient: SolidPressureGradient,
    /// How a cell's pressure force is shared between the phases. Default
    /// [`PressureForceSplit::VolumeFraction`].
    pub pressure_force: PressureForceSplit,
    /// The cell view of the particles for the exchange, reaction, heat sources and burn.
    /// Default [`SolidCellView::Nearest`].
    pub solid_cell_view: SolidCellView,
    /// The solid's contact stress against pore collapse. Default off.
    pub contact: ContactStress,
    /// Relative residual tolerance of the conjugate gradient of the implicit solid
    /// momentum (`‖r‖ ≤ tol ‖b‖`), dimensionless. Default 1e-10.
    pub solid_tolerance: f64,
    /// Largest number of CG iterations of the implicit solid momentum; a solve that does
    /// not converge within them rejects the step. Default 2000.
    pub solid_max_iterations: usize,
    /// Elastic CFL number of [`SolidStress::Explicit`] and [`SolidStress::ImplicitViscous`]:
    /// `Δt ≤ cfl_elastic · min(Δx, Δy) / (c_G + |u|max)` with `c_G = √(G/ρs)` the speed of
    /// the waves of the particles' explicit deviatoric stress (the solid's bulk stiffness
    /// is implicit, through the pressure equation). Default 0.4; unused with
    /// [`SolidStress::Implicit`].
    pub cfl_elastic: f64,
    /// Advective CFL number: `Δt ≤ cfl_advective · min(Δx, Δy) / max |u|`. Default 0.5.
    pub cfl_advective: f64,
    /// Explicit viscosity bound, for the gas `Δt ≤ viscous_number · min(Δx, Δy)² ρg / μg`
    /// and, with [`SolidStress::Explicit`], for the solid
    /// `Δt ≤ viscous_number · min(Δx, Δy)² ρs / (μ2 + 2μ)`. Default 0.2.
    pub viscous_number: f64,
    /// Largest burnt fraction of a cell's solid per step. Default 0.05.
    pub max_burn_fraction: f64,
    /// Largest temperature change per step (of either phase, by exchange, reaction and
    /// sources) as a fraction of `R0 T²/E`. Default 0.5.
    pub max_temperature_change: f64,
    /// Largest relative pressure change per step. Default 0.2.
    pub max_pressure_change: f64,
    /// Pressure scale below which a cell's pressure change counts as absolute, as a
    /// fraction of the highest pressure in the domain at the start of the step: the
    /// pressure-change limit uses `|Δp| / max(p, pressure_change_floor · p_max)`. A
    /// near-vacuum cell (a cavity opening in the solid, a jet leaving a corner) may
    /// change its pressure by orders of magnitude in a step without anything else in the
    /// step being inaccurate. Default 1e-3; 0 restores the purely relative rule.
    pub pressure_change_floor: f64,
    /// Largest growth factor of the recommended Δt from one step to the next.
    /// Default 1.2.
    pub max_dt_growth: f64,
    /// A step taken by [`crate::Model::step_within_limits`] (the driver's) is rejected
    /// and retried when its burnt fraction, temperature change or pressure change exceeds
    /// this many times its limit; 1 would reject every step over its target, larger
    /// values accept steps that overshoot. Default 2.
    pub step_overshoot: f64,
    /// A factor on every limit of the recommended Δt (the CFL numbers, the viscous
    /// number and the burn, temperature and pressure changes per step): 0.25 takes steps
    /// about four times shorter, to measure the time-discretisation error. Default 1.
    pub time_step_factor: f64,
    /// Cheap wall-clock timers per stage, reported in [`StepInfo::stage_seconds`].
    /// Default false.
    pub stage_timers: bool,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            linear_solver: LinearSolver::Auto,
            cg_tolerance: 1e-12,
            cg_max_iterations: 1000,
            outer_tolerance: 1e-12,
            max_outer_iterations: 30,
            advection: Advection::Upwind,
            reaction: ReactionModel::PoreBurning,
            exchange: ExchangeParams::default(),
            gas_viscosity: true,
            drag_heating: true,
            smooth_solid_exchange: false,
            exchange_slip: ExchangeSlip::Faces,
            face_velocity_memory: false,
            solid_fixed: false,
            stiff_increments: false,
            heat_exchange: true,
            solid_stress: SolidStress::Explicit,
            solid_pressure_gradient: SolidPressureGradient::Cells,
            pressure_force: PressureForceSplit::VolumeFraction,
            solid_cell_view: SolidCellView::Nearest,
            contact: ContactStress::default(),
            solid_tolerance: 1e-10,
            solid_max_iterations: 2000,
            cfl_elastic: 0.4,
            cfl_advective: 0.5,
            viscous_number: 0.2,
            max_burn_fraction: 0.05,
            max_temperature_change: 0.5,
            max_pressure_change: 0.2,
            pressure_change_floor: 1e-3,
            max_dt_growth: 1.2,
            time_step_factor: 1.0,
            step_overshoot: 2.0,
            stage_timers: false,
        }
    }
}

impl Params {
    /// Checks every field against its documented range; returns the field and what
    /// would be valid.
    pub fn validate(&self) -> Result<(), SetupError> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let checks: [(&'static str, f64, bool, &'static str); 18] = [
            (
                "contact.gas_fraction",
                self.contact.gas_fraction,
                (0.0..1.0).contains(&self.contact.gas_fraction),
                "in [0, 1)",
            ),
            (
                "contact.stress",
                self.contact.stress,
                pos(self.contact.stress),
                "> 0",
            ),
            (
                "step_overshoot",
                self.step_overshoot,
                self.step_overshoot >= 1.0 && self.step_overshoot.is_finite(),
                ">= 1",
            ),
            (
                "solid_tolerance",
                self.solid_tolerance,
                pos(self.solid_tolerance),
                "> 0",
            ),
            (
                "solid_max_iterations",
                self.solid_max_iterations as f64,
                self.solid_max_iterations >= 1,
                ">= 1",
            ),
            (
                "time_step_factor",
                self.time_step_factor,
                pos(self.time_step_factor) && self.time_step_factor <= 1e3,
                "> 0 and <= 1000",
            ),
            (
                "cg_tolerance",
                self.cg_tolerance,
                pos(self.cg_tolerance),
                "> 0",
            ),
            (
                "outer_tolerance",
                self.outer_tolerance,
                pos(self.outer_tolerance),
                "> 0",
            ),
            (
                "cfl_elastic",
                self.cfl_elastic,
                pos(self.cfl_elastic),
                "> 0",
            ),
            (
                "cfl_advective",
                self.cfl_advective,
                pos(self.cfl_advective),
                "> 0",
            ),
            (
                "viscous_number",
                self.viscous_number,
                pos(self.viscous_number),
                "> 0",
            ),
            (
                "max_burn_fraction",
                self.max_burn_fraction,
                pos(self.max_burn_fraction),
                "> 0",
            ),
            (
                "max_temperature_change",
                self.max_temperature_change,
                pos(self.max_temperature_change),
                "> 0",
            ),
            (
                "max_pressure_change",
                self.max_pressure_change,
                pos(self.max_pressure_change),
                "> 0",
            ),
            (
                "pressure_change_floor",
                self.pressure_change_floor,
                (0.0..1.0).contains(&self.pressure_change_floor),
                "in [0, 1)",
            ),
            (
                "max_dt_growth",
                self.max_dt_growth,
                self.max_dt_growth >= 1.0,
                ">= 1",
            ),
            (
                "max_outer_iterations",
                self.max_outer_iterations as f64,
                self.max_outer_iterations >= 1,
                ">= 1",
            ),
            (
                "reaction",
                match self.reaction {
                    ReactionModel::Constant(r) => r,
                    _ => 0.0,
                },
                match self.reaction {
                    ReactionModel::Constant(r) => r.is_finite() && r >= 0.0,
                    _ => true,
                },
                "a constant rate >= 0",
            ),
        ];
        for (field, value, ok, expected) in checks {
            if !ok {
                return Err(SetupError::InvalidParameter {
                    field: field.to_string(),
                    value,
                    expected,
                });
            }
        }
        self.exchange
            .validate()
            .map_err(|e| SetupError::InvalidParameter {
                field: format!("exchange: {e}"),
                value: f64::NAN,
                expected: "see the exchange parameter documentation",
            })
    }
}

/// What set the recommended next time step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DtLimit {
    /// Solid elastic CFL `Δx/(c_G + |u|)`, `c_G = √(G/ρs)`.
    ElasticCfl,
    /// CFL of the explicit contact stress, `Δx/(c_Π + |u|)`, `c_Π = √(dΠ/dθs / ρs)`.
    ContactCfl,
    /// Advective CFL `Δx/|u|`.
    AdvectiveCfl,
    /// Explicit gas or solid viscosity.
    Viscous,
    /// Burnt fraction per step.
    BurnFraction,
    /// Temperature change per step.
    TemperatureChange,
    /// Relative pressure change per step.
    PressureChange,
    /// Growth limit relative to the step just taken.
    Growth,
}

/// Wall-clock seconds spent in each stage of a step (zero unless
/// [`Params::stage_timers`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StageSeconds {
    /// Particles → nodes → cells (the P2G at the end of a step, reused by the next).
    pub particles_to_grid: f64,
    /// Burning the particles (ignis-pic `burn`).
    pub particle_burn: f64,
    /// Exchange and reaction (cell-local).
    pub exchange: f64,
    /// Forces and implicit drag.
    pub drag: f64,
    /// Pressure outer iterations: residual evaluation and assembly.
    pub pressure_assembly: f64,
    /// Pressure linear solves.
    pub pressure_solve: f64,
    /// Gas transport and commit.
    pub transport: f64,
    /// Nodal increments, grid → particles (19)–(23), particle volumes.
    pub grid_to_particles: f64,
}

/// Outcome of an accepted step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepInfo {
    /// The step taken, s.
    pub dt: f64,
    /// Time after the step, s.
    pub time: f64,
    /// Recommended next Δt, s.
    pub dt_next: f64,
    /// What set `dt_next`.
    pub limit: DtLimit,
    /// The cell (index `i + nx·j`) that set `dt_next`, for the cell-local limits
    /// (temperature change, pressure change, burnt fraction); `None` otherwise.
    #[serde(default)]
    pub limit_cell: Option<usize>,
    /// Outer (Newton) iterations of the pressure equation.
    pub outer_iterations: usize,
    /// Final outer residual `max |V − Σ Mk/ρk| / V`.
    pub outer_residual: f64,
    /// CG iterations summed over the outer iterations (0 with the direct solver).
    pub linear_iterations: usize,
    /// CG iterations of the implicit solid momentum: the predictor and, with
    /// [`Params::stiff_increments`], the increments (0 with [`SolidStress::Explicit`]).
    #[serde(default)]
    pub solid_iterations: usize,
    /// Whether the direct solver was used.
    pub direct_solver: bool,
    /// Largest burnt fraction of a cell's solid in the step.
    pub max_burn_fraction: f64,
    /// Largest relative pressure change of a cell in the step.
    pub max_pressure_change: f64,
    /// Stage timings (when enabled).
    pub stage_seconds: StageSeconds,
}

/// The quantity a rejected step names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Pressure, Pa.
    Pressure,
    /// Gas volume fraction θg.
    GasFraction,
    /// Gas mass per cell, kg/m.
    GasMass,
    /// Gas temperature, K.
    GasTemperature,
    /// Outer residual of the volume constraint.
    VolumeResidual,
}

/// A rejected step; the model state is unchanged and the run loop may retry with a
/// smaller Δt.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// A requested Δt that is not finite and positive.
    #[error("time step {dt} s is not finite and positive")]
    BadTimeStep {
        /// The offending Δt.
        dt: f64,
    },
    /// A quantity left its valid range (negative pressure, θ outside [0, 1], negative
    /// gas mass, non-finite temperature).
    #[error("step rejected at t = {time:e} s: {quantity:?} = {value:e} in cell {cell}")]
    OutOfRange {
        /// Model time at the start of the step, s.
        time: f64,
        /// Cell index.
        cell: usize,
        /// Which quantity.
        quantity: Quantity,
        /// Its value.
        value: f64,
    },
    /// The outer iterations did not reach [`Params::outer_tolerance`] (divergence or
    /// too slow convergence).
    #[error("pressure outer iterations failed at t = {time:e} s after {iterations}: residual {value:e} in cell {cell}")]
    OuterIterations {
        /// Model time at the start of the step, s.
        time: f64,
        /// Cell with the largest residual.
        cell: usize,
        /// Iterations done.
        iterations: usize,
        /// Largest relative residual.
        value: f64,
    },
    /// The step overshot its accuracy limits ([`crate::Model::step_within_limits`]):
    /// retry with `suggested`.
    #[error("step of {dt:e} s at t = {time:e} s too long for the {limit:?} limit: retry with {suggested:e} s")]
    TooLong {
        /// Model time at the start of the step, s.
        time: f64,
        /// The step tried, s.
        dt: f64,
        /// The Δt the limits give, s.
        suggested: f64,
        /// Which limit.
        limit: DtLimit,
        /// The cell that set it.
        cell: Option<usize>,
    },
    /// The implicit solid momentum did not converge.
    #[error("solid momentum solve failed at t = {time:e} s: residual {residual:e} of the right-hand side after {iterations} CG iterations")]
    SolidMomentum {
        /// Model time at the start of the step, s.
        time: f64,
        /// Iterations done.
        iterations: usize,
        /// Relative residual reached.
        residual: f64,
    },
    /// The linear solver failed.
    #[error("pressure linear solve failed at t = {time:e} s: {source}")]
    LinearSolver {
        /// Model time at the start of the step, s.
        time: f64,
        /// The solver's error.
        source: LinearError,
    },
    /// The cell-local exchange integrator failed.
    #[error("exchange/reaction failed at t = {time:e} s in cell {cell}: {message}")]
    Exchange {
        /// Model time at the start of the step, s.
        time: f64,
        /// Cell index.
        cell: usize,
        /// The integrator's message.
        message: String,
    },
}

/// Invalid set-up of a [`crate::Model`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// A numerical parameter is out of range.
    #[error("parameter `{field}` = {value} is invalid: expected {expected}")]
    InvalidParameter {
        /// Field name as in a case file.
        field: String,
        /// The offending value.
        value: f64,
        /// What would be valid.
        expected: &'static str,
    },
    /// A field of the initial state has the wrong length or an invalid value.
    #[error("initial state `{field}`: {message}")]
    InvalidState {
        /// Field name.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// Boundary description invalid.
    #[error("boundary `{field}`: {message}")]
    InvalidBoundary {
        /// Field name.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// Material parameters invalid.
    #[error("material: {0}")]
    InvalidMaterial(String),
    /// Particle set-up invalid.
    #[error("particles: {0}")]
    InvalidParticles(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contact_stress_law_value_slope_and_floor() {
        let law = ContactStress {
            gas_fraction: 0.005,
            stress: 4e8,
        };
        assert!(law.is_on() && !ContactStress::default().is_on());
        for theta in [0.005, 0.01, 0.5, f64::NAN] {
            assert_eq!(law.at(theta), (0.0, 0.0), "{theta}");
        }
        assert!((law.at(0.0025).0 - 4e8).abs() <= 1e-6);
        // dΠ/dθs = −dΠ/dθg against a central difference.
        for theta in [4e-3, 1e-3, 2e-5] {
            let (_, slope) = law.at(theta);
            let h = 1e-6 * theta;
            let fd = -(law.at(theta + h).0 - law.at(theta - h).0) / (2.0 * h);
            assert!((slope - fd).abs() <= 1e-6 * slope, "{theta}: {slope} {fd}");
        }
        // Below the floor (gas_fraction / 1000) Π stays at 999 `stress`, without slope.
        for theta in [1e-9, 0.0] {
            let (value, slope) = law.at(theta);
            assert!((value - 999.0 * 4e8).abs() <= 1e-9 * value && slope == 0.0);
        }
    }
}
