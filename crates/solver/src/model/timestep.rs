//! Stage 9 of the step and the accuracy check of stage 5: the changes a solved step
//! makes, the Δt its limits give, and the state's own Δt limits — the one Δt rule of the
//! solver and the driver (docs/numerics.md, "Stages of one step", stage 9).

use super::*;

impl Model {
    pub(super) fn limit_cell(&self, limit: DtLimit) -> Option<usize> {
        match limit {
            DtLimit::TemperatureChange => Some(self.w.limits.dtemp_cell),
            DtLimit::PressureChange => Some(self.w.limits.dp_cell),
            DtLimit::BurnFraction => Some(self.w.limits.burn_cell),
            _ => None,
        }
    }

    /// The accuracy measures of the solved (not yet committed) step: the largest burnt
    /// fraction of a cell's solid, the largest relative pressure change and the largest
    /// temperature change (in units of R0T²/E), with their cells in `w`.
    pub(super) fn measure_changes(&mut self) -> (f64, f64, f64) {
        let g = self.grid;
        let v = g.cell_volume();
        let floor = MASS_FLOOR * v;
        let w = &mut self.w;
        let mut burn = 0.0f64;
        for c in 0..g.n_cells() {
            if w.solid.mass_near[c] > 0.0 && w.ex.burnt[c] / w.solid.mass_near[c] > burn {
                burn = w.ex.burnt[c] / w.solid.mass_near[c];
                w.limits.burn_cell = c;
            }
        }
        let p_floor = self.params.pressure_change_floor
            * self.gas.pressure.iter().fold(0.0f64, |a, &p| a.max(p));
        let mut max_dp = 0.0f64;
        for c in 0..g.n_cells() {
            let (p, p0) = (w.trial.pressure[c], self.gas.pressure[c]);
            let mg = w.trial.gas_mass[c].max(0.0);
            // A cell whose gas is vanishing (θg below VANISHING_FRACTION before or after
            // the step) does not set the pressure-change limit: its pressure is the
            // solid's, whose EOS is linear in p (the Newton update is exact), and the
            // rule exists for the gas (its linearised EOS and θg Dp/Dt work).
            let theta_g1 = if mg > floor {
                mg / (self.material.gas_density(p, w.trial.gas_temperature[c]) * v)
            } else {
                0.0
            };
            if w.cell.theta_gas[c].min(theta_g1) >= VANISHING_FRACTION {
                let dp = ((p - p0) / p0.max(p_floor)).abs();
                if dp > max_dp {
                    max_dp = dp;
                    w.limits.dp_cell = c;
                }
            }
        }
        (burn, max_dp, w.limits.max_dtemp)
    }

    /// The limits of Δt that the present state sets, before any step is taken: the
    /// advective CFL (fastest gas, solid or moving wall), the explicit gas viscosity and,
    /// where [`crate::SolidStress`] leaves them explicit, the elastic CFL and the solid's
    /// viscous limit — each times [`Params::time_step_factor`]. `None` if nothing bounds Δt
    /// (a state at rest without explicit terms). The one Δt rule: [`StepInfo::dt_next`]
    /// is the smaller of this, the accuracy limits of the step just taken and the growth
    /// limit; the driver starts from a tenth of it.
    pub fn state_dt_limit(&self) -> Option<(f64, DtLimit)> {
        let g = &self.grid;
        let p = &self.params;
        let f = p.time_step_factor;
        let h = g.dx().min(g.dy());
        let mut best: Option<(f64, DtLimit)> = None;
        let mut consider = |v: f64, why: DtLimit| {
            if best.is_none_or(|(b, _)| v < b) {
                best = Some((v, why));
            }
        };
        let mut umax = 0.0f64;
        let mut rho_min = f64::INFINITY;
        for c in 0..g.n_cells() {
            let u = self.gas.velocity_x[c].hypot(self.gas.velocity_y[c]);
            let us = self.view.velocity_solid_x[c].hypot(self.view.velocity_solid_y[c]);
            umax = umax.max(u).max(us);
            if self.gas.mass[c] > 0.0 {
                rho_min = rho_min.min(self.view.density_gas[c]);
            }
        }
        for side in Side::ALL {
            if let Some((u, _)) = self.boundaries.side(side).tangential_velocity_at(self.time) {
                umax = umax.max(u.abs());
            }
        }
        if umax > 0.0 {
            consider(f * p.cfl_advective * h / umax, DtLimit::AdvectiveCfl);
        }
        if p.gas_viscosity && rho_min.is_finite() {
            consider(
                f * p.viscous_number * h * h * rho_min / self.material.mu_gas,
                DtLimit::Viscous,
            );
        }
        // The explicit solid stress: the elastic CFL and the solid's viscosity, each
        // where it is explicit (a fixed bed does not move: neither applies).
        let stress = p.solid_stress;
        if !stress.elastic_implicit() && !p.solid_fixed {
            if let Some(cl) = self
                .solid
                .max_wave_speed(&self.material, &self.view.density_solid)
            {
                consider(f * p.cfl_elastic * h / (cl + umax), DtLimit::ElasticCfl);
            }
        }
        if !stress.viscous_implicit() && !p.solid_fixed && !self.solid.is_empty() {
            // The same diffusion number on ν_s = (μ2 + 2μ)/ρs (a hot spot on a fine grid
            // hits this before the elastic CFL: at Δx = 76 µm, 1.4e-9 s against 1.0e-8 s).
            let mu_s = self.material.bulk_viscosity + 2.0 * self.material.shear_viscosity;
            let rho_s = self
                .view
                .density_solid
                .iter()
                .zip(&self.view.solid_mass)
                .filter(|(_, &ms)| ms > 0.0)
                .fold(f64::INFINITY, |a, (&r, _)| a.min(r));
            if mu_s > 0.0 && rho_s.is_finite() {
                consider(
                    f * p.viscous_number * h * h * rho_s / mu_s,
                    DtLimit::Viscous,
                );
            }
        }
        // The explicit contact stress: its wave speed `√(dΠ/dθs / ρs)` in the cells where
        // it acts, with the elastic CFL number (implicit with the implicit stress).
        if p.contact.is_on() && !p.solid_fixed && !stress.elastic_implicit() {
            let mut c2 = 0.0f64;
            for c in 0..g.n_cells() {
                if self.view.solid_mass[c] > 0.0 {
                    let (_, slope) = p.contact.at(self.view.theta_g[c]);
                    if slope > 0.0 {
                        c2 = c2.max(slope / self.view.density_solid[c]);
                    }
                }
            }
            if c2 > 0.0 {
                consider(
                    f * p.cfl_elastic * h / (c2.sqrt() + umax),
                    DtLimit::ContactCfl,
                );
            }
        }
        best
    }

    pub(super) fn next_dt(
        &self,
        dt: f64,
        burn_frac: f64,
        max_dp: f64,
        max_dtemp: f64,
    ) -> (f64, DtLimit) {
        let p = &self.params;
        let mut best = self.accuracy_dt(dt, burn_frac, max_dp, max_dtemp);
        if p.max_dt_growth * dt < best.0 {
            best = (p.max_dt_growth * dt, DtLimit::Growth);
        }
        if let Some((v, why)) = self.state_dt_limit() {
            if v < best.0 {
                best = (v, why);
            }
        }
        best
    }

    /// The Δt the accuracy limits give after a step of length `dt` with these changes
    /// (each change taken as proportional to Δt); infinite if nothing changed.
    pub(super) fn accuracy_dt(
        &self,
        dt: f64,
        burn_frac: f64,
        max_dp: f64,
        max_dtemp: f64,
    ) -> (f64, DtLimit) {
        let p = &self.params;
        let f = p.time_step_factor;
        let mut best = (f64::INFINITY, DtLimit::Growth);
        let mut consider = |v: f64, why: DtLimit| {
            if v < best.0 {
                best = (v, why);
            }
        };
        if burn_frac > 0.0 {
            consider(
                f * dt * p.max_burn_fraction / burn_frac,
                DtLimit::BurnFraction,
            );
        }
        if max_dtemp > 0.0 {
            consider(
                f * dt * p.max_temperature_change / max_dtemp,
                DtLimit::TemperatureChange,
            );
        }
        if max_dp > 0.0 {
            consider(
                f * dt * p.max_pressure_change / max_dp,
                DtLimit::PressureChange,
            );
        }
        best
    }
}
