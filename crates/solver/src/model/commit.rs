//! Stages 7–8 of the step: the range checks before anything is committed, and the commit
//! of the gas and of the solid (docs/numerics.md, "Stages of one step").

use super::*;

impl Model {
    pub(super) fn check_new_state(&self) -> Result<(), StepError> {
        let v = self.grid.cell_volume();
        let m = &self.material;
        let w = &self.w;
        let floor = MASS_FLOOR * v;
        for c in 0..self.grid.n_cells() {
            let err = |quantity, value| StepError::OutOfRange {
                time: self.time,
                cell: c,
                quantity,
                value,
            };
            if w.trial.gas_mass[c] < -floor {
                return Err(err(Quantity::GasMass, w.trial.gas_mass[c]));
            }
            if w.trial.gas_mass[c] > floor {
                let tg = w.trial.gas_temperature[c];
                if !(tg.is_finite() && tg > 0.0) {
                    return Err(err(Quantity::GasTemperature, tg));
                }
                let theta = w.trial.gas_mass[c] / (m.gas_density(w.trial.pressure[c], tg) * v);
                if !(-1e-9..=1.0 + 1e-9).contains(&theta) {
                    return Err(err(Quantity::GasFraction, theta));
                }
            }
        }
        Ok(())
    }

    /// Commits the gas state.
    pub(super) fn commit_gas(&mut self, dt: f64) {
        let g = self.grid;
        let v = g.cell_volume();
        let floor = MASS_FLOOR * v;
        let w = &mut self.w;
        let mut work_total = 0.0;
        let mut diss_total = 0.0;
        let mut dheat_total = 0.0;
        for c in 0..g.n_cells() {
            let p = w.trial.pressure[c];
            work_total += w.trial.work[c];
            diss_total += w.trial.dissipation[c];
            dheat_total += w.trial.drag_heat[c];
            let mg = w.trial.gas_mass[c].max(0.0);
            self.gas.mass[c] = mg;
            if mg > floor {
                self.gas.velocity_x[c] = w.trial.gas_momentum[0][c] / mg;
                self.gas.velocity_y[c] = w.trial.gas_momentum[1][c] / mg;
                self.gas.temperature[c] = w.trial.gas_temperature[c];
            } else {
                self.gas.velocity_x[c] = solid_velocity(w, 0, c, w.trial.grad_p[0][c]);
                self.gas.velocity_y[c] = solid_velocity(w, 1, c, w.trial.grad_p[1][c]);
                self.gas.temperature[c] = w.trial.solid_temperature[c];
            }
            self.gas.pressure[c] = p;
        }
        self.face_slip_x.copy_from_slice(&w.faces[0].slip);
        self.face_slip_y.copy_from_slice(&w.faces[1].slip);
        {
            // The face velocity's memory: the face gas velocity of the step minus the
            // mean of its cells' committed velocities (a boundary face: its one cell's),
            // kept with the option off too, so that it is current when switched on.
            let (nx, ny) = (g.nx(), g.ny());
            let (ux, uy) = (&self.gas.velocity_x, &self.gas.velocity_y);
            for j in 0..ny {
                for i in 0..=nx {
                    let f = g.xface(i, j);
                    let l = ux[g.cell(i.max(1) - 1, j)];
                    let h = ux[g.cell(i.min(nx - 1), j)];
                    self.face_memory_x[f] = w.faces[0].gas_velocity[f] - 0.5 * (l + h);
                }
            }
            for j in 0..=ny {
                for i in 0..nx {
                    let f = g.yface(i, j);
                    let l = uy[g.cell(i, j.max(1) - 1)];
                    let h = uy[g.cell(i, j.min(ny - 1))];
                    self.face_memory_y[f] = w.faces[1].gas_velocity[f] - 0.5 * (l + h);
                }
            }
        }
        self.budgets.gas_outflow += dt * w.trial.outflow_gas;
        self.budgets.enthalpy_outflow += dt * w.trial.outflow_enthalpy;
        self.budgets.pressure_work += work_total;
        self.budgets.kinetic_dissipation += diss_total;
        self.budgets.drag_heating += dheat_total;
        self.budgets.source_energy += w.ex.source_energy.iter().sum::<f64>();
    }

    /// The solid's end-of-step nodal velocities from the solved step, before anything is
    /// committed ([`SolidPhase::final_velocities`](crate::solid::SolidPhase)): the cell
    /// velocities after drag (and with [`SolidPressureGradient::Cells`] after the
    /// pressure too; with `Faces` the pressure's part goes to the nodes directly), then
    /// the nodal increments. Returns the CG iterations of the stiff increments
    /// ([`Params::stiff_increments`]).
    pub(super) fn solid_final_velocities(&mut self) -> Result<usize, StepError> {
        let cells = self.params.solid_pressure_gradient == SolidPressureGradient::Cells;
        {
            let w = &mut self.w;
            for c in 0..self.grid.n_cells() {
                let gx = if cells { w.trial.grad_p[0][c] } else { 0.0 };
                let gy = if cells { w.trial.grad_p[1][c] } else { 0.0 };
                // The force moved to the gas (PressureForceSplit::FaceFraction; 0
                // otherwise) is the solid's loss whichever way the pressure reaches its
                // nodes.
                w.solid.velocity[0][c] = solid_velocity(w, 0, c, gx);
                w.solid.velocity[1][c] = solid_velocity(w, 1, c, gy);
            }
        }
        if !cells {
            self.solid_node_pressure_increments();
        }
        let w = &self.w;
        let p = &self.params;
        self.solid
            .final_velocities(
                &self.grid,
                &self.boundaries,
                self.time,
                &w.solid.mass,
                &w.solid.velocity[0],
                &w.solid.velocity[1],
                (!cells).then_some((&w.node_dp[0][..], &w.node_dp[1][..])),
                p.solid_fixed,
                p.stiff_increments
                    .then_some((p.solid_tolerance, p.solid_max_iterations)),
            )
            .map_err(|info| StepError::SolidMomentum {
                time: self.time,
                iterations: info.iterations,
                residual: info.residual,
            })
    }

    /// The pressure's part of the solid's nodal velocity increment with
    /// [`SolidPressureGradient::Faces`]: per axis, the mean over the faces on the grid
    /// line through the node (two inside, one at the domain's edge) of the face term
    /// `−β_f,s (p_R − p_L)/d` of the solid face velocity of stage 5. A boundary face takes
    /// the term of `boundary_face` (the side's pressure half a cell from the centre) on a
    /// pressure side the solid may leave, and nothing on a wall or confining side, where
    /// the node's normal velocity is held anyway (`solid::solid_node_conditions`).
    fn solid_node_pressure_increments(&mut self) {
        let g = self.grid;
        let (nx, ny) = (g.nx(), g.ny());
        let (dx, dy) = (g.dx(), g.dy());
        let w = &mut self.w;
        let b = &self.boundaries;
        let open = |side: Side| match *b.side(side) {
            BoundaryCondition::Pressure { pressure, .. } if !b.solid_held(side) => Some(pressure),
            _ => None,
        };
        let (left, right, bottom, top) = (
            open(Side::Left),
            open(Side::Right),
            open(Side::Bottom),
            open(Side::Top),
        );
        let (p, mob, xc, yc) = (&w.trial.pressure, &w.mob, &w.xc, &w.yc);
        // x-face (i, j), between cells (i − 1, j) and (i, j).
        let x_term = |i: usize, j: usize| -> f64 {
            if i == 0 {
                let c = g.cell(0, j);
                left.map_or(0.0, |pb| -mob.beta_solid[0][c] * (p[c] - pb) / (0.5 * dx))
            } else if i == nx {
                let c = g.cell(nx - 1, j);
                right.map_or(0.0, |pb| -mob.beta_solid[0][c] * (pb - p[c]) / (0.5 * dx))
            } else {
                -xc.bs[g.xface(i, j)] * (p[g.cell(i, j)] - p[g.cell(i - 1, j)]) / dx
            }
        };
        // y-face (i, j), between cells (i, j − 1) and (i, j).
        let y_term = |i: usize, j: usize| -> f64 {
            if j == 0 {
                let c = g.cell(i, 0);
                bottom.map_or(0.0, |pb| -mob.beta_solid[1][c] * (p[c] - pb) / (0.5 * dy))
            } else if j == ny {
                let c = g.cell(i, ny - 1);
                top.map_or(0.0, |pb| -mob.beta_solid[1][c] * (pb - p[c]) / (0.5 * dy))
            } else {
                -yc.bs[g.yface(i, j)] * (p[g.cell(i, j)] - p[g.cell(i, j - 1)]) / dy
            }
        };
        let mean = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => 0.5 * (a + b),
            (Some(v), None) | (None, Some(v)) => v,
            (None, None) => 0.0,
        };
        for j in 0..=ny {
            for i in 0..=nx {
                let n = g.node(i, j);
                // The faces on the line x = i·Δx ending at the node: rows j − 1 and j.
                let below = (j > 0).then(|| x_term(i, j - 1));
                let above = (j < ny).then(|| x_term(i, j));
                w.node_dp[0][n] = mean(below, above);
                // The faces on the line y = j·Δy: columns i − 1 and i.
                let west = (i > 0).then(|| y_term(i - 1, j));
                let east = (i < nx).then(|| y_term(i, j));
                w.node_dp[1][n] = mean(west, east);
            }
        }
    }

    /// Solid update: nodal velocity increments from the cell solution, burn, G2P.
    /// Returns the seconds of the burn and of the P2G.
    pub(super) fn commit_solid(&mut self, dt: f64) -> (f64, f64) {
        let w = &mut self.w;
        for c in 0..self.grid.n_cells() {
            self.view.reaction_rate[c] = w.ex.rate[c];
        }
        let sink = self.solid.advance(
            &self.grid,
            &self.material,
            dt,
            &w.solid.mass,
            &w.solid.mass_near,
            &w.ex.burnt,
            &w.solid.temperature,
            &w.trial.solid_temperature,
            &self.gas.pressure,
            self.params.smooth_solid_exchange,
            self.params.stage_timers,
        );
        let (sec_burn, sec_p2g) = (sink.seconds_burn, sink.seconds_p2g);
        // What the particles actually gave up differs from the cell prediction only
        // where the burn met the node-to-cell weights; put the difference in the gas so
        // that mass and energy are conserved exactly.
        let m = self.material;
        for c in 0..self.grid.n_cells() {
            let dm = sink.mass[c] - self.w.ex.burnt[c];
            // The particles of the cell took the new temperature first and then lost
            // `burnt` (plus any spent particles deleted whole); the cell balance counts
            // the solid that stays at the new temperature, so the gas gets what the
            // particles actually gave up beyond `burnt` at the new temperature.
            let dh = sink.enthalpy[c]
                - if self.w.ex.burnt[c] > 0.0 {
                    self.w.ex.burnt[c] * m.solid_enthalpy(self.w.trial.solid_temperature[c])
                } else {
                    0.0
                };
            let dpx = sink.momentum_x[c] - self.w.ex.burn_momentum[0][c];
            let dpy = sink.momentum_y[c] - self.w.ex.burn_momentum[1][c];
            if dm != 0.0 || dh != 0.0 || dpx != 0.0 || dpy != 0.0 {
                let mg = self.gas.mass[c];
                let h = mg * m.gas_enthalpy(self.gas.temperature[c]) + dh;
                let px = mg * self.gas.velocity_x[c] + dpx;
                let py = mg * self.gas.velocity_y[c] + dpy;
                let mg1 = mg + dm;
                // The temperature the gas would take, if it can hold the difference.
                let held = (mg1 > MASS_FLOOR * self.grid.cell_volume())
                    .then(|| m.gas_temperature(h / mg1))
                    .filter(|&t| t > 0.0);
                if let Some(t1) = held {
                    self.gas.mass[c] = mg1;
                    self.gas.temperature[c] = t1;
                    self.gas.velocity_x[c] = px / mg1;
                    self.gas.velocity_y[c] = py / mg1;
                } else if mg1 > 0.0 {
                    // A vanishing gas (below the mass floor, or so little above it that
                    // the difference would leave it below 0 K: a corner cell's 3.4e-20
                    // kg/m at −5.4 K once) cannot hold the rounding difference: it takes
                    // the solid's state, as in `commit_gas`.
                    self.gas.mass[c] = mg1;
                    self.gas.temperature[c] = self.w.trial.solid_temperature[c];
                }
            }
        }
        self.budgets.solid_outflow += sink.outflow;
        self.budgets.enthalpy_outflow += sink.outflow_enthalpy;
        (sec_burn, sec_p2g)
    }

    /// The gas of a plate cell keeps the wall's tangential velocity (A9): what the
    /// transport, the burn and the drag did to it along the wall is the plate's work.
    pub(super) fn hold_plate_gas(&mut self) {
        let floor = MASS_FLOOR * self.grid.cell_volume();
        for pc in &self.plate {
            let c = pc.cell;
            if self.gas.mass[c] <= floor {
                continue;
            }
            let side = self.boundaries.side(pc.side);
            if let Some((u_wall, phase)) = side.tangential_velocity_at(self.time) {
                if phase.includes_gas() {
                    if pc.axis == 0 {
                        self.gas.velocity_x[c] = u_wall;
                    } else {
                        self.gas.velocity_y[c] = u_wall;
                    }
                }
            }
        }
    }
}

/// The solid's end-of-step cell velocity along `axis` for the cell pressure gradient
/// `grad` (stage 4's `û_s − β_s ∂p`, plus the response to the force moved to the gas).
#[inline]
fn solid_velocity(w: &Work, axis: usize, c: usize, grad: f64) -> f64 {
    w.mob.solid_hat[axis][c] - w.mob.beta_solid[axis][c] * grad
        + w.mob.kappa_solid[axis][c] * w.trial.force_shift[axis][c]
}
