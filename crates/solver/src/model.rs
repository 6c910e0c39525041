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

use crate::exchange::{integrate_cell, ExchangeInput, ExchangeLaws, LocalState};
use crate::params::{
    Advection, DtLimit, ExchangeSlip, Params, Quantity, ReactionModel, SetupError, StageSeconds,
    StepError, StepInfo,
};
use crate::pressure::PressureSystem;
use crate::solid::SolidPhase;

mod commit;
mod outer;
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
}

/// Mass below which a phase counts as absent in a cell: this fraction of the cell
/// volume times 1 kg/m³ (vanishing phases).
const MASS_FLOOR: f64 = 1e-14;

/// Volume fraction below which a phase of a cell counts as vanishing for the
/// temperature-change limit of Δt, and a vanishing gas for the pressure-change limit
/// (docs/numerics.md, time-step rules).
pub const VANISHING_FRACTION: f64 = 1e-6;

/// Scratch for one step: allocated once, sized by the grid.
#[derive(Debug)]
struct Work {
    // cells
    ms: Vec<f64>,
    ulx: Vec<f64>,
    uly: Vec<f64>,
    kel: Vec<f64>,
    hg1: Vec<f64>,
    burn_px: Vec<f64>,
    burn_py: Vec<f64>,
    mst: Vec<f64>,
    ms1t: Vec<f64>,
    ts: Vec<f64>,
    usx: Vec<f64>,
    usy: Vec<f64>,
    mg1: Vec<f64>,
    tg1: Vec<f64>,
    ms1: Vec<f64>,
    ts1: Vec<f64>,
    ts_new: Vec<f64>,
    kx: Vec<f64>,
    share_s: Vec<f64>,
    burnt: Vec<f64>,
    rate: Vec<f64>,
    ugx1: Vec<f64>,
    ugy1: Vec<f64>,
    theta_g0: Vec<f64>,
    rho_g: Vec<f64>,
    rho_s: Vec<f64>,
    uhgx: Vec<f64>,
    uhgy: Vec<f64>,
    uhsx: Vec<f64>,
    uhsy: Vec<f64>,
    /// Mobilities per axis: `u_k = û_k − β_k ∂p` along x and along y (equal except in
    /// the cells whose tangential gas velocity a moving wall holds, decision A9).
    beta_gx: Vec<f64>,
    beta_gy: Vec<f64>,
    beta_sx: Vec<f64>,
    beta_sy: Vec<f64>,
    /// Relative velocity the exchange laws see per cell (decision A17), m/s.
    slip: Vec<f64>,
    p: Vec<f64>,
    gpx: Vec<f64>,
    gpy: Vec<f64>,
    mg_new: Vec<f64>,
    hg_new: Vec<f64>,
    ms_new: Vec<f64>,
    tg_new: Vec<f64>,
    resid: Vec<f64>,
    rhs: Vec<f64>,
    momx: Vec<f64>,
    momy: Vec<f64>,
    qs: Vec<f64>,
    sqx_g: Vec<f64>,
    sqy_g: Vec<f64>,
    sqx_s: Vec<f64>,
    sqy_s: Vec<f64>,
    jdiag: Vec<f64>,
    // faces (x then y): mass flux (kg/s per m), enthalpy flux, momentum fluxes,
    // solid mass flux
    fxg: Vec<f64>,
    fxh: Vec<f64>,
    fxmx: Vec<f64>,
    fxmy: Vec<f64>,
    fxk: Vec<f64>,
    fxs: Vec<f64>,
    fyg: Vec<f64>,
    fyh: Vec<f64>,
    fymx: Vec<f64>,
    fymy: Vec<f64>,
    fyk: Vec<f64>,
    pnx: Vec<f64>,
    pny: Vec<f64>,
    work: Vec<f64>,
    diss: Vec<f64>,
    /// Drag conductance `V θsθg Kgs` of the momentum update per cell (kg/s per m) and
    /// the drag heat of the step (J/m).
    drag: Vec<f64>,
    dheat: Vec<f64>,
    /// Kgs and Ke the laws gave this step, times the coupling factor (for the view).
    kgs: Vec<f64>,
    ke: Vec<f64>,
    fys: Vec<f64>,
    /// Face-normal relative velocity `ug − us` of the last evaluation, x-faces and
    /// y-faces (zero on walls), m/s.
    wfx: Vec<f64>,
    wfy: Vec<f64>,
    // Per-step constants of the interior faces (x-faces then y-faces, grid face
    // indexing), the same expressions the face flux evaluates, hoisted out of the outer
    // iterations: mean mobilities, mean predicted velocities, the upwind densities of
    // either side, mean densities.
    xc: FaceConstants,
    yc: FaceConstants,
    // boundary outflow of this evaluation
    out_gas: f64,
    out_enthalpy: f64,
    max_dtemp: f64,
    /// Cells of the largest temperature change, pressure change and burnt fraction.
    dtemp_cell: usize,
    dp_cell: usize,
    burn_cell: usize,
}

impl Work {
    fn new(grid: &Grid) -> Self {
        let n = grid.n_cells();
        let nxf = grid.n_xfaces();
        let nyf = grid.n_yfaces();
        let c = || vec![0.0; n];
        let fx = || vec![0.0; nxf];
        let fy = || vec![0.0; nyf];
        Self {
            ms: c(),
            ulx: c(),
            uly: c(),
            kel: c(),
            hg1: c(),
            burn_px: c(),
            burn_py: c(),
            mst: c(),
            ms1t: c(),
            ts: c(),
            usx: c(),
            usy: c(),
            mg1: c(),
            tg1: c(),
            ms1: c(),
            ts1: c(),
            ts_new: c(),
            kx: c(),
            share_s: c(),
            burnt: c(),
            rate: c(),
            ugx1: c(),
            ugy1: c(),
            theta_g0: c(),
            rho_g: c(),
            rho_s: c(),
            uhgx: c(),
            uhgy: c(),
            uhsx: c(),
            uhsy: c(),
            beta_gx: c(),
            beta_gy: c(),
            beta_sx: c(),
            beta_sy: c(),
            slip: c(),
            wfx: fx(),
            wfy: fy(),
            p: c(),
            gpx: c(),
            gpy: c(),
            mg_new: c(),
            hg_new: c(),
            ms_new: c(),
            tg_new: c(),
            resid: c(),
            rhs: c(),
            momx: c(),
            momy: c(),
            qs: c(),
            sqx_g: c(),
            sqy_g: c(),
            sqx_s: c(),
            sqy_s: c(),
            jdiag: c(),
            fxg: fx(),
            fxh: fx(),
            fxmx: fx(),
            fxmy: fx(),
            fxk: fx(),
            fxs: fx(),
            fyg: fy(),
            fyh: fy(),
            fymx: fy(),
            fymy: fy(),
            fyk: fy(),
            pnx: c(),
            pny: c(),
            work: c(),
            diss: c(),
            drag: c(),
            dheat: c(),
            kgs: c(),
            ke: c(),
            fys: fy(),
            xc: FaceConstants::new(nxf),
            yc: FaceConstants::new(nyf),
            out_gas: 0.0,
            out_enthalpy: 0.0,
            max_dtemp: 0.0,
            dtemp_cell: 0,
            dp_cell: 0,
            burn_cell: 0,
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

    /// Face `f` between cells `lo` and `hi` along `axis` (0 = x).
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
    ) {
        let (uhg_lo, uhg_hi, uhs_lo, uhs_hi, sg_lo, sg_hi, ss_lo, ss_hi) = if axis == 0 {
            (
                w.uhgx[lo],
                w.uhgx[hi],
                w.uhsx[lo],
                w.uhsx[hi],
                w.sqx_g[lo],
                w.sqx_g[hi],
                w.sqx_s[lo],
                w.sqx_s[hi],
            )
        } else {
            (
                w.uhgy[lo],
                w.uhgy[hi],
                w.uhsy[lo],
                w.uhsy[hi],
                w.sqy_g[lo],
                w.sqy_g[hi],
                w.sqy_s[lo],
                w.sqy_s[hi],
            )
        };
        let (bg, bs) = if axis == 0 {
            (&w.beta_gx, &w.beta_sx)
        } else {
            (&w.beta_gy, &w.beta_sy)
        };
        self.bg[f] = 0.5 * (bg[lo] + bg[hi]);
        self.bs[f] = 0.5 * (bs[lo] + bs[hi]);
        self.ug0[f] = 0.5 * (uhg_lo + uhg_hi);
        self.us0[f] = 0.5 * (uhs_lo + uhs_hi);
        self.qg_lo[f] = w.mg1[lo] / v + if advect2 { 0.5 * sg_lo } else { 0.0 };
        self.qg_hi[f] = w.mg1[hi] / v - if advect2 { 0.5 * sg_hi } else { 0.0 };
        self.qs_lo[f] = w.ms1[lo] / v + if advect2 { 0.5 * ss_lo } else { 0.0 };
        self.qs_hi[f] = w.ms1[hi] / v - if advect2 { 0.5 * ss_hi } else { 0.0 };
        self.rg[f] = 0.5 * (w.rho_g[lo] + w.rho_g[hi]);
        self.rs[f] = 0.5 * (w.rho_s[lo] + w.rho_s[hi]);
    }
}

/// The laws of the exchange integrator chosen by [`Params::reaction`] and
/// [`Params::heat_exchange`], with the cell's coupling factor.
struct CellLaws<'a> {
    material: &'a Material,
    slip: f64,
    coupling: f64,
    reaction: ReactionModel,
    heat_exchange: bool,
}

impl ExchangeLaws for CellLaws<'_> {
    fn heat_exchange_coefficient(&self, s: &LocalState) -> f64 {
        if !self.heat_exchange {
            return 0.0;
        }
        let m = self.material;
        let t_select = m.regime_temperature(s.solid_temperature, s.gas_temperature);
        let rho_g = m.gas_density(s.pressure, s.gas_temperature);
        self.coupling * m.heat_exchange_coefficient(t_select, s.theta_g, rho_g, self.slip)
    }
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
    /// Derived cell fields (θg, densities, solid temperature and velocity, rate).
    pub fn cells(&self) -> &CellView {
        &self.view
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
        (&self.w.fxg, &self.w.fyg)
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
    /// exchange slip (`w.slip`, A17) that the next step uses.
    fn refresh_view(&mut self) {
        let v = self.grid.cell_volume();
        let m = self.material;
        self.solid.gather(
            &self.grid,
            &mut self.w.ms,
            &mut self.w.mst,
            &mut self.w.ts,
            &mut self.w.usx,
            &mut self.w.usy,
        );
        let mut ke = 0.0;
        let mut gas_mass = 0.0;
        let mut gas_h = 0.0;
        for c in 0..self.grid.n_cells() {
            let p = self.gas.pressure[c];
            let tg = self.gas.temperature[c];
            let mg = self.gas.mass[c];
            let ts = if self.w.mst[c] > 0.0 || self.w.ms[c] > 0.0 {
                self.w.ts[c]
            } else {
                tg
            };
            let rg = m.gas_density(p, tg);
            self.view.theta_g[c] = mg / (rg * v);
            self.view.density_gas[c] = rg;
            self.view.density_solid[c] = m.solid_density(p, ts);
            self.view.temperature_solid[c] = ts;
            self.view.solid_mass[c] = self.w.ms[c];
            self.view.velocity_solid_x[c] = self.w.usx[c];
            self.view.velocity_solid_y[c] = self.w.usy[c];
            gas_h += mg * m.gas_enthalpy(tg);
            let (ux, uy) = (self.gas.velocity_x[c], self.gas.velocity_y[c]);
            ke += 0.5 * mg * (ux * ux + uy * uy);
            gas_mass += mg;
        }
        match self.params.exchange_slip {
            ExchangeSlip::Faces => {
                self.cell_slip();
                self.view.exchange_slip.copy_from_slice(&self.w.slip);
            }
            ExchangeSlip::CellMean => {
                for c in 0..self.grid.n_cells() {
                    self.view.exchange_slip[c] = (self.gas.velocity_x[c] - self.w.usx[c])
                        .hypot(self.gas.velocity_y[c] - self.w.usy[c]);
                }
            }
        }
        // The solid budgets come from the particles themselves (Σ m_p, Σ m_p hs(T_p)):
        // that is what is conserved; the cell gathers above only serve the view.
        let t = self.solid.particles().totals();
        self.budgets.gas_mass = gas_mass;
        self.budgets.solid_mass = t.mass;
        let solid_h = m.h_formation_solid * t.mass
            + m.cp_solid * (t.mass_temperature - m.t_formation * t.mass);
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
            &mut self.w.ms,
            &mut self.w.mst,
            &mut self.w.ts,
            &mut self.w.usx,
            &mut self.w.usy,
        );
        lap(&mut stages.particles_to_grid, &mut clock);

        // 2. Cell-local exchange, reaction and heat sources at the old pressure, with the
        //    slip of the last step's faces (A17; `w.slip`, kept by `refresh_view`).
        self.exchange(dt)?;
        lap(&mut stages.exchange, &mut clock);

        // 3. Explicit forces, implicit drag in closed form per cell.
        let solid_iterations = self
            .solid
            .predict(
                &self.grid,
                &self.boundaries,
                dt,
                self.time,
                &mut self.w.usx,
                &mut self.w.usy,
                self.params.solid_fixed,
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

        // 6. Commit: gas transport with the same face fluxes, velocities, budgets.
        self.commit_gas(dt);
        lap(&mut stages.transport, &mut clock);

        // 7. Solid: velocity increments to nodes, burn, G2P.
        let (sec_burn, sec_p2g) = self.commit_solid(dt);
        self.hold_plate_gas();
        self.view.drag_coefficient.copy_from_slice(&self.w.kgs);
        self.view
            .heat_exchange_coefficient
            .copy_from_slice(&self.w.ke);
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
            solid_iterations,
            direct_solver: direct,
            max_burn_fraction: burn_frac,
            max_pressure_change: max_dp,
            stage_seconds: stages,
        })
    }

    /// The relative velocity the exchange laws see in each cell (decision A17): the root
    /// mean square of the face-normal relative velocities `ug − us` of the last step,
    /// per axis the mean of the cell's two faces, `s² = ½(w_l² + w_r²) + ½(w_b² + w_t²)`.
    /// A uniform flow gives |ug − us|; a symmetric outflow (w_r = −w_l) gives |w_l|,
    /// where the magnitude of the cell-centred relative velocity is zero.
    fn cell_slip(&mut self) {
        let g = self.grid;
        for j in 0..g.ny() {
            for i in 0..g.nx() {
                let (wl, wr) = (
                    self.face_slip_x[g.xface(i, j)],
                    self.face_slip_x[g.xface(i + 1, j)],
                );
                let (wb, wt) = (
                    self.face_slip_y[g.yface(i, j)],
                    self.face_slip_y[g.yface(i, j + 1)],
                );
                self.w.slip[g.cell(i, j)] =
                    (0.5 * (wl * wl + wr * wr) + 0.5 * (wb * wb + wt * wt)).sqrt();
            }
        }
    }

    fn exchange(&mut self, dt: f64) -> Result<(), StepError> {
        let n = self.grid.n_cells();
        let v = self.grid.cell_volume();
        let m = self.material;
        let w = &mut self.w;
        let scale = m.gas_constant_molar / m.activation_energy;
        let t_floor = m.t_reference;
        w.max_dtemp = 0.0;
        let burn_px_ = &mut w.burn_px[..n];
        let burn_py_ = &mut w.burn_py[..n];
        let burnt_ = &mut w.burnt[..n];
        let kx_ = &mut w.kx[..n];
        let ke_ = &mut w.ke[..n];
        let mg1_ = &mut w.mg1[..n];
        let ms_ = &w.ms[..n];
        let ms1_ = &mut w.ms1[..n];
        let ms1t_ = &mut w.ms1t[..n];
        let mst_ = &w.mst[..n];
        let qs_ = &mut w.qs[..n];
        let rate_ = &mut w.rate[..n];
        let tg1_ = &mut w.tg1[..n];
        let ts_ = &w.ts[..n];
        let ts1_ = &mut w.ts1[..n];
        let ugx1_ = &mut w.ugx1[..n];
        let ugy1_ = &mut w.ugy1[..n];
        let usx_ = &w.usx[..n];
        let usy_ = &w.usy[..n];
        for c in 0..n {
            let p = self.gas.pressure[c];
            let mg = self.gas.mass[c];
            let tg = self.gas.temperature[c];
            // Nearest-cell solid (see solid.rs): what the particles of this cell hold.
            let ms = mst_[c];
            // A cell with no particle centre but smooth solid mass (particles of the
            // neighbouring cells reach into it through the shape functions) keeps that
            // solid's own temperature: its density enters the pressure equation, and
            // with Ts := Tg an expanding gas would cool the smooth solid with it, whose
            // thermal contraction frees volume for more expansion (a run-away to 0 K).
            let smooth_solid = ms_[c] > 0.0;
            let ts = if ms > 0.0 || smooth_solid { ts_[c] } else { tg };
            // Option `smooth_solid_exchange`: such a cell's gas exchanges heat with the
            // smooth solid (inert: nothing of it burns here).
            let smooth_exchange = self.params.smooth_solid_exchange && ms == 0.0 && smooth_solid;
            let ms_ex = if smooth_exchange { ms_[c] } else { ms };
            let theta_s = (ms_ex / (m.solid_density(p, ts) * v)).clamp(0.0, 1.0);
            let theta_g = (mg / (m.gas_density(p, tg) * v)).clamp(0.0, 1.0);
            let qs = self.heat_solid[c];
            let qg = self.heat_gas[c];
            let active = ms_ex > 0.0 || qs != 0.0 || qg != 0.0;
            if !active || ms + mg <= 0.0 {
                ms1_[c] = ms_[c];
                ms1t_[c] = ms;
                mg1_[c] = mg;
                ts1_[c] = ts;
                tg1_[c] = tg;
                burnt_[c] = 0.0;
                burn_px_[c] = 0.0;
                burn_py_[c] = 0.0;
                kx_[c] = 0.0;
                ke_[c] = 0.0;
                rate_[c] = 0.0;
                qs_[c] = 0.0;
                ugx1_[c] = self.gas.velocity_x[c];
                ugy1_[c] = self.gas.velocity_y[c];
                continue;
            }
            let slip = match self.params.exchange_slip {
                ExchangeSlip::Faces => w.slip[c],
                ExchangeSlip::CellMean => ((self.gas.velocity_x[c] - usx_[c]).powi(2)
                    + (self.gas.velocity_y[c] - usy_[c]).powi(2))
                .sqrt(),
            };
            let laws = CellLaws {
                material: &m,
                slip,
                coupling: self.coupling[c],
                reaction: if smooth_exchange {
                    ReactionModel::Inert
                } else {
                    self.params.reaction
                },
                heat_exchange: self.params.heat_exchange,
            };
            let input = ExchangeInput {
                volume: v,
                pressure: p,
                solid_mass: ms_ex,
                gas_mass: mg,
                solid_temperature: ts,
                gas_temperature: tg,
                theta_s,
                theta_g,
                solid_heating: qs,
                gas_heating: qg,
            };
            // Ke at the cell's state at the start of the exchange, for the view.
            ke_[c] = if theta_s > 0.0 && theta_g > 0.0 && ms_ex > 0.0 {
                laws.heat_exchange_coefficient(&LocalState {
                    pressure: p,
                    solid_temperature: ts,
                    gas_temperature: tg,
                    theta_s,
                    theta_g,
                })
            } else {
                0.0
            };
            let out =
                integrate_cell(&m, &laws, &self.params.exchange, &input, dt).map_err(|e| {
                    StepError::Exchange {
                        time: self.time,
                        cell: c,
                        message: e.to_string(),
                    }
                })?;
            // The solid mass the exchange acted on (nearest-cell, or the smooth solid
            // with `smooth_solid_exchange`): it shares the step's pressure work.
            ms1t_[c] = out.solid_mass;
            if ms == 0.0 && smooth_solid && !smooth_exchange {
                // No particle here to receive heat: the smooth solid keeps its temperature
                // (the integrator's "Ts follows Tg" is for a cell without any solid).
                ts1_[c] = ts;
            } else {
                ts1_[c] = out.solid_temperature;
            }
            // The smooth solid mass of the pressure equation loses the same fraction.
            ms1_[c] = if ms > 0.0 {
                ms_[c] * (out.solid_mass / ms)
            } else {
                // A heat source on a cell without particles of its own: nothing burns.
                ms_[c]
            };
            mg1_[c] = out.gas_mass;
            tg1_[c] = out.gas_temperature;
            burnt_[c] = out.burnt_mass;
            // Exchange conductance Ke θs θg V at the end state (W/(m K)), for sharing
            // the pressure work of this step between the phases.
            kx_[c] = if out.theta_s > 0.0 && out.theta_g > 0.0 && out.solid_mass > 0.0 {
                let end = LocalState {
                    pressure: p,
                    solid_temperature: out.solid_temperature,
                    gas_temperature: out.gas_temperature,
                    theta_s: out.theta_s,
                    theta_g: out.theta_g,
                };
                laws.heat_exchange_coefficient(&end) * out.theta_s * out.theta_g * v
            } else {
                0.0
            };
            rate_[c] = out.reaction_rate;
            // The change in units of R0 T²/E (the Arrhenius sensitivity), with T not
            // below the reference temperature T0: below T0 nothing reacts, and the
            // limit becomes a relative one, |ΔT|/T ≤ max_temperature_change · R0 T0/E
            // (0.8 % per step by default). Without the floor a gas expanding towards
            // 0 K would drive Δt to zero (docs/numerics.md, time-step rules).
            let rel = |t1: f64, t0: f64| {
                let t = t0.min(t1);
                (t1 - t0).abs() / (scale * t * t.max(t_floor))
            };
            // A vanishing phase (volume fraction below VANISHING_FRACTION, before or
            // after the step) holds a negligible share of the cell's heat capacity: its
            // temperature may jump without affecting anything, so it does not limit Δt
            // (otherwise the gas left in a fully compacted corner cell drives Δt to 0).
            if ms_ex > 0.0 && theta_s.min(out.theta_s) >= VANISHING_FRACTION {
                let r = rel(out.solid_temperature, ts);
                if r > w.max_dtemp {
                    w.max_dtemp = r;
                    w.dtemp_cell = c;
                }
            }
            if mg > 0.0 && theta_g.min(out.theta_g) >= VANISHING_FRACTION {
                let r = rel(out.gas_temperature, tg);
                if r > w.max_dtemp {
                    w.max_dtemp = r;
                    w.dtemp_cell = c;
                }
            }
            qs_[c] = out.source_energy;
            burn_px_[c] = out.burnt_mass * usx_[c];
            burn_py_[c] = out.burnt_mass * usy_[c];
            // The new gas carries the solid's momentum (4), (5).
            let mg1 = out.gas_mass;
            if mg1 > 0.0 {
                ugx1_[c] = (mg * self.gas.velocity_x[c] + out.burnt_mass * usx_[c]) / mg1;
                ugy1_[c] = (mg * self.gas.velocity_y[c] + out.burnt_mass * usy_[c]) / mg1;
            } else {
                ugx1_[c] = usx_[c];
                ugy1_[c] = usy_[c];
            }
        }
        Ok(())
    }

    /// Gas viscous force (explicit), then the 2×2 backward-Euler drag per cell giving
    /// `û_k` and the mobilities `β_k` with `u_k = û_k − β_k ∇p`.
    fn forces_and_drag(&mut self, dt: f64) {
        let n = self.grid.n_cells();
        let g = self.grid;
        let (nx, ny) = (g.nx(), g.ny());
        let (dx, dy) = (g.dx(), g.dy());
        let v = g.cell_volume();
        let m = self.material;
        let w = &mut self.w;
        // Densities and volume fractions at the old pressure (after exchange).
        for c in 0..g.n_cells() {
            let p = self.gas.pressure[c];
            w.rho_g[c] = m.gas_density(p, w.tg1[c]);
            w.hg1[c] = m.gas_enthalpy(w.tg1[c]);
            w.rho_s[c] = m.solid_density(p, w.ts1[c]);
            w.theta_g0[c] = (w.mg1[c] / (w.rho_g[c] * v)).clamp(0.0, 1.0);
            // The pressure work of the step heats the gas; the stiff exchange passes
            // the fraction share_s = f Cs/(Cs + Cg), f = 1 − e^{−k Δt (1/Cs + 1/Cg)},
            // to the solid (exact for frozen k: no overshoot, energy conserved).
            let cs = w.ms1t[c] * m.cp_solid;
            let cg = w.mg1[c] * m.cp_gas;
            w.share_s[c] = if cs > 0.0 && cg > 0.0 && w.kx[c] > 0.0 {
                let f = -(-w.kx[c] * dt * (1.0 / cs + 1.0 / cg)).exp_m1();
                f * cs / (cs + cg)
            } else {
                0.0
            };
        }
        // Viscous force of the gas, θg μ ∇²u (per cell, N/m), into momx/momy.
        w.momx.fill(0.0);
        w.momy.fill(0.0);
        if self.params.gas_viscosity {
            let mu = m.mu_gas;
            for j in 0..ny {
                for i in 0..nx {
                    let c = g.cell(i, j);
                    let (ux, uy) = (w.ugx1[c], w.ugy1[c]);
                    let mut fx = 0.0;
                    let mut fy = 0.0;
                    let nbs = [
                        (i > 0, c.wrapping_sub(1), dy / dx, Side::Left),
                        (i + 1 < nx, c + 1, dy / dx, Side::Right),
                        (j > 0, c.wrapping_sub(nx), dx / dy, Side::Bottom),
                        (j + 1 < ny, c + nx, dx / dy, Side::Top),
                    ];
                    for (inside, nb, geom, side) in nbs {
                        if inside {
                            fx += mu * geom * (w.ugx1[nb] - ux);
                            fy += mu * geom * (w.ugy1[nb] - uy);
                        } else if let Some((ut, phase)) =
                            self.boundaries.side(side).tangential_velocity_at(self.time)
                        {
                            if phase.includes_gas() {
                                // Dirichlet tangential velocity half a cell away.
                                if side.normal_axis() == 0 {
                                    fy += mu * geom * 2.0 * (ut - uy);
                                } else {
                                    fx += mu * geom * 2.0 * (ut - ux);
                                }
                            }
                        }
                    }
                    w.momx[c] = w.theta_g0[c] * fx;
                    w.momy[c] = w.theta_g0[c] * fy;
                }
            }
        }
        let floor = MASS_FLOOR * v;
        let fixed = self.params.solid_fixed;
        for c in 0..n {
            let mg = w.mg1[c];
            let ms = w.ms1[c];
            let theta_g = w.theta_g0[c];
            let theta_s = (ms / (w.rho_s[c] * v)).clamp(0.0, 1.0);
            let bg = mg.max(floor) / dt;
            let ugx = w.ugx1[c] + if mg > floor { dt * w.momx[c] / mg } else { 0.0 };
            let ugy = w.ugy1[c] + if mg > floor { dt * w.momy[c] / mg } else { 0.0 };
            w.drag[c] = 0.0;
            w.kgs[c] = 0.0;
            if ms <= floor {
                // No solid: the gas alone; a phantom solid velocity follows the gas.
                w.uhgx[c] = ugx;
                w.uhgy[c] = ugy;
                let b = v * theta_g / bg;
                w.beta_gx[c] = b;
                w.beta_gy[c] = b;
                w.uhsx[c] = ugx;
                w.uhsy[c] = ugy;
                w.beta_sx[c] = b;
                w.beta_sy[c] = b;
                continue;
            }
            let a = ms / dt;
            // The slip of the drag law's inertial term (decision A17).
            let slip = match self.params.exchange_slip {
                ExchangeSlip::Faces => w.slip[c],
                ExchangeSlip::CellMean => {
                    ((ugx - w.usx[c]).powi(2) + (ugy - w.usy[c]).powi(2)).sqrt()
                }
            };
            let d = if mg > floor {
                let t_sel = m.regime_temperature(w.ts1[c], w.tg1[c]);
                let th = theta_g.clamp(1e-12, 1.0);
                let kgs = self.coupling[c] * m.drag_coefficient(t_sel, th, w.rho_g[c], slip);
                w.kgs[c] = kgs;
                (v * theta_s * theta_g * kgs).min(1e30)
            } else {
                0.0
            };
            w.drag[c] = d;
            if fixed {
                // A fixed bed: infinite solid inertia.
                w.uhsx[c] = 0.0;
                w.uhsy[c] = 0.0;
                w.beta_sx[c] = 0.0;
                w.beta_sy[c] = 0.0;
                w.uhgx[c] = bg * ugx / (bg + d);
                w.uhgy[c] = bg * ugy / (bg + d);
                let b = v * theta_g / (bg + d);
                w.beta_gx[c] = b;
                w.beta_gy[c] = b;
                continue;
            }
            // The 2×2 backward-Euler drag: a (us' − us) = d (ug' − us') − θs V ∂p,
            // bg (ug' − ug) = −d (ug' − us') − θg V ∂p.
            let det = a * bg + d * (a + bg);
            let (usx, usy) = (w.usx[c], w.usy[c]);
            w.uhsx[c] = ((bg + d) * a * usx + d * bg * ugx) / det;
            w.uhsy[c] = ((bg + d) * a * usy + d * bg * ugy) / det;
            w.uhgx[c] = (d * a * usx + (a + d) * bg * ugx) / det;
            w.uhgy[c] = (d * a * usy + (a + d) * bg * ugy) / det;
            let bs = v * ((bg + d) * theta_s + d * theta_g) / det;
            let bgm = v * (d * theta_s + (a + d) * theta_g) / det;
            w.beta_sx[c] = bs;
            w.beta_sy[c] = bs;
            w.beta_gx[c] = bgm;
            w.beta_gy[c] = bgm;
        }
        // A moving wall that carries the gas (decision A9): the tangential gas velocity
        // of the first cell layer is the wall's, whatever the pressure gradient and the
        // drag; the solid of the layer feels the drag of that gas,
        // a (us' − us) = d (U − us') − θs V ∂p.
        for pc in &self.plate {
            let Some((u_wall, phase)) = self
                .boundaries
                .side(pc.side)
                .tangential_velocity_at(self.time)
            else {
                continue;
            };
            let c = pc.cell;
            if !phase.includes_gas() || w.mg1[c] <= floor {
                continue;
            }
            let (uhg, bgv, uhs, bsv, us) = if pc.axis == 0 {
                (
                    &mut w.uhgx,
                    &mut w.beta_gx,
                    &mut w.uhsx,
                    &mut w.beta_sx,
                    w.usx[c],
                )
            } else {
                (
                    &mut w.uhgy,
                    &mut w.beta_gy,
                    &mut w.uhsy,
                    &mut w.beta_sy,
                    w.usy[c],
                )
            };
            uhg[c] = u_wall;
            bgv[c] = 0.0;
            let ms = w.ms1[c];
            if ms <= floor {
                uhs[c] = u_wall;
                bsv[c] = 0.0;
            } else if fixed {
                uhs[c] = 0.0;
                bsv[c] = 0.0;
            } else {
                let a = ms / dt;
                let d = w.drag[c];
                let theta_s = (ms / (w.rho_s[c] * v)).clamp(0.0, 1.0);
                uhs[c] = (a * us + d * u_wall) / (a + d);
                bsv[c] = v * theta_s / (a + d);
            }
        }
        // Face densities: (Mk/V) of each cell and its limited slopes.
        w.sqx_g.fill(0.0);
        w.sqy_g.fill(0.0);
        w.sqx_s.fill(0.0);
        w.sqy_s.fill(0.0);
        if self.params.advection == Advection::VanLeer {
            for j in 0..ny {
                for i in 0..nx {
                    let c = g.cell(i, j);
                    if i > 0 && i + 1 < nx {
                        w.sqx_g[c] = van_leer(w.mg1[c] - w.mg1[c - 1], w.mg1[c + 1] - w.mg1[c]) / v;
                        w.sqx_s[c] = van_leer(w.ms1[c] - w.ms1[c - 1], w.ms1[c + 1] - w.ms1[c]) / v;
                    }
                    if j > 0 && j + 1 < ny {
                        w.sqy_g[c] =
                            van_leer(w.mg1[c] - w.mg1[c - nx], w.mg1[c + nx] - w.mg1[c]) / v;
                        w.sqy_s[c] =
                            van_leer(w.ms1[c] - w.ms1[c - nx], w.ms1[c + nx] - w.ms1[c]) / v;
                    }
                }
            }
        }
        // Constants of the interior faces for the outer iterations.
        let advect2 = self.params.advection == Advection::VanLeer;
        let mut xc = std::mem::replace(&mut w.xc, FaceConstants::new(0));
        let mut yc = std::mem::replace(&mut w.yc, FaceConstants::new(0));
        for j in 0..ny {
            for i in 1..nx {
                xc.set(
                    w,
                    g.xface(i, j),
                    g.cell(i - 1, j),
                    g.cell(i, j),
                    0,
                    v,
                    advect2,
                );
            }
        }
        for j in 1..ny {
            for i in 0..nx {
                yc.set(
                    w,
                    g.yface(i, j),
                    g.cell(i, j - 1),
                    g.cell(i, j),
                    1,
                    v,
                    advect2,
                );
            }
        }
        w.xc = xc;
        w.yc = yc;
    }

    /// Evaluates face velocities, fluxes, the predicted end-of-step gas mass, enthalpy
    /// and solid mass and the volume residual at the pressure `w.p`; with `assemble`,
    /// also the Jacobian (the SPD 5-point system) into `system`.
    fn evaluate(&mut self, dt: f64, assemble: bool) -> (f64, usize) {
        let g = self.grid;
        let (nx, ny) = (g.nx(), g.ny());
        let (dx, dy) = (g.dx(), g.dy());
        let v = g.cell_volume();
        let m = self.material;
        let drag_heating = self.params.drag_heating;
        let w = &mut self.w;
        let floor = MASS_FLOOR * v;
        // Cell pressure gradient from face pressures, one row at a time on row slices
        // (a pressure side gives its pressure on the face, any other side the cell's).
        let side_p = |side: Side| match *self.boundaries.side(side) {
            BoundaryCondition::Pressure { pressure, .. } => Some(pressure),
            _ => None,
        };
        let (p_left, p_right) = (side_p(Side::Left), side_p(Side::Right));
        let (p_bottom, p_top) = (side_p(Side::Bottom), side_p(Side::Top));
        for j in 0..ny {
            let base = nx * j;
            let row = base..base + nx;
            let pr_ = &w.p[row.clone()];
            let pb_ = (j > 0).then(|| &w.p[base - nx..base]);
            let pt_ = (j + 1 < ny).then(|| &w.p[base + nx..base + 2 * nx]);
            let (uhgx, uhgy, beta_gx, beta_gy) = (
                &w.uhgx[row.clone()],
                &w.uhgy[row.clone()],
                &w.beta_gx[row.clone()],
                &w.beta_gy[row.clone()],
            );
            let gpx = &mut w.gpx[row.clone()];
            let gpy = &mut w.gpy[row.clone()];
            let ulx = &mut w.ulx[row.clone()];
            let uly = &mut w.uly[row.clone()];
            let kel = &mut w.kel[row];
            for i in 0..nx {
                let pc = pr_[i];
                let pl = if i > 0 {
                    0.5 * (pc + pr_[i - 1])
                } else {
                    p_left.unwrap_or(pc)
                };
                let pr = if i + 1 < nx {
                    0.5 * (pc + pr_[i + 1])
                } else {
                    p_right.unwrap_or(pc)
                };
                let pb = match pb_ {
                    Some(pb_) => 0.5 * (pc + pb_[i]),
                    None => p_bottom.unwrap_or(pc),
                };
                let pt = match pt_ {
                    Some(pt_) => 0.5 * (pc + pt_[i]),
                    None => p_top.unwrap_or(pc),
                };
                let (gx, gy) = ((pr - pl) / dx, (pt - pb) / dy);
                gpx[i] = gx;
                gpy[i] = gy;
                // Lagrangian gas velocity and its kinetic energy, for the face fluxes.
                let ux = uhgx[i] - beta_gx[i] * gx;
                let uy = uhgy[i] - beta_gy[i] * gy;
                ulx[i] = ux;
                uly[i] = uy;
                kel[i] = 0.5 * (ux * ux + uy * uy);
            }
        }
        w.out_gas = 0.0;
        w.out_enthalpy = 0.0;
        if assemble {
            // Every interior face coefficient is written below; the boundary entries of
            // `ax`/`ay` are never read (nor written: they stay zero).
            w.jdiag.fill(0.0);
        }
        // One face between cell `lo` (lower coordinate) and `hi`; `axis` 0 = x.
        // Returns nothing; writes fluxes (positive in +axis direction).
        struct FaceOut {
            fg: f64,
            fh: f64,
            fmx: f64,
            fmy: f64,
            fk: f64,
            fs: f64,
            coef: f64,
            w: f64,
        }
        let (cfx, cfy) = (dt * dy / dx, dt * dx / dy);
        // Boundary faces: fluxes positive outward from the cell, turned to the axis.
        macro_rules! boundary {
            ($f:expr, $c:expr, $side:expr, $sign:expr, $axis:expr, $area:expr, $d:expr,
             $fg:ident, $fh:ident, $fmx:ident, $fmy:ident, $fk:ident, $fs:ident,
             $fw:ident) => {{
                let (f, c, sign) = ($f, $c, $sign);
                let o = boundary_face(
                    w,
                    &m,
                    &self.boundaries,
                    c,
                    $side,
                    $axis,
                    $area,
                    $d,
                    dt,
                    v,
                    floor,
                );
                w.$fg[f] = sign * o.fg;
                w.$fh[f] = sign * o.fh;
                w.$fmx[f] = sign * o.fmx;
                w.$fmy[f] = sign * o.fmy;
                w.$fk[f] = sign * o.fk;
                w.$fs[f] = sign * o.fs;
                w.$fw[f] = sign * o.w;
                w.out_gas += o.fg;
                w.out_enthalpy += o.fh;
                if assemble {
                    w.jdiag[c] += o.coef;
                }
            }};
        }
        // Interior faces of one row of faces on row slices: `lo`/`hi` cell rows (the
        // same row for x-faces), face index `k` in the face row, cells `il`/`ih` in
        // their rows. Same expressions as `interior`.
        macro_rules! interior_row {
            ($fc:expr, $frow:expr, $lrow:expr, $hrow:expr, $range:expr, $off:expr,
             $area:expr, $d:expr, $cf:expr, $coef:expr,
             $fg:ident, $fh:ident, $fmx:ident, $fmy:ident, $fk:ident, $fs:ident,
             $fw:ident) => {{
                let fc = $fc;
                let fr = $frow;
                let (lr, hr) = ($lrow, $hrow);
                let (bg, bs, ug0, us0) = (
                    &fc.bg[fr.clone()],
                    &fc.bs[fr.clone()],
                    &fc.ug0[fr.clone()],
                    &fc.us0[fr.clone()],
                );
                let (qgl, qgh, qsl, qsh) = (
                    &fc.qg_lo[fr.clone()],
                    &fc.qg_hi[fr.clone()],
                    &fc.qs_lo[fr.clone()],
                    &fc.qs_hi[fr.clone()],
                );
                let (rg, rs) = (&fc.rg[fr.clone()], &fc.rs[fr.clone()]);
                let (pl, ph) = (&w.p[lr.clone()], &w.p[hr.clone()]);
                let (hgl, hgh) = (&w.hg1[lr.clone()], &w.hg1[hr.clone()]);
                let (uxl, uxh) = (&w.ulx[lr.clone()], &w.ulx[hr.clone()]);
                let (uyl, uyh) = (&w.uly[lr.clone()], &w.uly[hr.clone()]);
                let (kl, kh) = (&w.kel[lr.clone()], &w.kel[hr.clone()]);
                let o_g = &mut w.$fg[fr.clone()];
                let o_h = &mut w.$fh[fr.clone()];
                let o_mx = &mut w.$fmx[fr.clone()];
                let o_my = &mut w.$fmy[fr.clone()];
                let o_k = &mut w.$fk[fr.clone()];
                let o_s = &mut w.$fs[fr.clone()];
                let o_w = &mut w.$fw[fr.clone()];
                let coef: &mut [f64] = &mut $coef[fr];
                let off: usize = $off;
                for k in $range {
                    let (il, ih) = (k - off, k);
                    let dp = (ph[ih] - pl[il]) / $d;
                    let ug = ug0[k] - bg[k] * dp;
                    let us = us0[k] - bs[k] * dp;
                    let qg;
                    let (hg, ux, uy, ke) = if ug >= 0.0 {
                        qg = qgl[k];
                        (hgl[il], uxl[il], uyl[il], kl[il])
                    } else {
                        qg = qgh[k];
                        (hgh[ih], uxh[ih], uyh[ih], kh[ih])
                    };
                    let qs = if us >= 0.0 { qsl[k] } else { qsh[k] };
                    let fg = $area * ug * qg;
                    o_g[k] = fg;
                    o_h[k] = fg * hg;
                    o_mx[k] = fg * ux;
                    o_my[k] = fg * uy;
                    o_k[k] = fg * ke;
                    o_s[k] = $area * us * qs;
                    o_w[k] = ug - us;
                    if assemble {
                        coef[k] = $cf * (bg[k] * qg / rg[k] + bs[k] * qs / rs[k]);
                    }
                }
            }};
        }
        // x-faces
        for j in 0..ny {
            let xr = (nx + 1) * j;
            let row = nx * j..nx * (j + 1);
            boundary!(
                xr,
                g.cell(0, j),
                Side::Left,
                -1.0,
                0,
                dy,
                dx,
                fxg,
                fxh,
                fxmx,
                fxmy,
                fxk,
                fxs,
                wfx
            );
            interior_row!(
                &w.xc,
                xr..xr + nx + 1,
                row.clone(),
                row.clone(),
                1..nx,
                1,
                dy,
                dx,
                cfx,
                self.system.ax,
                fxg,
                fxh,
                fxmx,
                fxmy,
                fxk,
                fxs,
                wfx
            );
            boundary!(
                xr + nx,
                g.cell(nx - 1, j),
                Side::Right,
                1.0,
                0,
                dy,
                dx,
                fxg,
                fxh,
                fxmx,
                fxmy,
                fxk,
                fxs,
                wfx
            );
        }
        // y-faces
        for i in 0..nx {
            boundary!(
                g.yface(i, 0),
                g.cell(i, 0),
                Side::Bottom,
                -1.0,
                1,
                dx,
                dy,
                fyg,
                fyh,
                fymx,
                fymy,
                fyk,
                fys,
                wfy
            );
        }
        for j in 1..ny {
            let yr = nx * j;
            interior_row!(
                &w.yc,
                yr..yr + nx,
                nx * (j - 1)..nx * j,
                nx * j..nx * (j + 1),
                0..nx,
                0,
                dx,
                dy,
                cfy,
                self.system.ay,
                fyg,
                fyh,
                fymx,
                fymy,
                fyk,
                fys,
                wfy
            );
        }
        for i in 0..nx {
            boundary!(
                g.yface(i, ny),
                g.cell(i, ny - 1),
                Side::Top,
                1.0,
                1,
                dx,
                dy,
                fyg,
                fyh,
                fymx,
                fymy,
                fyk,
                fys,
                wfy
            );
        }

        /// A boundary face seen from its interior cell `c`, fluxes positive outward.
        #[allow(clippy::too_many_arguments)]
        fn boundary_face(
            w: &Work,
            m: &Material,
            b: &Boundaries,
            c: usize,
            side: Side,
            axis: usize,
            area: f64,
            d: f64,
            dt: f64,
            v: f64,
            floor: f64,
        ) -> FaceOut {
            let zero = FaceOut {
                fg: 0.0,
                fh: 0.0,
                fmx: 0.0,
                fmy: 0.0,
                fk: 0.0,
                fs: 0.0,
                coef: 0.0,
                w: 0.0,
            };
            let BoundaryCondition::Pressure {
                pressure,
                temperature,
            } = *b.side(side)
            else {
                return zero;
            };
            let n = side.outward_normal()[axis];
            let (uhg, uhs, beta_g, beta_s) = if axis == 0 {
                (w.uhgx[c], w.uhsx[c], w.beta_gx[c], w.beta_sx[c])
            } else {
                (w.uhgy[c], w.uhsy[c], w.beta_gy[c], w.beta_sy[c])
            };
            // Outward normal velocities; the boundary pressure sits on the face, half a
            // cell from the centre.
            let half = 0.5 * d;
            let dpn = (pressure - w.p[c]) / half;
            let ug = n * uhg - beta_g * dpn;
            // A confining side holds the solid (A14): no solid crosses it, and its
            // face velocity is the side's, zero (the particles' nodes on the side are
            // held at zero normal velocity, `solid::solid_node_conditions`).
            let held = b.solid_held(side);
            let us = if held { 0.0 } else { n * uhs - beta_s * dpn };
            let (qg, hg) = if ug >= 0.0 {
                (w.mg1[c] / v, w.hg1[c])
            } else {
                // Inflow takes the boundary state at the cell's gas fraction.
                let theta = if w.mg1[c] > floor { w.theta_g0[c] } else { 1.0 };
                (
                    theta * m.gas_density(pressure, temperature),
                    m.gas_enthalpy(temperature),
                )
            };
            let qs = if us >= 0.0 { w.ms1[c] / v } else { 0.0 };
            let fg = area * ug * qg;
            let fs = area * us * qs;
            let solid_coef = if held { 0.0 } else { beta_s * qs / w.rho_s[c] };
            let coef = dt * area / half * (beta_g * qg / w.rho_g[c] + solid_coef);
            FaceOut {
                fg,
                fh: fg * hg,
                fmx: fg * w.ulx[c],
                fmy: fg * w.uly[c],
                fk: fg * w.kel[c],
                fs,
                coef,
                w: ug - us,
            }
        }

        // Cell balances and the residual, one grid row at a time on row slices (no
        // bounds checks in the inner loop).
        let mut worst = 0.0f64;
        let mut worst_cell = 0;
        for j in 0..ny {
            let base = nx * j;
            let row = base..base + nx;
            let xrow = (nx + 1) * j..(nx + 1) * (j + 1);
            let (brow, trow) = (base..base + nx, base + nx..base + 2 * nx);
            let fxg = &w.fxg[xrow.clone()];
            let fxh = &w.fxh[xrow.clone()];
            let fxs = &w.fxs[xrow.clone()];
            let fxmx = &w.fxmx[xrow.clone()];
            let fxmy = &w.fxmy[xrow.clone()];
            let fxk = &w.fxk[xrow.clone()];
            let (fyg_b, fyg_t) = (&w.fyg[brow.clone()], &w.fyg[trow.clone()]);
            let (fyh_b, fyh_t) = (&w.fyh[brow.clone()], &w.fyh[trow.clone()]);
            let (fys_b, fys_t) = (&w.fys[brow.clone()], &w.fys[trow.clone()]);
            let (fymx_b, fymx_t) = (&w.fymx[brow.clone()], &w.fymx[trow.clone()]);
            let (fymy_b, fymy_t) = (&w.fymy[brow.clone()], &w.fymy[trow.clone()]);
            let (fyk_b, fyk_t) = (&w.fyk[brow.clone()], &w.fyk[trow.clone()]);
            let mg1 = &w.mg1[row.clone()];
            let ms1 = &w.ms1[row.clone()];
            let p = &w.p[row.clone()];
            let uhgx = &w.uhgx[row.clone()];
            let uhgy = &w.uhgy[row.clone()];
            let beta_gx = &w.beta_gx[row.clone()];
            let beta_gy = &w.beta_gy[row.clone()];
            let uhsx = &w.uhsx[row.clone()];
            let uhsy = &w.uhsy[row.clone()];
            let beta_sx = &w.beta_sx[row.clone()];
            let beta_sy = &w.beta_sy[row.clone()];
            let drag = &w.drag[row.clone()];
            let gpx = &w.gpx[row.clone()];
            let gpy = &w.gpy[row.clone()];
            let ugx1 = &w.ugx1[row.clone()];
            let ugy1 = &w.ugy1[row.clone()];
            let theta_g0 = &w.theta_g0[row.clone()];
            let hg1 = &w.hg1[row.clone()];
            let share_s = &w.share_s[row.clone()];
            let ts1 = &w.ts1[row.clone()];
            let ms1t = &w.ms1t[row.clone()];
            let tg1 = &w.tg1[row.clone()];
            let jdiag = &w.jdiag[row.clone()];
            let p0s = &self.gas.pressure[row.clone()];
            let pnx_o = &mut w.pnx[row.clone()];
            let pny_o = &mut w.pny[row.clone()];
            let work_o = &mut w.work[row.clone()];
            let diss_o = &mut w.diss[row.clone()];
            let dheat_o = &mut w.dheat[row.clone()];
            let ts_new_o = &mut w.ts_new[row.clone()];
            let mg_new_o = &mut w.mg_new[row.clone()];
            let ms_new_o = &mut w.ms_new[row.clone()];
            let hg_new_o = &mut w.hg_new[row.clone()];
            let tg_new_o = &mut w.tg_new[row.clone()];
            let resid_o = &mut w.resid[row.clone()];
            let diag = &mut self.system.diag[row];
            for i in 0..nx {
                let net_g = fxg[i + 1] - fxg[i] + fyg_t[i] - fyg_b[i];
                let net_h = fxh[i + 1] - fxh[i] + fyh_t[i] - fyh_b[i];
                let net_s = fxs[i + 1] - fxs[i] + fys_t[i] - fys_b[i];
                let mg = mg1[i] - dt * net_g;
                let ms = ms1[i] - dt * net_s;
                let p = p[i];
                let p0 = p0s[i];
                // θg Dp/Dt (A10): θg V (Δp + Δt ū·∇p), ū the mean of the start and
                // Lagrangian velocities, so that the work on the enthalpy is exactly
                // the negative of the pressure work on the kinetic energy.
                let ugx = uhgx[i] - beta_gx[i] * gpx[i];
                let ugy = uhgy[i] - beta_gy[i] * gpy[i];
                let ubx = 0.5 * (ugx + ugx1[i]);
                let uby = 0.5 * (ugy + ugy1[i]);
                let work = theta_g0[i] * v * ((p - p0) + dt * (ubx * gpx[i] + uby * gpy[i]));
                // Momentum after transport, and the kinetic energy the upwind transport
                // destroys (conservatively advected KE minus the KE of the advected
                // momentum): returned to the enthalpy, so that total energy is conserved
                // and shocks move at the right speed.
                let net_px = fxmx[i + 1] - fxmx[i] + fymx_t[i] - fymx_b[i];
                let net_py = fxmy[i + 1] - fxmy[i] + fymy_t[i] - fymy_b[i];
                let net_k = fxk[i + 1] - fxk[i] + fyk_t[i] - fyk_b[i];
                let px = mg1[i] * ugx - dt * net_px;
                let py = mg1[i] * ugy - dt * net_py;
                let diss = if mg > floor {
                    0.5 * mg1[i] * (ugx * ugx + ugy * ugy)
                        - dt * net_k
                        - 0.5 * (px * px + py * py) / mg
                } else {
                    0.0
                };
                // Work of the drag force at the end-of-step velocities (A16): exactly
                // the kinetic energy the backward-Euler drag removes.
                let dheat = if drag_heating && mg > floor && drag[i] > 0.0 {
                    let sx = ugx - (uhsx[i] - beta_sx[i] * gpx[i]);
                    let sy = ugy - (uhsy[i] - beta_sy[i] * gpy[i]);
                    dt * drag[i] * (sx * sx + sy * sy)
                } else {
                    0.0
                };
                pnx_o[i] = px;
                pny_o[i] = py;
                work_o[i] = work;
                diss_o[i] = diss;
                dheat_o[i] = dheat;
                let heat = work + diss + dheat;
                let share = share_s[i];
                let h = mg1[i] * hg1[i] - dt * net_h + heat * (1.0 - share);
                let ts_new = if share > 0.0 {
                    ts1[i] + heat * share / (ms1t[i] * m.cp_solid)
                } else {
                    ts1[i]
                };
                ts_new_o[i] = ts_new;
                mg_new_o[i] = mg;
                ms_new_o[i] = ms;
                hg_new_o[i] = h;
                let (vol_g, dvg) = if mg > floor {
                    let tg = m.gas_temperature(h / mg);
                    tg_new_o[i] = tg;
                    let rg = m.gas_density(p, tg);
                    // Compressibility with the heat of compression: dTg/dp = θg V (1 −
                    // share_s)/(Mg Cpg) (adiabatic when the exchange is slow).
                    let drdp = m.gas_density_dp(tg)
                        + m.gas_density_dt(p, tg) * theta_g0[i] * v * (1.0 - share)
                            / (mg * m.cp_gas);
                    // In a violent expansion (Mg' ≪ θg V ρg) the heat of compression
                    // can exceed the isothermal response and make this negative; the
                    // Jacobian is kept SPD with half the consistent adiabatic value
                    // (the residual stays exact, only the Newton step is affected).
                    let floor =
                        0.5 * (1.0 - 1.0 / (m.eos_bg * m.cp_gas)).max(0.0) * m.gas_density_dp(tg);
                    (mg / rg, mg * drdp.max(floor) / (rg * rg))
                } else {
                    tg_new_o[i] = tg1[i];
                    (mg.max(0.0) / m.gas_density(p, tg1[i]), 0.0)
                };
                let (vol_s, dvs) = if ms > floor {
                    let rs = m.solid_density(p, ts_new);
                    let dtdp = if share > 0.0 {
                        theta_g0[i] * v * share / (ms1t[i] * m.cp_solid)
                    } else {
                        0.0
                    };
                    let drdp = (m.solid_density_dp(ts_new) + m.solid_density_dt(p, ts_new) * dtdp)
                        .max(0.5 * m.solid_density_dp(ts_new));
                    (ms / rs, ms * drdp / (rs * rs))
                } else {
                    (0.0, 0.0)
                };
                let r = v - vol_g - vol_s;
                resid_o[i] = r;
                let rel = (r / v).abs();
                let rel = if rel.is_nan() { f64::INFINITY } else { rel };
                if rel > worst {
                    worst = rel;
                    worst_cell = base + i;
                }
                if assemble {
                    // Keep the diagonal strictly positive even for vanished phases.
                    diag[i] = (dvg + dvs).max(1e-30 * v / p.max(1.0)) + jdiag[i];
                }
            }
        }
        (worst, worst_cell)
    }
}
