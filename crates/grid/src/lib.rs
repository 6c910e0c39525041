//! Structured 2-D grid of ignis: cells, nodes and faces, their index maps,
//! struct-of-arrays field storage and boundary-condition descriptions.
//!
//! # Layout
//! The domain is the rectangle `[x0, x0 + nx·dx] × [y0, y0 + ny·dy]`, plane strain,
//! per unit depth (every "volume" is an area times 1 m, every mass is kg per metre).
//!
//! | entity | count | index | position |
//! |---|---|---|---|
//! | cell `(i, j)` | `nx·ny` | `i + nx·j` | centre `(x0 + (i+½)dx, y0 + (j+½)dy)` |
//! | node `(i, j)` | `(nx+1)(ny+1)` | `i + (nx+1)·j` | corner `(x0 + i·dx, y0 + j·dy)` |
//! | x-face `(i, j)` (normal +x) | `(nx+1)·ny` | `i + (nx+1)·j` | between cells `(i-1, j)` and `(i, j)` |
//! | y-face `(i, j)` (normal +y) | `nx·(ny+1)` | `i + nx·j` | between cells `(i, j-1)` and `(i, j)` |
//!
//! Row-major with `x` fastest everywhere, so a netCDF variable `(y, x)` is the field
//! array as stored.
//!
//! # Ghost cells
//! ignis stores **no ghost cells**. A face on the domain boundary (x-face `i = 0` or
//! `i = nx`, y-face `j = 0` or `j = ny`) has one interior cell; what lies outside is
//! given by the [`BoundaryCondition`] of its [`Side`]. The solver evaluates the
//! "ghost" state a face needs from that description (the prescribed pressure and inflow
//! temperature for [`BoundaryCondition::Pressure`], a mirror with zero normal velocity
//! for walls). This keeps every field array exactly the size of the grid entity it
//! lives on and puts all boundary logic in one place (the face loop), instead of in
//! fill-the-ghosts passes that must be remembered after every update.
//!
//! This crate knows nothing of physics: it owns geometry, indexing, storage and the
//! *description* of boundaries. Applying them is the solver's job.

use serde::{Deserialize, Serialize};
use std::ops::{Deref, DerefMut};

/// Errors in grid construction.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// A cell count was zero.
    #[error("grid must have at least one cell in each direction, got {nx} x {ny}")]
    NoCells {
        /// Cells along x.
        nx: usize,
        /// Cells along y.
        ny: usize,
    },
    /// A length or spacing was not finite and positive.
    #[error("{what} must be finite and > 0, got {value}")]
    BadLength {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A field had the wrong length for its grid entity.
    #[error("{entity} field has {got} values, grid has {expected}")]
    FieldLength {
        /// Cell, node or face.
        entity: &'static str,
        /// Values supplied.
        got: usize,
        /// Values the grid needs.
        expected: usize,
    },
}

/// A uniform structured 2-D grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    nx: usize,
    ny: usize,
    dx: f64,
    dy: f64,
    x0: f64,
    y0: f64,
}

/// One of the four sides of the rectangular domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// `x = x0`.
    Left,
    /// `x = x0 + nx·dx`.
    Right,
    /// `y = y0`.
    Bottom,
    /// `y = y0 + ny·dy`.
    Top,
}

impl Side {
    /// All four sides in a fixed order (left, right, bottom, top).
    pub const ALL: [Side; 4] = [Side::Left, Side::Right, Side::Bottom, Side::Top];

    /// Outward unit normal of the side.
    pub fn outward_normal(self) -> [f64; 2] {
        match self {
            Side::Left => [-1.0, 0.0],
            Side::Right => [1.0, 0.0],
            Side::Bottom => [0.0, -1.0],
            Side::Top => [0.0, 1.0],
        }
    }

    /// Index (0 = x, 1 = y) of the coordinate normal to this side.
    pub fn normal_axis(self) -> usize {
        match self {
            Side::Left | Side::Right => 0,
            Side::Bottom | Side::Top => 1,
        }
    }
}

/// A face on the domain boundary, with the interior cell it closes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoundaryFace {
    /// Index of the face among the x-faces (left/right) or y-faces (bottom/top).
    pub face: usize,
    /// The interior cell next to the face.
    pub cell: usize,
    /// The side the face lies on.
    pub side: Side,
}

impl Grid {
    /// A grid of `nx × ny` cells covering `lx × ly` metres with its lower-left corner at
    /// `origin`.
    pub fn new(
        nx: usize,
        ny: usize,
        lx: f64,
        ly: f64,
        origin: [f64; 2],
    ) -> Result<Self, GridError> {
        if nx == 0 || ny == 0 {
            return Err(GridError::NoCells { nx, ny });
        }
        for (what, value) in [("domain length lx", lx), ("domain length ly", ly)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(GridError::BadLength { what, value });
            }
        }
        for (what, value) in [("origin x", origin[0]), ("origin y", origin[1])] {
            if !value.is_finite() {
                return Err(GridError::BadLength { what, value });
            }
        }
        Ok(Self {
            nx,
            ny,
            dx: lx / nx as f64,
            dy: ly / ny as f64,
            x0: origin[0],
            y0: origin[1],
        })
    }

    /// Cells along x.
    #[inline]
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Cells along y.
    #[inline]
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// Cell width (m).
    #[inline]
    pub fn dx(&self) -> f64 {
        self.dx
    }
    /// Cell height (m).
    #[inline]
    pub fn dy(&self) -> f64 {
        self.dy
    }
    /// Lower-left corner of the domain (m).
    #[inline]
    pub fn origin(&self) -> [f64; 2] {
        [self.x0, self.y0]
    }
    /// Domain extent `[lx, ly]` (m).
    #[inline]
    pub fn extent(&self) -> [f64; 2] {
        [self.nx as f64 * self.dx, self.ny as f64 * self.dy]
    }
    /// Cell volume per unit depth, `dx·dy` (m³ per m).
    #[inline]
    pub fn cell_volume(&self) -> f64 {
        self.dx * self.dy
    }

    /// Number of cells.
    #[inline]
    pub fn n_cells(&self) -> usize {
        self.nx * self.ny
    }
    /// Number of nodes.
    #[inline]
    pub fn n_nodes(&self) -> usize {
        (self.nx + 1) * (self.ny + 1)
    }
    /// Number of x-faces (normal +x).
    #[inline]
    pub fn n_xfaces(&self) -> usize {
        (self.nx + 1) * self.ny
    }
    /// Number of y-faces (normal +y).
    #[inline]
    pub fn n_yfaces(&self) -> usize {
        self.nx * (self.ny + 1)
    }

    /// Cell index of cell `(i, j)`.
    #[inline]
    pub fn cell(&self, i: usize, j: usize) -> usize {
        debug_assert!(i < self.nx && j < self.ny);
        i + self.nx * j
    }
    /// `(i, j)` of cell index `c`.
    #[inline]
    pub fn cell_ij(&self, c: usize) -> (usize, usize) {
        (c % self.nx, c / self.nx)
    }
    /// Node index of node `(i, j)`.
    #[inline]
    pub fn node(&self, i: usize, j: usize) -> usize {
        debug_assert!(i <= self.nx && j <= self.ny);
        i + (self.nx + 1) * j
    }
    /// `(i, j)` of node index `n`.
    #[inline]
    pub fn node_ij(&self, n: usize) -> (usize, usize) {
        (n % (self.nx + 1), n / (self.nx + 1))
    }
    /// Index of x-face `(i, j)`, `i ∈ 0..=nx`, `j ∈ 0..ny`: between cells `(i-1, j)` and `(i, j)`.
    #[inline]
    pub fn xface(&self, i: usize, j: usize) -> usize {
        debug_assert!(i <= self.nx && j < self.ny);
        i + (self.nx + 1) * j
    }
    /// Index of y-face `(i, j)`, `i ∈ 0..nx`, `j ∈ 0..=ny`: between cells `(i, j-1)` and `(i, j)`.
    #[inline]
    pub fn yface(&self, i: usize, j: usize) -> usize {
        debug_assert!(i < self.nx && j <= self.ny);
        i + self.nx * j
    }

    /// Centre of cell `c` (m).
    #[inline]
    pub fn cell_center(&self, c: usize) -> [f64; 2] {
        let (i, j) = self.cell_ij(c);
        [
            self.x0 + (i as f64 + 0.5) * self.dx,
            self.y0 + (j as f64 + 0.5) * self.dy,
        ]
    }
    /// Position of node `n` (m).
    #[inline]
    pub fn node_position(&self, n: usize) -> [f64; 2] {
        let (i, j) = self.node_ij(n);
        [self.x0 + i as f64 * self.dx, self.y0 + j as f64 * self.dy]
    }
    /// Cell-centre x coordinates, `nx` values (m).
    pub fn cell_centers_x(&self) -> Vec<f64> {
        (0..self.nx)
            .map(|i| self.x0 + (i as f64 + 0.5) * self.dx)
            .collect()
    }
    /// Cell-centre y coordinates, `ny` values (m).
    pub fn cell_centers_y(&self) -> Vec<f64> {
        (0..self.ny)
            .map(|j| self.y0 + (j as f64 + 0.5) * self.dy)
            .collect()
    }

    /// The four nodes of cell `c`, ordered `[(i,j), (i+1,j), (i,j+1), (i+1,j+1)]`.
    #[inline]
    pub fn cell_nodes(&self, c: usize) -> [usize; 4] {
        let (i, j) = self.cell_ij(c);
        let n = self.node(i, j);
        let row = self.nx + 1;
        [n, n + 1, n + row, n + row + 1]
    }

    /// The up-to-four cells around node `n`, ordered `[(i-1,j-1), (i,j-1), (i-1,j), (i,j)]`;
    /// `None` where the node is on the boundary.
    pub fn node_cells(&self, n: usize) -> [Option<usize>; 4] {
        let (i, j) = self.node_ij(n);
        let cell = |di: isize, dj: isize| {
            let ci = i as isize + di;
            let cj = j as isize + dj;
            (ci >= 0 && cj >= 0 && (ci as usize) < self.nx && (cj as usize) < self.ny)
                .then(|| self.cell(ci as usize, cj as usize))
        };
        [cell(-1, -1), cell(0, -1), cell(-1, 0), cell(0, 0)]
    }

    /// The neighbour of cell `c` across `side`, or `None` on the domain boundary.
    #[inline]
    pub fn cell_neighbor(&self, c: usize, side: Side) -> Option<usize> {
        let (i, j) = self.cell_ij(c);
        match side {
            Side::Left => (i > 0).then(|| c - 1),
            Side::Right => (i + 1 < self.nx).then(|| c + 1),
            Side::Bottom => (j > 0).then(|| c - self.nx),
            Side::Top => (j + 1 < self.ny).then(|| c + self.nx),
        }
    }

    /// The cells left and right of x-face `f` (`None` outside the domain).
    #[inline]
    pub fn xface_cells(&self, f: usize) -> (Option<usize>, Option<usize>) {
        let (i, j) = (f % (self.nx + 1), f / (self.nx + 1));
        let left = (i > 0).then(|| self.cell(i - 1, j));
        let right = (i < self.nx).then(|| self.cell(i, j));
        (left, right)
    }
    /// The cells below and above y-face `f` (`None` outside the domain).
    #[inline]
    pub fn yface_cells(&self, f: usize) -> (Option<usize>, Option<usize>) {
        let (i, j) = (f % self.nx, f / self.nx);
        let below = (j > 0).then(|| self.cell(i, j - 1));
        let above = (j < self.ny).then(|| self.cell(i, j));
        (below, above)
    }
    /// The two nodes at the ends of x-face `f` (lower, upper).
    #[inline]
    pub fn xface_nodes(&self, f: usize) -> [usize; 2] {
        let (i, j) = (f % (self.nx + 1), f / (self.nx + 1));
        [self.node(i, j), self.node(i, j + 1)]
    }
    /// The two nodes at the ends of y-face `f` (left, right).
    #[inline]
    pub fn yface_nodes(&self, f: usize) -> [usize; 2] {
        let (i, j) = (f % self.nx, f / self.nx);
        [self.node(i, j), self.node(i + 1, j)]
    }

    /// The cell containing point `p` and the point's local coordinates `(ξ, η) ∈ [0, 1]²`
    /// in it, or `None` outside the closed domain. Points on the upper/right boundary
    /// belong to the last cell.
    #[inline]
    pub fn locate(&self, p: [f64; 2]) -> Option<(usize, [f64; 2])> {
        let sx = (p[0] - self.x0) / self.dx;
        let sy = (p[1] - self.y0) / self.dy;
        if !(sx >= 0.0 && sy >= 0.0 && sx <= self.nx as f64 && sy <= self.ny as f64) {
            return None;
        }
        let i = (sx.floor() as usize).min(self.nx - 1);
        let j = (sy.floor() as usize).min(self.ny - 1);
        Some((self.cell(i, j), [sx - i as f64, sy - j as f64]))
    }

    /// Whether point `p` lies in the closed domain.
    #[inline]
    pub fn contains(&self, p: [f64; 2]) -> bool {
        self.locate(p).is_some()
    }

    /// Iterator over `(cell, i, j)` in storage order.
    pub fn cells(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        (0..self.n_cells()).map(move |c| {
            let (i, j) = self.cell_ij(c);
            (c, i, j)
        })
    }

    /// Iterator over interior x-faces as `(face, left cell, right cell)`.
    pub fn interior_xfaces(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        (0..self.ny).flat_map(move |j| {
            (1..self.nx).map(move |i| (self.xface(i, j), self.cell(i - 1, j), self.cell(i, j)))
        })
    }

    /// Iterator over interior y-faces as `(face, lower cell, upper cell)`.
    pub fn interior_yfaces(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        (1..self.ny).flat_map(move |j| {
            (0..self.nx).map(move |i| (self.yface(i, j), self.cell(i, j - 1), self.cell(i, j)))
        })
    }

    /// Iterator over the boundary faces of one side, in increasing coordinate order.
    pub fn boundary_faces(&self, side: Side) -> impl Iterator<Item = BoundaryFace> + '_ {
        let (count, nx, ny) = match side {
            Side::Left | Side::Right => (self.ny, self.nx, self.ny),
            Side::Bottom | Side::Top => (self.nx, self.nx, self.ny),
        };
        (0..count).map(move |k| match side {
            Side::Left => BoundaryFace {
                face: self.xface(0, k),
                cell: self.cell(0, k),
                side,
            },
            Side::Right => BoundaryFace {
                face: self.xface(nx, k),
                cell: self.cell(nx - 1, k),
                side,
            },
            Side::Bottom => BoundaryFace {
                face: self.yface(k, 0),
                cell: self.cell(k, 0),
                side,
            },
            Side::Top => BoundaryFace {
                face: self.yface(k, ny),
                cell: self.cell(k, ny - 1),
                side,
            },
        })
    }

    /// Iterator over the nodes on one side, in increasing coordinate order (corners
    /// belong to both sides that meet there).
    pub fn boundary_nodes(&self, side: Side) -> impl Iterator<Item = usize> + '_ {
        let count = match side {
            Side::Left | Side::Right => self.ny + 1,
            Side::Bottom | Side::Top => self.nx + 1,
        };
        (0..count).map(move |k| match side {
            Side::Left => self.node(0, k),
            Side::Right => self.node(self.nx, k),
            Side::Bottom => self.node(k, 0),
            Side::Top => self.node(k, self.ny),
        })
    }

    /// Iterator over the cells of the first `layers` rows/columns next to `side`.
    pub fn cells_next_to(&self, side: Side, layers: usize) -> impl Iterator<Item = usize> + '_ {
        self.cells()
            .filter(move |&(_, i, j)| match side {
                Side::Left => i < layers,
                Side::Right => i + layers >= self.nx,
                Side::Bottom => j < layers,
                Side::Top => j + layers >= self.ny,
            })
            .map(|(c, _, _)| c)
    }

    /// Whether node `n` lies on `side`.
    #[inline]
    pub fn node_on_side(&self, n: usize, side: Side) -> bool {
        let (i, j) = self.node_ij(n);
        match side {
            Side::Left => i == 0,
            Side::Right => i == self.nx,
            Side::Bottom => j == 0,
            Side::Top => j == self.ny,
        }
    }

    /// A zero-filled field on cells.
    pub fn cell_field(&self) -> Field<Cell> {
        Field::filled(self.n_cells(), 0.0)
    }
    /// A zero-filled field on nodes.
    pub fn node_field(&self) -> Field<Node> {
        Field::filled(self.n_nodes(), 0.0)
    }
    /// A zero-filled field on x-faces.
    pub fn xface_field(&self) -> Field<XFace> {
        Field::filled(self.n_xfaces(), 0.0)
    }
    /// A zero-filled field on y-faces.
    pub fn yface_field(&self) -> Field<YFace> {
        Field::filled(self.n_yfaces(), 0.0)
    }
}

/// Marker: a field lives on cell centres.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cell;
/// Marker: a field lives on nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Node;
/// Marker: a field lives on x-faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct XFace;
/// Marker: a field lives on y-faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct YFace;

/// The grid entity a [`Field`] lives on.
pub trait Location {
    /// Name used in messages.
    const NAME: &'static str;
    /// Number of entities of this kind on `grid`.
    fn count(grid: &Grid) -> usize;
}
impl Location for Cell {
    const NAME: &'static str = "cell";
    fn count(grid: &Grid) -> usize {
        grid.n_cells()
    }
}
impl Location for Node {
    const NAME: &'static str = "node";
    fn count(grid: &Grid) -> usize {
        grid.n_nodes()
    }
}
impl Location for XFace {
    const NAME: &'static str = "x-face";
    fn count(grid: &Grid) -> usize {
        grid.n_xfaces()
    }
}
impl Location for YFace {
    const NAME: &'static str = "y-face";
    fn count(grid: &Grid) -> usize {
        grid.n_yfaces()
    }
}

/// One scalar quantity on one kind of grid entity: a plain `Vec<f64>` tagged with its
/// location so that a cell field cannot be passed where a node field is expected.
/// It dereferences to `[f64]`; struct-of-arrays storage is a struct of these.
#[derive(Debug, Clone, PartialEq)]
pub struct Field<L> {
    values: Vec<f64>,
    _at: std::marker::PhantomData<L>,
}

impl<L: Location> Field<L> {
    /// A field of `len` copies of `value`.
    pub fn filled(len: usize, value: f64) -> Self {
        Self {
            values: vec![value; len],
            _at: std::marker::PhantomData,
        }
    }
    /// A field of `value` everywhere on `grid`.
    pub fn uniform(grid: &Grid, value: f64) -> Self {
        Self::filled(L::count(grid), value)
    }
    /// Wraps `values`, checking their number against `grid`.
    pub fn from_vec(grid: &Grid, values: Vec<f64>) -> Result<Self, GridError> {
        let expected = L::count(grid);
        if values.len() != expected {
            return Err(GridError::FieldLength {
                entity: L::NAME,
                got: values.len(),
                expected,
            });
        }
        Ok(Self {
            values,
            _at: std::marker::PhantomData,
        })
    }
    /// Sets every value to `value` (no allocation).
    pub fn fill(&mut self, value: f64) {
        self.values.fill(value);
    }
    /// The values.
    pub fn as_slice(&self) -> &[f64] {
        &self.values
    }
    /// The values, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.values
    }
    /// Unwraps the storage.
    pub fn into_vec(self) -> Vec<f64> {
        self.values
    }
}

impl<L> Deref for Field<L> {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.values
    }
}
impl<L> DerefMut for Field<L> {
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }
}

/// Which phase a boundary prescription applies to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// The gas only.
    Gas,
    /// The solid only.
    Solid,
    /// Both phases.
    Both,
}

impl Phase {
    /// Whether the prescription applies to the gas.
    pub fn includes_gas(self) -> bool {
        matches!(self, Phase::Gas | Phase::Both)
    }
    /// Whether the prescription applies to the solid.
    pub fn includes_solid(self) -> bool {
        matches!(self, Phase::Solid | Phase::Both)
    }
}

fn default_inflow_temperature() -> f64 {
    300.0
}

/// What lies beyond one side of the domain.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum BoundaryCondition {
    /// Constant pressure: the ghost state is gas at `pressure` (Pa); gas flowing *in*
    /// carries `temperature` (K, default 300). Gas may leave freely. What the side does
    /// to the solid is set once for all pressure sides by
    /// [`Boundaries::solid_at_pressure_sides`] (decision A14): held (zero normal solid
    /// velocity) by default, or free, when particles crossing the side are removed and
    /// their mass is accounted as outflow.
    Pressure {
        /// Boundary pressure (Pa).
        pressure: f64,
        /// Temperature of inflowing gas (K). Default 300 K.
        #[serde(default = "default_inflow_temperature")]
        temperature: f64,
    },
    /// Adiabatic wall with no penetration: zero normal velocity of both phases, no
    /// heat flux, free slip tangentially.
    Wall,
    /// Adiabatic no-penetration wall that moves tangentially: the tangential velocity
    /// of `phase` on the wall is `velocity` (m/s, in the direction of increasing
    /// coordinate along the side) until time `until` (s; forever if `None`), and zero
    /// afterwards.
    MovingWall {
        /// Tangential velocity (m/s).
        velocity: f64,
        /// Phase(s) whose tangential velocity is prescribed.
        phase: Phase,
        /// Time after which the wall stops (s). Default: never.
        #[serde(default)]
        until: Option<f64>,
        /// Where the wall's velocity is imposed on the gas (decision A9). Default
        /// [`GasWallCondition::Layer`].
        #[serde(default)]
        gas_condition: GasWallCondition,
    },
}

/// Where a moving wall imposes its tangential velocity on the gas (decision A9,
/// docs/model.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GasWallCondition {
    /// The gas of the first cell layer moves with the wall along it (the paper's plate
    /// in a packed bed, where the viscous layer the drag allows is far thinner than a
    /// cell). Default.
    #[default]
    Layer,
    /// The wall velocity is the gas's on the wall face, reached through the gas viscous
    /// stress half a cell away (a resolved viscous layer: pure gas, Stokes' problem).
    Face,
}

impl BoundaryCondition {
    /// Whether the normal velocity through the side is zero (walls).
    pub fn is_wall(&self) -> bool {
        !matches!(self, BoundaryCondition::Pressure { .. })
    }

    /// The prescribed tangential velocity at time `t` (m/s), if this is a moving wall.
    pub fn tangential_velocity_at(&self, t: f64) -> Option<(f64, Phase)> {
        match *self {
            BoundaryCondition::MovingWall {
                velocity,
                phase,
                until,
                ..
            } => {
                let moving = until.is_none_or(|end| t < end);
                Some((if moving { velocity } else { 0.0 }, phase))
            }
            _ => None,
        }
    }
}

/// A layer of cells next to a side in which the momentum and energy coupling between
/// the phases (drag Kgs and heat exchange Ke) is multiplied by `factor`
/// (docs/equations.md §8.2, decision A9).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReducedCoupling {
    /// The side the layer lies against.
    pub side: Side,
    /// Thickness of the layer in cells. Default 1.
    #[serde(default = "default_layers")]
    pub layers: usize,
    /// Multiplier on Kgs and Ke in the layer, in `[0, 1]`.
    pub factor: f64,
}

fn default_layers() -> usize {
    1
}

/// What a constant-pressure side does to the solid (decision A14, docs/model.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolidAtPressureSides {
    /// The solid is held: zero normal solid velocity at the side, free slip
    /// tangentially, no solid flux; the gas still sees the side's pressure. The
    /// domain is a piece of a larger bed whose solid beyond the side stays put.
    #[default]
    Confined,
    /// The solid may leave: a particle crossing the side is removed and its mass,
    /// momentum and enthalpy are counted as solid outflow.
    Free,
}

/// Boundary conditions on the four sides plus any reduced-coupling layers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Boundaries {
    /// Condition at `x = x0`.
    pub left: BoundaryCondition,
    /// Condition at `x = x0 + lx`.
    pub right: BoundaryCondition,
    /// Condition at `y = y0`.
    pub bottom: BoundaryCondition,
    /// Condition at `y = y0 + ly`.
    pub top: BoundaryCondition,
    /// Layers of reduced phase coupling next to sides. Default: none.
    #[serde(default)]
    pub reduced_coupling: Vec<ReducedCoupling>,
    /// What the pressure sides do to the solid (A14). Default: `confined`.
    #[serde(default)]
    pub solid_at_pressure_sides: SolidAtPressureSides,
}

impl Boundaries {
    /// The same condition on all four sides, no reduced coupling.
    pub fn all(bc: BoundaryCondition) -> Self {
        Self {
            left: bc,
            right: bc,
            bottom: bc,
            top: bc,
            reduced_coupling: Vec::new(),
            solid_at_pressure_sides: SolidAtPressureSides::default(),
        }
    }

    /// The same, with the given treatment of the solid at pressure sides.
    pub fn with_solid_at_pressure_sides(mut self, s: SolidAtPressureSides) -> Self {
        self.solid_at_pressure_sides = s;
        self
    }

    /// Whether solid particles leave the domain through `side` (a pressure side with
    /// a free solid).
    pub fn solid_leaves(&self, side: Side) -> bool {
        matches!(self.side(side), BoundaryCondition::Pressure { .. })
            && self.solid_at_pressure_sides == SolidAtPressureSides::Free
    }

    /// Whether the normal solid velocity at `side` is zero (walls, and pressure sides
    /// with a confined solid).
    pub fn solid_held(&self, side: Side) -> bool {
        !self.solid_leaves(side)
    }

    /// The condition on `side`.
    pub fn side(&self, side: Side) -> &BoundaryCondition {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
            Side::Bottom => &self.bottom,
            Side::Top => &self.top,
        }
    }

    /// Per-cell coupling multiplier (1 everywhere except in reduced-coupling layers;
    /// where layers overlap, the factors multiply).
    pub fn coupling_factors(&self, grid: &Grid) -> Field<Cell> {
        let mut f = Field::uniform(grid, 1.0);
        for layer in &self.reduced_coupling {
            for c in grid.cells_next_to(layer.side, layer.layers) {
                f[c] *= layer.factor;
            }
        }
        f
    }

    /// Checks values a case file could get wrong; returns the field name and the
    /// problem.
    pub fn validate(&self) -> Result<(), (String, String)> {
        for side in Side::ALL {
            let name = format!("{side:?}").to_lowercase();
            match *self.side(side) {
                BoundaryCondition::Pressure {
                    pressure,
                    temperature,
                } => {
                    if !(pressure.is_finite() && pressure > 0.0) {
                        return Err((
                            format!("{name}.pressure"),
                            format!("must be > 0 Pa, got {pressure}"),
                        ));
                    }
                    if !(temperature.is_finite() && temperature > 0.0) {
                        return Err((
                            format!("{name}.temperature"),
                            format!("must be > 0 K, got {temperature}"),
                        ));
                    }
                }
                BoundaryCondition::MovingWall {
                    velocity, until, ..
                } => {
                    if !velocity.is_finite() {
                        return Err((
                            format!("{name}.velocity"),
                            format!("must be finite, got {velocity}"),
                        ));
                    }
                    if let Some(u) = until {
                        if !(u.is_finite() && u >= 0.0) {
                            return Err((
                                format!("{name}.until"),
                                format!("must be >= 0 s, got {u}"),
                            ));
                        }
                    }
                }
                BoundaryCondition::Wall => {}
            }
        }
        for (k, layer) in self.reduced_coupling.iter().enumerate() {
            if !(0.0..=1.0).contains(&layer.factor) {
                return Err((
                    format!("reduced_coupling[{k}].factor"),
                    format!("must be in [0, 1], got {}", layer.factor),
                ));
            }
            if layer.layers == 0 {
                return Err((
                    format!("reduced_coupling[{k}].layers"),
                    "must be >= 1".into(),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Grid {
        Grid::new(4, 3, 2.0, 1.5, [1.0, -1.0]).unwrap()
    }

    #[test]
    fn counts_and_spacing() {
        let g = grid();
        assert_eq!(
            (g.n_cells(), g.n_nodes(), g.n_xfaces(), g.n_yfaces()),
            (12, 20, 15, 16)
        );
        assert_eq!((g.dx(), g.dy()), (0.5, 0.5));
        assert_eq!(g.cell_volume(), 0.25);
        assert_eq!(g.extent(), [2.0, 1.5]);
    }

    #[test]
    fn index_maps_round_trip() {
        let g = grid();
        for c in 0..g.n_cells() {
            let (i, j) = g.cell_ij(c);
            assert_eq!(g.cell(i, j), c);
        }
        for n in 0..g.n_nodes() {
            let (i, j) = g.node_ij(n);
            assert_eq!(g.node(i, j), n);
        }
    }

    #[test]
    fn cell_nodes_surround_the_centre() {
        let g = grid();
        for c in 0..g.n_cells() {
            let [xc, yc] = g.cell_center(c);
            let nodes = g.cell_nodes(c);
            let sum = nodes.iter().fold([0.0, 0.0], |a, &n| {
                let p = g.node_position(n);
                [a[0] + p[0], a[1] + p[1]]
            });
            assert!((sum[0] / 4.0 - xc).abs() < 1e-14 && (sum[1] / 4.0 - yc).abs() < 1e-14);
            for n in nodes {
                assert!(g.node_cells(n).contains(&Some(c)));
            }
        }
    }

    #[test]
    fn node_cells_at_corner_and_interior() {
        let g = grid();
        assert_eq!(g.node_cells(g.node(0, 0)), [None, None, None, Some(0)]);
        let n = g.node(1, 1);
        assert_eq!(g.node_cells(n), [Some(0), Some(1), Some(4), Some(5)]);
    }

    #[test]
    fn faces_connect_neighbours() {
        let g = grid();
        let mut seen = 0;
        for (f, l, r) in g.interior_xfaces() {
            assert_eq!(g.xface_cells(f), (Some(l), Some(r)));
            assert_eq!(g.cell_neighbor(l, Side::Right), Some(r));
            seen += 1;
        }
        assert_eq!(seen, 3 * 3);
        let mut seen = 0;
        for (f, b, a) in g.interior_yfaces() {
            assert_eq!(g.yface_cells(f), (Some(b), Some(a)));
            assert_eq!(g.cell_neighbor(a, Side::Bottom), Some(b));
            seen += 1;
        }
        assert_eq!(seen, 4 * 2);
        // Every face is either interior or on exactly one side.
        let boundary_x: usize = [Side::Left, Side::Right]
            .iter()
            .map(|&s| g.boundary_faces(s).count())
            .sum();
        let boundary_y: usize = [Side::Bottom, Side::Top]
            .iter()
            .map(|&s| g.boundary_faces(s).count())
            .sum();
        assert_eq!(boundary_x + 9, g.n_xfaces());
        assert_eq!(boundary_y + 8, g.n_yfaces());
        for side in Side::ALL {
            for bf in g.boundary_faces(side) {
                assert_eq!(g.cell_neighbor(bf.cell, side), None);
                let (a, b) = if side.normal_axis() == 0 {
                    g.xface_cells(bf.face)
                } else {
                    g.yface_cells(bf.face)
                };
                assert!(a.is_none() ^ b.is_none());
                assert_eq!(a.or(b), Some(bf.cell));
            }
        }
    }

    #[test]
    fn face_nodes_lie_on_the_face() {
        let g = grid();
        for f in 0..g.n_xfaces() {
            let [a, b] = g.xface_nodes(f);
            let (pa, pb) = (g.node_position(a), g.node_position(b));
            assert_eq!(pa[0], pb[0]);
            assert!((pb[1] - pa[1] - g.dy()).abs() < 1e-14);
        }
        for f in 0..g.n_yfaces() {
            let [a, b] = g.yface_nodes(f);
            let (pa, pb) = (g.node_position(a), g.node_position(b));
            assert_eq!(pa[1], pb[1]);
            assert!((pb[0] - pa[0] - g.dx()).abs() < 1e-14);
        }
    }

    #[test]
    fn locate_points() {
        let g = grid();
        assert_eq!(g.locate([1.0, -1.0]), Some((0, [0.0, 0.0])));
        assert_eq!(g.locate([3.0, 0.5]).map(|(c, _)| c), Some(g.cell(3, 2)));
        let (c, [xi, eta]) = g.locate([1.6, -0.1]).unwrap();
        assert_eq!(c, g.cell(1, 1));
        assert!((xi - 0.2).abs() < 1e-12 && (eta - 0.8).abs() < 1e-12);
        assert_eq!(g.locate([0.99, 0.0]), None);
        assert_eq!(g.locate([1.5, f64::NAN]), None);
    }

    #[test]
    fn boundary_nodes_and_layers() {
        let g = grid();
        assert_eq!(g.boundary_nodes(Side::Bottom).count(), 5);
        assert!(g
            .boundary_nodes(Side::Top)
            .all(|n| g.node_on_side(n, Side::Top)));
        assert_eq!(
            g.cells_next_to(Side::Bottom, 1).collect::<Vec<_>>(),
            vec![0, 1, 2, 3]
        );
        assert_eq!(g.cells_next_to(Side::Right, 2).count(), 6);
    }

    #[test]
    fn bad_grids_are_errors() {
        assert!(matches!(
            Grid::new(0, 3, 1.0, 1.0, [0.0; 2]),
            Err(GridError::NoCells { .. })
        ));
        assert!(matches!(
            Grid::new(2, 3, -1.0, 1.0, [0.0; 2]),
            Err(GridError::BadLength { .. })
        ));
        assert!(matches!(
            Grid::new(2, 3, 1.0, f64::NAN, [0.0; 2]),
            Err(GridError::BadLength { .. })
        ));
        let g = grid();
        assert!(Field::<Cell>::from_vec(&g, vec![0.0; 11]).is_err());
        assert!(Field::<Node>::from_vec(&g, vec![0.0; 20]).is_ok());
    }

    #[test]
    fn coupling_factors_and_moving_wall() {
        let g = grid();
        let mut b = Boundaries::all(BoundaryCondition::Wall);
        b.bottom = BoundaryCondition::MovingWall {
            velocity: 6.0,
            phase: Phase::Gas,
            until: Some(0.01),
            gas_condition: GasWallCondition::Layer,
        };
        b.reduced_coupling.push(ReducedCoupling {
            side: Side::Bottom,
            layers: 1,
            factor: 0.1,
        });
        let f = b.coupling_factors(&g);
        assert_eq!(f.iter().filter(|&&x| x == 0.1).count(), 4);
        assert_eq!(f.iter().filter(|&&x| x == 1.0).count(), 8);
        assert_eq!(
            b.bottom.tangential_velocity_at(0.0),
            Some((6.0, Phase::Gas))
        );
        assert_eq!(
            b.bottom.tangential_velocity_at(0.02),
            Some((0.0, Phase::Gas))
        );
        assert_eq!(b.left.tangential_velocity_at(0.0), None);
        assert!(b.validate().is_ok());
        b.reduced_coupling[0].factor = 1.5;
        assert_eq!(b.validate().unwrap_err().0, "reduced_coupling[0].factor");
    }
}
