//! Burning: particle mass loss `ṁ = θs ρs R` (paper eq. (1)) with positivity, and
//! deletion of spent particles, handing everything lost to the caller per cell.

use rayon::prelude::*;

use crate::particles::{ColumnsMut, Particles};
use crate::scatter::{chunk_range, BLOCK, CHUNK};
use crate::shape::ShapeFunction;
use crate::transfer::{cell_bounds_of_view, half_width, CellSums, Transfer};

/// The burn rate `R` (1/s) of (1), (16); must be ≥ 0 (decision A7 keeps it so).
#[derive(Debug, Clone, Copy)]
pub enum BurnRate<'a> {
    /// The same rate for every particle.
    Uniform(f64),
    /// One rate per cell; a particle burns at the rate of the cell holding it, or with
    /// [`crate::TransferParams::cell_overlap`] by the fraction `Σ_c w_pc (1 − e^{−R_c Δt})`
    /// of the cells its square overlaps (each cell then loses `(1 − e^{−R_c Δt}) Σ_p w_pc
    /// m_p`, the burn of the cell view's mass, plus the shares of particles deleted).
    PerCell(&'a [f64]),
    /// One rate per particle (in particle order).
    PerParticle(&'a [f64]),
}

/// What [`Transfer::burn`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BurnInfo {
    /// Particles deleted because their mass fell below `spent_mass_fraction · mass0`.
    pub deleted: usize,
}

impl<S: ShapeFunction<K>, const K: usize> Transfer<S, K> {
    /// Burns every particle for `dt` (s) at rate `rate`: `m ← m e^{−R Δt}`, volume
    /// scaled by the same factor (the density is unchanged by burning), so mass stays
    /// positive for any Δt. The mass lost, with the momentum `Δm u`, `Δm T` and kinetic
    /// energy `½ Δm |u|²` it carries, is **added** to `to_gas` in the cell holding the
    /// particle. A particle left with less than `spent_mass_fraction · mass0` is deleted
    /// and its whole remaining mass (with momentum and energy) is added likewise.
    ///
    /// Conservation: particle totals after + the added sums = particle totals before,
    /// to round-off (each particle's loss is `m − m_new`, computed once).
    ///
    /// # Panics
    /// If a rate slice has the wrong length, or `to_gas` belongs to another grid.
    pub fn burn(
        &mut self,
        particles: &mut Particles,
        rate: BurnRate<'_>,
        dt: f64,
        to_gas: &mut CellSums,
    ) -> BurnInfo {
        let n = particles.len();
        let nc = self.grid().n_cells();
        assert_eq!(to_gas.mass.len(), nc, "CellSums of another grid");
        match rate {
            BurnRate::PerCell(r) => {
                assert_eq!(r.len(), nc, "PerCell rate needs one value per cell")
            }
            BurnRate::PerParticle(r) => {
                assert_eq!(r.len(), n, "PerParticle rate needs one value per particle")
            }
            BurnRate::Uniform(_) => {}
        }
        let spent = self.params().spent_mass_fraction;
        let overlap = self.params().cell_overlap && matches!(rate, BurnRate::PerCell(_));
        let (g, scatter) = self.cell_scatter();
        let g = *g;
        {
            let p = particles.columns();
            let p = &p;
            scatter.prepare(n.div_ceil(CHUNK), nc, |c| {
                let (lo, hi) = cell_bounds_of_view(&g, p, chunk_range(c, n), overlap);
                (lo, hi, 0)
            });
        }
        let kernel = |c: usize, lo: usize, win: &mut [[f64; 5]], ch: ColumnsMut<'_>| -> usize {
            let start = c * CHUNK;
            let mut deleted = 0;
            if overlap {
                let BurnRate::PerCell(r) = rate else {
                    unreachable!("overlap burns only per cell")
                };
                for k in 0..ch.x.len() {
                    let cells = g.overlap(ch.x[k], ch.y[k], half_width(ch.volume[k]));
                    let m = ch.mass[k];
                    // Each overlapped cell's share burns at that cell's rate.
                    // The burnt fraction `Σ w (1 − e^{−R Δt})`, from `expm1` so that
                    // shares in cells that do not burn give exactly nothing.
                    let mut lost = [0.0; 4];
                    let mut burnt = 0.0;
                    for (q, &(cell, w)) in cells.iter().enumerate() {
                        if w > 0.0 {
                            let bc = -(-r[cell] * dt).exp_m1();
                            burnt += w * bc;
                            lost[q] = w * m * bc;
                        }
                    }
                    let mut m_new = m - m * burnt;
                    let mut v_new = ch.volume[k] - ch.volume[k] * burnt;
                    if m_new < spent * ch.mass0[k] {
                        // Deleted: the remainder goes to the cells by their shares.
                        for (q, &(_, w)) in cells.iter().enumerate() {
                            lost[q] += w * m_new;
                        }
                        m_new = 0.0;
                        v_new = 0.0;
                        deleted += 1;
                    }
                    // The shares add up to the particle's loss `m − m_new` to round-off;
                    // the first share takes the round-off, so the loss is exact.
                    let others: f64 = lost[1..].iter().sum();
                    lost[0] = (m - m_new) - others;
                    let (ux, uy) = (ch.vx[k], ch.vy[k]);
                    for (q, &(cell, _)) in cells.iter().enumerate() {
                        if lost[q] != 0.0 {
                            give(&mut win[cell - lo], lost[q], ux, uy, ch.temperature[k]);
                        }
                    }
                    ch.mass[k] = m_new;
                    ch.volume[k] = v_new;
                }
                return deleted;
            }
            // Particles are sorted by cell: with a per-cell rate, consecutive particles
            // share the factor e^{−RΔt} (the same bits: the same argument).
            let mut last: Option<(usize, f64)> = None;
            for k in 0..ch.x.len() {
                let cell = g.cell_of(ch.x[k], ch.y[k]);
                let f = match rate {
                    BurnRate::Uniform(r) => (-r * dt).exp(),
                    BurnRate::PerCell(r) => match last {
                        Some((lc, f)) if lc == cell => f,
                        _ => {
                            debug_assert!(
                                r[cell] >= 0.0,
                                "burn rate must be >= 0, got {}",
                                r[cell]
                            );
                            let f = (-r[cell] * dt).exp();
                            last = Some((cell, f));
                            f
                        }
                    },
                    BurnRate::PerParticle(r) => {
                        debug_assert!(r[start + k] >= 0.0, "burn rate must be >= 0");
                        (-r[start + k] * dt).exp()
                    }
                };
                let m = ch.mass[k];
                let mut m_new = m * f;
                let mut v_new = ch.volume[k] * f;
                if m_new < spent * ch.mass0[k] {
                    m_new = 0.0;
                    v_new = 0.0;
                    deleted += 1;
                }
                let dm = m - m_new;
                if dm != 0.0 {
                    let (ux, uy) = (ch.vx[k], ch.vy[k]);
                    give(&mut win[cell - lo], dm, ux, uy, ch.temperature[k]);
                }
                ch.mass[k] = m_new;
                ch.volume[k] = v_new;
            }
            deleted
        };
        let deleted: usize = if scatter.is_single() {
            let (lo, win) = scatter.single_window();
            let mut cols = particles.columns_mut();
            (0..n.div_ceil(CHUNK))
                .map(|c| kernel(c, lo, win, cols.range(chunk_range(c, n))))
                .sum()
        } else {
            scatter
                .windows()
                .zip(particles.par_chunks_mut(CHUNK))
                .enumerate()
                .map(|(c, ((lo, win), ch))| kernel(c, lo, win, ch))
                .sum()
        };
        let (_, scatter) = self.cell_scatter();
        let scatter = &*scatter;
        (
            to_gas.mass.as_mut_slice().par_chunks_mut(BLOCK),
            to_gas.momentum_x.as_mut_slice().par_chunks_mut(BLOCK),
            to_gas.momentum_y.as_mut_slice().par_chunks_mut(BLOCK),
            to_gas.mass_temperature.as_mut_slice().par_chunks_mut(BLOCK),
            to_gas.kinetic_energy.as_mut_slice().par_chunks_mut(BLOCK),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(b, (m, px, py, mt, ke))| {
                let mut acc = [[0.0; 5]; BLOCK];
                let acc = &mut acc[..m.len()];
                scatter.gather_block(b * BLOCK, acc);
                for (k, a) in acc.iter().enumerate() {
                    m[k] += a[0];
                    px[k] += a[1];
                    py[k] += a[2];
                    mt[k] += a[3];
                    ke[k] += a[4];
                }
            });
        if deleted > 0 {
            let keep = self.keep_buffer();
            keep.clear();
            keep.extend(particles.mass().iter().map(|&m| m > 0.0));
            particles.retain_mask(keep);
        }
        BurnInfo { deleted }
    }
}

/// Adds burnt mass `dm` of a particle at velocity `(ux, uy)` and temperature `t` to a cell's
/// sums: mass, momentum x and y, m·T, kinetic energy.
#[inline(always)]
fn give(e: &mut [f64; 5], dm: f64, ux: f64, uy: f64, t: f64) {
    e[0] += dm;
    e[1] += dm * ux;
    e[2] += dm * uy;
    e[3] += dm * t;
    e[4] += 0.5 * dm * (ux * ux + uy * uy);
}
