//! The solid phase as the coupled step sees it: ignis-pic particles and transfers.
//!
//! Two cell views of the same particles:
//! - *smooth* (node → cell with the conservative sharing of
//!   [`ignis_pic::Transfer::nodes_to_cells`]): mass and momentum for the volume
//!   fraction, the drag and the pressure equation, so that θs does not jump when a
//!   particle crosses a cell edge; velocity increments go back to the nodes through the
//!   transpose of that sharing (momentum exact);
//! - *nearest cell* ([`ignis_pic::Transfer::particles_to_cells`]): mass and temperature
//!   for the exchange, the reaction and the heat sources; temperature increments go back
//!   to the particles of the same cell ([`ignis_pic::Particles::add_cell_temperature_increment`]),
//!   the burn uses the same cells ([`ignis_pic::BurnRate::PerCell`]), so enthalpy and
//!   burnt mass are exact and a hot spot keeps its heat (a node round trip would smear
//!   every temperature increment over 3 × 3 cells each step — a numerical conduction
//!   the model does not have). With `Params::solid_cell_view = Overlap` the same three
//!   go by each particle's overlap shares instead of its centre's cell
//!   ([`ignis_pic::TransferParams::cell_overlap`]).

use ignis_grid::{Boundaries, Grid, Side};
use ignis_laws::Material;
use ignis_pic::{
    node_share, BurnRate, CellFields, CellSums, NodalStiffness, NodeFields, NodeUpdate, Particles,
    SolidParams, StressLinearisation, Transfer, TransferParams,
};

use crate::params::{SetupError, SolidCellView, SolidStress};
use crate::solid_momentum::{SolidMomentum, SolveInfo};

/// The solid's nodal velocity conditions, the one implementation of them: on every side
/// that holds the solid (walls, confining pressure sides; A14) the normal component of
/// the nodal velocity is zero, and a moving wall that drives the solid prescribes the
/// tangential one. Calls `set(node, axis, value)` for each prescribed component.
pub(crate) fn solid_node_conditions(
    grid: &Grid,
    boundaries: &Boundaries,
    time: f64,
    mut set: impl FnMut(usize, usize, f64),
) {
    for side in Side::ALL {
        if !boundaries.solid_held(side) {
            continue;
        }
        let tangential = boundaries
            .side(side)
            .tangential_velocity_at(time)
            .filter(|(_, phase)| phase.includes_solid())
            .map(|(u, _)| u);
        let normal = side.normal_axis();
        for n in grid.boundary_nodes(side) {
            set(n, normal, 0.0);
            if let Some(u) = tangential {
                set(n, 1 - normal, u);
            }
        }
    }
}

/// What left the solid in a step, per cell.
#[derive(Debug)]
pub(crate) struct Sink<'a> {
    /// Mass burnt or deleted into the gas of each cell, kg/m.
    pub mass: &'a [f64],
    /// Its enthalpy `Σ Δm hs(T_p)`, J/m.
    pub enthalpy: &'a [f64],
    /// Its momentum `Σ Δm u_p`, x, kg/(m s) per m.
    pub momentum_x: &'a [f64],
    /// Its momentum, y.
    pub momentum_y: &'a [f64],
    /// Total solid mass that left through open boundaries, kg/m.
    pub outflow: f64,
    /// Its enthalpy `Σ m_p hs(T_p)`, J/m.
    pub outflow_enthalpy: f64,
    /// Wall-clock seconds in the particle burn and in the end-of-step P2G (0 unless
    /// timed).
    pub seconds_burn: f64,
    /// See `seconds_burn`.
    pub seconds_p2g: f64,
}

/// Particles plus the pic workspace and nodal scratch.
#[derive(Debug)]
pub(crate) struct SolidPhase {
    particles: Particles,
    pic: Transfer,
    nodes: NodeFields,
    cells: CellFields,
    near: CellFields,
    burn: CellSums,
    out: CellSums,
    nodes_valid: bool,
    /// Predicted nodal velocity u* (after the stress force).
    nvx: Vec<f64>,
    nvy: Vec<f64>,
    /// Final nodal velocity and temperature.
    fvx: Vec<f64>,
    fvy: Vec<f64>,
    /// Cell velocity u* (node → cell of the predictor).
    cvx: Vec<f64>,
    cvy: Vec<f64>,
    rate: Vec<f64>,
    rho: Vec<f64>,
    dtc: Vec<f64>,
    /// Smooth-solid temperature increments (`smooth_solid_exchange`) and their nodes.
    dts: Vec<f64>,
    node_dts: Vec<f64>,
    sink_mass: Vec<f64>,
    sink_enthalpy: Vec<f64>,
    sink_px: Vec<f64>,
    sink_py: Vec<f64>,
    /// How the stress enters the momentum update.
    stress: SolidStress,
    /// The solid's constants for the implicit stiffness (its Δt set per step).
    lin: StressLinearisation,
    stiffness: NodalStiffness,
    momentum: SolidMomentum,
    mass_dt: Vec<f64>,
    /// Nodal force of the contact stress (x, y), N/m per m.
    contact_force: [Vec<f64>; 2],
    /// Per cell, the backward-Euler bulk coefficient of the contact stress, `Δt dΠ/dθs`
    /// (Pa s), for the implicit stiffness (see `predict`).
    contact_bulk: Vec<f64>,
}

/// The contact stress of the cells for the solid's momentum update: its value Π and its
/// slope `dΠ/dθs` (Pa), one value per cell.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ContactCells<'a> {
    pub stress: &'a [f64],
    pub slope: &'a [f64],
}

/// The nodal force of an isotropic cell stress `−Π_c I` (compression positive), the
/// weak form `f_n = Σ_c Π_c ∫_c ∇N_n dA` with the bilinear nodal functions: each cell
/// pushes its four nodes outward by `Π_c Δy/2` in x and `Π_c Δx/2` in y. Cells outside
/// the grid carry no stress: a held side (wall, confining pressure side) holds its nodes,
/// an open one lets Π push them out.
pub(crate) fn cell_stress_force(grid: &Grid, stress: &[f64], force: &mut [Vec<f64>; 2]) {
    let (nx, ny) = (grid.nx(), grid.ny());
    let (hx, hy) = (0.5 * grid.dx(), 0.5 * grid.dy());
    let [fx, fy] = force;
    for n in 0..grid.n_nodes() {
        let (i, j) = grid.node_ij(n);
        let at = |ci: usize, cj: usize| {
            if ci < nx && cj < ny {
                stress[grid.cell(ci, cj)]
            } else {
                0.0
            }
        };
        let (im, jm) = (i.wrapping_sub(1), j.wrapping_sub(1));
        let (sw, se, nw, ne) = (at(im, jm), at(i, jm), at(im, j), at(i, j));
        fx[n] = hy * ((sw + nw) - (se + ne));
        fy[n] = hx * ((sw + se) - (nw + ne));
    }
}

impl SolidPhase {
    pub(crate) fn new(
        grid: &Grid,
        boundaries: &Boundaries,
        material: &Material,
        particles: Particles,
        stress: SolidStress,
        view: SolidCellView,
    ) -> Result<Self, SetupError> {
        if let Some(k) =
            (0..particles.len()).find(|&k| !grid.contains([particles.x()[k], particles.y()[k]]))
        {
            return Err(SetupError::InvalidParticles(format!(
                "particle {k} at ({}, {}) lies outside the grid",
                particles.x()[k],
                particles.y()[k]
            )));
        }
        let solid = SolidParams::from_material(material);
        // With the viscosity alone implicit the stiffness has no elastic part (G = 0: the
        // elastic stress stays the explicit force of τⁿ, and no plastic tangent either).
        let lin = StressLinearisation {
            dt: 0.0,
            shear_modulus: if stress.elastic_implicit() {
                solid.shear_modulus
            } else {
                0.0
            },
            yield_stress: solid.yield_stress,
            bulk_viscosity: solid.bulk_viscosity,
            shear_viscosity: solid.shear_viscosity,
        };
        // Viscosity implicit: the P2G force is that of the elastic stress τⁿ alone; the
        // viscous stress is in the stiffness, at the new velocity.
        let p2g_solid = if stress.viscous_implicit() {
            SolidParams {
                bulk_viscosity: 0.0,
                shear_viscosity: 0.0,
                ..solid
            }
        } else {
            solid
        };
        let transfer = TransferParams {
            cell_overlap: view == SolidCellView::Overlap,
            ..TransferParams::default()
        };
        let pic = Transfer::new(grid, boundaries, p2g_solid, transfer)
            .map_err(|e| SetupError::InvalidParticles(e.to_string()))?;
        let nn = grid.n_nodes();
        let n = grid.n_cells();
        let mut s = Self {
            particles,
            pic,
            nodes: NodeFields::new(grid),
            cells: CellFields::new(grid),
            near: CellFields::new(grid),
            burn: CellSums::new(grid),
            out: CellSums::new(grid),
            nodes_valid: false,
            nvx: vec![0.0; nn],
            nvy: vec![0.0; nn],
            fvx: vec![0.0; nn],
            fvy: vec![0.0; nn],
            cvx: vec![0.0; n],
            cvy: vec![0.0; n],
            rate: vec![0.0; n],
            rho: vec![0.0; n],
            dtc: vec![0.0; n],
            dts: vec![0.0; n],
            node_dts: vec![0.0; nn],
            sink_mass: vec![0.0; n],
            sink_enthalpy: vec![0.0; n],
            sink_px: vec![0.0; n],
            sink_py: vec![0.0; n],
            stress,
            lin,
            stiffness: NodalStiffness::new(grid.nx(), grid.ny()),
            momentum: SolidMomentum::new(nn),
            mass_dt: vec![0.0; nn],
            contact_force: [vec![0.0; nn], vec![0.0; nn]],
            contact_bulk: vec![0.0; n],
        };
        s.particles_to_grid(grid);
        Ok(s)
    }

    pub(crate) fn particles(&self) -> &Particles {
        &self.particles
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }

    /// P2G and node → cell, unless already done for the current particles.
    pub(crate) fn particles_to_grid(&mut self, _grid: &Grid) {
        if self.nodes_valid {
            return;
        }
        self.pic.particles_to_grid(&self.particles, &mut self.nodes);
        self.pic.nodes_to_cells(&self.nodes, &mut self.cells);
        self.pic.particles_to_cells(&self.particles, &mut self.near);
        self.nodes_valid = true;
    }

    /// Cell solid mass (smooth), velocity (smooth), nearest-cell mass and the cell's solid
    /// temperature (nearest-cell; smooth where no particle centre lies in the cell),
    /// from the last P2G.
    pub(crate) fn gather(
        &mut self,
        grid: &Grid,
        ms: &mut [f64],
        mst: &mut [f64],
        ts: &mut [f64],
        velocity: &mut [Vec<f64>; 2],
    ) {
        let [usx, usy] = velocity;
        self.particles_to_grid(grid);
        for c in 0..grid.n_cells() {
            let m = self.cells.mass[c];
            ms[c] = m;
            if m > 0.0 {
                usx[c] = self.cells.momentum_x[c] / m;
                usy[c] = self.cells.momentum_y[c] / m;
            } else {
                usx[c] = 0.0;
                usy[c] = 0.0;
            }
            let mn = self.near.mass[c];
            mst[c] = mn;
            // The particles' temperature where a particle centre lies in the cell; where
            // only the smooth (nodal) solid reaches into it, the smooth solid's own
            // temperature (its density in the pressure equation must not follow the
            // gas: see `Model::exchange`).
            ts[c] = if mn > 0.0 {
                self.near.temperature[c]
            } else if m > 0.0 {
                self.cells.temperature[c]
            } else {
                0.0
            };
        }
    }

    /// Nodal predictor u* with the stress force (24), and the cell velocities of u* in
    /// `usx`, `usy`. Implicit ([`SolidStress::Implicit`], or its viscous part alone with
    /// [`SolidStress::ImplicitViscous`]): `(M/Δt + K) u* = M uⁿ/Δt + fτ`
    /// with the walls' conditions ([`solid_node_conditions`] at `time`) as Dirichlet
    /// values (crate::solid_momentum); explicit: `u* = u + Δt f/m`. With `contact` the
    /// nodal force of its stress Π ([`cell_stress_force`]) is added to f; with the
    /// implicit elastic stress its change over the step, `ΔΠ = −Δt θs dΠ/dθs tr ε̇` (backward
    /// Euler, `dθs/dt = −θs tr ε̇`), is in the stiffness too, as the bulk coefficient
    /// `Δt dΠ/dθs` of the cell's particles: their volumes sum to θs of the cell's area,
    /// over which the explicit force integrates Π (a particle quadrature of the
    /// linearisation, not the exact Jacobian of [`cell_stress_force`]). Returns the CG
    /// iterations, or the solve's outcome if it did not converge.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn predict(
        &mut self,
        grid: &Grid,
        boundaries: &Boundaries,
        dt: f64,
        time: f64,
        velocity: &mut [Vec<f64>; 2],
        fixed: bool,
        contact: Option<ContactCells<'_>>,
        tolerance: f64,
        max_iterations: usize,
    ) -> Result<usize, SolveInfo> {
        let [usx, usy] = velocity;
        if self.is_empty() {
            return Ok(0);
        }
        if let Some(cc) = contact {
            cell_stress_force(grid, cc.stress, &mut self.contact_force);
            // What a held side holds takes no contact force: the predictor below does
            // not apply the node conditions (`advance` does), and an outward force on a
            // held node would enter the cells' predicted velocities.
            let force = &mut self.contact_force;
            solid_node_conditions(grid, boundaries, time, |n, axis, _| force[axis][n] = 0.0);
        }
        let with_contact = contact.is_some();
        let [cfx, cfy] = &self.contact_force;
        let force = |n: usize| {
            let (fx, fy) = (self.nodes.force_x[n], self.nodes.force_y[n]);
            if with_contact {
                (fx + cfx[n], fy + cfy[n])
            } else {
                (fx, fy)
            }
        };
        let mut iterations = 0;
        match self.stress {
            SolidStress::Explicit => {
                for n in 0..grid.n_nodes() {
                    let m = self.nodes.mass[n];
                    if m > 0.0 && !fixed {
                        let (fx, fy) = force(n);
                        self.nvx[n] = self.nodes.velocity_x[n] + dt * fx / m;
                        self.nvy[n] = self.nodes.velocity_y[n] + dt * fy / m;
                    } else {
                        self.nvx[n] = 0.0;
                        self.nvy[n] = 0.0;
                    }
                }
            }
            SolidStress::Implicit | SolidStress::ImplicitViscous => {
                let sm = &mut self.momentum;
                for n in 0..grid.n_nodes() {
                    let m = self.nodes.mass[n];
                    let md = m / dt;
                    self.mass_dt[n] = md;
                    if m > 0.0 && !fixed {
                        let (ux, uy) = (self.nodes.velocity_x[n], self.nodes.velocity_y[n]);
                        sm.free[n] = [true, true];
                        sm.x[n] = [ux, uy];
                        let (fx, fy) = force(n);
                        sm.rhs[n] = [md * ux + fx, md * uy + fy];
                    } else {
                        sm.free[n] = [false, false];
                        sm.x[n] = [0.0, 0.0];
                        sm.rhs[n] = [0.0, 0.0];
                    }
                }
                if !fixed {
                    solid_node_conditions(grid, boundaries, time, |n, axis, u| {
                        sm.free[n][axis] = false;
                        sm.x[n][axis] = u;
                    });
                    self.lin.dt = dt;
                    // The contact stress goes with the elastic one: implicit only with
                    // `Implicit` (with `ImplicitViscous` it is the explicit force above).
                    let implicit_contact = contact.filter(|_| self.stress.elastic_implicit());
                    let bulk = implicit_contact.map(|cc| {
                        for (b, &k) in self.contact_bulk.iter_mut().zip(cc.slope) {
                            *b = dt * k;
                        }
                        &self.contact_bulk[..]
                    });
                    self.pic.assemble_stiffness(
                        &self.particles,
                        &self.lin,
                        bulk,
                        &mut self.stiffness,
                    );
                    let info = sm.solve(&self.stiffness, &self.mass_dt, tolerance, max_iterations);
                    if !info.converged {
                        return Err(info);
                    }
                    iterations = info.iterations;
                }
                for n in 0..grid.n_nodes() {
                    self.nvx[n] = sm.x[n][0];
                    self.nvy[n] = sm.x[n][1];
                }
            }
        }
        let (nx, ny) = (grid.nx(), grid.ny());
        for j in 0..ny {
            for i in 0..nx {
                let c = grid.cell(i, j);
                let (mut px, mut py) = (0.0, 0.0);
                for (k, nd) in grid.cell_nodes(c).into_iter().enumerate() {
                    let w = node_share(i + (k & 1), j + (k >> 1), nx, ny);
                    px += w * self.nodes.mass[nd] * self.nvx[nd];
                    py += w * self.nodes.mass[nd] * self.nvy[nd];
                }
                let m = self.cells.mass[c];
                let (vx, vy) = if m > 0.0 {
                    (px / m, py / m)
                } else {
                    (0.0, 0.0)
                };
                self.cvx[c] = vx;
                self.cvy[c] = vy;
                usx[c] = vx;
                usy[c] = vy;
            }
        }
        Ok(iterations)
    }

    /// The end-of-step nodal velocities from the cell solution: u* plus the nodal
    /// increments (the transpose of the node → cell sharing of `usx_new − us*`, plus
    /// `node_pressure` per node when given), then the walls' conditions. With
    /// `stiff` (tolerance, iterations; only with the implicit elastic stress) the
    /// increments δu are replaced by δu' solving `(M/Δt + K) δu' = (M/Δt) δu` on the free
    /// components, with K the stiffness of the step's predictor: the backward-Euler
    /// stress then also answers the pressure and drag of the step (docs/numerics.md,
    /// "The solid's stress, implicit"). Returns the CG iterations, or the solve's outcome
    /// if it did not converge.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn final_velocities(
        &mut self,
        grid: &Grid,
        boundaries: &Boundaries,
        time: f64,
        ms_old: &[f64],
        usx_new: &[f64],
        usy_new: &[f64],
        node_pressure: Option<(&[f64], &[f64])>,
        fixed: bool,
        stiff: Option<(f64, usize)>,
    ) -> Result<usize, SolveInfo> {
        if self.is_empty() {
            return Ok(0);
        }
        let (nx, ny) = (grid.nx(), grid.ny());
        for n in 0..grid.n_nodes() {
            let (i, j) = grid.node_ij(n);
            let (mut dux, mut duy) = (0.0, 0.0);
            // Cells around the node, each with the node's share in it.
            for (ci, cj) in [
                (i.wrapping_sub(1), j.wrapping_sub(1)),
                (i, j.wrapping_sub(1)),
                (i.wrapping_sub(1), j),
                (i, j),
            ] {
                if ci < nx && cj < ny {
                    let c = grid.cell(ci, cj);
                    if ms_old[c] > 0.0 {
                        let w = node_share(i, j, nx, ny);
                        dux += w * (usx_new[c] - self.cvx[c]);
                        duy += w * (usy_new[c] - self.cvy[c]);
                    }
                }
            }
            if let Some((px, py)) = node_pressure {
                dux += px[n];
                duy += py[n];
            }
            if fixed {
                self.fvx[n] = 0.0;
                self.fvy[n] = 0.0;
            } else {
                self.fvx[n] = self.nvx[n] + dux;
                self.fvy[n] = self.nvy[n] + duy;
            }
        }
        let mut iterations = 0;
        if let Some((tolerance, max_iterations)) =
            stiff.filter(|_| !fixed && self.stress.elastic_implicit())
        {
            // The predictor left `free`, `mass_dt` and the stiffness of this step.
            let sm = &mut self.momentum;
            for n in 0..grid.n_nodes() {
                let du = [self.fvx[n] - self.nvx[n], self.fvy[n] - self.nvy[n]];
                sm.x[n] = [0.0, 0.0];
                for c in 0..2 {
                    sm.rhs[n][c] = if sm.free[n][c] {
                        self.mass_dt[n] * du[c]
                    } else {
                        0.0
                    };
                }
            }
            let info = sm.solve(&self.stiffness, &self.mass_dt, tolerance, max_iterations);
            if !info.converged {
                return Err(info);
            }
            iterations = info.iterations;
            for n in 0..grid.n_nodes() {
                self.fvx[n] = self.nvx[n] + sm.x[n][0];
                self.fvy[n] = self.nvy[n] + sm.x[n][1];
            }
        }
        // Walls and confining pressure sides (A14): zero normal velocity of the solid;
        // a moving wall prescribes the tangential velocity of the phases it drives.
        let (fvx, fvy) = (&mut self.fvx, &mut self.fvy);
        solid_node_conditions(grid, boundaries, time, |n, axis, u| {
            if axis == 0 {
                fvx[n] = u;
            } else {
                fvy[n] = u;
            }
        });
        Ok(iterations)
    }

    /// Applies the end-of-step nodal velocities of [`Self::final_velocities`] and the cell
    /// temperatures to the particles: burn, G2P (19), volumes from the EOS, and the P2G
    /// for the next step.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn advance(
        &mut self,
        grid: &Grid,
        material: &Material,
        dt: f64,
        ms_old: &[f64],
        ms_near: &[f64],
        burnt: &[f64],
        ts_old: &[f64],
        ts_new: &[f64],
        pressure: &[f64],
        smooth_exchange: bool,
        timers: bool,
    ) -> Sink<'_> {
        let clock = || timers.then(std::time::Instant::now);
        let since = |t: Option<std::time::Instant>| t.map_or(0.0, |t| t.elapsed().as_secs_f64());
        self.sink_mass.fill(0.0);
        self.sink_enthalpy.fill(0.0);
        self.sink_px.fill(0.0);
        self.sink_py.fill(0.0);
        if self.is_empty() {
            return Sink {
                mass: &self.sink_mass,
                enthalpy: &self.sink_enthalpy,
                momentum_x: &self.sink_px,
                momentum_y: &self.sink_py,
                outflow: 0.0,
                outflow_enthalpy: 0.0,
                seconds_burn: 0.0,
                seconds_p2g: 0.0,
            };
        }
        // Burn at the per-cell rate that removes the fraction the exchange burnt.
        let mut any_burn = false;
        for c in 0..grid.n_cells() {
            let m = ms_near[c];
            self.dtc[c] = if m > 0.0 { ts_new[c] - ts_old[c] } else { 0.0 };
            self.rate[c] = if m > 0.0 && burnt[c] > 0.0 {
                any_burn = true;
                let left = 1.0 - burnt[c] / m;
                if left > 0.0 {
                    -left.ln() / dt
                } else {
                    f64::MAX
                }
            } else {
                0.0
            };
        }
        // Temperature increments to the particles of each cell, before the burn (so that
        // burnt and deleted mass leaves at the new temperature, as the cell balance
        // assumes) and before the particles move.
        self.pic
            .add_cell_temperature_increment(&mut self.particles, &self.dtc);
        // With `smooth_solid_exchange`, what the exchange gave the smooth solid of a cell
        // without particle centres goes to the particles that make it up (through the
        // nodes: exactly the heat M_c Cs ΔT_c, the particles being those of the P2G).
        if smooth_exchange {
            let mut any = false;
            for c in 0..grid.n_cells() {
                let d = if ms_near[c] == 0.0 && ms_old[c] > 0.0 {
                    ts_new[c] - ts_old[c]
                } else {
                    0.0
                };
                self.dts[c] = d;
                any |= d != 0.0;
            }
            if any {
                self.pic.add_smooth_temperature_increment(
                    &mut self.particles,
                    &self.dts,
                    &mut self.node_dts,
                );
            }
        }
        self.burn.clear();
        self.out.clear();
        let t_burn = clock();
        if any_burn {
            self.pic.burn(
                &mut self.particles,
                BurnRate::PerCell(&self.rate),
                dt,
                &mut self.burn,
            );
        }
        let seconds_burn = since(t_burn);
        let update = NodeUpdate {
            velocity_x: &self.fvx,
            velocity_y: &self.fvy,
            temperature: None,
        };
        self.pic
            .grid_to_particles(&mut self.particles, &self.nodes, &update, dt, &mut self.out);
        for c in 0..grid.n_cells() {
            let t = if self.cells.mass[c] > 0.0 {
                ts_new[c]
            } else {
                300.0
            };
            self.rho[c] = material.solid_density(pressure[c], t);
        }
        self.particles.set_volume_from_cell_density(grid, &self.rho);
        self.nodes_valid = false;
        let t_p2g = clock();
        self.particles_to_grid(grid);
        let seconds_p2g = since(t_p2g);
        for c in 0..grid.n_cells() {
            let m = self.burn.mass[c];
            self.sink_mass[c] = m;
            self.sink_enthalpy[c] =
                material.solid_enthalpy_of_sums(m, self.burn.mass_temperature[c]);
            self.sink_px[c] = self.burn.momentum_x[c];
            self.sink_py[c] = self.burn.momentum_y[c];
        }
        let outflow: f64 = self.out.mass.iter().sum();
        let outflow_mt: f64 = self.out.mass_temperature.iter().sum();
        let outflow_enthalpy = material.solid_enthalpy_of_sums(outflow, outflow_mt);
        Sink {
            mass: &self.sink_mass,
            enthalpy: &self.sink_enthalpy,
            momentum_x: &self.sink_px,
            momentum_y: &self.sink_py,
            outflow,
            outflow_enthalpy,
            seconds_burn,
            seconds_p2g,
        }
    }

    /// Largest wave speed of the explicit deviatoric stress, `√(G/ρs)`, over the cells
    /// holding solid, m/s (the bulk stiffness is implicit, in the pressure equation).
    pub(crate) fn max_wave_speed(&self, m: &Material, rho_s: &[f64]) -> Option<f64> {
        if self.is_empty() {
            return None;
        }
        let mut best: Option<f64> = None;
        for (c, &r) in rho_s.iter().enumerate() {
            if self.cells.mass[c] > 0.0 {
                let cl = m.solid_deviatoric_wave_speed(r);
                best = Some(best.map_or(cl, |b: f64| b.max(cl)));
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An affine cell stress `Π = a + b x + c y`: at every interior node the weak-form
    /// force is exactly `−∇Π ΔxΔy` (the node's area), and the forces of any stress sum
    /// to what the boundary nodes carry (a uniform stress pushes only the edge nodes,
    /// outward, by `Π` times their half-edges).
    #[test]
    fn cell_stress_force_is_the_gradient_times_the_node_area() {
        let (nx, ny, lx, ly) = (7, 5, 0.7, 0.2);
        let grid = Grid::new(nx, ny, lx, ly, [0.0, 0.0]).unwrap();
        let (dx, dy) = (grid.dx(), grid.dy());
        let (a, b, c) = (3.0e8, -2.0e9, 7.0e8);
        let stress: Vec<f64> = (0..grid.n_cells())
            .map(|k| {
                let (i, j) = (k % nx, k / nx);
                a + b * (i as f64 + 0.5) * dx + c * (j as f64 + 0.5) * dy
            })
            .collect();
        let mut force = [vec![0.0; grid.n_nodes()], vec![0.0; grid.n_nodes()]];
        cell_stress_force(&grid, &stress, &mut force);
        for n in 0..grid.n_nodes() {
            let (i, j) = grid.node_ij(n);
            if i > 0 && i < nx && j > 0 && j < ny {
                assert!((force[0][n] + b * dx * dy).abs() <= 1e-9 * (b * dx * dy).abs());
                assert!((force[1][n] + c * dx * dy).abs() <= 1e-9 * (c * dx * dy).abs());
            }
        }
        let uniform = vec![a; grid.n_cells()];
        cell_stress_force(&grid, &uniform, &mut force);
        for n in 0..grid.n_nodes() {
            let (i, j) = grid.node_ij(n);
            // −1 on the lower side of an axis, +1 on the upper one, 0 inside.
            let side = |k: usize, n: usize| (k == n) as i32 as f64 - (k == 0) as i32 as f64;
            let (edge_x, edge_y) = (side(i, nx), side(j, ny));
            // The length of the node's half-edges along the side it lies on.
            let along_y = if j == 0 || j == ny { 0.5 * dy } else { dy };
            let along_x = if i == 0 || i == nx { 0.5 * dx } else { dx };
            assert!((force[0][n] - edge_x * a * along_y).abs() <= 1e-6, "{n}");
            assert!((force[1][n] - edge_y * a * along_x).abs() <= 1e-6, "{n}");
        }
    }
}
