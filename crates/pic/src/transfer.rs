//! Particle ↔ grid transfers (docs/equations.md §6, equations (19)–(24)) and the workspace
//! [`Transfer`] that owns their scratch memory.

use ignis_grid::{Boundaries, Cell, Field, Grid, Node, Side};
use rayon::prelude::*;

use crate::params::{PicError, SolidParams, TransferParams};
use crate::particles::{Columns, ColumnsMut, Particles};
use crate::scatter::{chunk_range, Scatter, BLOCK, CHUNK};
use crate::shape::{stencil, stencil_base, Bilinear, Geometry, ShapeFunction};
use crate::stress;

/// Nodal solid quantities from [`Transfer::particles_to_grid`] (every field is per node).
#[derive(Debug, Clone, PartialEq)]
pub struct NodeFields {
    /// `Σ_p m_p S_pg` (kg/m).
    pub mass: Field<Node>,
    /// `Σ_p m_p u_p S_pg`, x (kg/(m s)).
    pub momentum_x: Field<Node>,
    /// `Σ_p m_p u_p S_pg`, y (kg/(m s)).
    pub momentum_y: Field<Node>,
    /// Velocity (20), `momentum / mass` (m/s); 0 where the mass is 0.
    pub velocity_x: Field<Node>,
    /// Velocity (20), y (m/s); 0 where the mass is 0.
    pub velocity_y: Field<Node>,
    /// Mass-weighted temperature `Σ m T S / Σ m S` (K); 0 where the mass is 0.
    pub temperature: Field<Node>,
    /// `Σ_p V_p S_pg` (m³/m).
    pub volume: Field<Node>,
    /// Stress force (24) `−Σ_p V_p σ'_p · ∇S_pg`, x (N/m); `σ' = τ + viscous(ε̇)` of (6).
    pub force_x: Field<Node>,
    /// Stress force (24), y (N/m).
    pub force_y: Field<Node>,
}

impl NodeFields {
    /// Zero fields on the nodes of `grid`.
    pub fn new(grid: &Grid) -> Self {
        Self {
            mass: grid.node_field(),
            momentum_x: grid.node_field(),
            momentum_y: grid.node_field(),
            velocity_x: grid.node_field(),
            velocity_y: grid.node_field(),
            temperature: grid.node_field(),
            volume: grid.node_field(),
            force_x: grid.node_field(),
            force_y: grid.node_field(),
        }
    }
}

/// Per-cell solid quantities (from [`Transfer::nodes_to_cells`] or
/// [`Transfer::particles_to_cells`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CellFields {
    /// Solid mass `Ms` in the cell (kg/m); `θs = Ms / (ρs V_cell)`.
    pub mass: Field<Cell>,
    /// Solid momentum, x (kg/(m s)).
    pub momentum_x: Field<Cell>,
    /// Solid momentum, y (kg/(m s)).
    pub momentum_y: Field<Cell>,
    /// Mass-weighted solid temperature (K); 0 where the mass is 0.
    pub temperature: Field<Cell>,
    /// Particle volume `Σ V_p` (m³/m).
    pub volume: Field<Cell>,
}

impl CellFields {
    /// Zero fields on the cells of `grid`.
    pub fn new(grid: &Grid) -> Self {
        Self {
            mass: grid.cell_field(),
            momentum_x: grid.cell_field(),
            momentum_y: grid.cell_field(),
            temperature: grid.cell_field(),
            volume: grid.cell_field(),
        }
    }
}

/// Per-cell sums of what leaves the particles: burnt mass, spent particles deleted,
/// particles escaping through open sides. Caller-owned; the transfers only *add* to
/// it, so call [`CellSums::clear`] when the solver has consumed it.
#[derive(Debug, Clone, PartialEq)]
pub struct CellSums {
    /// Mass (kg/m).
    pub mass: Field<Cell>,
    /// Momentum x, `Σ Δm u` (kg/(m s)).
    pub momentum_x: Field<Cell>,
    /// Momentum y (kg/(m s)).
    pub momentum_y: Field<Cell>,
    /// `Σ Δm T` (kg K/m): with (10) the enthalpy is `h^f Σ Δm + Cp (Σ Δm T − T^f Σ Δm)`.
    pub mass_temperature: Field<Cell>,
    /// Kinetic energy `Σ ½ Δm |u|²` (J/m).
    pub kinetic_energy: Field<Cell>,
}

impl CellSums {
    /// Zero sums on the cells of `grid`.
    pub fn new(grid: &Grid) -> Self {
        Self {
            mass: grid.cell_field(),
            momentum_x: grid.cell_field(),
            momentum_y: grid.cell_field(),
            mass_temperature: grid.cell_field(),
            kinetic_energy: grid.cell_field(),
        }
    }

    /// Sets every sum to zero.
    pub fn clear(&mut self) {
        self.mass.fill(0.0);
        self.momentum_x.fill(0.0);
        self.momentum_y.fill(0.0);
        self.mass_temperature.fill(0.0);
        self.kinetic_energy.fill(0.0);
    }

    /// Totals over all cells, in cell order (mass, momentum, Σ m T, kinetic energy;
    /// `volume` is 0).
    pub fn totals(&self) -> crate::Totals {
        let mut t = crate::Totals::default();
        for c in 0..self.mass.len() {
            t.mass += self.mass[c];
            t.momentum[0] += self.momentum_x[c];
            t.momentum[1] += self.momentum_y[c];
            t.mass_temperature += self.mass_temperature[c];
            t.kinetic_energy += self.kinetic_energy[c];
        }
        t
    }

    /// Adds one particle's `(m, m u, m T, ½ m u²)` to cell `c`.
    #[inline]
    pub(crate) fn add(&mut self, c: usize, m: f64, u: [f64; 2], t: f64) {
        self.mass[c] += m;
        self.momentum_x[c] += m * u[0];
        self.momentum_y[c] += m * u[1];
        self.mass_temperature[c] += m * t;
        self.kinetic_energy[c] += 0.5 * m * (u[0] * u[0] + u[1] * u[1]);
    }
}

/// The solver's updated nodal fields for [`Transfer::grid_to_particles`].
#[derive(Debug, Clone, Copy)]
pub struct NodeUpdate<'a> {
    /// New nodal solid velocity `u*_g`, x (m/s).
    pub velocity_x: &'a [f64],
    /// New nodal solid velocity `u*_g`, y (m/s).
    pub velocity_y: &'a [f64],
    /// New nodal solid temperature (K), or `None` to leave particle temperatures alone.
    pub temperature: Option<&'a [f64]>,
}

/// What [`Transfer::grid_to_particles`] did besides the update.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct G2pInfo {
    /// Particles removed because they left through an open side (a
    /// [`ignis_grid::BoundaryCondition::Pressure`] side with `SolidAtPressureSides::Free`).
    pub removed: usize,
    /// Whether the particles were re-sorted by cell afterwards.
    pub sorted: bool,
}

/// Workspace of the particle–grid transfers for one grid: geometry, parameters,
/// boundary kinds and every scratch buffer. Create once; each call reuses its memory.
///
/// Generic over the shape function (`S` with `K` support nodes per direction); the
/// default is the paper's [`Bilinear`].
#[derive(Debug, Clone)]
pub struct Transfer<S: ShapeFunction<K> = Bilinear, const K: usize = 2> {
    grid: Grid,
    geo: Geometry,
    shape: S,
    solid: SolidParams,
    params: TransferParams,
    /// Left, right, bottom, top: whether the side is open (a pressure side that lets
    /// the solid leave, A14).
    open: [bool; 4],
    nodes: Scatter<8>,
    cells: Scatter<5>,
    /// The scatter of the implicit stiffness (crate::implicit).
    stiff: Scatter<{ crate::implicit::STENCIL_VALUES }>,
    /// The scatter of the per-cell moments of the linear-hat stiffness, and their sums
    /// (one slot per node: the cell whose lower-left node it is).
    moments: Scatter<{ crate::implicit::MOMENTS }>,
    moment_sums: Vec<[f64; crate::implicit::MOMENTS]>,
    /// Interleaved nodal values gathered by grid_to_particles.
    gather: Vec<[f64; 8]>,
    /// Set by particles_to_grid when the particles are out of order.
    sort_pending: bool,
    /// Keep flags for removing particles.
    keep: Vec<bool>,
    keys: Vec<u32>,
    offsets: Vec<usize>,
    perm: Vec<u32>,
    scratch: Vec<f64>,
}

impl Transfer<Bilinear, 2> {
    /// The workspace for the paper's bilinear shape functions.
    ///
    /// # Errors
    /// [`PicError::BadParameter`] if `solid` or `params` fail their `validate`.
    pub fn new(
        grid: &Grid,
        boundaries: &Boundaries,
        solid: SolidParams,
        params: TransferParams,
    ) -> Result<Self, PicError> {
        Self::with_shape(grid, boundaries, Bilinear, solid, params)
    }
}

/// The share `w_nc` of node `(ni, nj)` that each cell around it receives in
/// [`Transfer::nodes_to_cells`]: 1 / (number of cells at the node) on an `nx × ny` grid.
#[inline]
pub fn node_share(ni: usize, nj: usize, nx: usize, ny: usize) -> f64 {
    let share = |i: usize, n: usize| if i == 0 || i == n { 1.0 } else { 0.5 };
    share(ni, nx) * share(nj, ny)
}

impl<S: ShapeFunction<K>, const K: usize> Transfer<S, K> {
    /// The workspace for shape function `shape`.
    ///
    /// # Errors
    /// [`PicError::BadParameter`] if `solid` or `params` fail their `validate`.
    pub fn with_shape(
        grid: &Grid,
        boundaries: &Boundaries,
        shape: S,
        solid: SolidParams,
        params: TransferParams,
    ) -> Result<Self, PicError> {
        solid.validate()?;
        params.validate()?;
        let open = Side::ALL.map(|s| boundaries.solid_leaves(s));
        Ok(Self {
            grid: *grid,
            geo: Geometry::new(grid),
            shape,
            solid,
            params,
            open,
            nodes: Scatter::default(),
            cells: Scatter::default(),
            stiff: Scatter::default(),
            moments: Scatter::default(),
            moment_sums: Vec::new(),
            gather: vec![[0.0; 8]; grid.n_nodes()],
            sort_pending: false,
            keep: Vec::new(),
            keys: Vec::new(),
            offsets: Vec::new(),
            perm: Vec::new(),
            scratch: Vec::new(),
        })
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }
    /// The solid parameters.
    pub fn solid(&self) -> &SolidParams {
        &self.solid
    }
    /// Replaces the solid parameters (e.g. temperature-dependent yield).
    ///
    /// # Errors
    /// [`PicError::BadParameter`] if they fail [`SolidParams::validate`].
    pub fn set_solid(&mut self, solid: SolidParams) -> Result<(), PicError> {
        solid.validate()?;
        self.solid = solid;
        Ok(())
    }
    /// The transfer parameters.
    pub fn params(&self) -> &TransferParams {
        &self.params
    }

    /// Particle → node transfer: fills every field of `nodes` (overwriting) with
    /// `Σ_p (m, m u, m T, V) S_pg`, the velocity (20) and temperature as mass-weighted
    /// averages, and the stress force (24) `−Σ_p V_p σ'_p·∇S_pg` with
    /// `σ' = τ + μ2 tr(ε̇) I + 2μ dev(ε̇)` from the stored strain rate.
    ///
    /// By the partition of unity `Σ_g S_pg = 1`, `Σ_g mass = Σ_p m_p` and likewise for
    /// momentum, m·T and volume (to round-off); by `Σ_g ∇S_pg = 0`, `Σ_g force = 0`.
    ///
    /// # Panics
    /// If `nodes` was made for another grid. (A particle outside the domain is not an
    /// error: its stencil is the nearest boundary cell's, extrapolated; a NaN position
    /// gives NaN nodal values in that cell, for the caller's NaN check to catch.)
    pub fn particles_to_grid(&mut self, particles: &Particles, nodes: &mut NodeFields) {
        let nn = self.grid.n_nodes();
        assert_eq!(nodes.mass.len(), nn, "NodeFields of another grid");
        let n = particles.len();
        let n_chunks = n.div_ceil(CHUNK);
        let (g, shape) = (self.geo, self.shape);
        let extent = (K - 1) * (g.row + 1) + 1;
        let pc = particles.columns();
        let (x, y) = (pc.x, pc.y);
        // Window bounds, and the number of particles out of cell order (for the sort
        // decision of the next grid_to_particles).
        let disorder = self.nodes.prepare(n_chunks, nn, |c| {
            let mut lo = usize::MAX;
            let mut hi = 0;
            let mut prev = 0;
            let mut disorder = 0;
            for p in chunk_range(c, n) {
                let b = stencil_base(&shape, &g, x[p], y[p]);
                lo = lo.min(b);
                hi = hi.max(b);
                disorder += (b < prev) as usize;
                prev = b;
            }
            (lo, hi + extent, disorder)
        });
        self.sort_pending = disorder as f64 > self.params.sort_threshold * n as f64;
        let solid = self.solid;
        let visc = solid.bulk_viscosity != 0.0 || solid.shear_viscosity != 0.0;
        self.nodes.run(n_chunks, |c, lo, win| {
            let r = chunk_range(c, n);
            if visc {
                p2g_chunk::<S, K, true>(&shape, &g, &solid, &pc, r, lo, win);
            } else {
                p2g_chunk::<S, K, false>(&shape, &g, &solid, &pc, r, lo, win);
            }
        });
        let scatter = &self.nodes;
        (
            nodes.mass.as_mut_slice().par_chunks_mut(BLOCK),
            nodes.momentum_x.as_mut_slice().par_chunks_mut(BLOCK),
            nodes.momentum_y.as_mut_slice().par_chunks_mut(BLOCK),
            nodes.velocity_x.as_mut_slice().par_chunks_mut(BLOCK),
            nodes.velocity_y.as_mut_slice().par_chunks_mut(BLOCK),
            nodes.temperature.as_mut_slice().par_chunks_mut(BLOCK),
            nodes.volume.as_mut_slice().par_chunks_mut(BLOCK),
            nodes.force_x.as_mut_slice().par_chunks_mut(BLOCK),
            nodes.force_y.as_mut_slice().par_chunks_mut(BLOCK),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(b, (m, px, py, ux, uy, t, v, fx, fy))| {
                let mut acc = [[0.0; 8]; BLOCK];
                let len = m.len();
                let acc = &mut acc[..len];
                scatter.gather_block(b * BLOCK, acc);
                for k in 0..len {
                    let a = acc[k];
                    m[k] = a[0];
                    px[k] = a[1];
                    py[k] = a[2];
                    v[k] = a[4];
                    fx[k] = a[6];
                    fy[k] = a[7];
                    if a[0] > 0.0 {
                        let inv = 1.0 / a[0];
                        ux[k] = a[1] * inv;
                        uy[k] = a[2] * inv;
                        t[k] = a[3] * inv;
                    } else {
                        ux[k] = 0.0;
                        uy[k] = 0.0;
                        t[k] = 0.0;
                    }
                }
            });
    }

    /// Cell → particle temperature increments through the smooth view: the transpose of
    /// [`Transfer::nodes_to_cells`] gives node increments `ΔT_n = Σ_c w_nc ΔT_c`
    /// (`w_nc` = 1 / number of cells at the node), which the shape functions carry to
    /// the particles, `ΔT_p += Σ_n S_pn ΔT_n`. With the particles as at the last
    /// [`Transfer::particles_to_grid`], `Σ_p m_p ΔT_p = Σ_c M_c ΔT_c` exactly in exact
    /// arithmetic, `M_c` the smooth cell mass of `nodes_to_cells`: heat given to a cell's
    /// smooth solid lands, conserved, on the particles that make it up. `node_delta` is
    /// scratch (one value per node, overwritten).
    ///
    /// # Panics
    /// If `delta` is not a cell field or `node_delta` not a node field of this grid.
    pub fn add_smooth_temperature_increment(
        &self,
        particles: &mut Particles,
        delta: &[f64],
        node_delta: &mut [f64],
    ) {
        let grid = self.grid;
        assert_eq!(delta.len(), grid.n_cells(), "delta must be a cell field");
        assert_eq!(
            node_delta.len(),
            grid.n_nodes(),
            "node_delta must be a node field"
        );
        let (nx, ny) = (grid.nx(), grid.ny());
        node_delta.fill(0.0);
        for j in 0..ny {
            for i in 0..nx {
                let c = grid.cell(i, j);
                let d = delta[c];
                if d == 0.0 {
                    continue;
                }
                for (k, nd) in grid.cell_nodes(c).into_iter().enumerate() {
                    let (ni, nj) = (i + (k & 1), j + (k >> 1));
                    node_delta[nd] += node_share(ni, nj, nx, ny) * d;
                }
            }
        }
        let (g, shape) = (self.geo, self.shape);
        let row = nx + 1;
        let c = particles.columns_mut();
        let (x, y) = (&*c.x, &*c.y);
        let node_delta = &*node_delta;
        c.temperature
            .par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(p, t)| {
                let st = stencil(&shape, &g, x[p], y[p]);
                let mut sum = 0.0;
                for b in 0..K {
                    for a in 0..K {
                        sum += st.weight(a, b) * node_delta[st.node(a, b, row)];
                    }
                }
                *t += sum;
            });
    }

    /// Adds a per-cell temperature increment to the particles in the cell view of
    /// [`Transfer::particles_to_cells`]: nearest cell `T_p += ΔT[cell(p)]`, or with
    /// [`TransferParams::cell_overlap`] `T_p += Σ_c w_pc ΔT_c` over the cells its square
    /// overlaps. Either way `Σ_p m_p ΔT_p = Σ_c M_c ΔT_c` with `M_c` the view's cell
    /// masses, so the heat a cell balance assigns to its solid is what the particles get.
    ///
    /// # Panics
    /// If `delta` does not have one value per cell.
    pub fn add_cell_temperature_increment(&self, particles: &mut Particles, delta: &[f64]) {
        if !self.params.cell_overlap {
            particles.add_cell_temperature_increment(&self.grid, delta);
            return;
        }
        assert_eq!(
            delta.len(),
            self.grid.n_cells(),
            "delta must be a cell field"
        );
        let g = self.geo;
        let c = particles.columns_mut();
        let (x, y, v) = (&*c.x, &*c.y, &*c.volume);
        c.temperature
            .par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(p, t)| {
                *t += g
                    .overlap(x[p], y[p], half_width(v[p]))
                    .iter()
                    .map(|&(cell, w)| w * delta[cell])
                    .sum::<f64>();
            });
    }

    /// Node → cell: each node's mass, momentum, m·T and volume are shared equally among
    /// the cells around it (¼ each inside, ½ on an edge, all of it at a corner), so the
    /// cell sums equal the node sums and hence the particle sums exactly in exact
    /// arithmetic (conservative). Smooth: a particle's mass reaches the 3 × 3 cells around
    /// it with weights linear in its position, so θs does not jump when it crosses a
    /// cell edge. Overwrites `cells`.
    ///
    /// # Panics
    /// If the fields belong to another grid.
    pub fn nodes_to_cells(&self, nodes: &NodeFields, cells: &mut CellFields) {
        let grid = self.grid;
        assert_eq!(
            nodes.mass.len(),
            grid.n_nodes(),
            "NodeFields of another grid"
        );
        assert_eq!(
            cells.mass.len(),
            grid.n_cells(),
            "CellFields of another grid"
        );
        let (nx, ny) = (grid.nx(), grid.ny());
        (
            cells.mass.as_mut_slice().par_chunks_mut(nx),
            cells.momentum_x.as_mut_slice().par_chunks_mut(nx),
            cells.momentum_y.as_mut_slice().par_chunks_mut(nx),
            cells.temperature.as_mut_slice().par_chunks_mut(nx),
            cells.volume.as_mut_slice().par_chunks_mut(nx),
        )
            .into_par_iter()
            .enumerate()
            // Rows are independent (same bits however they are split); keep at least
            // BLOCK cells per task so that small grids do not pay rayon's dispatch.
            .with_min_len((BLOCK / nx).max(1))
            .for_each(|(j, (m, px, py, t, v))| {
                for i in 0..nx {
                    let c = grid.cell(i, j);
                    let mut acc = [0.0; 5];
                    for (k, nd) in grid.cell_nodes(c).into_iter().enumerate() {
                        let (ni, nj) = (i + (k & 1), j + (k >> 1));
                        let w = node_share(ni, nj, nx, ny);
                        let mass = nodes.mass[nd];
                        acc[0] += w * mass;
                        acc[1] += w * nodes.momentum_x[nd];
                        acc[2] += w * nodes.momentum_y[nd];
                        acc[3] += w * mass * nodes.temperature[nd];
                        acc[4] += w * nodes.volume[nd];
                    }
                    m[i] = acc[0];
                    px[i] = acc[1];
                    py[i] = acc[2];
                    t[i] = if acc[0] > 0.0 { acc[3] / acc[0] } else { 0.0 };
                    v[i] = acc[4];
                }
            });
    }

    /// Particle → cell, nearest cell: each particle's mass, momentum, m·T and volume go
    /// to the cell holding it. Exactly conservative and local, but θs jumps when a
    /// particle crosses a cell edge. With [`TransferParams::cell_overlap`] they go to the
    /// cells the particle's square overlaps, by the overlap fractions (continuous in the
    /// particle's position). Overwrites `cells`.
    ///
    /// # Panics
    /// If `cells` belongs to another grid.
    pub fn particles_to_cells(&mut self, particles: &Particles, cells: &mut CellFields) {
        assert_eq!(
            cells.mass.len(),
            self.grid.n_cells(),
            "CellFields of another grid"
        );
        let n = particles.len();
        let g = self.geo;
        let p = particles.columns();
        let p = &p;
        let nc = self.grid.n_cells();
        let overlap = self.params.cell_overlap;
        self.cells.prepare(n.div_ceil(CHUNK), nc, |c| {
            let (lo, hi) = cell_bounds_of_view(&g, p, chunk_range(c, n), overlap);
            (lo, hi, 0)
        });
        self.cells.run(n.div_ceil(CHUNK), |c, lo, win| {
            for k in chunk_range(c, n) {
                let m = p.mass[k];
                let deposit = |e: &mut [f64; 5], w: f64| {
                    e[0] += w * m;
                    e[1] += w * m * p.vx[k];
                    e[2] += w * m * p.vy[k];
                    e[3] += w * m * p.temperature[k];
                    e[4] += w * p.volume[k];
                };
                if overlap {
                    for (cell, w) in g.overlap(p.x[k], p.y[k], half_width(p.volume[k])) {
                        if w > 0.0 {
                            deposit(&mut win[cell - lo], w);
                        }
                    }
                } else {
                    deposit(&mut win[g.cell_of(p.x[k], p.y[k]) - lo], 1.0);
                }
            }
        });
        let scatter = &self.cells;
        (
            cells.mass.as_mut_slice().par_chunks_mut(BLOCK),
            cells.momentum_x.as_mut_slice().par_chunks_mut(BLOCK),
            cells.momentum_y.as_mut_slice().par_chunks_mut(BLOCK),
            cells.temperature.as_mut_slice().par_chunks_mut(BLOCK),
            cells.volume.as_mut_slice().par_chunks_mut(BLOCK),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(b, (m, px, py, t, v))| {
                let mut acc = [[0.0; 5]; BLOCK];
                let acc = &mut acc[..m.len()];
                scatter.gather_block(b * BLOCK, acc);
                for (k, a) in acc.iter().enumerate() {
                    m[k] = a[0];
                    px[k] = a[1];
                    py[k] = a[2];
                    t[k] = if a[0] > 0.0 { a[3] / a[0] } else { 0.0 };
                    v[k] = a[4];
                }
            });
    }

    /// Node → particle update, fused in one pass per particle:
    /// 1. velocity, FLIP increment (19) with PIC blend α:
    ///    `u_p ← (1−α)(u_p + Σ (u*_g − u_g) S) + α Σ u*_g S`, `u_g = nodes.velocity`;
    /// 2. temperature likewise, if `update.temperature` is given (old = `nodes.temperature`);
    /// 3. strain rate (21) from `u*`: `ε̇ = sym Σ u*_g ⊗ ∇S`, stored on the particle;
    /// 4. deviatoric stress (22) with the von Mises cap (23);
    /// 5. position `x_p ← x_p + Δt Σ u*_g S`;
    /// 6. boundaries: a particle beyond a wall or a confining pressure side is put back
    ///    on the side (its coordinate clamped; velocity untouched — the grid's condition
    ///    is what stops the solid); a particle beyond an open side is removed and its
    ///    mass, momentum, m·T and kinetic energy are added to `outflow` in the boundary
    ///    cell it left through;
    /// 7. if more than `sort_threshold` of the particles were out of cell order at the
    ///    last [`Transfer::particles_to_grid`], they are re-sorted by cell (stable), see
    ///    [`Transfer::sort_particles`]. (The decision depends only on the particle state,
    ///    so a run restarted from a checkpoint sorts at the same steps.)
    ///
    /// `nodes` must be the output of [`Transfer::particles_to_grid`] for these particles.
    ///
    /// # Panics
    /// If a nodal field has the wrong length.
    pub fn grid_to_particles(
        &mut self,
        particles: &mut Particles,
        nodes: &NodeFields,
        update: &NodeUpdate<'_>,
        dt: f64,
        outflow: &mut CellSums,
    ) -> G2pInfo {
        let nn = self.grid.n_nodes();
        assert_eq!(nodes.velocity_x.len(), nn, "NodeFields of another grid");
        assert_eq!(
            update.velocity_x.len(),
            nn,
            "velocity_x must be a node field"
        );
        assert_eq!(
            update.velocity_y.len(),
            nn,
            "velocity_y must be a node field"
        );
        if let Some(t) = update.temperature {
            assert_eq!(t.len(), nn, "temperature must be a node field");
        }
        // Interleave what a particle gathers from a node, so that a stencil row is one
        // contiguous load: [u*x, u*y, u*x − ux, u*y − uy, T*, T* − T, 0, 0].
        let (ovx, ovy, ot) = (&nodes.velocity_x, &nodes.velocity_y, &nodes.temperature);
        let (nvx, nvy, nt) = (update.velocity_x, update.velocity_y, update.temperature);
        self.gather.resize(nn, [0.0; 8]);
        self.gather
            .par_chunks_mut(BLOCK)
            .enumerate()
            .for_each(|(b, blk)| {
                for (k, e) in blk.iter_mut().enumerate() {
                    let n = b * BLOCK + k;
                    let (t, dtemp) = match nt {
                        Some(t) => (t[n], t[n] - ot[n]),
                        None => (0.0, 0.0),
                    };
                    *e = [
                        nvx[n],
                        nvy[n],
                        nvx[n] - ovx[n],
                        nvy[n] - ovy[n],
                        t,
                        dtemp,
                        0.0,
                        0.0,
                    ];
                }
            });
        let ctx = G2p {
            g: self.geo,
            shape: self.shape,
            solid: self.solid,
            alpha: self.params.pic_blend,
            dt,
            open: self.open,
            nodes: &self.gather,
        };
        let temp = update.temperature.is_some();
        let escaped = particles
            .par_chunks_mut(CHUNK)
            .map(|ch| {
                if temp {
                    ctx.chunk::<true, K>(ch)
                } else {
                    ctx.chunk::<false, K>(ch)
                }
            })
            .sum::<usize>();
        let mut info = G2pInfo::default();
        if escaped > 0 {
            let g = self.geo;
            let p = particles.columns();
            self.keep.clear();
            for k in 0..particles.len() {
                let inside = g.contains(p.x[k], p.y[k]);
                if !inside {
                    let c = g.cell_of(p.x[k], p.y[k]);
                    outflow.add(c, p.mass[k], [p.vx[k], p.vy[k]], p.temperature[k]);
                }
                self.keep.push(inside);
            }
            let before = particles.len();
            particles.retain_mask(&self.keep);
            info.removed = before - particles.len();
        }
        if std::mem::take(&mut self.sort_pending) {
            self.sort_particles(particles);
            info.sorted = true;
        }
        info
    }

    /// Sorts the particles by cell (row-major cell index; stable, so equal-cell
    /// particles keep their order). Deterministic; allocation-free after the first
    /// call at this particle count.
    pub fn sort_particles(&mut self, particles: &mut Particles) {
        let n = particles.len();
        let g = self.geo;
        self.keys.resize(n, 0);
        {
            let (x, y) = (particles.x(), particles.y());
            self.keys
                .par_iter_mut()
                .enumerate()
                .with_min_len(CHUNK)
                .for_each(|(p, k)| *k = g.cell_of(x[p], y[p]) as u32);
        }
        if self.keys.windows(2).all(|w| w[0] <= w[1]) {
            return;
        }
        let nc = self.grid.n_cells();
        self.offsets.clear();
        self.offsets.resize(nc + 1, 0);
        for &k in &self.keys {
            self.offsets[k as usize + 1] += 1;
        }
        for c in 0..nc {
            self.offsets[c + 1] += self.offsets[c];
        }
        self.perm.resize(n, 0);
        for (p, &k) in self.keys.iter().enumerate() {
            let slot = &mut self.offsets[k as usize];
            self.perm[*slot] = p as u32;
            *slot += 1;
        }
        let (perm, scratch) = (&self.perm, &mut self.scratch);
        scratch.resize(n, 0.0);
        for c in 0..crate::particles::N_COLUMNS {
            let a = particles.column_mut(c);
            scratch
                .par_iter_mut()
                .zip(perm.par_iter())
                .with_min_len(CHUNK)
                .for_each(|(s, &q)| *s = a[q as usize]);
            a.copy_from_slice(scratch);
        }
    }

    /// The grid geometry, for the implicit stiffness.
    pub(crate) fn geometry(&self) -> Geometry {
        self.geo
    }

    /// The shape function, for the implicit stiffness.
    pub(crate) fn shape(&self) -> &S {
        &self.shape
    }

    /// The scatter of the implicit stiffness.
    pub(crate) fn stiffness_scatter(
        &mut self,
    ) -> &mut Scatter<{ crate::implicit::STENCIL_VALUES }> {
        &mut self.stiff
    }

    /// The scatter of the stiffness moments and the buffer of their sums.
    pub(crate) fn moment_scatter(
        &mut self,
    ) -> (
        &mut Scatter<{ crate::implicit::MOMENTS }>,
        &mut Vec<[f64; crate::implicit::MOMENTS]>,
    ) {
        (&mut self.moments, &mut self.moment_sums)
    }

    /// The keep-flag buffer, for the burn module.
    pub(crate) fn keep_buffer(&mut self) -> &mut Vec<bool> {
        &mut self.keep
    }

    /// The geometry and cell scatter, for the burn module.
    pub(crate) fn cell_scatter(&mut self) -> (&Geometry, &mut Scatter<5>) {
        (&self.geo, &mut self.cells)
    }
}

/// Half-width (m) of a particle's square in the cell-overlap view
/// ([`TransferParams::cell_overlap`]): half the side `√V_p` of a square of the particle's
/// area.
#[inline(always)]
pub(crate) fn half_width(volume: f64) -> f64 {
    0.5 * volume.max(0.0).sqrt()
}

/// The entity range `lo..hi` of the cells particles `r` belong to: those holding them,
/// or with `overlap` those their squares may overlap (one row and one cell more each
/// way).
pub(crate) fn cell_bounds_of_view(
    g: &Geometry,
    p: &Columns<'_>,
    r: std::ops::Range<usize>,
    overlap: bool,
) -> (usize, usize) {
    let (lo, hi) = cell_bounds(g, p, r);
    if overlap && hi > lo {
        (
            lo.saturating_sub(g.nx + 1),
            (hi + g.nx + 1).min(g.nx * g.ny),
        )
    } else {
        (lo, hi)
    }
}

/// The entity range `lo..hi` of the cells holding particles `r`.
pub(crate) fn cell_bounds(
    g: &Geometry,
    p: &Columns<'_>,
    r: std::ops::Range<usize>,
) -> (usize, usize) {
    let mut lo = usize::MAX;
    let mut hi = 0;
    for k in r {
        let c = g.cell_of(p.x[k], p.y[k]);
        lo = lo.min(c);
        hi = hi.max(c);
    }
    (lo, hi + 1)
}

/// P2G of one chunk into its window (`lo` = node index of the window's first slot).
/// Slot layout: m, m·ux, m·uy, m·T, V, (unused), fx, fy.
#[inline(always)]
fn p2g_chunk<S: ShapeFunction<K>, const K: usize, const VISC: bool>(
    shape: &S,
    g: &Geometry,
    solid: &SolidParams,
    p: &Columns<'_>,
    r: std::ops::Range<usize>,
    lo: usize,
    win: &mut [[f64; 8]],
) {
    let n = r.len();
    let x = &p.x[r.clone()];
    let y = &p.y[r.clone()][..n];
    let vx = &p.vx[r.clone()][..n];
    let vy = &p.vy[r.clone()][..n];
    let mass = &p.mass[r.clone()][..n];
    let vol = &p.volume[r.clone()][..n];
    let temp = &p.temperature[r.clone()][..n];
    let txx = &p.tau_xx[r.clone()][..n];
    let txy = &p.tau_xy[r.clone()][..n];
    let tyy = &p.tau_yy[r.clone()][..n];
    let exx = &p.strain_rate_xx[r.clone()][..n];
    let exy = &p.strain_rate_xy[r.clone()][..n];
    let eyy = &p.strain_rate_yy[r][..n];
    let row = g.row;
    for k in 0..n {
        let st = stencil(shape, g, x[k], y[k]);
        let m = mass[k];
        let (mux, muy, mt, v) = (m * vx[k], m * vy[k], m * temp[k], vol[k]);
        let mut s = [txx[k], txy[k], tyy[k]];
        if VISC {
            let e = stress::viscous(
                [exx[k], exy[k], eyy[k]],
                solid.bulk_viscosity,
                solid.shear_viscosity,
            );
            s = [s[0] + e[0], s[1] + e[1], s[2] + e[2]];
        }
        // Slot lanes: the weight multiplies lanes 0..5, the stress rows (x-row, y-row)
        // give lanes 6..8; lane 5 is padding (never touched).
        let q = [m, mux, muy, mt, v];
        let sx = [-v * s[0], -v * s[1]];
        let sy = [-v * s[1], -v * s[2]];
        let base = st.base[0] + row * st.base[1] - lo;
        for b in 0..K {
            let slots = &mut win[base + b * row..][..K];
            let (wyb, gyb) = (st.wy[b], st.gy[b]);
            for a in 0..K {
                let w = st.wx[a] * wyb;
                let dx = st.gx[a] * wyb;
                let dy = st.wx[a] * gyb;
                let e = &mut slots[a];
                for i in 0..5 {
                    e[i] += q[i] * w;
                }
                for i in 0..2 {
                    e[6 + i] += sx[i] * dx + sy[i] * dy;
                }
            }
        }
    }
}

/// Everything a G2P chunk needs, shared by all chunks.
struct G2p<'a, S> {
    g: Geometry,
    shape: S,
    solid: SolidParams,
    alpha: f64,
    dt: f64,
    open: [bool; 4],
    nodes: &'a [[f64; 8]],
}

impl<S> G2p<'_, S> {
    /// Updates one chunk; returns the number of particles beyond an open side.
    #[inline(always)]
    fn chunk<const TEMP: bool, const K: usize>(&self, c: ColumnsMut<'_>) -> usize
    where
        S: ShapeFunction<K>,
    {
        let g = &self.g;
        let row = g.row;
        let n = c.x.len();
        let (x, y) = (c.x, &mut c.y[..n]);
        let (vx, vy) = (&mut c.vx[..n], &mut c.vy[..n]);
        let temp = &mut c.temperature[..n];
        let (txx, txy, tyy) = (&mut c.tau_xx[..n], &mut c.tau_xy[..n], &mut c.tau_yy[..n]);
        let (exx, exy, eyy) = (
            &mut c.strain_rate_xx[..n],
            &mut c.strain_rate_xy[..n],
            &mut c.strain_rate_yy[..n],
        );
        let (alpha, beta) = (self.alpha, 1.0 - self.alpha);
        let dt = self.dt;
        let (gm, y_cap) = (self.solid.shear_modulus, self.solid.yield_stress);
        let mut escaped = 0;
        for k in 0..n {
            let st = stencil(&self.shape, g, x[k], y[k]);
            let base = st.base[0] + row * st.base[1];
            let mut un = [0.0; 2];
            let mut du = [0.0; 2];
            let mut l = [0.0; 4];
            let mut tn = 0.0;
            let mut dtemp = 0.0;
            for b in 0..K {
                let r = &self.nodes[base + b * row..][..K];
                let (wyb, gyb) = (st.wy[b], st.gy[b]);
                for a in 0..K {
                    let e = &r[a];
                    let w = st.wx[a] * wyb;
                    let dx = st.gx[a] * wyb;
                    let dy = st.wx[a] * gyb;
                    let (ux, uy) = (e[0], e[1]);
                    un[0] += ux * w;
                    un[1] += uy * w;
                    du[0] += e[2] * w;
                    du[1] += e[3] * w;
                    l[0] += ux * dx;
                    l[1] += ux * dy;
                    l[2] += uy * dx;
                    l[3] += uy * dy;
                    if TEMP {
                        tn += e[4] * w;
                        dtemp += e[5] * w;
                    }
                }
            }
            vx[k] = beta * (vx[k] + du[0]) + alpha * un[0];
            vy[k] = beta * (vy[k] + du[1]) + alpha * un[1];
            if TEMP {
                temp[k] = beta * (temp[k] + dtemp) + alpha * tn;
            }
            let eps = [l[0], 0.5 * (l[1] + l[2]), l[3]];
            exx[k] = eps[0];
            exy[k] = eps[1];
            eyy[k] = eps[2];
            let t = stress::update_deviatoric([txx[k], txy[k], tyy[k]], eps, gm, y_cap, dt);
            txx[k] = t[0];
            txy[k] = t[1];
            tyy[k] = t[2];
            let mut xn = x[k] + dt * un[0];
            let mut yn = y[k] + dt * un[1];
            let mut out = false;
            if xn < g.x0 {
                if self.open[0] {
                    out = true;
                } else {
                    xn = g.x0;
                }
            } else if xn > g.x1 {
                if self.open[1] {
                    out = true;
                } else {
                    xn = g.x1;
                }
            }
            if yn < g.y0 {
                if self.open[2] {
                    out = true;
                } else {
                    yn = g.y0;
                }
            } else if yn > g.y1 {
                if self.open[3] {
                    out = true;
                } else {
                    yn = g.y1;
                }
            }
            x[k] = xn;
            y[k] = yn;
            escaped += out as usize;
        }
        escaped
    }
}
