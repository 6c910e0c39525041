//! Stage 2 of the step: the slip the exchange laws see (A17) and the cell-local exchange,
//! reaction and heat sources at the pressure of the start of the step (docs/numerics.md,
//! stage 2; the integrator is crate::exchange).

use super::*;

impl Model {
    /// The relative velocity the exchange laws see in each cell (decision A17): the root
    /// mean square of the face-normal relative velocities `ug − us` of the last step,
    /// per axis the mean of the cell's two faces, `s² = ½(w_l² + w_r²) + ½(w_b² + w_t²)`.
    /// A uniform flow gives |ug − us|; a symmetric outflow (w_r = −w_l) gives |w_l|,
    /// where the magnitude of the cell-centred relative velocity is zero.
    pub(super) fn cell_slip(&mut self) {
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
                self.w.cell.slip[g.cell(i, j)] =
                    (0.5 * (wl * wl + wr * wr) + 0.5 * (wb * wb + wt * wt)).sqrt();
            }
        }
    }

    pub(super) fn exchange(&mut self, dt: f64) -> Result<(), StepError> {
        let n = self.grid.n_cells();
        let v = self.grid.cell_volume();
        let m = self.material;
        let w = &mut self.w;
        let scale = m.gas_constant_molar / m.activation_energy;
        let t_floor = m.t_reference;
        w.limits.max_dtemp = 0.0;
        let [burn_px_, burn_py_] = &mut w.ex.burn_momentum;
        let (burn_px_, burn_py_) = (&mut burn_px_[..n], &mut burn_py_[..n]);
        let burnt_ = &mut w.ex.burnt[..n];
        let kx_ = &mut w.ex.relaxation[..n];
        let ke_ = &mut w.ex.heat_coefficient[..n];
        let mg1_ = &mut w.ex.gas_mass[..n];
        let ms_ = &w.solid.mass[..n];
        let ms1_ = &mut w.ex.solid_mass[..n];
        let ms1t_ = &mut w.ex.solid_mass_near[..n];
        let mst_ = &w.solid.mass_near[..n];
        let qs_ = &mut w.ex.source_energy[..n];
        let rate_ = &mut w.ex.rate[..n];
        let tg1_ = &mut w.ex.gas_temperature[..n];
        let ts_ = &w.solid.temperature[..n];
        let ts1_ = &mut w.ex.solid_temperature[..n];
        let [ugx1_, ugy1_] = &mut w.ex.gas_velocity;
        let (ugx1_, ugy1_) = (&mut ugx1_[..n], &mut ugy1_[..n]);
        let usx_ = &w.solid.velocity[0][..n];
        let usy_ = &w.solid.velocity[1][..n];
        for c in 0..n {
            let p = self.gas.pressure[c];
            let mg = self.gas.mass[c];
            let tg = self.gas.temperature[c];
            // The exchange's solid (see solid.rs): what the particles of this cell hold
            // (nearest cell, or their overlap shares).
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
                ExchangeSlip::Faces => w.cell.slip[c],
                ExchangeSlip::CellMean => ((self.gas.velocity_x[c] - usx_[c]).powi(2)
                    + (self.gas.velocity_y[c] - usy_[c]).powi(2))
                .sqrt(),
            };
            let laws = ModelLaws {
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
            // The solid mass the exchange acted on (its cell view, or the smooth solid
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
                if r > w.limits.max_dtemp {
                    w.limits.max_dtemp = r;
                    w.limits.dtemp_cell = c;
                }
            }
            if mg > 0.0 && theta_g.min(out.theta_g) >= VANISHING_FRACTION {
                let r = rel(out.gas_temperature, tg);
                if r > w.limits.max_dtemp {
                    w.limits.max_dtemp = r;
                    w.limits.dtemp_cell = c;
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
}
