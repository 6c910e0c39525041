//! Shape functions `S_pg` relating particles and grid nodes (docs/equations.md §6).
//!
//! Every shape function here is a tensor product `S(x, y) = N(sx) · N(sy)` of a 1-D
//! function of the scaled coordinate `s = (x − x0)/h` on the node lattice, with support
//! on `K` consecutive nodes per direction (`K = 2` bilinear, `K = 3` quadratic B-spline
//! or uniform GIMP, ...). The support size is a const generic, so weights and gradients
//! live in fixed-size arrays on the stack: evaluating a stencil never allocates.
//!
//! To add a shape function, implement [`ShapeFunction::weights_1d`]; everything else
//! (the 2-D stencil, its gradients, every transfer) is generic. An implementation must
//! keep its `K` nodes inside `0..=n_cells` (e.g. boundary-modified B-splines near the
//! edges) and form a partition of unity there, `Σ N = 1` and `Σ N' = 0`: the
//! conservation properties of the transfers rest on it.

use ignis_grid::Grid;

/// Weights and gradients of one particle's `K × K` nodes.
///
/// Node `(a, b)`, `a, b ∈ 0..K`, is grid node `(base[0] + a, base[1] + b)`; its weight is
/// `wx[a]·wy[b]` and its gradient `(gx[a]·wy[b], wx[a]·gy[b])` (1/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stencil<const K: usize> {
    /// Grid `(i, j)` of node `(0, 0)` of the stencil.
    pub base: [usize; 2],
    /// 1-D weights along x.
    pub wx: [f64; K],
    /// 1-D weights along y.
    pub wy: [f64; K],
    /// 1-D derivatives d/dx (1/m).
    pub gx: [f64; K],
    /// 1-D derivatives d/dy (1/m).
    pub gy: [f64; K],
}

impl<const K: usize> Stencil<K> {
    /// Weight `S` of stencil node `(a, b)`.
    #[inline(always)]
    pub fn weight(&self, a: usize, b: usize) -> f64 {
        self.wx[a] * self.wy[b]
    }
    /// Gradient `∇S` of stencil node `(a, b)` (1/m).
    #[inline(always)]
    pub fn gradient(&self, a: usize, b: usize) -> [f64; 2] {
        [self.gx[a] * self.wy[b], self.wx[a] * self.gy[b]]
    }
    /// Grid node index of stencil node `(a, b)` on a grid with `row = nx + 1` nodes per row.
    #[inline(always)]
    pub fn node(&self, a: usize, b: usize, row: usize) -> usize {
        self.base[0] + a + row * (self.base[1] + b)
    }
}

/// A tensor-product shape function with `K` nodes of support per direction.
pub trait ShapeFunction<const K: usize>: Copy + Send + Sync + std::fmt::Debug {
    /// The 1-D function at scaled coordinate `s` on a lattice of `n_cells` cells (nodes
    /// `0..=n_cells`): the first node of the support and the `K` weights `N` and
    /// derivatives `dN/ds` there. For `s ∈ [0, n_cells]` the weights must sum to 1, the
    /// derivatives to 0, and the nodes must lie in `0..=n_cells`.
    fn weights_1d(&self, s: f64, n_cells: usize) -> (usize, [f64; K], [f64; K]);

    /// Whether the 1-D function is the linear hat: `K = 2`, `N = (1 − ξ, ξ)` on the cell
    /// of the point and `dN/ds = (−1, 1)` whatever ξ, the support's first node being that
    /// of the cell `floor(s)` clamped to `0..n_cells` (the cell a per-cell coefficient of
    /// the stiffness is read from). The implicit stiffness then sums
    /// ten moments of the weights per cell instead of every particle's products of
    /// gradients ([`crate::Transfer::assemble_stiffness`]).
    const LINEAR_HAT: bool = false;

    /// The 2-D stencil of point `p` (m) on `grid`.
    #[inline]
    fn stencil(&self, grid: &Grid, p: [f64; 2]) -> Stencil<K> {
        let g = Geometry::new(grid);
        stencil(self, &g, p[0], p[1])
    }
}

/// The paper's finite-element shape functions: bilinear hat functions on the four
/// nodes of the cell holding the point. Exact for linear fields; gradients are
/// piecewise constant in each direction (discontinuous across cell edges).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Bilinear;

impl ShapeFunction<2> for Bilinear {
    const LINEAR_HAT: bool = true;

    #[inline(always)]
    fn weights_1d(&self, s: f64, n_cells: usize) -> (usize, [f64; 2], [f64; 2]) {
        // Truncation is the floor for s ≥ 0; the clamp puts the upper boundary in the
        // last cell (as Grid::locate does). (f64 → i64 is one instruction on x86-64;
        // f64 → usize is not.)
        let i = (s as i64).clamp(0, n_cells as i64 - 1) as usize;
        let xi = s - i as f64;
        (i, [1.0 - xi, xi], [-1.0, 1.0])
    }
}

/// Grid geometry with the reciprocals the hot loops need.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Geometry {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
    pub inv_dx: f64,
    pub inv_dy: f64,
    pub nx: usize,
    pub ny: usize,
    /// Nodes per row, `nx + 1`.
    pub row: usize,
}

impl Geometry {
    pub fn new(grid: &Grid) -> Self {
        let [x0, y0] = grid.origin();
        let [lx, ly] = grid.extent();
        Self {
            x0,
            y0,
            x1: x0 + lx,
            y1: y0 + ly,
            inv_dx: 1.0 / grid.dx(),
            inv_dy: 1.0 / grid.dy(),
            nx: grid.nx(),
            ny: grid.ny(),
            row: grid.nx() + 1,
        }
    }

    /// The cell holding `(x, y)` (clamped into the grid), row-major index.
    #[inline(always)]
    pub fn cell_of(&self, x: f64, y: f64) -> usize {
        let i = (((x - self.x0) * self.inv_dx) as i64).clamp(0, self.nx as i64 - 1) as usize;
        let j = (((y - self.y0) * self.inv_dy) as i64).clamp(0, self.ny as i64 - 1) as usize;
        i + self.nx * j
    }

    /// Whether `(x, y)` lies in the closed domain.
    #[inline(always)]
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }

    /// The cells overlapped by the square of half-width `half` (m) centred at `(x, y)`,
    /// each with the fraction of the square's area inside it: up to 2 × 2 cells, weights
    /// ≥ 0 summing to 1. The half-width is capped at half a cell per axis, so the square
    /// spans at most two cells along each; a part outside the grid counts for the edge
    /// cell. The weights are continuous in `(x, y)` (a square crossing a cell edge moves
    /// its weight over linearly), and for `half = 0` the one cell is [`Geometry::cell_of`].
    /// Unused entries repeat a cell with weight 0.
    #[inline(always)]
    pub fn overlap(&self, x: f64, y: f64, half: f64) -> [(usize, f64); 4] {
        let (i0, i1, wx) = overlap_1d((x - self.x0) * self.inv_dx, half * self.inv_dx, self.nx);
        let (j0, j1, wy) = overlap_1d((y - self.y0) * self.inv_dy, half * self.inv_dy, self.ny);
        let n = self.nx;
        [
            (i0 + n * j0, (1.0 - wx) * (1.0 - wy)),
            (i1 + n * j0, wx * (1.0 - wy)),
            (i0 + n * j1, (1.0 - wx) * wy),
            (i1 + n * j1, wx * wy),
        ]
    }
}

/// One axis of [`Geometry::overlap`]: for the interval `s ± a` (cell units) on `n`
/// cells, the lower and upper cell and the weight of the upper one.
#[inline(always)]
fn overlap_1d(s: f64, a: f64, n: usize) -> (usize, usize, f64) {
    let a = a.min(0.5);
    let i = (s as i64).clamp(0, n as i64 - 1) as usize;
    let left = i as f64;
    if i > 0 && s - a < left {
        // Reaches into the previous cell: weight of cell i is the part above its edge.
        (i - 1, i, ((s + a - left) / (2.0 * a)).min(1.0))
    } else if i + 1 < n && s + a > left + 1.0 {
        (i, i + 1, ((s + a - left - 1.0) / (2.0 * a)).min(1.0))
    } else {
        (i, i, 0.0)
    }
}

/// The stencil of `(x, y)` with precomputed geometry.
#[inline(always)]
pub(crate) fn stencil<S: ShapeFunction<K>, const K: usize>(
    shape: &S,
    g: &Geometry,
    x: f64,
    y: f64,
) -> Stencil<K> {
    let (i, wx, mut gx) = shape.weights_1d((x - g.x0) * g.inv_dx, g.nx);
    let (j, wy, mut gy) = shape.weights_1d((y - g.y0) * g.inv_dy, g.ny);
    for a in 0..K {
        gx[a] *= g.inv_dx;
        gy[a] *= g.inv_dy;
    }
    Stencil {
        base: [i, j],
        wx,
        wy,
        gx,
        gy,
    }
}

/// Lowest grid node index touched by the stencil of `(x, y)`, and the node-index
/// extent `(K − 1)(row + 1) + 1` of a stencil (so the stencil lies in
/// `lo .. lo + extent`).
#[inline(always)]
pub(crate) fn stencil_base<S: ShapeFunction<K>, const K: usize>(
    shape: &S,
    g: &Geometry,
    x: f64,
    y: f64,
) -> usize {
    let (i, _, _) = shape.weights_1d((x - g.x0) * g.inv_dx, g.nx);
    let (j, _, _) = shape.weights_1d((y - g.y0) * g.inv_dy, g.ny);
    i + g.row * j
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_partition_of_unity_and_gradients() {
        let grid = Grid::new(3, 2, 3.0, 1.0, [0.0, 0.0]).unwrap();
        for &p in &[[0.0, 0.0], [1.3, 0.2], [3.0, 1.0], [2.999, 0.5]] {
            let st = Bilinear.stencil(&grid, p);
            let mut sum = 0.0;
            let mut gsum = [0.0, 0.0];
            let mut xs = 0.0;
            for b in 0..2 {
                for a in 0..2 {
                    sum += st.weight(a, b);
                    let g = st.gradient(a, b);
                    gsum[0] += g[0];
                    gsum[1] += g[1];
                    xs += st.weight(a, b) * grid.node_position(st.node(a, b, 4))[0];
                }
            }
            assert!((sum - 1.0).abs() < 1e-15);
            assert!(gsum[0].abs() < 1e-14 && gsum[1].abs() < 1e-14);
            assert!((xs - p[0]).abs() < 1e-14);
        }
    }

    #[test]
    fn overlap_weights_partition_and_continuity() {
        let grid = Grid::new(4, 3, 4.0, 3.0, [0.0, 0.0]).unwrap();
        let g = Geometry::new(&grid);
        let area = |c: usize, lo: [f64; 2], hi: [f64; 2]| {
            // The exact overlap of [lo, hi] with cell c, the outside folded into edge cells.
            let (i, j) = ((c % 4) as f64, (c / 4) as f64);
            let span = |a: f64, b: f64, k: f64, n: f64| {
                let l = if k == 0.0 { f64::NEG_INFINITY } else { k };
                let r = if k == n - 1.0 { f64::INFINITY } else { k + 1.0 };
                (b.min(r) - a.max(l)).max(0.0)
            };
            span(lo[0], hi[0], i, 4.0) * span(lo[1], hi[1], j, 3.0)
                / ((hi[0] - lo[0]) * (hi[1] - lo[1]))
        };
        for &(x, y, h) in &[
            (0.1, 0.1, 0.25),
            (1.9, 1.2, 0.25),
            (2.0, 2.0, 0.25),
            (3.99, 2.95, 0.3),
            (1.5, 1.5, 0.5),
            (0.6, 2.6, 0.45),
        ] {
            let w = g.overlap(x, y, h);
            let mut by_cell = [0.0; 12];
            for (c, wc) in w {
                assert!(wc >= 0.0);
                by_cell[c] += wc;
            }
            let sum: f64 = by_cell.iter().sum();
            assert!((sum - 1.0).abs() < 1e-14, "{sum}");
            for (c, &wc) in by_cell.iter().enumerate() {
                let exact = area(c, [x - h, y - h], [x + h, y + h]);
                assert!(
                    (wc - exact).abs() < 1e-14,
                    "cell {c} at ({x}, {y}): {wc} vs {exact}"
                );
            }
        }
        // Continuous across an edge; the nearest cell when the square has no size.
        let a = g.overlap(2.0 - 1e-12, 1.5, 0.25);
        let b = g.overlap(2.0 + 1e-12, 1.5, 0.25);
        let weight = |w: [(usize, f64); 4], c: usize| -> f64 {
            w.iter().filter(|e| e.0 == c).map(|e| e.1).sum()
        };
        for c in [5, 6] {
            assert!((weight(a, c) - weight(b, c)).abs() < 1e-11);
        }
        assert_eq!(g.overlap(1.3, 2.7, 0.0)[0], (g.cell_of(1.3, 2.7), 1.0));
    }

    #[test]
    fn bilinear_gradient_matches_finite_difference() {
        let grid = Grid::new(4, 4, 2.0, 2.0, [-1.0, 0.5]).unwrap();
        let p = [0.137, 1.21];
        let st = Bilinear.stencil(&grid, p);
        let h = 1e-6;
        for b in 0..2 {
            for a in 0..2 {
                // The same node's weight at shifted points (same cell, so same stencil base).
                let sx = |q: [f64; 2]| {
                    let s = Bilinear.stencil(&grid, q);
                    assert_eq!(s.base, st.base);
                    s.weight(a, b)
                };
                let fdx = (sx([p[0] + h, p[1]]) - sx([p[0] - h, p[1]])) / (2.0 * h);
                let fdy = (sx([p[0], p[1] + h]) - sx([p[0], p[1] - h])) / (2.0 * h);
                let g = st.gradient(a, b);
                assert!((g[0] - fdx).abs() < 1e-8, "{} vs {}", g[0], fdx);
                assert!((g[1] - fdy).abs() < 1e-8, "{} vs {}", g[1], fdy);
            }
        }
    }
}
