//! [`Model`]: the state of one two-phase simulation and its coupled time step.
//!
//! Layout (MPM-ICE): pressure, gas mass, gas temperature and gas velocity at cell
//! centres; the solid on particles with nodal velocities (ignis-pic), gathered to cells
//! for the exchange, the drag and the pressure equation; face-normal transport
//! velocities on faces. See docs/numerics.md "The coupled time step (ignis-solver)".

use std::time::Instant;

use ignis_grid::{Boundaries, BoundaryCondition, GasWallCondition, Grid, Side};
use ignis_laws::Material;
use serde::{Deserialize, Serialize};

use crate::exchange::{integrate_cell, ExchangeInput, ExchangeLaws, LocalState, ModelLaws};
use crate::params::{
    Advection, DtLimit, ExchangeSlip, Params, PressureForceSplit, Quantity, ReactionModel,
    SetupError, SolidPressureGradient, StageSeconds, StepError, StepInfo,
};
use crate::pressure::PressureSystem;
use crate::solid::{ContactCells, SolidPhase};

mod cell_exchange;
mod commit;
mod drag;
mod outer;
mod residual;
mod timestep;

/// Initial (and checkpointed) cell state of the gas and the pressure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GasState {
    /// Pressure per cell, Pa.
    pub pressure: Vec<f64>,
    /// Gas temperature per cell, K.
    pub temperature: Vec<f64>,
    /// Gas mass per cell per unit depth, kg/m.
    pub mass: Vec<f64>,
    /// Gas velocity x per cell, m/s.
    pub velocity_x: Vec<f64>,
    /// Gas velocity y per cell, m/s.
    pub velocity_y: Vec<f64>,
}

impl GasState {
    /// A uniform gas state filling the fraction `theta_g` of every cell at pressure `p`
    /// (Pa), temperature `t` (K) and velocity `u` (m/s).
    pub fn uniform(
        grid: &Grid,
        material: &Material,
        theta_g: f64,
        p: f64,
        t: f64,
        u: [f64; 2],
    ) -> Self {
        let n = grid.n_cells();
        let m = theta_g * material.gas_density(p, t) * grid.cell_volume();
        Self {
            pressure: vec![p; n],
            temperature: vec![t; n],
            mass: vec![m; n],
            velocity_x: vec![u[0]; n],
            velocity_y: vec![u[1]; n],
        }
    }
}

/// Conservation budgets (per unit depth), cumulative since the model was built.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Budgets {
    /// Total solid mass now, kg/m.
    pub solid_mass: f64,
    /// Total gas mass now, kg/m.
    pub gas_mass: f64,
    /// Gas mass that has left through the boundaries (net, outflow positive), kg/m.
    pub gas_outflow: f64,
    /// Solid mass that has left through the boundaries, kg/m.
    pub solid_outflow: f64,
    /// Enthalpy content `Σ (Ms hs + Mg hg)` now, J/m.
    pub enthalpy: f64,
    /// Kinetic energy of both phases now, J/m.
    pub kinetic_energy: f64,
    /// Cumulative pressure work on the gas `Σ θg V (Δp + Δt ug·∇p)` (the `θg Dp/Dt` term
    /// of (9), decision A10), J/m.
    pub pressure_work: f64,
    /// Cumulative energy added by the heat sources, J/m.
    pub source_energy: f64,
    /// Cumulative work of the drag force returned to the enthalpy as heat
    /// `Σ Δt V θsθg Kgs |ug − us|²` (decision A16), J/m.
    #[serde(default)]
    pub drag_heating: f64,
    /// Cumulative kinetic energy of the gas destroyed by the upwind transport of
    /// momentum and returned to the gas enthalpy (total-energy consistency), J/m.
    pub kinetic_dissipation: f64,
    /// Cumulative enthalpy that has left through the boundaries (net; gas flux plus the
    /// enthalpy of solid particles leaving through pressure sides), J/m.
    pub enthalpy_outflow: f64,
    /// Initial enthalpy content, J/m.
    pub enthalpy_initial: f64,
}

impl Budgets {
    /// The energy balance of the model's enthalpy equations (8), (9):
    /// `enthalpy − enthalpy_initial − pressure_work − source_energy − kinetic_dissipation
    /// − drag_heating + enthalpy_outflow`, J/m; zero up to round-off.
    pub fn energy_imbalance(&self) -> f64 {
        self.enthalpy
            - self.enthalpy_initial
            - self.pressure_work
            - self.source_energy
            - self.kinetic_dissipation
            - self.drag_heating
            + self.enthalpy_outflow
    }
}

/// Cell fields derived at the end of every step (for output).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellView {
    /// Gas volume fraction θg.
    pub theta_g: Vec<f64>,
    /// Gas density ρg, kg/m³.
    pub density_gas: Vec<f64>,
    /// Solid density ρs (EOS at the cell pressure and solid temperature), kg/m³.
    pub density_solid: Vec<f64>,
    /// Solid temperature (mass-weighted from the nodes), K; the gas temperature where no
    /// solid is.
    pub temperature_solid: Vec<f64>,
    /// Solid mass per cell, kg/m.
    pub solid_mass: Vec<f64>,
    /// Solid velocity x (cell average of the nodal momentum), m/s.
    pub velocity_solid_x: Vec<f64>,
    /// Solid velocity y, m/s.
    pub velocity_solid_y: Vec<f64>,
    /// Effective reaction rate R of the last step, 1/s.
    pub reaction_rate: Vec<f64>,
    /// The relative velocity the exchange laws of the next step see (decision A17,
    /// [`crate::ExchangeSlip`]), m/s.
    pub exchange_slip: Vec<f64>,
    /// Drag coefficient Kgs (17) of the last step's momentum update, times the cell's
    /// coupling factor, kg m⁻³ s⁻¹ (0 where a phase is absent).
    pub drag_coefficient: Vec<f64>,
    /// Heat-exchange coefficient Ke (18) at the cell's state at the start of the last
    /// step's exchange, times the cell's coupling factor, W m⁻³ K⁻¹ (0 where a phase is
    /// absent).
    pub heat_exchange_coefficient: Vec<f64>,
}

impl CellView {
    fn new(n: usize) -> Self {
        Self {
            theta_g: vec![1.0; n],
            density_gas: vec![0.0; n],
            density_solid: vec![0.0; n],
            temperature_solid: vec![0.0; n],
            solid_mass: vec![0.0; n],
            velocity_solid_x: vec![0.0; n],
            velocity_solid_y: vec![0.0; n],
            reaction_rate: vec![0.0; n],
            exchange_slip: vec![0.0; n],
            drag_coefficient: vec![0.0; n],
            heat_exchange_coefficient: vec![0.0; n],
        }
    }
}

/// Everything needed to continue a run bit for bit: restore with
/// [`Model::from_checkpoint`] on the same grid, boundaries, material and parameters.
/// Any serde format that round-trips `f64` exactly will do (e.g. serde_json with its
/// `float_roundtrip` feature — without it, JSON parsing may change the last bit).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Model time, s.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Gas state.
    pub gas: GasState,
    /// Solid particles.
    pub particles: ignis_pic::Particles,
    /// Budgets.
    pub budgets: Budgets,
    /// Heat source on the solid per cell, W/m³.
    pub heat_solid: Vec<f64>,
    /// Heat source on the gas per cell, W/m³.
    pub heat_gas: Vec<f64>,
    /// Face-normal relative velocity `ug − us` of the last step on the x-faces (grid
    /// face indexing), m/s: the exchange slip of the next step (decision A17). Empty in
    /// checkpoints written before it existed (then zero).
    #[serde(default)]
    pub face_slip_x: Vec<f64>,
    /// The same on the y-faces, m/s.
    #[serde(default)]
    pub face_slip_y: Vec<f64>,
    /// The last step's face gas velocity minus the mean of its two cells' velocities (a
    /// pressure side's face: its one cell's) on the x-faces (grid face indexing), m/s: the
    /// memory of [`Params::face_velocity_memory`], kept whether or not the option is on.
    /// Empty in older checkpoints (then zero).
    #[serde(default)]
    pub face_memory_x: Vec<f64>,
    /// The same on the y-faces, m/s.
    #[serde(default)]
    pub face_memory_y: Vec<f64>,
}

/// Mass below which a phase counts as absent in a cell: this fraction of the cell
/// volume times 1 kg/m³ (vanishing phases).
const MASS_FLOOR: f64 = 1e-14;

/// Volume fraction below which a phase of a cell counts as vanishing for the
/// temperature-change limit of Δt, and a vanishing gas for the pressure-change limit
/// (docs/numerics.md, time-step rules).
pub const VANISHING_FRACTION: f64 = 1e-6;

/// The face fluxes of one axis's faces (stages 5–6; grid face indexing), positive along
/// the axis. `FaceFluxes` holds the x-faces' then the y-faces'.
#[derive(Debug)]
struct AxisFluxes {
    /// Gas mass flux, kg/s per m.
    gas_mass: Vec<f64>,
    /// The enthalpy it carries, W/m.
    gas_enthalpy: Vec<f64>,
    /// The momentum it carries, x and y components, N/m.
    gas_momentum: [Vec<f64>; 2],
    /// The kinetic energy it carries, W/m.
    gas_kinetic: Vec<f64>,
    /// Solid mass flux (the prediction of the particles' motion), kg/s per m.
    solid_mass: Vec<f64>,
    /// Face-normal relative velocity `ug − us` of the last evaluation (zero on walls), m/s.
    slip: Vec<f64>,
    /// Face-normal gas velocity of the last evaluation (axis-signed; zero on walls), m/s.
    gas_velocity: Vec<f64>,
}

impl AxisFluxes {
    fn new(n_faces: usize) -> Self {
        let f = || vec![0.0; n_faces];
        Self {
            gas_mass: f(),
            gas_enthalpy: f(),
            gas_momentum: [f(), f()],
            gas_kinetic: f(),
            solid_mass: f(),
            slip: f(),
            gas_velocity: f(),
        }
    }
}

/// The face fluxes of the x-faces and the y-faces.
type FaceFluxes = [AxisFluxes; 2];

/// The drag stage's result per cell (stage 4): the predicted velocities û of the gas and
/// the solid, their mobilities β per axis, the drag conductance and the laws' Kgs.
#[derive(Debug)]
struct Mobilities {
    /// Predicted gas velocity `û_g` (x, y), m/s.
    gas_hat: [Vec<f64>; 2],
    /// Predicted solid velocity `û_s` (x, y), m/s.
    solid_hat: [Vec<f64>; 2],
    /// Gas mobility per axis: `u_g = û_g − β_g ∂p` along x and along y (equal except in
    /// the cells whose tangential gas velocity a moving wall holds, decision A9), m³ s/kg.
    beta_gas: [Vec<f64>; 2],
    /// Solid mobility per axis, likewise.
    beta_solid: [Vec<f64>; 2],
    /// Response to a force `δ` moved from the solid to the gas of a cell
    /// ([`PressureForceSplit::FaceFraction`]), per axis: `u_g −= κ_g δ`, `u_s += κ_s δ`
    /// (the 2×2 drag solve with `a = Ms/Δt`, `b = Mg/Δt`: `κ_g = a/det`, `κ_s = b/det`;
    /// zero where a phase is absent), s/kg·m.
    kappa_gas: [Vec<f64>; 2],
    kappa_solid: [Vec<f64>; 2],
    /// Weight of the old gas velocity in `û_g` per axis (the face velocity's memory).
    gas_memory: [Vec<f64>; 2],
    /// Weight of the old gas velocity in `û_s` per axis (the same memory for the solid).
    solid_memory: [Vec<f64>; 2],
    /// Drag conductance `V θsθg Kgs` of the momentum update per cell (kg/s per m).
    drag: Vec<f64>,
    /// Kgs the law gave this step, times the coupling factor (for the view).
    kgs: Vec<f64>,
}

/// The exchange stage's result per cell (stage 2): the masses, temperatures and gas
/// velocity after the exchange, reaction and heat sources, the burnt mass and its momentum,
/// the relaxation coefficient, the rate and the source energy.
#[derive(Debug)]
struct ExchangeOut {
    /// Momentum of the burnt mass, `Δm us` (x, y), kg/(m s) per m.
    burn_momentum: [Vec<f64>; 2],
    /// Solid mass after the burn, of the cell's particles (the exchange's cell view), kg/m.
    solid_mass_near: Vec<f64>,
    /// Gas mass after the exchange, kg/m.
    gas_mass: Vec<f64>,
    /// Gas temperature after the exchange, K.
    gas_temperature: Vec<f64>,
    /// Smooth solid mass after the burn (the pressure equation's), kg/m.
    solid_mass: Vec<f64>,
    /// Solid temperature after the exchange, K.
    solid_temperature: Vec<f64>,
    /// Relaxation coefficient `Ke θs θg V` of the step's end state, W/K per m.
    relaxation: Vec<f64>,
    /// Burnt mass, kg/m.
    burnt: Vec<f64>,
    /// The reaction rate R, 1/s.
    rate: Vec<f64>,
    /// Gas velocity after the burnt mass joined the gas (x, y), m/s.
    gas_velocity: [Vec<f64>; 2],
    /// Energy of the heat sources in the step, J/m.
    source_energy: Vec<f64>,
    /// Ke the law gave this step, times the coupling factor (for the view).
    heat_coefficient: Vec<f64>,
}

/// The solid as the cells see it (stage 1 of the step), and the cell velocity of the
/// nodal prediction u* (stage 3).
#[derive(Debug)]
struct SolidCells {
    /// Smooth (node → cell) solid mass, kg/m: the volume fraction's and the drag's.
    mass: Vec<f64>,
    /// The exchange's cell view of the particles' mass (nearest cell or overlap), kg/m.
    mass_near: Vec<f64>,
    /// The solid temperature the exchange sees, K.
    temperature: Vec<f64>,
    /// Smooth solid cell velocity (x, y), m/s: the gathered one at stage 1, that of u*
    /// after stage 3, the velocity after drag (and pressure, with `cells`) after the
    /// commit, and the gathered one again once the step is done.
    velocity: [Vec<f64>; 2],
    /// The contact stress Π of each cell at the start of the step, Pa ([`ContactStress`];
    /// zero when it is off).
    contact: Vec<f64>,
    /// Its slope `dΠ/dθs`, Pa.
    contact_slope: Vec<f64>,
}

/// Per-step constants of the cells, evaluated once before the outer iterations.
#[derive(Debug)]
struct StepCells {
    /// Gas and solid density at the start pressure and the exchange's temperatures, kg/m³.
    rho_gas: Vec<f64>,
    rho_solid: Vec<f64>,
    /// Gas volume fraction after the exchange, at the start pressure.
    theta_gas: Vec<f64>,
    /// Gas specific enthalpy after the exchange, J/kg.
    gas_enthalpy: Vec<f64>,
    /// The share `s` of the compression work and the dissipated kinetic energy that goes
    /// to the solid (stage 6).
    solid_share: Vec<f64>,
    /// The gas viscous force `F_visc` (x, y), N/m per m.
    viscous_force: [Vec<f64>; 2],
    /// Limited slopes of the gas and solid densities per axis (van Leer; zero with upwind).
    slope_gas: [Vec<f64>; 2],
    slope_solid: [Vec<f64>; 2],
    /// Relative velocity the exchange laws see per cell (decision A17), m/s.
    slip: Vec<f64>,
}

/// The end-of-step state one trial pressure gives (stages 5–6), and the Newton system's
/// right-hand side.
#[derive(Debug)]
struct Trial {
    /// The trial pressure, Pa.
    pressure: Vec<f64>,
    /// Its cell-centred gradient (x, y), Pa/m.
    grad_p: [Vec<f64>; 2],
    /// The part of the cell's pressure force moved from the solid to the gas with
    /// [`PressureForceSplit::FaceFraction`] (x, y), N/m: the gas's force is
    /// `−(θg V ∇p_c + δ)`, the solid's `−(θs V ∇p_c − δ)`; zero otherwise.
    force_shift: [Vec<f64>; 2],
    /// The Lagrangian gas velocity `û_g − β_g ∇p` (x, y), m/s, and its kinetic energy per
    /// mass, J/kg.
    gas_velocity: [Vec<f64>; 2],
    gas_kinetic: Vec<f64>,
    /// End-of-step gas mass, kg/m, gas enthalpy, J/m, solid mass, kg/m.
    gas_mass: Vec<f64>,
    gas_enthalpy: Vec<f64>,
    solid_mass: Vec<f64>,
    /// End-of-step gas and solid temperatures, K.
    gas_temperature: Vec<f64>,
    solid_temperature: Vec<f64>,
    /// The volume residual `G_c`, m³/m.
    residual: Vec<f64>,
    /// The Newton step's right-hand side and solution.
    newton_rhs: Vec<f64>,
    /// Diagonal terms of the Jacobian from the pressure sides.
    jacobian_diagonal: Vec<f64>,
    /// End-of-step gas momentum `P'` (x, y), kg/s.
    gas_momentum: [Vec<f64>; 2],
    /// Compression work `W` and dissipated kinetic energy `K` of the step (A10), J/m.
    work: Vec<f64>,
    dissipation: Vec<f64>,
    /// The drag heat of the step, J/m.
    drag_heat: Vec<f64>,
    /// Gas mass and enthalpy that leave through the pressure sides per unit time (this
    /// evaluation), kg/s and W per m.
    outflow_gas: f64,
    outflow_enthalpy: f64,
}

/// The cells of the step's largest changes, for the Δt limits (stage 9).
#[derive(Debug)]
struct LimitCells {
    /// Largest scaled temperature change of the step, and its cell.
    max_dtemp: f64,
    dtemp_cell: usize,
    /// Cells of the largest pressure change and burnt fraction.
    dp_cell: usize,
    burn_cell: usize,
}

/// Scratch for one step: allocated once, sized by the grid.
#[derive(Debug)]
struct Work {
    /// The exchange stage's result (stage 2).
    ex: ExchangeOut,
    /// Face fluxes of the residual (stages 5–6).
    faces: FaceFluxes,
    /// The drag stage's result (stage 4).
    mob: Mobilities,
    /// The solid as the cells see it at the start of the step (stage 1) and its predicted
    /// velocity (stage 3).
    solid: SolidCells,
    /// Per-step constants of the cells (stages 3–4).
    cell: StepCells,
    /// The state of the outer iteration's trial pressure (stages 5–6).
    trial: Trial,
    /// The pressure's part of the solid's nodal velocity increment
    /// ([`SolidPressureGradient::Faces`]), per node, x and y.
    node_dp: [Vec<f64>; 2],
    /// Where the step's changes were largest (stage 9).
    limits: LimitCells,
    // Per-step constants of the interior faces (x-faces then y-faces, grid face
    // indexing), the same expressions the face flux evaluates, hoisted out of the outer
    // iterations: mean mobilities, mean predicted velocities, the upwind densities of
    // either side, mean densities.
    xc: FaceConstants,
    yc: FaceConstants,
}

impl Work {
    fn new(grid: &Grid) -> Self {
        let n = grid.n_cells();
        let nxf = grid.n_xfaces();
        let nyf = grid.n_yfaces();
        let c = || vec![0.0; n];
        Self {
            ex: ExchangeOut {
                burn_momentum: [c(), c()],
                solid_mass_near: c(),
                gas_mass: c(),
                gas_temperature: c(),
                solid_mass: c(),
                solid_temperature: c(),
                relaxation: c(),
                burnt: c(),
                rate: c(),
                gas_velocity: [c(), c()],
                source_energy: c(),
                heat_coefficient: c(),
            },
            faces: [AxisFluxes::new(nxf), AxisFluxes::new(nyf)],
            mob: Mobilities {
                gas_hat: [c(), c()],
                solid_hat: [c(), c()],
                beta_gas: [c(), c()],
                beta_solid: [c(), c()],
                kappa_gas: [c(), c()],
                kappa_solid: [c(), c()],
                gas_memory: [c(), c()],
                solid_memory: [c(), c()],
                drag: c(),
                kgs: c(),
            },
            solid: SolidCells {
                mass: c(),
                mass_near: c(),
                temperature: c(),
                velocity: [c(), c()],
                contact: c(),
                contact_slope: c(),
            },
            cell: StepCells {
                rho_gas: c(),
                rho_solid: c(),
                theta_gas: c(),
                gas_enthalpy: c(),
                solid_share: c(),
                viscous_force: [c(), c()],
                slope_gas: [c(), c()],
                slope_solid: [c(), c()],
                slip: c(),
            },
            trial: Trial {
                pressure: c(),
                grad_p: [c(), c()],
                force_shift: [c(), c()],
                gas_velocity: [c(), c()],
                gas_kinetic: c(),
                gas_mass: c(),
                gas_enthalpy: c(),
                solid_mass: c(),
                gas_temperature: c(),
                solid_temperature: c(),
                residual: c(),
                newton_rhs: c(),
                jacobian_diagonal: c(),
                gas_momentum: [c(), c()],
                work: c(),
                dissipation: c(),
                drag_heat: c(),
                outflow_gas: 0.0,
                outflow_enthalpy: 0.0,
            },
            node_dp: [vec![0.0; grid.n_nodes()], vec![0.0; grid.n_nodes()]],
            limits: LimitCells {
                max_dtemp: 0.0,
                dtemp_cell: 0,
                dp_cell: 0,
                burn_cell: 0,
            },
            xc: FaceConstants::new(nxf),
            yc: FaceConstants::new(nyf),
        }
    }
}

/// Constants of the interior faces over one step (see [`Work`]).
#[derive(Debug)]
struct FaceConstants {
    bg: Vec<f64>,
    bs: Vec<f64>,
    ug0: Vec<f64>,
    us0: Vec<f64>,
    qg_lo: Vec<f64>,
    qg_hi: Vec<f64>,
    qs_lo: Vec<f64>,
    qs_hi: Vec<f64>,
    rg: Vec<f64>,
    rs: Vec<f64>,
}

impl FaceConstants {
    fn new(n: usize) -> Self {
        let f = || vec![0.0; n];
        Self {
            bg: f(),
            bs: f(),
            ug0: f(),
            us0: f(),
            qg_lo: f(),
            qg_hi: f(),
            qs_lo: f(),
            qs_hi: f(),
            rg: f(),
            rs: f(),
        }
    }

    /// Face `f` between cells `lo` and `hi` along `axis` (0 = x); `memory` is the last
    /// step's face gas velocity minus the mean of its cells' (0 without
    /// [`Params::face_velocity_memory`]).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn set(
        &mut self,
        w: &Work,
        f: usize,
        lo: usize,
        hi: usize,
        axis: usize,
        v: f64,
        advect2: bool,
        memory: f64,
    ) {
        let (uhg, uhs) = (&w.mob.gas_hat[axis], &w.mob.solid_hat[axis]);
        let (uhg_lo, uhg_hi, uhs_lo, uhs_hi) = (uhg[lo], uhg[hi], uhs[lo], uhs[hi]);
        let (sg, ss) = (&w.cell.slope_gas[axis], &w.cell.slope_solid[axis]);
        let (sg_lo, sg_hi, ss_lo, ss_hi) = (sg[lo], sg[hi], ss[lo], ss[hi]);
        let (bg, bs) = (&w.mob.beta_gas[axis], &w.mob.beta_solid[axis]);
        self.bg[f] = 0.5 * (bg[lo] + bg[hi]);
        self.bs[f] = 0.5 * (bs[lo] + bs[hi]);
        self.ug0[f] = 0.5 * (uhg_lo + uhg_hi);
        self.us0[f] = 0.5 * (uhs_lo + uhs_hi);
        if memory != 0.0 {
            // The old gas velocity's part of both phases' û taken at the face's own old
            // gas velocity.
            let (cg, cs) = (&w.mob.gas_memory[axis], &w.mob.solid_memory[axis]);
            self.ug0[f] += 0.5 * (cg[lo] + cg[hi]) * memory;
            self.us0[f] += 0.5 * (cs[lo] + cs[hi]) * memory;
        }
        self.qg_lo[f] = w.ex.gas_mass[lo] / v + if advect2 { 0.5 * sg_lo } else { 0.0 };
        self.qg_hi[f] = w.ex.gas_mass[hi] / v - if advect2 { 0.5 * sg_hi } else { 0.0 };
        self.qs_lo[f] = w.ex.solid_mass[lo] / v + if advect2 { 0.5 * ss_lo } else { 0.0 };
        self.qs_hi[f] = w.ex.solid_mass[hi] / v - if advect2 { 0.5 * ss_hi } else { 0.0 };
        self.rg[f] = 0.5 * (w.cell.rho_gas[lo] + w.cell.rho_gas[hi]);
        self.rs[f] = 0.5 * (w.cell.rho_solid[lo] + w.cell.rho_solid[hi]);
    }
}

/// One two-phase simulation: grid, boundaries, material, numerical parameters, state,
/// and all work space of the step.
#[derive(Debug)]
pub struct Model {
    grid: Grid,
    boundaries: Boundaries,
    material: Material,
    params: Params,
    coupling: Vec<f64>,
    time: f64,
    steps: u64,
    gas: GasState,
    solid: SolidPhase,
    budgets: Budgets,
    heat_solid: Vec<f64>,
    heat_gas: Vec<f64>,
    view: CellView,
    system: PressureSystem,
    /// Anderson mixing of the outer iterations.
    anderson: crate::anderson::Anderson,
    /// Scratch: 1/p weights of the mixing, and the plain update.
    anderson_weight: Vec<f64>,
    anderson_plain: Vec<f64>,
    w: Work,
    /// Face-normal relative velocity `ug − us` of the last step (x-faces, y-faces).
    face_slip_x: Vec<f64>,
    face_slip_y: Vec<f64>,
    /// The last step's face gas velocity minus the mean of its cells' (x-faces, y-faces).
    face_memory_x: Vec<f64>,
    face_memory_y: Vec<f64>,
    /// The cells whose tangential gas velocity a moving wall holds (decision A9).
    plate: Vec<PlateCell>,
}

/// A cell of the first layer next to a moving wall, with the axis along the wall.
#[derive(Debug, Clone, Copy)]
struct PlateCell {
    cell: usize,
    side: Side,
    axis: usize,
}

#[inline]
fn van_leer(a: f64, b: f64) -> f64 {
    if a * b <= 0.0 {
        0.0
    } else {
        2.0 * a * b / (a + b)
    }
}

impl Model {
    /// Builds a model.
    ///
    /// `gas` gives pressure, gas temperature, gas mass and velocity per cell;
    /// `particles` the solid (may be empty for a gas-only problem). The gas mass of a
    /// consistent initial state is `(1 − θs) ρg(p, Tg) V` with `θs` the particles'
    /// volume per cell; the first step's pressure equation absorbs any mismatch.
    ///
    /// # Errors
    /// [`SetupError`] for invalid parameters, boundaries, material, state or particles.
    pub fn new(
        grid: Grid,
        boundaries: Boundaries,
        material: Material,
        params: Params,
        gas: GasState,
        particles: ignis_pic::Particles,
    ) -> Result<Self, SetupError> {
        params.validate()?;
        boundaries
            .validate()
            .map_err(|(field, message)| SetupError::InvalidBoundary { field, message })?;
        material
            .validate()
            .map_err(|e| SetupError::InvalidMaterial(e.to_string()))?;
        let n = grid.n_cells();
        for (field, v, positive) in [
            ("pressure", &gas.pressure, true),
            ("temperature", &gas.temperature, true),
            ("mass", &gas.mass, false),
            ("velocity_x", &gas.velocity_x, false),
            ("velocity_y", &gas.velocity_y, false),
        ] {
            if v.len() != n {
                return Err(SetupError::InvalidState {
                    field: field.into(),
                    message: format!("has {} values, the grid has {n} cells", v.len()),
                });
            }
            if let Some((c, x)) = v.iter().enumerate().find(|(_, x)| {
                !x.is_finite() || (positive && **x <= 0.0) || (field == "mass" && **x < 0.0)
            }) {
                return Err(SetupError::InvalidState {
                    field: field.into(),
                    message: format!("value {x} in cell {c} is invalid"),
                });
            }
        }
        let solid = SolidPhase::new(
            &grid,
            &boundaries,
            &material,
            particles,
            params.solid_stress,
            params.solid_cell_view,
        )?;
        let coupling = boundaries.coupling_factors(&grid).into_vec();
        let mut plate = Vec::new();
        for side in Side::ALL {
            if let BoundaryCondition::MovingWall {
                phase,
                gas_condition: GasWallCondition::Layer,
                ..
            } = *boundaries.side(side)
            {
                if phase.includes_gas() {
                    let axis = 1 - side.normal_axis();
                    plate.extend(grid.cells_next_to(side, 1).map(|cell| PlateCell {
                        cell,
                        side,
                        axis,
                    }));
                }
            }
        }
        let mut model = Self {
            face_slip_x: vec![0.0; grid.n_xfaces()],
            face_slip_y: vec![0.0; grid.n_yfaces()],
            face_memory_x: vec![0.0; grid.n_xfaces()],
            face_memory_y: vec![0.0; grid.n_yfaces()],
            plate,
            system: PressureSystem::new(grid.nx(), grid.ny()),
            anderson: crate::anderson::Anderson::new(grid.n_cells()),
            anderson_weight: vec![0.0; grid.n_cells()],
            anderson_plain: vec![0.0; grid.n_cells()],
            w: Work::new(&grid),
            view: CellView::new(n),
            heat_solid: vec![0.0; n],
            heat_gas: vec![0.0; n],
            budgets: Budgets::default(),
            grid,
            boundaries,
            material,
            params,
            coupling,
            time: 0.0,
            steps: 0,
            gas,
            solid,
        };
        model.refresh_view();
        model.budgets.enthalpy_initial = model.budgets.enthalpy;
        Ok(model)
    }

    /// Restores a model from a checkpoint taken on the same grid, boundaries,
    /// material and parameters.
    ///
    /// # Errors
    /// As [`Model::new`].
    pub fn from_checkpoint(
        grid: Grid,
        boundaries: Boundaries,
        material: Material,
        params: Params,
        checkpoint: Checkpoint,
    ) -> Result<Self, SetupError> {
        let mut m = Self::new(
            grid,
            boundaries,
            material,
            params,
            checkpoint.gas,
            checkpoint.particles,
        )?;
        m.time = checkpoint.time;
        m.steps = checkpoint.steps;
        m.heat_solid = checkpoint.heat_solid;
        m.heat_gas = checkpoint.heat_gas;
        m.budgets = checkpoint.budgets;
        if checkpoint.face_slip_x.len() == m.face_slip_x.len()
            && checkpoint.face_slip_y.len() == m.face_slip_y.len()
        {
            m.face_slip_x = checkpoint.face_slip_x;
            m.face_slip_y = checkpoint.face_slip_y;
        }
        if checkpoint.face_memory_x.len() == m.face_memory_x.len()
            && checkpoint.face_memory_y.len() == m.face_memory_y.len()
        {
            m.face_memory_x = checkpoint.face_memory_x;
            m.face_memory_y = checkpoint.face_memory_y;
        }
        m.refresh_view();
        Ok(m)
    }

    /// The full state for a bit-exact restart.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            time: self.time,
            steps: self.steps,
            gas: self.gas.clone(),
            particles: self.solid.particles().clone(),
            budgets: self.budgets,
            heat_solid: self.heat_solid.clone(),
            heat_gas: self.heat_gas.clone(),
            face_slip_x: self.face_slip_x.clone(),
            face_slip_y: self.face_slip_y.clone(),
            face_memory_x: self.face_memory_x.clone(),
            face_memory_y: self.face_memory_y.clone(),
        }
    }

    /// Model time, s.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }
    /// The material.
    pub fn material(&self) -> &Material {
        &self.material
    }
    /// The numerical parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// Gas state and pressure per cell.
    pub fn gas(&self) -> &GasState {
        &self.gas
    }
    /// Pressure per cell, Pa.
    pub fn pressure(&self) -> &[f64] {
        &self.gas.pressure
    }
    /// Gas temperature per cell, K.
    pub fn gas_temperature(&self) -> &[f64] {
        &self.gas.temperature
    }
    /// The solid mass per cell, kg/m, that the last step's volume constraint assumed at the
    /// end of the step: the exchange's solid mass minus the predicted face fluxes of the
    /// pressure equation. The particles' smooth mass after the step,
    /// [`CellView::solid_mass`], differs from it by the solid the particles did not move
    /// as the pressure equation predicted (docs/numerics.md, "How the pressure moves the
    /// solid"); the next step starts with that difference in its volume residual.
    pub fn constraint_solid_mass(&self) -> &[f64] {
        &self.w.trial.solid_mass
    }
    /// Derived cell fields (θg, densities, solid temperature and velocity, rate).
    pub fn cells(&self) -> &CellView {
        &self.view
    }
    /// The solid mass per cell that the next step's exchange, reaction and heat sources
    /// act on (the particles in the cell view of `Params::solid_cell_view`), kg/m. It
    /// differs from the smooth [`CellView::solid_mass`] of the volume fraction where
    /// particles straddle cells, and with the nearest-cell view it is zero in a cell
    /// without particle centres (a burnt-out hot cell still holds the smooth solid of its
    /// neighbours' particles).
    pub fn exchange_solid_mass(&self) -> &[f64] {
        &self.w.solid.mass_near
    }
    /// The solid particles.
    pub fn particles(&self) -> &ignis_pic::Particles {
        self.solid.particles()
    }
    /// Conservation budgets.
    pub fn budgets(&self) -> Budgets {
        self.budgets
    }

    /// Gas mass fluxes of the last step through the x-faces and the y-faces (kg/s per
    /// m of depth, positive along +x / +y; grid face indexing).
    pub fn gas_mass_flux(&self) -> (&[f64], &[f64]) {
        (&self.w.faces[0].gas_mass, &self.w.faces[1].gas_mass)
    }

    /// Face-normal relative velocities `ug − us` of the last step on the x-faces and the
    /// y-faces (m/s, grid face indexing; zero on walls): what the exchange slip of the
    /// next step is made of (decision A17).
    pub fn face_slip(&self) -> (&[f64], &[f64]) {
        (&self.face_slip_x, &self.face_slip_y)
    }

    /// Sets the volumetric heat sources per cell (decision A8): `q_s` on the solid and
    /// `q_g` on the gas, W per m³ of cell volume, applied in the enthalpy equations
    /// until changed. A source on a phase absent from a cell heats the other phase.
    ///
    /// # Panics
    /// If a slice does not have one value per cell.
    pub fn set_heat_sources(&mut self, solid: &[f64], gas: &[f64]) {
        self.heat_solid.copy_from_slice(solid);
        self.heat_gas.copy_from_slice(gas);
    }

    /// Switches all heat sources off.
    pub fn clear_heat_sources(&mut self) {
        self.heat_solid.fill(0.0);
        self.heat_gas.fill(0.0);
    }

    /// Recomputes the derived cell view and the budgets from the state, and the cells'
    /// exchange slip (`w.cell.slip`, A17) that the next step uses.
    fn refresh_view(&mut self) {
        let v = self.grid.cell_volume();
        let m = self.material;
        self.solid.gather(
            &self.grid,
            &mut self.w.solid.mass,
            &mut self.w.solid.mass_near,
            &mut self.w.solid.temperature,
            &mut self.w.solid.velocity,
        );
        let mut ke = 0.0;
        let mut gas_mass = 0.0;
        let mut gas_h = 0.0;
        for c in 0..self.grid.n_cells() {
            let p = self.gas.pressure[c];
            let tg = self.gas.temperature[c];
            let mg = self.gas.mass[c];
            let ts = if self.w.solid.mass_near[c] > 0.0 || self.w.solid.mass[c] > 0.0 {
                self.w.solid.temperature[c]
            } else {
                tg
            };
            let rg = m.gas_density(p, tg);
            self.view.theta_g[c] = mg / (rg * v);
            self.view.density_gas[c] = rg;
            self.view.density_solid[c] = m.solid_density(p, ts);
            self.view.temperature_solid[c] = ts;
            self.view.solid_mass[c] = self.w.solid.mass[c];
            self.view.velocity_solid_x[c] = self.w.solid.velocity[0][c];
            self.view.velocity_solid_y[c] = self.w.solid.velocity[1][c];
            gas_h += mg * m.gas_enthalpy(tg);
            let (ux, uy) = (self.gas.velocity_x[c], self.gas.velocity_y[c]);
            ke += 0.5 * mg * (ux * ux + uy * uy);
            gas_mass += mg;
        }
        match self.params.exchange_slip {
            ExchangeSlip::Faces => {
                self.cell_slip();
                self.view.exchange_slip.copy_from_slice(&self.w.cell.slip);
            }
            ExchangeSlip::CellMean => {
                for c in 0..self.grid.n_cells() {
                    self.view.exchange_slip[c] = (self.gas.velocity_x[c]
                        - self.w.solid.velocity[0][c])
                        .hypot(self.gas.velocity_y[c] - self.w.solid.velocity[1][c]);
                }
            }
        }
        // The solid budgets come from the particles themselves (Σ m_p, Σ m_p hs(T_p)):
        // that is what is conserved; the cell gathers above only serve the view.
        let t = self.solid.particles().totals();
        self.budgets.gas_mass = gas_mass;
        self.budgets.solid_mass = t.mass;
        let solid_h = m.solid_enthalpy_of_sums(t.mass, t.mass_temperature);
        self.budgets.enthalpy = solid_h + gas_h;
        self.budgets.kinetic_energy = ke + t.kinetic_energy;
    }

    /// Advances the model by `dt` seconds (one coupled step, docs/numerics.md "Stages
    /// of one step of length Δt"). On error the state is unchanged.
    ///
    /// # Errors
    /// [`StepError`] for a rejected step: retry with a smaller Δt.
    pub fn step(&mut self, dt: f64) -> Result<StepInfo, StepError> {
        self.step_impl(dt, None)
    }

    /// [`Model::step`], rejecting (state unchanged) a step whose burnt fraction,
    /// temperature change or pressure change exceeds [`Params::step_overshoot`] times its
    /// limit ([`Params::max_burn_fraction`], [`Params::max_temperature_change`],
    /// [`Params::max_pressure_change`], each times [`Params::time_step_factor`]):
    /// [`StepError::TooLong`] then carries the Δt the limits give, to retry with. This is
    /// the step the driver takes; [`Model::step`] accepts any step (for fixed-Δt
    /// verification).
    ///
    /// # Errors
    /// As [`Model::step`], and [`StepError::TooLong`].
    pub fn step_within_limits(&mut self, dt: f64) -> Result<StepInfo, StepError> {
        self.step_impl(dt, Some(self.params.step_overshoot))
    }

    fn step_impl(&mut self, dt: f64, overshoot: Option<f64>) -> Result<StepInfo, StepError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(StepError::BadTimeStep { dt });
        }
        let timers = self.params.stage_timers;
        let mut stages = StageSeconds::default();
        let mut clock = timers.then(Instant::now);
        let lap = |slot: &mut f64, clock: &mut Option<Instant>| {
            if let Some(t0) = clock {
                let now = Instant::now();
                *slot += (now - *t0).as_secs_f64();
                *clock = Some(now);
            }
        };

        // 1. Particles -> nodes -> cells.
        self.solid.particles_to_grid(&self.grid);
        self.solid.gather(
            &self.grid,
            &mut self.w.solid.mass,
            &mut self.w.solid.mass_near,
            &mut self.w.solid.temperature,
            &mut self.w.solid.velocity,
        );
        lap(&mut stages.particles_to_grid, &mut clock);

        // 2. Cell-local exchange, reaction and heat sources at the old pressure, with the
        //    slip of the last step's faces (A17; `w.cell.slip`, kept by `refresh_view`).
        self.exchange(dt)?;
        lap(&mut stages.exchange, &mut clock);

        // 3. Explicit forces, implicit drag in closed form per cell.
        let with_contact = self.params.contact.is_on();
        if with_contact {
            for c in 0..self.grid.n_cells() {
                let theta_g = self.view.theta_g[c];
                let (pi, slope) = if self.w.solid.mass[c] > 0.0 {
                    self.params.contact.at(theta_g)
                } else {
                    (0.0, 0.0)
                };
                self.w.solid.contact[c] = pi;
                self.w.solid.contact_slope[c] = slope;
            }
        }
        let contact = with_contact.then_some(ContactCells {
            stress: &self.w.solid.contact,
            slope: &self.w.solid.contact_slope,
        });
        let solid_iterations = self
            .solid
            .predict(
                &self.grid,
                &self.boundaries,
                dt,
                self.time,
                &mut self.w.solid.velocity,
                self.params.solid_fixed,
                contact,
                self.params.solid_tolerance,
                self.params.solid_max_iterations,
            )
            .map_err(|info| StepError::SolidMomentum {
                time: self.time,
                iterations: info.iterations,
                residual: info.residual,
            })?;
        self.forces_and_drag(dt);
        lap(&mut stages.drag, &mut clock);

        // 4. Pressure: outer iterations on the volume constraint.
        let (outer_iterations, outer_residual, linear_iterations, direct) =
            self.solve_pressure(dt, &mut stages, timers)?;
        let mut clock = timers.then(Instant::now);

        // 5. Range checks and the step's accuracy before anything is committed.
        self.check_new_state()?;
        let (burn_frac, max_dp, max_dtg) = self.measure_changes();
        if let Some(overshoot) = overshoot {
            let (ok, limit) = self.accuracy_dt(dt, burn_frac, max_dp, max_dtg);
            if dt > overshoot * ok {
                return Err(StepError::TooLong {
                    time: self.time,
                    dt,
                    suggested: ok,
                    limit,
                    cell: self.limit_cell(limit),
                });
            }
        }

        // The solid's end-of-step nodal velocities (a CG with stiff increments, which
        // may fail: before anything is committed).
        let stiff_iterations = self.solid_final_velocities()?;

        // 6. Commit: gas transport with the same face fluxes, velocities, budgets.
        self.commit_gas(dt);
        lap(&mut stages.transport, &mut clock);

        // 7. Solid: velocity increments to nodes, burn, G2P.
        let (sec_burn, sec_p2g) = self.commit_solid(dt);
        self.hold_plate_gas();
        self.view.drag_coefficient.copy_from_slice(&self.w.mob.kgs);
        self.view
            .heat_exchange_coefficient
            .copy_from_slice(&self.w.ex.heat_coefficient);
        lap(&mut stages.grid_to_particles, &mut clock);
        stages.grid_to_particles -= sec_burn + sec_p2g;
        stages.particle_burn += sec_burn;
        stages.particles_to_grid += sec_p2g;

        self.time += dt;
        self.steps += 1;
        self.refresh_view();

        // 8. Next time step.
        let (dt_next, limit) = self.next_dt(dt, burn_frac, max_dp, max_dtg);
        let limit_cell = self.limit_cell(limit);
        Ok(StepInfo {
            dt,
            time: self.time,
            dt_next,
            limit,
            limit_cell,
            outer_iterations,
            outer_residual,
            linear_iterations,
            solid_iterations: solid_iterations + stiff_iterations,
            direct_solver: direct,
            max_burn_fraction: burn_frac,
            max_pressure_change: max_dp,
            stage_seconds: stages,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An interior face's predicted velocities with the memory: each phase's `û_f` is the
    /// mean of its cells' `û` plus the mean of their memory weights times the face's
    /// memory `δ_f` (docs/numerics.md, "The face velocity's memory"); without memory, the
    /// mean alone.
    #[test]
    fn face_constants_add_the_memory_to_both_phases() {
        let grid = Grid::new(2, 1, 2e-3, 1e-3, [0.0, 0.0]).unwrap();
        let mut w = Work::new(&grid);
        let (lo, hi) = (grid.cell(0, 0), grid.cell(1, 0));
        let f = grid.xface(1, 0);
        let (ug, us, cg, cs) = ([3.0, -1.0], [0.5, 0.25], [0.9, 0.7], [0.2, 0.6]);
        for (k, c) in [lo, hi].into_iter().enumerate() {
            w.mob.gas_hat[0][c] = ug[k];
            w.mob.solid_hat[0][c] = us[k];
            w.mob.gas_memory[0][c] = cg[k];
            w.mob.solid_memory[0][c] = cs[k];
        }
        let delta = 0.125;
        let mut fc = FaceConstants::new(grid.n_xfaces());
        fc.set(&w, f, lo, hi, 0, grid.cell_volume(), false, delta);
        let mean = |a: [f64; 2]| 0.5 * (a[0] + a[1]);
        assert_eq!(fc.ug0[f], mean(ug) + mean(cg) * delta);
        assert_eq!(fc.us0[f], mean(us) + mean(cs) * delta);
        fc.set(&w, f, lo, hi, 0, grid.cell_volume(), false, 0.0);
        assert_eq!(fc.ug0[f], mean(ug));
        assert_eq!(fc.us0[f], mean(us));
    }
}
