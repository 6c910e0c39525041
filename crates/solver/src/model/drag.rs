//! Stage 4 of the step: densities at the start pressure, the gas viscous force and the
//! implicit drag in closed form per cell, giving the mobilities of the pressure equation
//! (docs/numerics.md, stage 4).

use super::*;

impl Model {
    /// Gas viscous force (explicit), then the 2×2 backward-Euler drag per cell giving
    /// `û_k` and the mobilities `β_k` with `u_k = û_k − β_k ∇p`.
    pub(super) fn forces_and_drag(&mut self, dt: f64) {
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
            w.cell.rho_gas[c] = m.gas_density(p, w.ex.gas_temperature[c]);
            w.cell.gas_enthalpy[c] = m.gas_enthalpy(w.ex.gas_temperature[c]);
            w.cell.rho_solid[c] = m.solid_density(p, w.ex.solid_temperature[c]);
            w.cell.theta_gas[c] = (w.ex.gas_mass[c] / (w.cell.rho_gas[c] * v)).clamp(0.0, 1.0);
            // The pressure work of the step heats the gas; the stiff exchange passes
            // the fraction share_s = f Cs/(Cs + Cg), f = 1 − e^{−k Δt (1/Cs + 1/Cg)},
            // to the solid (exact for frozen k: no overshoot, energy conserved).
            let cs = w.ex.solid_mass_near[c] * m.cp_solid;
            let cg = w.ex.gas_mass[c] * m.cp_gas;
            w.cell.solid_share[c] = if cs > 0.0 && cg > 0.0 && w.ex.relaxation[c] > 0.0 {
                let f = -(-w.ex.relaxation[c] * dt * (1.0 / cs + 1.0 / cg)).exp_m1();
                f * cs / (cs + cg)
            } else {
                0.0
            };
        }
        // Viscous force of the gas, θg μ ∇²u (per cell, N/m), into momx/momy.
        w.cell.viscous_force[0].fill(0.0);
        w.cell.viscous_force[1].fill(0.0);
        if self.params.gas_viscosity {
            let mu = m.mu_gas;
            for j in 0..ny {
                for i in 0..nx {
                    let c = g.cell(i, j);
                    let (ux, uy) = (w.ex.gas_velocity[0][c], w.ex.gas_velocity[1][c]);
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
                            fx += mu * geom * (w.ex.gas_velocity[0][nb] - ux);
                            fy += mu * geom * (w.ex.gas_velocity[1][nb] - uy);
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
                    w.cell.viscous_force[0][c] = w.cell.theta_gas[c] * fx;
                    w.cell.viscous_force[1][c] = w.cell.theta_gas[c] * fy;
                }
            }
        }
        let floor = MASS_FLOOR * v;
        let fixed = self.params.solid_fixed;
        for c in 0..n {
            let mg = w.ex.gas_mass[c];
            let ms = w.ex.solid_mass[c];
            let theta_g = w.cell.theta_gas[c];
            let theta_s = (ms / (w.cell.rho_solid[c] * v)).clamp(0.0, 1.0);
            let bg = mg.max(floor) / dt;
            let ugx = w.ex.gas_velocity[0][c]
                + if mg > floor {
                    dt * w.cell.viscous_force[0][c] / mg
                } else {
                    0.0
                };
            let ugy = w.ex.gas_velocity[1][c]
                + if mg > floor {
                    dt * w.cell.viscous_force[1][c] / mg
                } else {
                    0.0
                };
            w.mob.drag[c] = 0.0;
            w.mob.kgs[c] = 0.0;
            for k in 0..2 {
                w.mob.kappa_gas[k][c] = 0.0;
                w.mob.kappa_solid[k][c] = 0.0;
            }
            // A vanishing solid (θs below VANISHING_FRACTION: the tail of the shape
            // functions of particles in the neighbouring cells, or the last of a burnt
            // particle) counts as none. Its cell velocity comes from nodes of almost no
            // mass, whose stress accelerations f_n/m_n are unbounded; in the drag, the
            // drag heating and the face velocities it would act as a real solid moving at
            // that speed (seen: 1e9 m/s, heating a gas cell to 1e6 K in the violent phase).
            // (A fixed bed keeps its solid at rest whatever its amount, below.)
            if ms <= floor || (!fixed && theta_s < VANISHING_FRACTION) {
                // No solid: the gas alone; a phantom solid velocity follows the gas.
                w.mob.gas_hat[0][c] = ugx;
                w.mob.gas_hat[1][c] = ugy;
                let b = v * theta_g / bg;
                w.mob.beta_gas[0][c] = b;
                w.mob.beta_gas[1][c] = b;
                w.mob.solid_hat[0][c] = ugx;
                w.mob.solid_hat[1][c] = ugy;
                w.mob.beta_solid[0][c] = b;
                w.mob.beta_solid[1][c] = b;
                w.mob.gas_memory[0][c] = 1.0;
                w.mob.gas_memory[1][c] = 1.0;
                w.mob.solid_memory[0][c] = 1.0;
                w.mob.solid_memory[1][c] = 1.0;
                continue;
            }
            let a = ms / dt;
            // The slip of the drag law's inertial term (decision A17).
            let slip = match self.params.exchange_slip {
                ExchangeSlip::Faces => w.cell.slip[c],
                ExchangeSlip::CellMean => ((ugx - w.solid.velocity[0][c]).powi(2)
                    + (ugy - w.solid.velocity[1][c]).powi(2))
                .sqrt(),
            };
            let d = if mg > floor {
                let t_sel =
                    m.regime_temperature(w.ex.solid_temperature[c], w.ex.gas_temperature[c]);
                let th = theta_g.clamp(1e-12, 1.0);
                let kgs = self.coupling[c] * m.drag_coefficient(t_sel, th, w.cell.rho_gas[c], slip);
                w.mob.kgs[c] = kgs;
                (v * theta_s * theta_g * kgs).min(1e30)
            } else {
                0.0
            };
            w.mob.drag[c] = d;
            if fixed {
                // A fixed bed: infinite solid inertia.
                w.mob.solid_hat[0][c] = 0.0;
                w.mob.solid_hat[1][c] = 0.0;
                w.mob.beta_solid[0][c] = 0.0;
                w.mob.beta_solid[1][c] = 0.0;
                w.mob.gas_hat[0][c] = bg * ugx / (bg + d);
                w.mob.gas_hat[1][c] = bg * ugy / (bg + d);
                let b = v * theta_g / (bg + d);
                w.mob.beta_gas[0][c] = b;
                w.mob.beta_gas[1][c] = b;
                w.mob.gas_memory[0][c] = bg / (bg + d);
                w.mob.gas_memory[1][c] = bg / (bg + d);
                w.mob.solid_memory[0][c] = 0.0;
                w.mob.solid_memory[1][c] = 0.0;
                if mg > floor {
                    w.mob.kappa_gas[0][c] = 1.0 / (bg + d);
                    w.mob.kappa_gas[1][c] = 1.0 / (bg + d);
                }
                continue;
            }
            // The 2×2 backward-Euler drag: a (us' − us) = d (ug' − us') − θs V ∂p,
            // bg (ug' − ug) = −d (ug' − us') − θg V ∂p.
            let det = a * bg + d * (a + bg);
            let (usx, usy) = (w.solid.velocity[0][c], w.solid.velocity[1][c]);
            w.mob.solid_hat[0][c] = ((bg + d) * a * usx + d * bg * ugx) / det;
            w.mob.solid_hat[1][c] = ((bg + d) * a * usy + d * bg * ugy) / det;
            w.mob.gas_hat[0][c] = (d * a * usx + (a + d) * bg * ugx) / det;
            w.mob.gas_hat[1][c] = (d * a * usy + (a + d) * bg * ugy) / det;
            let bs = v * ((bg + d) * theta_s + d * theta_g) / det;
            let bgm = v * (d * theta_s + (a + d) * theta_g) / det;
            w.mob.beta_solid[0][c] = bs;
            w.mob.beta_solid[1][c] = bs;
            w.mob.beta_gas[0][c] = bgm;
            w.mob.beta_gas[1][c] = bgm;
            w.mob.gas_memory[0][c] = (a + d) * bg / det;
            w.mob.gas_memory[1][c] = (a + d) * bg / det;
            w.mob.solid_memory[0][c] = d * bg / det;
            w.mob.solid_memory[1][c] = d * bg / det;
            if mg > floor {
                for k in 0..2 {
                    w.mob.kappa_gas[k][c] = a / det;
                    w.mob.kappa_solid[k][c] = bg / det;
                }
            }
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
            if !phase.includes_gas() || w.ex.gas_mass[c] <= floor {
                continue;
            }
            let a = pc.axis;
            let (uhg, bgv) = (&mut w.mob.gas_hat[a], &mut w.mob.beta_gas[a]);
            let (uhs, bsv) = (&mut w.mob.solid_hat[a], &mut w.mob.beta_solid[a]);
            let us = w.solid.velocity[a][c];
            uhg[c] = u_wall;
            bgv[c] = 0.0;
            w.mob.gas_memory[a][c] = 0.0;
            // The plate's solid feels the wall's gas, not the old one.
            w.mob.solid_memory[a][c] = 0.0;
            w.mob.kappa_gas[a][c] = 0.0;
            let ms = w.ex.solid_mass[c];
            let theta_s = (ms / (w.cell.rho_solid[c] * v)).clamp(0.0, 1.0);
            if ms <= floor || (!fixed && theta_s < VANISHING_FRACTION) {
                // No solid, or a vanishing one (as in the drag above): it follows the gas.
                uhs[c] = u_wall;
                bsv[c] = 0.0;
                w.mob.kappa_solid[a][c] = 0.0;
            } else if fixed {
                uhs[c] = 0.0;
                bsv[c] = 0.0;
            } else {
                let ad = ms / dt;
                let d = w.mob.drag[c];
                uhs[c] = (ad * us + d * u_wall) / (ad + d);
                bsv[c] = v * theta_s / (ad + d);
                // The wall holds the gas: a force moved to it is the wall's reaction,
                // and the solid keeps the rest, a (us' − us) = d (U − us') − θs V ∂p + δ.
                w.mob.kappa_solid[a][c] = 1.0 / (ad + d);
            }
        }
        // Face densities: (Mk/V) of each cell and its limited slopes.
        w.cell.slope_gas[0].fill(0.0);
        w.cell.slope_gas[1].fill(0.0);
        w.cell.slope_solid[0].fill(0.0);
        w.cell.slope_solid[1].fill(0.0);
        if self.params.advection == Advection::VanLeer {
            for j in 0..ny {
                for i in 0..nx {
                    let c = g.cell(i, j);
                    if i > 0 && i + 1 < nx {
                        w.cell.slope_gas[0][c] = van_leer(
                            w.ex.gas_mass[c] - w.ex.gas_mass[c - 1],
                            w.ex.gas_mass[c + 1] - w.ex.gas_mass[c],
                        ) / v;
                        w.cell.slope_solid[0][c] = van_leer(
                            w.ex.solid_mass[c] - w.ex.solid_mass[c - 1],
                            w.ex.solid_mass[c + 1] - w.ex.solid_mass[c],
                        ) / v;
                    }
                    if j > 0 && j + 1 < ny {
                        w.cell.slope_gas[1][c] = van_leer(
                            w.ex.gas_mass[c] - w.ex.gas_mass[c - nx],
                            w.ex.gas_mass[c + nx] - w.ex.gas_mass[c],
                        ) / v;
                        w.cell.slope_solid[1][c] = van_leer(
                            w.ex.solid_mass[c] - w.ex.solid_mass[c - nx],
                            w.ex.solid_mass[c + nx] - w.ex.solid_mass[c],
                        ) / v;
                    }
                }
            }
        }
        // Constants of the interior faces for the outer iterations.
        let advect2 = self.params.advection == Advection::VanLeer;
        // The face velocity's memory (`Params::face_velocity_memory`): zero without it.
        let memory = self.params.face_velocity_memory;
        let (mem_x, mem_y) = (&self.face_memory_x, &self.face_memory_y);
        let mut xc = std::mem::replace(&mut w.xc, FaceConstants::new(0));
        let mut yc = std::mem::replace(&mut w.yc, FaceConstants::new(0));
        for j in 0..ny {
            for i in 1..nx {
                let f = g.xface(i, j);
                let delta = if memory { mem_x[f] } else { 0.0 };
                xc.set(w, f, g.cell(i - 1, j), g.cell(i, j), 0, v, advect2, delta);
            }
        }
        for j in 1..ny {
            for i in 0..nx {
                let f = g.yface(i, j);
                let delta = if memory { mem_y[f] } else { 0.0 };
                yc.set(w, f, g.cell(i, j - 1), g.cell(i, j), 1, v, advect2, delta);
            }
        }
        w.xc = xc;
        w.yc = yc;
    }
}
