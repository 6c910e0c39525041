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
            if w.mg_new[c] < -floor {
                return Err(err(Quantity::GasMass, w.mg_new[c]));
            }
            if w.mg_new[c] > floor {
                let tg = w.tg_new[c];
                if !(tg.is_finite() && tg > 0.0) {
                    return Err(err(Quantity::GasTemperature, tg));
                }
                let theta = w.mg_new[c] / (m.gas_density(w.p[c], tg) * v);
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
            let p = w.p[c];
            work_total += w.work[c];
            diss_total += w.diss[c];
            dheat_total += w.dheat[c];
            let mg = w.mg_new[c].max(0.0);
            self.gas.mass[c] = mg;
            if mg > floor {
                self.gas.velocity_x[c] = w.pnx[c] / mg;
                self.gas.velocity_y[c] = w.pny[c] / mg;
                self.gas.temperature[c] = w.tg_new[c];
            } else {
                self.gas.velocity_x[c] = w.mob.uhsx[c] - w.mob.beta_sx[c] * w.gpx[c];
                self.gas.velocity_y[c] = w.mob.uhsy[c] - w.mob.beta_sy[c] * w.gpy[c];
                self.gas.temperature[c] = w.ts_new[c];
            }
            self.gas.pressure[c] = p;
            // Solid cell velocity after drag and pressure (for the nodes).
            w.usx[c] = w.mob.uhsx[c] - w.mob.beta_sx[c] * w.gpx[c];
            w.usy[c] = w.mob.uhsy[c] - w.mob.beta_sy[c] * w.gpy[c];
        }
        self.face_slip_x.copy_from_slice(&w.faces.wfx);
        self.face_slip_y.copy_from_slice(&w.faces.wfy);
        self.budgets.gas_outflow += dt * w.out_gas;
        self.budgets.enthalpy_outflow += dt * w.out_enthalpy;
        self.budgets.pressure_work += work_total;
        self.budgets.kinetic_dissipation += diss_total;
        self.budgets.drag_heating += dheat_total;
        self.budgets.source_energy += w.ex.qs.iter().sum::<f64>();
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
            &self.boundaries,
            &self.material,
            dt,
            self.time,
            &w.ms,
            &w.mst,
            &w.ex.burnt,
            &w.ts,
            &w.ts_new,
            &w.usx,
            &w.usy,
            &self.gas.pressure,
            self.params.solid_fixed,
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
                    self.w.ex.burnt[c] * m.solid_enthalpy(self.w.ts_new[c])
                } else {
                    0.0
                };
            let dpx = sink.momentum_x[c] - self.w.ex.burn_px[c];
            let dpy = sink.momentum_y[c] - self.w.ex.burn_py[c];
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
                    self.gas.temperature[c] = self.w.ts_new[c];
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
