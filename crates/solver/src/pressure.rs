//! The linear pressure-correction system: a 5-point symmetric positive-definite matrix
//! on the cells, `A = diag(d) + Σ_f a_f (e_L − e_R)(e_L − e_R)ᵀ`, solved either by a
//! sparse Cholesky factorization (faer, symbolic analysis once per grid, numeric
//! refactorization per call, all work space allocated up front) or by a
//! Jacobi-preconditioned conjugate gradient on the matrix-free stencil (the algorithm of
//! faer's `matrix_free::conjugate_gradient` for one right-hand side, written out scalar),
//! or by faer's own `matrix_free::conjugate_gradient` with the same operator and
//! preconditioner ([`LinearSolver::FaerConjugateGradient`]).
//!
//! `d_c > 0` (the phase compressibilities plus the Dirichlet terms of pressure
//! boundaries) and `a_f ≥ 0` make `A` a diagonally dominant M-matrix with positive
//! diagonal: symmetric positive definite. This module owns only linear algebra; what the
//! coefficients mean is in `model.rs`.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::matrix_free::conjugate_gradient::{self, CgError, CgParams};
use faer::matrix_free::{InitialGuessStatus, LinOp, Precond};
use faer::reborrow::ReborrowMut;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymbolicCholesky};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, MatRef, Par, Side};
use serde::{Deserialize, Serialize};

/// How the pressure-correction system is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LinearSolver {
    /// Default: CG when the system is strongly diagonally dominant —
    /// `max_c Σ_f a_f / d_c ≤` [`AUTO_CG_DOMINANCE`] on grids up to 441 cells, a bound
    /// that grows with the grid ([`auto_chooses_direct`]), i.e. `Δt` is short against the
    /// mixture's acoustic time of a cell, as at the elastic CFL step of any case with
    /// solid, where Jacobi-CG converges in a handful of iterations — or when the grid
    /// has more than [`AUTO_DIRECT_MAX_CELLS`] cells (Cholesky fill-in grows faster than
    /// CG's work); sparse Cholesky otherwise (e.g. gas-only problems at acoustic
    /// Courant numbers ~1).
    #[default]
    Auto,
    /// Sparse Cholesky `LLᵀ` (exact up to round-off).
    Direct,
    /// Jacobi-preconditioned conjugate gradient (scalar, the algorithm of faer's
    /// `matrix_free::conjugate_gradient`).
    ConjugateGradient,
    /// faer's `matrix_free::conjugate_gradient` itself, with the same matrix-free
    /// stencil, Jacobi preconditioner and stopping test (`‖r‖₂ < tol ‖b‖₂`): the
    /// reference implementation of the scalar CG above (same iterates up to round-off;
    /// slower on small grids because of its block formulation, see docs/performance.md).
    FaerConjugateGradient,
}

/// Largest grid for which [`LinearSolver::Auto`] may choose the direct solver.
pub const AUTO_DIRECT_MAX_CELLS: usize = 20_000;

/// Diagonal-dominance ratio `r = max_c Σ_f a_f / d_c` up to which [`LinearSolver::Auto`]
/// chooses CG on a grid of [`AUTO_CG_REFERENCE_CELLS`] cells (the Jacobi-preconditioned
/// condition number `κ ≤ 1 + 2r` is then at most 3).
pub const AUTO_CG_DOMINANCE: f64 = 1.0;

/// The grid (21 × 21, the paper's) at which [`AUTO_CG_DOMINANCE`] holds as it is.
pub const AUTO_CG_REFERENCE_CELLS: usize = 441;

/// Whether [`LinearSolver::Auto`] chooses the sparse Cholesky for `cells` cells at the
/// diagonal-dominance ratio `dominance`. CG's work grows like `cells · √κ`, `κ ≤ 1 + 2r`,
/// the refactorization's like `cells^1.5` (`cargo xtask bench`, docs/performance.md: the
/// refactorization and solve ×73 from 21² to 84², 60 µs → 4.38 ms, a whole CG solve at the
/// elastic-CFL step ×14, 16.6 → 238 µs), so CG is kept while `√(1 + 2r)` is below `√cells` times a constant,
/// the constant set so that the 21² grid keeps the threshold [`AUTO_CG_DOMINANCE`]:
/// `1 + 2r ≤ (1 + 2 AUTO_CG_DOMINANCE) · max(1, cells / AUTO_CG_REFERENCE_CELLS)` (r ≤ 1 up
/// to 21², 5.5 at 42², 23.5 at 84²). Above [`AUTO_DIRECT_MAX_CELLS`] CG always; a NaN ratio takes the direct
/// solver.
pub fn auto_chooses_direct(cells: usize, dominance: f64) -> bool {
    let scale = (cells as f64 / AUTO_CG_REFERENCE_CELLS as f64).max(1.0);
    let bound = (1.0 + 2.0 * AUTO_CG_DOMINANCE) * scale;
    cells <= AUTO_DIRECT_MAX_CELLS && (1.0 + 2.0 * dominance > bound || dominance.is_nan())
}

/// Outcome of one linear solve.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LinearInfo {
    /// Whether the direct solver was used.
    pub direct: bool,
    /// CG iterations (0 for the direct solver).
    pub iterations: usize,
}

/// Failure of the linear solve.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearError {
    /// The Cholesky factorization met a non-positive pivot.
    #[error("Cholesky factorization met a non-positive pivot at row {row}")]
    NotPositiveDefinite {
        /// Row (cell) of the pivot, in the permuted ordering.
        row: usize,
    },
    /// CG met a direction of non-positive curvature (operator or preconditioner not
    /// positive definite).
    #[error("conjugate gradient met a non-positive-definite operator")]
    CgNotPositiveDefinite,
    /// CG did not reach the tolerance.
    #[error("conjugate gradient did not converge: relative residual {residual:e}")]
    NoConvergence {
        /// Relative residual reached.
        residual: f64,
    },
}

/// The 5-point system on an `nx × ny` cell grid with all its work space.
pub struct PressureSystem {
    nx: usize,
    ny: usize,
    /// Diagonal `d_c` (without the face terms).
    diag: Vec<f64>,
    /// Coefficient of each x-face (grid x-face indexing, boundary entries ignored).
    ax: Vec<f64>,
    /// Coefficient of each y-face (grid y-face indexing, boundary entries ignored).
    ay: Vec<f64>,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    direct_stack: MemBuffer,
    faer_cg_stack: MemBuffer,
    x: Vec<f64>,
    cg_r: Vec<f64>,
    cg_p: Vec<f64>,
    cg_ap: Vec<f64>,
    full_diag: Vec<f64>,
}

/// Matrix-free view of the stencil for CG.
#[derive(Debug, Clone, Copy)]
struct Stencil<'a> {
    nx: usize,
    ny: usize,
    full_diag: &'a [f64],
    ax: &'a [f64],
    ay: &'a [f64],
}

impl Stencil<'_> {
    /// `out = A x`, row by row on slices of one grid row (no bounds checks in the inner
    /// loop; the operations per cell in the same order as the stencil reads).
    fn apply_slice(&self, x: &[f64], out: &mut [f64]) {
        let (nx, ny) = (self.nx, self.ny);
        assert!(x.len() == nx * ny && out.len() == nx * ny);
        assert!(self.full_diag.len() == nx * ny);
        assert!(self.ax.len() == (nx + 1) * ny && self.ay.len() == nx * (ny + 1));
        for j in 0..ny {
            let base = nx * j;
            let xr = &x[base..base + nx];
            let xb = (j > 0).then(|| &x[base - nx..base]);
            let xt = (j + 1 < ny).then(|| &x[base + nx..base + 2 * nx]);
            let ayb = &self.ay[base..base + nx];
            let ayt = &self.ay[base + nx..base + 2 * nx];
            let axr = &self.ax[(nx + 1) * j..(nx + 1) * (j + 1)];
            let d = &self.full_diag[base..base + nx];
            let o = &mut out[base..base + nx];
            for i in 0..nx {
                let mut v = d[i] * xr[i];
                if i > 0 {
                    v -= axr[i] * xr[i - 1];
                }
                if i + 1 < nx {
                    v -= axr[i + 1] * xr[i + 1];
                }
                if let Some(xb) = xb {
                    v -= ayb[i] * xb[i];
                }
                if let Some(xt) = xt {
                    v -= ayt[i] * xt[i];
                }
                o[i] = v;
            }
        }
    }
}

impl LinOp<f64> for Stencil<'_> {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        self.nx * self.ny
    }
    fn ncols(&self) -> usize {
        self.nx * self.ny
    }
    fn apply(&self, mut out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _par: Par, _s: &mut MemStack) {
        for k in 0..rhs.ncols() {
            let x = rhs.col(k).try_as_col_major().expect("contiguous column");
            let o = out
                .rb_mut()
                .col_mut(k)
                .try_as_col_major_mut()
                .expect("contiguous column");
            self.apply_slice(x.as_slice(), o.as_slice_mut());
        }
    }
    fn conj_apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, par: Par, s: &mut MemStack) {
        // Real symmetric: the conjugate is the operator itself.
        self.apply(out, rhs, par, s);
    }
}

/// Jacobi preconditioner `M⁻¹ = diag(A)⁻¹` for faer's CG.
#[derive(Debug, Clone, Copy)]
struct Jacobi<'a> {
    full_diag: &'a [f64],
}

impl LinOp<f64> for Jacobi<'_> {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        self.full_diag.len()
    }
    fn ncols(&self) -> usize {
        self.full_diag.len()
    }
    fn apply(&self, mut out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _par: Par, _s: &mut MemStack) {
        for k in 0..rhs.ncols() {
            for (i, d) in self.full_diag.iter().enumerate() {
                out[(i, k)] = rhs[(i, k)] / d;
            }
        }
    }
    fn conj_apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, par: Par, s: &mut MemStack) {
        self.apply(out, rhs, par, s);
    }
}

impl Precond<f64> for Jacobi<'_> {
    fn apply_in_place_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn apply_in_place(&self, mut rhs: MatMut<'_, f64>, _par: Par, _s: &mut MemStack) {
        for k in 0..rhs.ncols() {
            for (i, d) in self.full_diag.iter().enumerate() {
                rhs[(i, k)] /= d;
            }
        }
    }
    fn conj_apply_in_place(&self, rhs: MatMut<'_, f64>, par: Par, s: &mut MemStack) {
        self.apply_in_place(rhs, par, s);
    }
}

impl std::fmt::Debug for PressureSystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PressureSystem")
            .field("nx", &self.nx)
            .field("ny", &self.ny)
            .finish_non_exhaustive()
    }
}

impl PressureSystem {
    /// Builds the lower-triangular pattern, its symbolic Cholesky factorization (AMD
    /// ordering) and all work space for an `nx × ny` cell grid.
    ///
    /// # Panics
    /// If faer cannot analyse the pattern (only on allocation failure).
    pub fn new(nx: usize, ny: usize) -> Self {
        let n = nx * ny;
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(3 * n);
        col_ptr.push(0);
        for c in 0..n {
            let i = c % nx;
            let j = c / nx;
            row_idx.push(c);
            if i + 1 < nx {
                row_idx.push(c + 1);
            }
            if j + 1 < ny {
                row_idx.push(c + nx);
            }
            col_ptr.push(row_idx.len());
        }
        let values = vec![0.0; row_idx.len()];
        let symbolic = {
            let sym = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
            factorize_symbolic_cholesky(sym, Side::Lower, Default::default(), Default::default())
                .expect("symbolic Cholesky of the 5-point pattern")
        };
        let l_values = vec![0.0; symbolic.len_val()];
        let direct_req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let faer_cg_req = {
            let zero = vec![0.0; n];
            let op = Stencil {
                nx,
                ny,
                full_diag: &zero,
                ax: &[],
                ay: &[],
            };
            let pre = Jacobi { full_diag: &zero };
            conjugate_gradient::conjugate_gradient_scratch(pre, op, 1, Par::Seq)
        };
        Self {
            nx,
            ny,
            diag: vec![0.0; n],
            ax: vec![0.0; (nx + 1) * ny],
            ay: vec![0.0; nx * (ny + 1)],
            col_ptr,
            row_idx,
            values,
            symbolic,
            l_values,
            direct_stack: MemBuffer::new(direct_req),
            faer_cg_stack: MemBuffer::new(faer_cg_req),
            x: vec![0.0; n],
            cg_r: vec![0.0; n],
            cg_p: vec![0.0; n],
            cg_ap: vec![0.0; n],
            full_diag: vec![0.0; n],
        }
    }

    /// The coefficients to fill before [`PressureSystem::solve`]: the diagonal `d_c`
    /// (without the face terms, one per cell), and the coefficient `a_f` of each x-face and
    /// of each y-face (grid face indexing; the entries of boundary faces are ignored).
    pub fn coefficients_mut(&mut self) -> (&mut [f64], &mut [f64], &mut [f64]) {
        (&mut self.diag, &mut self.ax, &mut self.ay)
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether the system is empty (never, for a valid grid).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Fills the full diagonal; returns `max_c Σ_f a_f / d_c`.
    fn assemble_full_diag(&mut self) -> f64 {
        let (nx, ny) = (self.nx, self.ny);
        let mut ratio = 0.0f64;
        for j in 0..ny {
            for i in 0..nx {
                let c = i + nx * j;
                let mut d = self.diag[c];
                if i > 0 {
                    d += self.ax[i + (nx + 1) * j];
                }
                if i + 1 < nx {
                    d += self.ax[i + 1 + (nx + 1) * j];
                }
                if j > 0 {
                    d += self.ay[i + nx * j];
                }
                if j + 1 < ny {
                    d += self.ay[i + nx * (j + 1)];
                }
                self.full_diag[c] = d;
                ratio = ratio.max((d - self.diag[c]) / self.diag[c]);
            }
        }
        ratio
    }

    /// Solves `A x = rhs` in place with the coefficients currently in
    /// [`diag`](Self::diag), [`ax`](Self::ax), [`ay`](Self::ay). `rel_tol` is the CG
    /// relative-residual tolerance. Does not allocate.
    ///
    /// # Errors
    /// [`LinearError`] if the factorization fails or CG does not converge.
    pub fn solve(
        &mut self,
        rhs: &mut [f64],
        method: LinearSolver,
        rel_tol: f64,
        max_iters: usize,
    ) -> Result<LinearInfo, LinearError> {
        assert_eq!(rhs.len(), self.len(), "right-hand side length");
        let dominance = self.assemble_full_diag();
        let direct = match method {
            LinearSolver::Direct => true,
            LinearSolver::ConjugateGradient | LinearSolver::FaerConjugateGradient => false,
            LinearSolver::Auto => auto_chooses_direct(self.len(), dominance),
        };
        if direct {
            let nx = self.nx;
            for c in 0..self.len() {
                let start = self.col_ptr[c];
                let end = self.col_ptr[c + 1];
                self.values[start] = self.full_diag[c];
                for k in start + 1..end {
                    let r = self.row_idx[k];
                    let (i, j) = (c % nx, c / nx);
                    self.values[k] = if r == c + 1 {
                        -self.ax[i + 1 + (nx + 1) * j]
                    } else {
                        -self.ay[i + nx * (j + 1)]
                    };
                }
            }
            let n = self.len();
            let sym =
                SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
            let mat = SparseColMatRef::new(sym, &self.values);
            let stack = MemStack::new(&mut self.direct_stack);
            let llt = self
                .symbolic
                .factorize_numeric_llt::<f64>(
                    &mut self.l_values,
                    mat,
                    Side::Lower,
                    LltRegularization {
                        dynamic_regularization_delta: 0.0,
                        dynamic_regularization_epsilon: 0.0,
                    },
                    Par::Seq,
                    stack,
                    Default::default(),
                )
                .map_err(|e| match e {
                    faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => {
                        LinearError::NotPositiveDefinite { row: index }
                    }
                })?;
            let stack = MemStack::new(&mut self.direct_stack);
            let b = MatMut::from_column_major_slice_mut(rhs, n, 1);
            llt.solve_in_place_with_conj(Conj::No, b, Par::Seq, stack);
            Ok(LinearInfo {
                direct: true,
                iterations: 0,
            })
        } else if method == LinearSolver::FaerConjugateGradient {
            let iterations = self.faer_pcg(rhs, rel_tol, max_iters)?;
            Ok(LinearInfo {
                direct: false,
                iterations,
            })
        } else {
            let iterations = self.pcg(rhs, rel_tol, max_iters)?;
            Ok(LinearInfo {
                direct: false,
                iterations,
            })
        }
    }

    /// Jacobi-preconditioned conjugate gradient from `x = 0` on the current
    /// coefficients (the algorithm of faer's `matrix_free::conjugate_gradient` for one
    /// right-hand side, written out scalar: faer's block formulation costs more than
    /// the arithmetic on these small systems). Stops when `‖b − A x‖₂ < rel_tol ‖b‖₂`;
    /// writes `x` into `rhs`. Does not allocate.
    fn pcg(
        &mut self,
        rhs: &mut [f64],
        rel_tol: f64,
        max_iters: usize,
    ) -> Result<usize, LinearError> {
        let n = self.len();
        let b_norm = rhs.iter().map(|v| v * v).sum::<f64>().sqrt();
        if b_norm == 0.0 {
            rhs.fill(0.0);
            return Ok(0);
        }
        let threshold = rel_tol * b_norm;
        let x = &mut self.x[..n];
        let r = &mut self.cg_r[..n];
        let p = &mut self.cg_p[..n];
        let ap = &mut self.cg_ap[..n];
        let d = &self.full_diag[..n];
        x.fill(0.0);
        r.copy_from_slice(rhs);
        if b_norm < threshold {
            rhs.fill(0.0);
            return Ok(0);
        }
        let mut rtz = 0.0;
        for c in 0..n {
            let z = r[c] / d[c];
            p[c] = z;
            rtz += r[c] * z;
        }
        let op = Stencil {
            nx: self.nx,
            ny: self.ny,
            full_diag: d,
            ax: &self.ax,
            ay: &self.ay,
        };
        let mut res = b_norm;
        for iter in 0..max_iters {
            op.apply_slice(p, ap);
            let pap: f64 = p.iter().zip(ap.iter()).map(|(a, b)| a * b).sum();
            if pap.is_nan() || pap <= 0.0 || !rtz.is_finite() {
                return Err(LinearError::CgNotPositiveDefinite);
            }
            let alpha = rtz / pap;
            let mut rr = 0.0;
            for c in 0..n {
                x[c] += alpha * p[c];
                r[c] -= alpha * ap[c];
                rr += r[c] * r[c];
            }
            res = rr.sqrt();
            if res < threshold {
                rhs.copy_from_slice(x);
                return Ok(iter + 1);
            }
            let mut rtz_new = 0.0;
            for c in 0..n {
                // z = M⁻¹ r, kept in `ap` (no longer needed this iteration).
                let z = r[c] / d[c];
                ap[c] = z;
                rtz_new += r[c] * z;
            }
            let beta = rtz_new / rtz;
            rtz = rtz_new;
            for c in 0..n {
                p[c] = ap[c] + beta * p[c];
            }
        }
        Err(LinearError::NoConvergence {
            residual: res / b_norm,
        })
    }

    /// faer's `matrix_free::conjugate_gradient` from `x = 0` with the Jacobi
    /// preconditioner on the current coefficients; same stopping test as [`Self::pcg`].
    /// Writes `x` into `rhs`. Does not allocate (the scratch is sized in `new`).
    fn faer_pcg(
        &mut self,
        rhs: &mut [f64],
        rel_tol: f64,
        max_iters: usize,
    ) -> Result<usize, LinearError> {
        let n = self.len();
        let op = Stencil {
            nx: self.nx,
            ny: self.ny,
            full_diag: &self.full_diag,
            ax: &self.ax,
            ay: &self.ay,
        };
        let pre = Jacobi {
            full_diag: &self.full_diag,
        };
        // faer 0.24 leaves the residual uninitialised for `Zero`; x = 0 with
        // `MaybeNonZero` computes r = b − A·0 explicitly.
        let params = CgParams::<f64> {
            initial_guess: InitialGuessStatus::MaybeNonZero,
            rel_tolerance: rel_tol,
            abs_tolerance: 0.0,
            max_iters,
            ..Default::default()
        };
        self.x.fill(0.0);
        let out = MatMut::from_column_major_slice_mut(&mut self.x, n, 1);
        let b = MatRef::from_column_major_slice(rhs, n, 1);
        let stack = MemStack::new(&mut self.faer_cg_stack);
        let res = conjugate_gradient::conjugate_gradient(
            out,
            pre,
            op,
            b,
            params,
            |_| {},
            Par::Seq,
            stack,
        );
        match res {
            Ok(info) => {
                rhs.copy_from_slice(&self.x);
                Ok(info.iter_count)
            }
            Err(CgError::NoConvergence { rel_residual, .. }) => Err(LinearError::NoConvergence {
                residual: rel_residual,
            }),
            Err(_) => Err(LinearError::CgNotPositiveDefinite),
        }
    }

    /// `out = A x` with the current coefficients (for tests and residual checks).
    pub fn apply(&mut self, x: &[f64], out: &mut [f64]) {
        self.assemble_full_diag();
        Stencil {
            nx: self.nx,
            ny: self.ny,
            full_diag: &self.full_diag,
            ax: &self.ax,
            ay: &self.ay,
        }
        .apply_slice(x, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The direct/CG choice: the old fixed bound up to 21² cells, a bound that grows with
    /// the cell count above (`1 + 2r ≤ 3 n/441`), CG always above 20 000 cells.
    #[test]
    fn auto_bound_grows_with_the_grid_and_keeps_the_small_grids() {
        for n in [1, 100, 441] {
            assert!(!auto_chooses_direct(n, 1.0), "{n} cells, r = 1");
            assert!(
                auto_chooses_direct(n, 1.0 + 1e-9),
                "{n} cells, r just above 1"
            );
        }
        // 42²: 1 + 2r ≤ 12, r ≤ 5.5; 84²: r ≤ 23.5.
        assert!(!auto_chooses_direct(42 * 42, 5.5));
        assert!(auto_chooses_direct(42 * 42, 5.6));
        assert!(!auto_chooses_direct(84 * 84, 23.4));
        assert!(auto_chooses_direct(84 * 84, 23.6));
        assert!(!auto_chooses_direct(AUTO_DIRECT_MAX_CELLS + 1, 1e6));
        assert!(auto_chooses_direct(441, f64::NAN));
    }

    fn system(nx: usize, ny: usize) -> PressureSystem {
        let mut s = PressureSystem::new(nx, ny);
        for (c, d) in s.diag.iter_mut().enumerate() {
            *d = 1e-3 * (1.0 + (c % 7) as f64);
        }
        for (f, a) in s.ax.iter_mut().enumerate() {
            *a = 1.0 + (f % 5) as f64 * 0.3;
        }
        for (f, a) in s.ay.iter_mut().enumerate() {
            *a = 0.5 + (f % 3) as f64 * 0.7;
        }
        s
    }

    #[test]
    fn direct_and_cg_solve_the_stencil() {
        for method in [
            LinearSolver::Direct,
            LinearSolver::ConjugateGradient,
            LinearSolver::FaerConjugateGradient,
        ] {
            let mut s = system(7, 5);
            let x_true: Vec<f64> = (0..35).map(|c| ((c * 13) % 11) as f64 - 4.0).collect();
            let mut b = vec![0.0; 35];
            s.apply(&x_true, &mut b);
            s.solve(&mut b, method, 1e-14, 10_000).unwrap();
            for (x, t) in b.iter().zip(&x_true) {
                // Condition number ~1e4: 1e-9 absolute on O(1) values.
                assert!((x - t).abs() < 1e-9, "{method:?}: {x} vs {t}");
            }
        }
    }

    #[test]
    fn scalar_cg_takes_faer_cg_iterates() {
        // The scalar CG is faer's algorithm written out: same iteration count and the
        // same solution up to round-off on a system that needs many iterations.
        let n = 9 * 8;
        let x_true: Vec<f64> = (0..n).map(|c| ((c * 7) % 13) as f64 - 6.0).collect();
        let mut solutions = Vec::new();
        for method in [
            LinearSolver::ConjugateGradient,
            LinearSolver::FaerConjugateGradient,
        ] {
            let mut s = system(9, 8);
            let mut b = vec![0.0; n];
            s.apply(&x_true, &mut b);
            let info = s.solve(&mut b, method, 1e-10, 10_000).unwrap();
            assert!(!info.direct && info.iterations > 10, "{method:?}: {info:?}");
            solutions.push((info.iterations, b));
        }
        let (i0, x0) = &solutions[0];
        let (i1, x1) = &solutions[1];
        assert!(i0.abs_diff(*i1) <= 1, "iterations {i0} vs {i1}");
        for (a, b) in x0.iter().zip(x1) {
            assert!((a - b).abs() < 1e-7 * (1.0 + b.abs()), "{a} vs {b}");
        }
    }

    #[test]
    fn refactorization_reuses_the_symbolic_analysis() {
        let mut s = system(4, 6);
        let mut b = vec![1.0; 24];
        s.solve(&mut b, LinearSolver::Direct, 0.0, 0).unwrap();
        s.diag.iter_mut().for_each(|d| *d *= 10.0);
        let x_true = vec![2.0; 24];
        let mut b = vec![0.0; 24];
        s.apply(&x_true, &mut b);
        s.solve(&mut b, LinearSolver::Direct, 0.0, 0).unwrap();
        assert!(b.iter().all(|x| (x - 2.0).abs() < 1e-10));
    }
}
