//! Stages 5–6 of the step for a trial pressure: face velocities and fluxes, the cell
//! balances, the residual of the volume constraint and the matrix of its Newton step
//! (docs/numerics.md, stages 5 and 6).

use super::*;

impl Model {
    /// Evaluates face velocities, fluxes, the predicted end-of-step gas mass, enthalpy
    /// and solid mass and the volume residual at the pressure `w.trial.pressure`; with `assemble`,
    /// also the Jacobian (the SPD 5-point system) into `system`.
    pub(super) fn evaluate(&mut self, dt: f64, assemble: bool) -> (f64, usize) {
        let g = self.grid;
        let (nx, ny) = (g.nx(), g.ny());
        let (dx, dy) = (g.dx(), g.dy());
        let v = g.cell_volume();
        let m = self.material;
        let drag_heating = self.params.drag_heating;
        let face_fraction = self.params.pressure_force == PressureForceSplit::FaceFraction;
        let w = &mut self.w;
        let (sys_diag, sys_ax, sys_ay) = self.system.coefficients_mut();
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
            let pr_ = &w.trial.pressure[row.clone()];
            let pb_ = (j > 0).then(|| &w.trial.pressure[base - nx..base]);
            let pt_ = (j + 1 < ny).then(|| &w.trial.pressure[base + nx..base + 2 * nx]);
            let (uhgx, uhgy, beta_gx, beta_gy) = (
                &w.mob.gas_hat[0][row.clone()],
                &w.mob.gas_hat[1][row.clone()],
                &w.mob.beta_gas[0][row.clone()],
                &w.mob.beta_gas[1][row.clone()],
            );
            let [gpx_all, gpy_all] = &mut w.trial.grad_p;
            let (gpx, gpy) = (&mut gpx_all[row.clone()], &mut gpy_all[row.clone()]);
            let [dfx_all, dfy_all] = &mut w.trial.force_shift;
            let (dfx, dfy) = (&mut dfx_all[row.clone()], &mut dfy_all[row.clone()]);
            let (kgx, kgy) = (
                &w.mob.kappa_gas[0][row.clone()],
                &w.mob.kappa_gas[1][row.clone()],
            );
            let (ksx, ksy) = (
                &w.mob.kappa_solid[0][row.clone()],
                &w.mob.kappa_solid[1][row.clone()],
            );
            let th = &w.cell.theta_gas;
            let [ulx_all, uly_all] = &mut w.trial.gas_velocity;
            let (ulx, uly) = (&mut ulx_all[row.clone()], &mut uly_all[row.clone()]);
            let kel = &mut w.trial.gas_kinetic[row];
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
                let mut ux = uhgx[i] - beta_gx[i] * gx;
                let mut uy = uhgy[i] - beta_gy[i] * gy;
                if face_fraction {
                    // δ = Σ_f A n (θg,f − θg,c)(p_f − p_c), θg,f = min(θg,c, θg,nb): the
                    // gas's force over the face area where it meets the neighbour's gas
                    // (its own pressure elsewhere) minus its volume-fraction force
                    // θg,c V ∇p_c. Boundary faces (θg,f = θg,c) add nothing.
                    let c = base + i;
                    let tc = th[c];
                    let tf = |nb: usize| th[nb].min(tc) - tc;
                    let mut sx = 0.0;
                    let mut sy = 0.0;
                    if i > 0 {
                        sx -= tf(c - 1) * (pl - pc);
                    }
                    if i + 1 < nx {
                        sx += tf(c + 1) * (pr - pc);
                    }
                    if j > 0 {
                        sy -= tf(c - nx) * (pb - pc);
                    }
                    if j + 1 < ny {
                        sy += tf(c + nx) * (pt - pc);
                    }
                    // Only where both phases are (the drag stage gives no response
                    // otherwise): a phase alone takes the whole force.
                    dfx[i] = if kgx[i] > 0.0 || ksx[i] > 0.0 {
                        dy * sx
                    } else {
                        0.0
                    };
                    dfy[i] = if kgy[i] > 0.0 || ksy[i] > 0.0 {
                        dx * sy
                    } else {
                        0.0
                    };
                    ux -= kgx[i] * dfx[i];
                    uy -= kgy[i] * dfy[i];
                }
                ulx[i] = ux;
                uly[i] = uy;
                kel[i] = 0.5 * (ux * ux + uy * uy);
            }
        }
        w.trial.outflow_gas = 0.0;
        w.trial.outflow_enthalpy = 0.0;
        if assemble {
            // Every interior face coefficient is written below; the boundary entries of
            // `ax`/`ay` are never read (nor written: they stay zero).
            w.trial.jacobian_diagonal.fill(0.0);
        }
        let geometry = [
            AxisGeometry {
                area: dy,
                d: dx,
                jacobian_scale: dt * dy / dx,
            },
            AxisGeometry {
                area: dx,
                d: dy,
                jacobian_scale: dt * dx / dy,
            },
        ];
        let ctx = BoundaryContext {
            material: &m,
            boundaries: &self.boundaries,
            dt,
            v,
            floor,
            memory: self
                .params
                .face_velocity_memory
                .then_some([&self.face_memory_x[..], &self.face_memory_y[..]]),
        };
        let boundary = |w: &mut Work, f: usize, c: usize, side: Side| {
            let axis = side.normal_axis();
            let o = boundary_face(w, &ctx, f, c, side, geometry[axis]);
            store_boundary(w, axis, f, c, side.outward_normal()[axis], &o, assemble);
        };
        // x-faces
        for j in 0..ny {
            let xr = (nx + 1) * j;
            let row = nx * j..nx * (j + 1);
            boundary(w, xr, g.cell(0, j), Side::Left);
            interior_row(
                &w.xc,
                &w.trial,
                &w.cell,
                &mut w.faces[0],
                sys_ax,
                FaceRow {
                    faces: xr..xr + nx + 1,
                    lo: row.clone(),
                    hi: row,
                    k: 1..nx,
                    offset: 1,
                },
                geometry[0],
                assemble,
            );
            boundary(w, xr + nx, g.cell(nx - 1, j), Side::Right);
        }
        // y-faces
        for i in 0..nx {
            boundary(w, g.yface(i, 0), g.cell(i, 0), Side::Bottom);
        }
        for j in 1..ny {
            let yr = nx * j;
            interior_row(
                &w.yc,
                &w.trial,
                &w.cell,
                &mut w.faces[1],
                sys_ay,
                FaceRow {
                    faces: yr..yr + nx,
                    lo: nx * (j - 1)..nx * j,
                    hi: nx * j..nx * (j + 1),
                    k: 0..nx,
                    offset: 0,
                },
                geometry[1],
                assemble,
            );
        }
        for i in 0..nx {
            boundary(w, g.yface(i, ny), g.cell(i, ny - 1), Side::Top);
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
            let fxg = &w.faces[0].gas_mass[xrow.clone()];
            let fxh = &w.faces[0].gas_enthalpy[xrow.clone()];
            let fxs = &w.faces[0].solid_mass[xrow.clone()];
            let fxmx = &w.faces[0].gas_momentum[0][xrow.clone()];
            let fxmy = &w.faces[0].gas_momentum[1][xrow.clone()];
            let fxk = &w.faces[0].gas_kinetic[xrow.clone()];
            let (fyg_b, fyg_t) = (
                &w.faces[1].gas_mass[brow.clone()],
                &w.faces[1].gas_mass[trow.clone()],
            );
            let (fyh_b, fyh_t) = (
                &w.faces[1].gas_enthalpy[brow.clone()],
                &w.faces[1].gas_enthalpy[trow.clone()],
            );
            let (fys_b, fys_t) = (
                &w.faces[1].solid_mass[brow.clone()],
                &w.faces[1].solid_mass[trow.clone()],
            );
            let (fymx_b, fymx_t) = (
                &w.faces[1].gas_momentum[0][brow.clone()],
                &w.faces[1].gas_momentum[0][trow.clone()],
            );
            let (fymy_b, fymy_t) = (
                &w.faces[1].gas_momentum[1][brow.clone()],
                &w.faces[1].gas_momentum[1][trow.clone()],
            );
            let (fyk_b, fyk_t) = (
                &w.faces[1].gas_kinetic[brow.clone()],
                &w.faces[1].gas_kinetic[trow.clone()],
            );
            let mg1 = &w.ex.gas_mass[row.clone()];
            let ms1 = &w.ex.solid_mass[row.clone()];
            let p = &w.trial.pressure[row.clone()];
            let uhsx = &w.mob.solid_hat[0][row.clone()];
            let uhsy = &w.mob.solid_hat[1][row.clone()];
            let beta_sx = &w.mob.beta_solid[0][row.clone()];
            let beta_sy = &w.mob.beta_solid[1][row.clone()];
            let drag = &w.mob.drag[row.clone()];
            let gpx = &w.trial.grad_p[0][row.clone()];
            let gpy = &w.trial.grad_p[1][row.clone()];
            let dfx = &w.trial.force_shift[0][row.clone()];
            let dfy = &w.trial.force_shift[1][row.clone()];
            let ksx = &w.mob.kappa_solid[0][row.clone()];
            let ksy = &w.mob.kappa_solid[1][row.clone()];
            let ulx = &w.trial.gas_velocity[0][row.clone()];
            let uly = &w.trial.gas_velocity[1][row.clone()];
            let ugx1 = &w.ex.gas_velocity[0][row.clone()];
            let ugy1 = &w.ex.gas_velocity[1][row.clone()];
            let theta_g0 = &w.cell.theta_gas[row.clone()];
            let hg1 = &w.cell.gas_enthalpy[row.clone()];
            let share_s = &w.cell.solid_share[row.clone()];
            let ts1 = &w.ex.solid_temperature[row.clone()];
            let ms1t = &w.ex.solid_mass_near[row.clone()];
            let tg1 = &w.ex.gas_temperature[row.clone()];
            let jdiag = &w.trial.jacobian_diagonal[row.clone()];
            let p0s = &self.gas.pressure[row.clone()];
            let [pnx_o_all, pny_o_all] = &mut w.trial.gas_momentum;
            let (pnx_o, pny_o) = (&mut pnx_o_all[row.clone()], &mut pny_o_all[row.clone()]);
            let work_o = &mut w.trial.work[row.clone()];
            let diss_o = &mut w.trial.dissipation[row.clone()];
            let dheat_o = &mut w.trial.drag_heat[row.clone()];
            let ts_new_o = &mut w.trial.solid_temperature[row.clone()];
            let mg_new_o = &mut w.trial.gas_mass[row.clone()];
            let ms_new_o = &mut w.trial.solid_mass[row.clone()];
            let hg_new_o = &mut w.trial.gas_enthalpy[row.clone()];
            let tg_new_o = &mut w.trial.gas_temperature[row.clone()];
            let resid_o = &mut w.trial.residual[row.clone()];
            let diag = &mut sys_diag[row];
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
                let (ugx, ugy) = (ulx[i], uly[i]);
                let ubx = 0.5 * (ugx + ugx1[i]);
                let uby = 0.5 * (ugy + ugy1[i]);
                // The gas's pressure force is θg V ∇p_c + δ (δ = 0 unless
                // PressureForceSplit::FaceFraction).
                let work = if face_fraction {
                    theta_g0[i] * v * (p - p0)
                        + dt * (ubx * (theta_g0[i] * v * gpx[i] + dfx[i])
                            + uby * (theta_g0[i] * v * gpy[i] + dfy[i]))
                } else {
                    theta_g0[i] * v * ((p - p0) + dt * (ubx * gpx[i] + uby * gpy[i]))
                };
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
                    let sx = ugx - (uhsx[i] - beta_sx[i] * gpx[i] + ksx[i] * dfx[i]);
                    let sy = ugy - (uhsy[i] - beta_sy[i] * gpy[i] + ksy[i] * dfy[i]);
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
                    let floor = 0.5 * m.gas_density_dp_adiabatic(tg);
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

/// One face's fluxes — gas mass, its enthalpy, momentum (x, y) and kinetic energy, solid
/// mass — its Jacobian coefficient, the face-normal relative velocity `ug − us` and the
/// gas velocity `ug`.
struct FaceOut {
    fg: f64,
    fh: f64,
    fmx: f64,
    fmy: f64,
    fk: f64,
    fs: f64,
    coef: f64,
    w: f64,
    /// Outward normal gas velocity.
    ug: f64,
}

/// The faces of one axis: face area, distance of the two cell centres, and
/// `Δt · area / distance`, the scale of the Jacobian's face coefficient.
#[derive(Clone, Copy)]
struct AxisGeometry {
    area: f64,
    d: f64,
    jacobian_scale: f64,
}

/// A row of interior faces on row slices: the row's faces `faces` (grid face indexing),
/// the cell rows `lo` (lower coordinate) and `hi` (the same row for x-faces), and the
/// faces `k` of the row to evaluate, between cell `k − offset` of `lo` and cell `k` of `hi`.
struct FaceRow {
    faces: std::ops::Range<usize>,
    lo: std::ops::Range<usize>,
    hi: std::ops::Range<usize>,
    k: std::ops::Range<usize>,
    offset: usize,
}

/// What a boundary face needs besides the cell state.
struct BoundaryContext<'a> {
    material: &'a Material,
    boundaries: &'a Boundaries,
    dt: f64,
    v: f64,
    floor: f64,
    /// The face velocity's memory per axis (grid face indexing), when on.
    memory: Option<[&'a [f64]; 2]>,
}

/// Interior faces of one face row (stage 5): the compact two-point pressure difference,
/// the face velocities of both phases, the upwind fluxes, and with `assemble` the
/// Jacobian's face coefficients into `coef` (grid face indexing).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn interior_row(
    fc: &FaceConstants,
    trial: &Trial,
    cell: &StepCells,
    out: &mut AxisFluxes,
    coef: &mut [f64],
    row: FaceRow,
    geo: AxisGeometry,
    assemble: bool,
) {
    let fr = row.faces;
    let (lr, hr) = (row.lo, row.hi);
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
    let (pl, ph) = (&trial.pressure[lr.clone()], &trial.pressure[hr.clone()]);
    let (hgl, hgh) = (
        &cell.gas_enthalpy[lr.clone()],
        &cell.gas_enthalpy[hr.clone()],
    );
    let (uxl, uxh) = (
        &trial.gas_velocity[0][lr.clone()],
        &trial.gas_velocity[0][hr.clone()],
    );
    let (uyl, uyh) = (
        &trial.gas_velocity[1][lr.clone()],
        &trial.gas_velocity[1][hr.clone()],
    );
    let (kl, kh) = (&trial.gas_kinetic[lr.clone()], &trial.gas_kinetic[hr]);
    let [mom_x, mom_y] = &mut out.gas_momentum;
    let o_g = &mut out.gas_mass[fr.clone()];
    let o_h = &mut out.gas_enthalpy[fr.clone()];
    let o_mx = &mut mom_x[fr.clone()];
    let o_my = &mut mom_y[fr.clone()];
    let o_k = &mut out.gas_kinetic[fr.clone()];
    let o_s = &mut out.solid_mass[fr.clone()];
    let o_w = &mut out.slip[fr.clone()];
    let o_u = &mut out.gas_velocity[fr.clone()];
    let coef = &mut coef[fr.clone()];
    let (area, d, scale) = (geo.area, geo.d, geo.jacobian_scale);
    // Every index below is in bounds; saying so once lets the loop run without checks.
    let (n_faces, n_cells) = (fr.len(), pl.len());
    assert!(row.k.end <= n_faces && row.k.start >= row.offset);
    assert!(row.k.end - row.offset <= n_cells && row.k.end <= ph.len());
    for k in row.k {
        let (il, ih) = (k - row.offset, k);
        let dp = (ph[ih] - pl[il]) / d;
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
        let fg = area * ug * qg;
        o_g[k] = fg;
        o_h[k] = fg * hg;
        o_mx[k] = fg * ux;
        o_my[k] = fg * uy;
        o_k[k] = fg * ke;
        o_s[k] = area * us * qs;
        o_w[k] = ug - us;
        o_u[k] = ug;
        if assemble {
            coef[k] = scale * (bg[k] * qg / rg[k] + bs[k] * qs / rs[k]);
        }
    }
}

/// A boundary face seen from its interior cell `c`, fluxes positive outward.
#[inline(always)]
fn boundary_face(
    w: &Work,
    ctx: &BoundaryContext<'_>,
    f: usize,
    c: usize,
    side: Side,
    geo: AxisGeometry,
) -> FaceOut {
    let (m, b) = (ctx.material, ctx.boundaries);
    let (dt, v, floor) = (ctx.dt, ctx.v, ctx.floor);
    let (area, d) = (geo.area, geo.d);
    let axis = side.normal_axis();
    let zero = FaceOut {
        fg: 0.0,
        fh: 0.0,
        fmx: 0.0,
        fmy: 0.0,
        fk: 0.0,
        fs: 0.0,
        coef: 0.0,
        w: 0.0,
        ug: 0.0,
    };
    let BoundaryCondition::Pressure {
        pressure,
        temperature,
    } = *b.side(side)
    else {
        return zero;
    };
    let n = side.outward_normal()[axis];
    let (uhg, uhs, beta_g, beta_s) = (
        w.mob.gas_hat[axis][c],
        w.mob.solid_hat[axis][c],
        w.mob.beta_gas[axis][c],
        w.mob.beta_solid[axis][c],
    );
    // Outward normal velocities; the boundary pressure sits on the face, half a
    // cell from the centre.
    let half = 0.5 * d;
    let dpn = (pressure - w.trial.pressure[c]) / half;
    // The face velocity's memory: the old velocity's part of û at the face's own.
    let (uhg, uhs) = match ctx.memory {
        Some(mem) => (
            uhg + w.mob.gas_memory[axis][c] * mem[axis][f],
            uhs + w.mob.solid_memory[axis][c] * mem[axis][f],
        ),
        None => (uhg, uhs),
    };
    let ug = n * uhg - beta_g * dpn;
    // A confining side holds the solid (A14): no solid crosses it, and its
    // face velocity is the side's, zero (the particles' nodes on the side are
    // held at zero normal velocity, `solid::solid_node_conditions`).
    let held = b.solid_held(side);
    let us = if held { 0.0 } else { n * uhs - beta_s * dpn };
    let (qg, hg) = if ug >= 0.0 {
        (w.ex.gas_mass[c] / v, w.cell.gas_enthalpy[c])
    } else {
        // Inflow takes the boundary state at the cell's gas fraction.
        let theta = if w.ex.gas_mass[c] > floor {
            w.cell.theta_gas[c]
        } else {
            1.0
        };
        (
            theta * m.gas_density(pressure, temperature),
            m.gas_enthalpy(temperature),
        )
    };
    let qs = if us >= 0.0 {
        w.ex.solid_mass[c] / v
    } else {
        0.0
    };
    let fg = area * ug * qg;
    let fs = area * us * qs;
    let solid_coef = if held {
        0.0
    } else {
        beta_s * qs / w.cell.rho_solid[c]
    };
    let coef = dt * area / half * (beta_g * qg / w.cell.rho_gas[c] + solid_coef);
    FaceOut {
        fg,
        fh: fg * hg,
        fmx: fg * w.trial.gas_velocity[0][c],
        fmy: fg * w.trial.gas_velocity[1][c],
        fk: fg * w.trial.gas_kinetic[c],
        fs,
        coef,
        w: ug - us,
        ug,
    }
}

/// Stores a boundary face's fluxes, outward from cell `c` in `o`, along the axis
/// (`sign` the outward normal's component), adds its outflow, and with `assemble` its
/// Jacobian term to the cell's diagonal.
fn store_boundary(
    w: &mut Work,
    axis: usize,
    f: usize,
    c: usize,
    sign: f64,
    o: &FaceOut,
    assemble: bool,
) {
    let out = &mut w.faces[axis];
    out.gas_mass[f] = sign * o.fg;
    out.gas_enthalpy[f] = sign * o.fh;
    out.gas_momentum[0][f] = sign * o.fmx;
    out.gas_momentum[1][f] = sign * o.fmy;
    out.gas_kinetic[f] = sign * o.fk;
    out.solid_mass[f] = sign * o.fs;
    out.slip[f] = sign * o.w;
    out.gas_velocity[f] = sign * o.ug;
    w.trial.outflow_gas += o.fg;
    w.trial.outflow_enthalpy += o.fh;
    if assemble {
        w.trial.jacobian_diagonal[c] += o.coef;
    }
}
