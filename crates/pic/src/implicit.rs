//! The solid's stress, linearised over one step, as a nodal stiffness: what makes the
//! deviatoric elastic stress (22) and the viscous stress of (6) implicit in the grid
//! momentum update (docs/numerics.md, "The solid's stress, implicit").
//!
//! Over a step of length Δt the stress a particle will carry at the end of the step,
//! as a function of the end-of-step nodal velocity `v`, is
//! `σ'(v) = τⁿ + Δt C_p : ε̇_p(v) + σ_v(ε̇_p(v))` with `ε̇_p(v) = sym Σ_n v_n ⊗ ∇S_pn` (21),
//! `σ_v` the viscous stress of (6) and `C_p` the tangent of (22)–(23): `2G dev` for a
//! particle inside the yield circle, and `2G (dev − n̂ ⊗ n̂)` (the deviator with its
//! component along the stress direction `n̂ = τⁿ/|τⁿ|` removed) for a particle on it. The
//! nodal force (24) is then `f_n(v) = fτ_n − Σ_c K_nc v_c` with `fτ` the force of `τⁿ`
//! ([`crate::Transfer::particles_to_grid`]) and
//!
//! `K_rc = Σ_p V_p [A_p ∇S_r ∇S_cᵀ + B_p (∇S_r·∇S_c) I + B_p ∇S_c ∇S_rᵀ
//!          − P_p (n̂ ∇S_r)(n̂ ∇S_c)ᵀ]`,
//!
//! `σ = A tr(ε̇) I + 2B ε̇` the isotropic part with `B = μ + GΔt`, `A = μ2 − μ − GΔt`,
//! and `P = 2GΔt` on the yield circle (0 inside). `K` is symmetric positive semi-definite
//! (each particle adds `Bᵀ D B` with `D` its positive semi-definite stress tangent). An
//! optional per-cell bulk coefficient (`cell_bulk` of
//! [`Transfer::assemble_stiffness`], ≥ 0) adds to `A` of the particles of that cell: an
//! isotropic stress linear in `tr ε̇` such as a contact stress advanced by backward Euler.
//!
//! With bilinear shape functions a particle couples the four nodes of its cell, so `K`
//! is a 9-point stencil of 2 × 2 blocks, stored per node ([`NodalStiffness`]).

use rayon::prelude::*;

use crate::scatter::{chunk_range, BLOCK, CHUNK};
use crate::shape::{stencil, stencil_base, ShapeFunction};
use crate::transfer::Transfer;
use crate::Particles;

/// Number of 2 × 2 blocks per node: the node itself and its eight neighbours.
pub const STENCIL_BLOCKS: usize = 9;
/// Values per node: 9 blocks of `[xx, xy, yx, yy]` (row component, column component).
pub const STENCIL_VALUES: usize = 4 * STENCIL_BLOCKS;
/// Moments per cell of the linear-hat assembly: `V wx_a wx_c` (3), `V wy_b wy_d` (3),
/// `V wx_a wy_b` (4), summed over the cell's particles.
pub const MOMENTS: usize = 10;

/// Block index of the neighbour at node offset `(di, dj)`, each in `−1..=1`.
#[inline(always)]
pub fn block_index(di: isize, dj: isize) -> usize {
    ((di + 1) + 3 * (dj + 1)) as usize
}

/// What the stiffness linearises: the step length and the solid's constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StressLinearisation {
    /// Step length Δt, s.
    pub dt: f64,
    /// Shear modulus G of (22), Pa.
    pub shear_modulus: f64,
    /// Yield stress Y of (23), Pa: a particle with `|τⁿ| ≥ Y (1 − 1e-9)` takes the
    /// plastic tangent.
    pub yield_stress: f64,
    /// Bulk viscosity μ2 of (6), Pa s.
    pub bulk_viscosity: f64,
    /// Shear viscosity μ of (6), Pa s.
    pub shear_viscosity: f64,
}

/// The nodal stiffness `K` of the linearised solid stress: a 9-point stencil of 2 × 2
/// blocks per node (see the module text). Units N/m per (m/s), per unit depth.
#[derive(Debug, Clone)]
pub struct NodalStiffness {
    nx: usize,
    ny: usize,
    /// Per node, [`STENCIL_VALUES`] values: block `k` = [`block_index`] at `4k..4k + 4`.
    pub blocks: Vec<[f64; STENCIL_VALUES]>,
}

impl NodalStiffness {
    /// A zero stiffness for an `nx × ny`-cell grid.
    pub fn new(nx: usize, ny: usize) -> Self {
        Self {
            nx,
            ny,
            blocks: vec![[0.0; STENCIL_VALUES]; (nx + 1) * (ny + 1)],
        }
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.blocks.len()
    }

    /// `out_n = Σ_c K_nc x_c` over every node (`x`, `out` of [`Self::n_nodes`] entries).
    ///
    /// # Panics
    /// If `x` or `out` has the wrong length.
    pub fn apply(&self, x: &[[f64; 2]], out: &mut [[f64; 2]]) {
        let nn = self.blocks.len();
        assert!(
            x.len() == nn && out.len() == nn,
            "node vectors of another grid"
        );
        let row = self.nx + 1;
        let ny = self.ny;
        let blocks = &self.blocks;
        // At least 4096 nodes per task, as the particle loops: a CG iteration on a small
        // grid costs less than waking the other thread.
        out.par_chunks_mut(BLOCK)
            .enumerate()
            .with_min_len(4096 / BLOCK)
            .for_each(|(b, chunk)| {
                for (k, o) in chunk.iter_mut().enumerate() {
                    let n = b * BLOCK + k;
                    let (i, j) = (n % row, n / row);
                    let kb = &blocks[n];
                    let mut acc = [0.0; 2];
                    if i > 0 && i + 1 < row && j > 0 && j < ny {
                        // Interior node: all nine neighbours exist (the same products in
                        // the same order as below, without the bounds tests).
                        for (rj, m0) in [n - row - 1, n - 1, n + row - 1].into_iter().enumerate() {
                            let xs: &[[f64; 2]; 3] = x[m0..m0 + 3].try_into().unwrap();
                            for (di, v) in xs.iter().enumerate() {
                                let e = 12 * rj + 4 * di;
                                acc[0] += kb[e] * v[0] + kb[e + 1] * v[1];
                                acc[1] += kb[e + 2] * v[0] + kb[e + 3] * v[1];
                            }
                        }
                        *o = acc;
                        continue;
                    }
                    for dj in -1isize..=1 {
                        let jj = j as isize + dj;
                        if jj < 0 || jj > ny as isize {
                            continue;
                        }
                        for di in -1isize..=1 {
                            let ii = i as isize + di;
                            if ii < 0 || ii >= row as isize {
                                continue;
                            }
                            let m = ii as usize + row * jj as usize;
                            let v = x[m];
                            let e = &kb[4 * block_index(di, dj)..][..4];
                            acc[0] += e[0] * v[0] + e[1] * v[1];
                            acc[1] += e[2] * v[0] + e[3] * v[1];
                        }
                    }
                    *o = acc;
                }
            });
    }

    /// The diagonal 2 × 2 block of node `n`, `[xx, xy, yx, yy]`.
    pub fn diagonal(&self, n: usize) -> [f64; 4] {
        let k = 4 * block_index(0, 0);
        let b = &self.blocks[n];
        [b[k], b[k + 1], b[k + 2], b[k + 3]]
    }
}

impl<S: ShapeFunction<2>> Transfer<S, 2> {
    /// Assembles the nodal stiffness `K` of the stress the particles will carry at the end
    /// of a step of length `lin.dt` (module text) into `out` (overwritten). The particles'
    /// positions, volumes and stresses `τⁿ` are those of the last
    /// [`Transfer::particles_to_grid`]. `cell_bulk`, if given, adds per cell a bulk
    /// coefficient (Pa s, one value per cell) to μ2 of the particles whose centres lie in
    /// that cell: an isotropic stress linear in `tr ε̇`, such as a contact stress `Π(θs)`
    /// advanced by backward Euler (the solver passes `Δt dΠ/dθs`). Deterministic for any
    /// thread count (the chunked scatter of the P2G).
    ///
    /// # Panics
    /// If `out` was made for another grid, or `cell_bulk` has not one value per cell.
    pub fn assemble_stiffness(
        &mut self,
        particles: &Particles,
        lin: &StressLinearisation,
        cell_bulk: Option<&[f64]>,
        out: &mut NodalStiffness,
    ) {
        if S::LINEAR_HAT {
            self.assemble_linear_hat(particles, lin, cell_bulk, out);
        } else {
            self.assemble_per_particle(particles, lin, cell_bulk, out, Terms::All);
        }
    }

    /// The assembly particle by particle: each particle's 16 blocks scattered to its
    /// nodes (any shape function with `K = 2`). With [`Terms::Plastic`] only the
    /// plastic term of the particles on the yield circle.
    fn assemble_per_particle(
        &mut self,
        particles: &Particles,
        lin: &StressLinearisation,
        cell_bulk: Option<&[f64]>,
        out: &mut NodalStiffness,
        terms: Terms,
    ) {
        let g = self.geometry();
        let nn = (g.nx + 1) * (g.ny + 1);
        assert_eq!(out.blocks.len(), nn, "NodalStiffness of another grid");
        if let Some(b) = cell_bulk {
            assert_eq!(b.len(), g.nx * g.ny, "cell_bulk of another grid");
        }
        let n = particles.len();
        let n_chunks = n.div_ceil(CHUNK);
        let shape = *self.shape();
        let row = g.row;
        let extent = row + 2;
        let pc = particles.columns();
        let (x, y) = (pc.x, pc.y);
        let scatter = self.stiffness_scatter();
        scatter.prepare(n_chunks, nn, |c| {
            let mut lo = usize::MAX;
            let mut hi = 0;
            for p in chunk_range(c, n) {
                let b = stencil_base(&shape, &g, x[p], y[p]);
                lo = lo.min(b);
                hi = hi.max(b);
            }
            (lo, hi + extent, 0)
        });
        let gdt = lin.shear_modulus * lin.dt;
        let b_iso = lin.shear_viscosity + gdt;
        let a_iso = lin.bulk_viscosity - lin.shear_viscosity - gdt;
        let is_plastic = plastic_test(lin);
        let (vol, txx, txy, tyy) = (pc.volume, pc.tau_xx, pc.tau_xy, pc.tau_yy);
        scatter.run(n_chunks, |c, lo, win| {
            for p in chunk_range(c, n) {
                let st = stencil(&shape, &g, x[p], y[p]);
                let v = vol[p];
                let a_p = match cell_bulk {
                    Some(bulk) => a_iso + bulk[g.cell_of(x[p], y[p])],
                    None => a_iso,
                };
                let t = [txx[p], txy[p], tyy[p]];
                let t2 = t[0] * t[0] + t[2] * t[2] + 2.0 * t[1] * t[1];
                // Plastic tangent: the unit deviatoric direction, scaled so that the
                // rank-one term is P V (n̂ g_r)(n̂ g_c)ᵀ with P = 2GΔt.
                let plastic = is_plastic(t2);
                let (a_v, b_v) = match terms {
                    Terms::All => (v * a_p, v * b_iso),
                    Terms::Plastic if plastic => (0.0, 0.0),
                    Terms::Plastic => continue,
                };
                let (nh, pv) = if plastic {
                    let s = 1.0 / t2.sqrt();
                    ([t[0] * s, t[1] * s, t[2] * s], 2.0 * gdt * v)
                } else {
                    ([0.0; 3], 0.0)
                };
                let grad = |a: usize| st.gradient(a & 1, a >> 1);
                let gs = [grad(0), grad(1), grad(2), grad(3)];
                let ng = gs.map(|g| [nh[0] * g[0] + nh[1] * g[1], nh[1] * g[0] + nh[2] * g[1]]);
                let base = st.base[0] + row * st.base[1] - lo;
                for r in 0..4 {
                    let (gr, nr) = (gs[r], ng[r]);
                    let slot = &mut win[base + (r & 1) + row * (r >> 1)];
                    for cc in 0..4 {
                        let (gc, nc) = (gs[cc], ng[cc]);
                        let dot = gr[0] * gc[0] + gr[1] * gc[1];
                        let di = (cc & 1) as isize - (r & 1) as isize;
                        let dj = (cc >> 1) as isize - (r >> 1) as isize;
                        let e = &mut slot[4 * block_index(di, dj)..][..4];
                        // A g_r g_cᵀ + B (g_r·g_c) I + B g_c g_rᵀ − P (n̂g_r)(n̂g_c)ᵀ (the
                        // last term only on the yield circle: subtracting its zeros
                        // elsewhere would change nothing but the cost).
                        let mut k = [
                            a_v * gr[0] * gc[0] + b_v * (dot + gc[0] * gr[0]),
                            a_v * gr[0] * gc[1] + b_v * gc[0] * gr[1],
                            a_v * gr[1] * gc[0] + b_v * gc[1] * gr[0],
                            a_v * gr[1] * gc[1] + b_v * (dot + gc[1] * gr[1]),
                        ];
                        if plastic {
                            k[0] -= pv * nr[0] * nc[0];
                            k[1] -= pv * nr[0] * nc[1];
                            k[2] -= pv * nr[1] * nc[0];
                            k[3] -= pv * nr[1] * nc[1];
                        }
                        for (ev, kv) in e.iter_mut().zip(k) {
                            *ev += kv;
                        }
                    }
                }
            }
        });
        let scatter = self.stiffness_scatter();
        out.blocks
            .par_chunks_mut(BLOCK)
            .enumerate()
            .with_min_len(4096 / BLOCK)
            .for_each(|(b, blk)| scatter.gather_block(b * BLOCK, blk));
    }

    /// The assembly for linear hats ([`ShapeFunction::LINEAR_HAT`]). In a cell every
    /// gradient component is a constant times a weight, `∂x S_ab = gx_a wy_b`,
    /// `∂y S_ab = wx_a gy_b` with `gx = (−1, 1)/dx`, `gy = (−1, 1)/dy`, and the
    /// coefficients `A`, `B` of the module text are the same for every particle of the
    /// cell, so the cell's 16 blocks need only the sums over its particles of `V wx_a wx_c`,
    /// `V wy_b wy_d` and `V wx_a wy_b`: ten moments (`wx_0 wx_1` counted once). The
    /// moments are scattered (the P2G's deterministic chunks) to the slot of each cell's
    /// lower-left node; each node then adds the blocks of the up to four cells around
    /// it. The plastic term, which depends on each particle's stress direction, is
    /// assembled particle by particle for the particles on the yield circle only.
    fn assemble_linear_hat(
        &mut self,
        particles: &Particles,
        lin: &StressLinearisation,
        cell_bulk: Option<&[f64]>,
        out: &mut NodalStiffness,
    ) {
        let g = self.geometry();
        let nn = (g.nx + 1) * (g.ny + 1);
        assert_eq!(out.blocks.len(), nn, "NodalStiffness of another grid");
        if let Some(b) = cell_bulk {
            assert_eq!(b.len(), g.nx * g.ny, "cell_bulk of another grid");
        }
        let n = particles.len();
        let pc = particles.columns();
        let is_plastic = plastic_test(lin);
        let (txx, txy, tyy) = (pc.tau_xx, pc.tau_xy, pc.tau_yy);
        let any_plastic = lin.shear_modulus * lin.dt > 0.0
            && (0..n).into_par_iter().with_min_len(CHUNK).any(|p| {
                let t = [txx[p], txy[p], tyy[p]];
                is_plastic(t[0] * t[0] + t[2] * t[2] + 2.0 * t[1] * t[1])
            });
        if any_plastic {
            self.assemble_per_particle(particles, lin, cell_bulk, out, Terms::Plastic);
        } else {
            out.blocks.fill([0.0; STENCIL_VALUES]);
        }
        let n_chunks = n.div_ceil(CHUNK);
        let shape = *self.shape();
        let (x, y, vol) = (pc.x, pc.y, pc.volume);
        let (scatter, sums) = self.moment_scatter();
        scatter.prepare(n_chunks, nn, |c| {
            let mut lo = usize::MAX;
            let mut hi = 0;
            for p in chunk_range(c, n) {
                let b = stencil_base(&shape, &g, x[p], y[p]);
                lo = lo.min(b);
                hi = hi.max(b);
            }
            (lo, hi + 1, 0)
        });
        scatter.run(n_chunks, |c, lo, win| {
            for p in chunk_range(c, n) {
                let st = stencil(&shape, &g, x[p], y[p]);
                let v = vol[p];
                let (wx, wy) = (st.wx, st.wy);
                let m = &mut win[st.base[0] + g.row * st.base[1] - lo];
                let (vx0, vx1) = (v * wx[0], v * wx[1]);
                let add = [
                    vx0 * wx[0],
                    vx0 * wx[1],
                    vx1 * wx[1],
                    v * wy[0] * wy[0],
                    v * wy[0] * wy[1],
                    v * wy[1] * wy[1],
                    vx0 * wy[0],
                    vx0 * wy[1],
                    vx1 * wy[0],
                    vx1 * wy[1],
                ];
                for (mk, ak) in m.iter_mut().zip(add) {
                    *mk += ak;
                }
            }
        });
        sums.resize(nn, [0.0; MOMENTS]);
        sums.par_chunks_mut(BLOCK)
            .enumerate()
            .with_min_len(4096 / BLOCK)
            .for_each(|(b, blk)| scatter.gather_block(b * BLOCK, blk));
        let sums = &*sums;
        let gdt = lin.shear_modulus * lin.dt;
        let b_iso = lin.shear_viscosity + gdt;
        let a_iso = lin.bulk_viscosity - lin.shear_viscosity - gdt;
        let gx = [-g.inv_dx, g.inv_dx];
        let gy = [-g.inv_dy, g.inv_dy];
        let (nx, ny, row) = (g.nx, g.ny, g.row);
        out.blocks
            .par_chunks_mut(BLOCK)
            .enumerate()
            .with_min_len(4096 / BLOCK)
            .for_each(|(b, blk)| {
                for (k, kb) in blk.iter_mut().enumerate() {
                    let node = b * BLOCK + k;
                    let (i, j) = (node % row, node / row);
                    for rb in 0..2 {
                        // Cell (ci, cj) = (i − ra, j − rb): node (i, j) is its node r.
                        if j < rb || j - rb >= ny {
                            continue;
                        }
                        let cj = j - rb;
                        for ra in 0..2 {
                            if i < ra || i - ra >= nx {
                                continue;
                            }
                            let ci = i - ra;
                            let mo = &sums[ci + row * cj];
                            let a = match cell_bulk {
                                Some(bulk) => a_iso + bulk[ci + nx * cj],
                                None => a_iso,
                            };
                            let xx = |p: usize, q: usize| mo[p + q];
                            let yy = |p: usize, q: usize| mo[3 + p + q];
                            let xy = |p: usize, q: usize| mo[6 + 2 * p + q];
                            for cb in 0..2 {
                                for ca in 0..2 {
                                    let gxx = gx[ra] * gx[ca] * yy(rb, cb);
                                    let gyy = gy[rb] * gy[cb] * xx(ra, ca);
                                    let gxy = gx[ra] * gy[cb] * xy(ca, rb);
                                    let gyx = gy[rb] * gx[ca] * xy(ra, cb);
                                    let e = &mut kb[4 * block_index(
                                        ca as isize - ra as isize,
                                        cb as isize - rb as isize,
                                    )..][..4];
                                    e[0] += (a + 2.0 * b_iso) * gxx + b_iso * gyy;
                                    e[1] += a * gxy + b_iso * gyx;
                                    e[2] += a * gyx + b_iso * gxy;
                                    e[3] += (a + 2.0 * b_iso) * gyy + b_iso * gxx;
                                }
                            }
                        }
                    }
                }
            });
    }
}

/// Which terms [`Transfer::assemble_stiffness`]'s per-particle path adds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Terms {
    /// The whole linearised stress.
    All,
    /// Only the plastic term of the particles on the yield circle.
    Plastic,
}

/// Whether a particle with `τ:τ = t2` takes the plastic tangent: on the yield circle
/// (within 1e-9 of Y), with an elastic part in the step.
fn plastic_test(lin: &StressLinearisation) -> impl Fn(f64) -> bool + Sync + '_ {
    let gdt = lin.shear_modulus * lin.dt;
    let y2 = (lin.yield_stress * (1.0 - 1e-9)).powi(2);
    move |t2| gdt > 0.0 && t2 > 0.0 && t2 >= y2 && lin.yield_stress.is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{stress, SolidParams, TransferParams};
    use ignis_grid::{Boundaries, BoundaryCondition, Grid};

    /// A deterministic pseudo-random sequence in [0, 1) (a 64-bit LCG).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Particles at pseudo-random positions with pseudo-random stresses, some on the
    /// yield circle.
    fn setup() -> (Grid, Transfer, Particles, StressLinearisation) {
        let grid = Grid::new(4, 3, 0.04, 0.03, [0.0, 0.0]).unwrap();
        let b = Boundaries::all(BoundaryCondition::Wall);
        let t =
            Transfer::new(&grid, &b, SolidParams::default(), TransferParams::default()).unwrap();
        let mut p = Particles::with_capacity(40);
        let mut next = uniform(12345);
        let lin = StressLinearisation {
            dt: 1e-6,
            shear_modulus: 3.5e9,
            yield_stress: 40e6,
            bulk_viscosity: 500.0,
            shear_viscosity: 300.0,
        };
        for k in 0..40 {
            p.push(
                [0.04 * next(), 0.03 * next()],
                [0.0, 0.0],
                1.0,
                2e-5 * (0.5 + next()),
                300.0,
            );
            let tau = [next() - 0.5, next() - 0.5, 0.0];
            let tau = [tau[0], tau[1], -tau[0]];
            let scale = if k % 3 == 0 {
                lin.yield_stress / stress::norm(tau)
            } else {
                1e6
            };
            p.tau_xx_mut()[k] = tau[0] * scale;
            p.tau_xy_mut()[k] = tau[1] * scale;
            p.tau_yy_mut()[k] = tau[2] * scale;
        }
        (grid, t, p, lin)
    }

    /// The force of the linearised stress of velocity `v`, assembled particle by particle
    /// with the stress kernels: `−Σ_p V_p σ_p(v)·∇S`, σ from `stress::viscous` and the
    /// (tangent) deviatoric increment.
    fn direct_force(
        grid: &Grid,
        p: &Particles,
        lin: &StressLinearisation,
        v: &[[f64; 2]],
    ) -> Vec<[f64; 2]> {
        let row = grid.nx() + 1;
        let mut f = vec![[0.0; 2]; v.len()];
        for k in 0..p.len() {
            let st = crate::Bilinear.stencil(grid, [p.x()[k], p.y()[k]]);
            let mut l = [0.0; 4];
            for a in 0..2 {
                for b in 0..2 {
                    let g = st.gradient(a, b);
                    let u = v[st.node(a, b, row)];
                    l[0] += u[0] * g[0];
                    l[1] += u[0] * g[1];
                    l[2] += u[1] * g[0];
                    l[3] += u[1] * g[1];
                }
            }
            let eps = [l[0], 0.5 * (l[1] + l[2]), l[3]];
            let mut s = stress::viscous(eps, lin.bulk_viscosity, lin.shear_viscosity);
            let dtau = stress::update_deviatoric([0.0; 3], eps, lin.shear_modulus, 1e300, lin.dt);
            let t = [p.tau_xx()[k], p.tau_xy()[k], p.tau_yy()[k]];
            let tn = stress::norm(t);
            let mut d = dtau;
            if tn >= lin.yield_stress * (1.0 - 1e-9) {
                let nh = [t[0] / tn, t[1] / tn, t[2] / tn];
                let proj = nh[0] * dtau[0] + 2.0 * nh[1] * dtau[1] + nh[2] * dtau[2];
                d = [
                    d[0] - proj * nh[0],
                    d[1] - proj * nh[1],
                    d[2] - proj * nh[2],
                ];
            }
            s = [s[0] + d[0], s[1] + d[1], s[2] + d[2]];
            let vol = p.volume()[k];
            for a in 0..2 {
                for b in 0..2 {
                    let g = st.gradient(a, b);
                    let n = st.node(a, b, row);
                    f[n][0] -= vol * (s[0] * g[0] + s[1] * g[1]);
                    f[n][1] -= vol * (s[1] * g[0] + s[2] * g[1]);
                }
            }
        }
        f
    }

    /// The largest difference between the blocks of two stiffnesses, relative to the
    /// largest entry of the second (which must not be zero).
    fn block_difference(a: &NodalStiffness, b: &NodalStiffness) -> f64 {
        let scale = b
            .blocks
            .iter()
            .flat_map(|k| k.iter())
            .fold(0.0f64, |m, &v| m.max(v.abs()));
        assert!(scale > 0.0);
        a.blocks
            .iter()
            .zip(&b.blocks)
            .flat_map(|(x, y)| x.iter().zip(y))
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs() / scale))
    }

    /// The linear-hat and the particle-by-particle assembly of the same state, compared:
    /// the largest difference relative to the largest entry.
    fn assemblies_differ_by(
        grid: &Grid,
        t: &mut Transfer,
        p: &Particles,
        lin: &StressLinearisation,
        cell_bulk: Option<&[f64]>,
    ) -> (NodalStiffness, f64) {
        let mut k_lin = NodalStiffness::new(grid.nx(), grid.ny());
        t.assemble_linear_hat(p, lin, cell_bulk, &mut k_lin);
        let mut k_par = NodalStiffness::new(grid.nx(), grid.ny());
        t.assemble_per_particle(p, lin, cell_bulk, &mut k_par, Terms::All);
        let worst = block_difference(&k_lin, &k_par);
        (k_lin, worst)
    }

    /// The linear-hat assembly (ten moments per cell) gives the blocks of the particle by
    /// particle one: with plastic particles, with a per-cell bulk coefficient, and without
    /// an elastic part.
    #[test]
    fn moment_assembly_equals_the_particle_by_particle_one() {
        let (grid, mut t, p, lin) = setup();
        let bulk: Vec<f64> = (0..grid.n_cells()).map(|c| 100.0 * c as f64).collect();
        let viscous = StressLinearisation {
            shear_modulus: 0.0,
            ..lin
        };
        for (lin, cell_bulk) in [(lin, None), (lin, Some(bulk.as_slice())), (viscous, None)] {
            let (_, worst) = assemblies_differ_by(&grid, &mut t, &p, &lin, cell_bulk);
            assert!(
                worst <= 1e-14,
                "largest difference {worst:e} of the largest entry"
            );
        }
        // The plastic particles' term is not negligible: the assembly without it (the
        // viscous and elastic terms from the moments alone) differs.
        let mut k_par = NodalStiffness::new(grid.nx(), grid.ny());
        t.assemble_per_particle(&p, &lin, None, &mut k_par, Terms::All);
        let mut k_plastic = NodalStiffness::new(grid.nx(), grid.ny());
        t.assemble_per_particle(&p, &lin, None, &mut k_plastic, Terms::Plastic);
        let mut k_without = k_par.clone();
        for (w, q) in k_without.blocks.iter_mut().zip(&k_plastic.blocks) {
            for (a, b) in w.iter_mut().zip(q) {
                *a -= b;
            }
        }
        assert!(block_difference(&k_without, &k_par) > 1e-3);
    }

    /// The same on a grid of unequal spacings (dx ≠ dy), with more than one chunk of
    /// particles, none in the bottom row of cells (so every chunk's window starts above
    /// node 0 and the bottom cells are empty), particles on the domain's edges and
    /// corners and one just outside by round-off, and an elastic part with no particle
    /// on the yield circle.
    #[test]
    fn moment_assembly_on_an_uneven_grid_with_edges_and_several_chunks() {
        let grid = Grid::new(5, 4, 0.05, 0.012, [0.1, -0.2]).unwrap();
        let b = Boundaries::all(BoundaryCondition::Wall);
        let mut t =
            Transfer::new(&grid, &b, SolidParams::default(), TransferParams::default()).unwrap();
        let [x0, y0] = grid.origin();
        let [lx, ly] = grid.extent();
        let (x1, y1) = (x0 + lx, y0 + ly);
        let mut next = uniform(987);
        let mut p = Particles::with_capacity(CHUNK + 1000);
        let y_low = y0 + grid.dy();
        let mut pos = vec![[x0, y1], [x1, y1], [x1, y_low], [x1, 0.5 * (y_low + y1)]];
        pos.push([x1 * (1.0 + f64::EPSILON), y1]);
        while pos.len() < CHUNK + 1000 {
            pos.push([x0 + lx * next(), y_low + (y1 - y_low) * next()]);
        }
        for (k, &xy) in pos.iter().enumerate() {
            p.push(xy, [0.0, 0.0], 1.0, 1e-7 * (0.5 + next()), 300.0);
            let txx = 1e6 * (next() - 0.5);
            p.tau_xx_mut()[k] = txx;
            p.tau_xy_mut()[k] = 1e6 * (next() - 0.5);
            p.tau_yy_mut()[k] = -txx;
        }
        let lin = StressLinearisation {
            dt: 1e-6,
            shear_modulus: 3.5e9,
            yield_stress: 40e6,
            bulk_viscosity: 500.0,
            shear_viscosity: 300.0,
        };
        let bulk: Vec<f64> = (0..grid.n_cells()).map(|c| 10.0 * c as f64).collect();
        for cell_bulk in [None, Some(bulk.as_slice())] {
            let (k_lin, worst) = assemblies_differ_by(&grid, &mut t, &p, &lin, cell_bulk);
            assert!(
                worst <= 1e-13,
                "largest difference {worst:e} of the largest entry"
            );
            // The bottom row of nodes touches only the empty bottom cells.
            assert!(k_lin.blocks[..grid.nx() + 1]
                .iter()
                .all(|b| b.iter().all(|&v| v == 0.0)));
        }
    }

    /// A per-cell bulk coefficient acts as that much more μ2 on the particles of the cell.
    #[test]
    fn cell_bulk_adds_to_the_bulk_viscosity_of_the_cells_particles() {
        let (grid, mut t, p, lin) = setup();
        let extra = 2.5e3;
        let mut k_cells = NodalStiffness::new(grid.nx(), grid.ny());
        t.assemble_stiffness(&p, &lin, Some(&vec![extra; grid.n_cells()]), &mut k_cells);
        let more = StressLinearisation {
            bulk_viscosity: lin.bulk_viscosity + extra,
            ..lin
        };
        let mut k_more = NodalStiffness::new(grid.nx(), grid.ny());
        t.assemble_stiffness(&p, &more, None, &mut k_more);
        let scale = k_more
            .blocks
            .iter()
            .flat_map(|b| b.iter())
            .fold(0.0f64, |a, &v| a.max(v.abs()));
        for (a, b) in k_cells.blocks.iter().zip(&k_more.blocks) {
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() <= 1e-13 * scale, "{x} {y}");
            }
        }
        // Only the cell that has the coefficient changes: K differs from the plain one
        // exactly on the four nodes of cell 5 (bilinear: a particle couples the nodes of
        // its own cell).
        let mut one = vec![0.0; grid.n_cells()];
        one[5] = extra;
        let mut k_one = NodalStiffness::new(grid.nx(), grid.ny());
        t.assemble_stiffness(&p, &lin, Some(&one), &mut k_one);
        let mut k_plain = NodalStiffness::new(grid.nx(), grid.ny());
        t.assemble_stiffness(&p, &lin, None, &mut k_plain);
        let cell_nodes = grid.cell_nodes(5);
        for n in 0..k_one.n_nodes() {
            let differs = k_one.blocks[n] != k_plain.blocks[n];
            assert_eq!(differs, cell_nodes.contains(&n), "node {n}");
        }
    }

    #[test]
    fn stiffness_is_the_linearised_stress_force_and_symmetric() {
        let (grid, mut t, p, lin) = setup();
        let mut k = NodalStiffness::new(grid.nx(), grid.ny());
        t.assemble_stiffness(&p, &lin, None, &mut k);
        let nn = k.n_nodes();
        let v: Vec<[f64; 2]> = (0..nn)
            .map(|n| [(n as f64 * 0.37).sin(), (n as f64 * 0.91).cos()])
            .collect();
        let mut kv = vec![[0.0; 2]; nn];
        k.apply(&v, &mut kv);
        let f = direct_force(&grid, &p, &lin, &v);
        let scale = kv
            .iter()
            .map(|a| a[0].abs().max(a[1].abs()))
            .fold(0.0, f64::max);
        for n in 0..nn {
            for c in 0..2 {
                assert!(
                    (kv[n][c] + f[n][c]).abs() <= 1e-12 * scale,
                    "node {n}: K v = {:?}, −f = {:?}",
                    kv[n],
                    f[n]
                );
            }
        }
        // Symmetry and semi-definiteness: wᵀK v = vᵀK w, vᵀK v ≥ 0.
        let w: Vec<[f64; 2]> = (0..nn)
            .map(|n| [(n as f64 * 1.3).cos(), (n as f64 * 0.2).sin()])
            .collect();
        let mut kw = vec![[0.0; 2]; nn];
        k.apply(&w, &mut kw);
        let dot = |a: &[[f64; 2]], b: &[[f64; 2]]| -> f64 {
            a.iter()
                .zip(b)
                .map(|(x, y)| x[0] * y[0] + x[1] * y[1])
                .sum()
        };
        let (wkv, vkw) = (dot(&w, &kv), dot(&v, &kw));
        assert!((wkv - vkw).abs() <= 1e-12 * wkv.abs().max(vkw.abs()));
        assert!(dot(&v, &kv) >= 0.0 && dot(&w, &kw) >= 0.0);
        // A rigid translation costs no stress.
        let one = vec![[1.0, -2.0]; nn];
        let mut k1 = vec![[0.0; 2]; nn];
        k.apply(&one, &mut k1);
        assert!(k1.iter().all(|a| a[0].abs() + a[1].abs() <= 1e-12 * scale));
    }
}
