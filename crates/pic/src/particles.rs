//! The solid material points: struct of arrays, seeding, totals.

use ignis_grid::Grid;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::params::PicError;
use crate::shape::Geometry;

/// Names of the particle arrays, in storage order.
pub const COLUMN_NAMES: [&str; N_COLUMNS] = [
    "x",
    "y",
    "vx",
    "vy",
    "mass",
    "mass0",
    "volume",
    "volume0",
    "temperature",
    "tau_xx",
    "tau_xy",
    "tau_yy",
    "strain_rate_xx",
    "strain_rate_xy",
    "strain_rate_yy",
];

/// Number of particle arrays.
pub const N_COLUMNS: usize = 15;

/// Solid material points as a struct of arrays: one contiguous array per quantity, all
/// of length [`Particles::len`]; index `p` is one particle throughout.
///
/// | array | unit | meaning |
/// |---|---|---|
/// | `x`, `y` | m | position |
/// | `vx`, `vy` | m/s | velocity |
/// | `mass` | kg/m | mass |
/// | `mass0` | kg/m | mass at seeding (reference for deleting spent particles) |
/// | `volume`, `volume0` | m³/m | volume, and at seeding |
/// | `temperature` | K | temperature |
/// | `tau_xx`, `tau_xy`, `tau_yy` | Pa | deviatoric elastic stress τ of (7), (22) |
/// | `strain_rate_xx`, `_xy`, `_yy` | 1/s | strain rate (21) of the last update |
///
/// Plane strain, per unit depth. The stress carried is the 2-D deviator of the paper's
/// (7) with `nd = 2`: (22) keeps `τxx + τyy = 0` and gives `τzz ≡ 0`, so τzz is not
/// stored (see the crate docs). The strain rate is kept because the viscous part of the
/// stress (6) in the next force evaluation (24) needs it.
///
/// Storage: the arrays are columns of one allocation, `column c = data[c·stride ..]`,
/// with a stride padded so that the columns start at different offsets modulo 4 KiB.
/// (Fifteen separately allocated large arrays all start page-aligned, so element `p` of
/// every array falls into the same L1/L2 cache set: a kernel touching ~20 of them at
/// once thrashes the 8-way caches; measured 10× slower on a streaming kernel, see
/// docs/performance.md.) Read one array with [`Particles::x`] etc., several at once
/// with [`Particles::columns`] / [`Particles::columns_mut`].
///
/// The order of particles is not stable: the transfers sort them by cell and remove
/// spent and escaped ones. Serde writes the named arrays (`x: [..], y: [..], ...`);
/// every `f64` round-trips bit-exactly with a format that does (binary, or JSON/RON
/// with round-trip float printing).
#[derive(Clone, Default)]
pub struct Particles {
    len: usize,
    stride: usize,
    data: Vec<f64>,
}

impl std::fmt::Debug for Particles {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The arrays can hold millions of values: show the size only.
        f.debug_struct("Particles")
            .field("len", &self.len)
            .field("capacity", &self.stride)
            .finish_non_exhaustive()
    }
}

impl PartialEq for Particles {
    fn eq(&self, other: &Self) -> bool {
        self.len == other.len && (0..N_COLUMNS).all(|c| self.column(c) == other.column(c))
    }
}

macro_rules! columns_struct {
    ($(#[$doc:meta])* $name:ident, $($ref:tt)+) => {
        $(#[$doc])*
        #[derive(Debug)]
        #[allow(missing_docs)]
        pub struct $name<'a> {
            pub x: $($ref)+ [f64],
            pub y: $($ref)+ [f64],
            pub vx: $($ref)+ [f64],
            pub vy: $($ref)+ [f64],
            pub mass: $($ref)+ [f64],
            pub mass0: $($ref)+ [f64],
            pub volume: $($ref)+ [f64],
            pub volume0: $($ref)+ [f64],
            pub temperature: $($ref)+ [f64],
            pub tau_xx: $($ref)+ [f64],
            pub tau_xy: $($ref)+ [f64],
            pub tau_yy: $($ref)+ [f64],
            pub strain_rate_xx: $($ref)+ [f64],
            pub strain_rate_xy: $($ref)+ [f64],
            pub strain_rate_yy: $($ref)+ [f64],
        }
    };
}
columns_struct!(
    /// Every particle array, borrowed (fields as in the table of [`Particles`]).
    Columns, &'a
);
columns_struct!(
    /// Every particle array, mutably borrowed (fields as in the table of [`Particles`]).
    ColumnsMut, &'a mut
);

impl ColumnsMut<'_> {
    /// The particles `r` of every array (a reborrow).
    ///
    /// # Panics
    /// If `r` reaches past the end.
    pub fn range(&mut self, r: std::ops::Range<usize>) -> ColumnsMut<'_> {
        ColumnsMut {
            x: &mut self.x[r.clone()],
            y: &mut self.y[r.clone()],
            vx: &mut self.vx[r.clone()],
            vy: &mut self.vy[r.clone()],
            mass: &mut self.mass[r.clone()],
            mass0: &mut self.mass0[r.clone()],
            volume: &mut self.volume[r.clone()],
            volume0: &mut self.volume0[r.clone()],
            temperature: &mut self.temperature[r.clone()],
            tau_xx: &mut self.tau_xx[r.clone()],
            tau_xy: &mut self.tau_xy[r.clone()],
            tau_yy: &mut self.tau_yy[r.clone()],
            strain_rate_xx: &mut self.strain_rate_xx[r.clone()],
            strain_rate_xy: &mut self.strain_rate_xy[r.clone()],
            strain_rate_yy: &mut self.strain_rate_yy[r],
        }
    }
}

macro_rules! accessors {
    ($($idx:literal $get:ident $get_mut:ident),+ $(,)?) => {
        impl Particles {
            $(
                #[doc = concat!("The `", stringify!($get), "` array (see the table of [`Particles`]).")]
                #[inline]
                pub fn $get(&self) -> &[f64] {
                    self.column($idx)
                }
                #[doc = concat!("The `", stringify!($get), "` array, mutable.")]
                #[inline]
                pub fn $get_mut(&mut self) -> &mut [f64] {
                    self.column_mut($idx)
                }
            )+
        }
    };
}
accessors!(
    0 x x_mut,
    1 y y_mut,
    2 vx vx_mut,
    3 vy vy_mut,
    4 mass mass_mut,
    5 mass0 mass0_mut,
    6 volume volume_mut,
    7 volume0 volume0_mut,
    8 temperature temperature_mut,
    9 tau_xx tau_xx_mut,
    10 tau_xy tau_xy_mut,
    11 tau_yy tau_yy_mut,
    12 strain_rate_xx strain_rate_xx_mut,
    13 strain_rate_xy strain_rate_xy_mut,
    14 strain_rate_yy strain_rate_yy_mut,
);

/// Column stride for `cap` particles: a multiple of 512 elements plus 40 (320 B), so
/// that column `c` starts at `c · 320 B` modulo 4 KiB (and spreads over L2 sets too).
fn stride_for(cap: usize) -> usize {
    if cap == 0 {
        0
    } else {
        cap.div_ceil(512) * 512 + 40
    }
}

/// The state to seed a cell with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellSeed {
    /// Solid density ρs (kg/m³).
    pub density: f64,
    /// Solid volume fraction θs of the cell, in `(0, 1]`.
    pub solid_fraction: f64,
    /// Temperature (K).
    pub temperature: f64,
    /// Velocity (m/s).
    pub velocity: [f64; 2],
}

/// Sums over all particles (for conservation checks and diagnostics).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Totals {
    /// Σ m (kg/m).
    pub mass: f64,
    /// Σ m u (kg/s per m).
    pub momentum: [f64; 2],
    /// Σ m T (kg K/m).
    pub mass_temperature: f64,
    /// Σ ½ m |u|² (J/m).
    pub kinetic_energy: f64,
    /// Σ V (m³/m).
    pub volume: f64,
}

/// One particle's values, in column order.
pub(crate) type Row = [f64; N_COLUMNS];

impl Particles {
    /// No particles, with room for `n` without reallocation.
    pub fn with_capacity(n: usize) -> Self {
        let stride = stride_for(n);
        Self {
            len: 0,
            stride,
            data: vec![0.0; N_COLUMNS * stride],
        }
    }

    /// Number of particles.
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no particles.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Particles that fit without reallocation.
    pub fn capacity(&self) -> usize {
        self.stride
    }

    /// Array `c` (in the order of [`COLUMN_NAMES`]).
    #[inline]
    pub fn column(&self, c: usize) -> &[f64] {
        &self.data[c * self.stride..c * self.stride + self.len]
    }

    /// Array `c`, mutable.
    #[inline]
    pub fn column_mut(&mut self, c: usize) -> &mut [f64] {
        let s = self.stride;
        &mut self.data[c * s..c * s + self.len]
    }

    /// All arrays, borrowed.
    pub fn columns(&self) -> Columns<'_> {
        let c = |k| self.column(k);
        Columns {
            x: c(0),
            y: c(1),
            vx: c(2),
            vy: c(3),
            mass: c(4),
            mass0: c(5),
            volume: c(6),
            volume0: c(7),
            temperature: c(8),
            tau_xx: c(9),
            tau_xy: c(10),
            tau_yy: c(11),
            strain_rate_xx: c(12),
            strain_rate_xy: c(13),
            strain_rate_yy: c(14),
        }
    }

    /// All arrays, mutably borrowed at once.
    pub fn columns_mut(&mut self) -> ColumnsMut<'_> {
        let [x, y, vx, vy, mass, mass0, volume, volume0, temperature, tau_xx, tau_xy, tau_yy, strain_rate_xx, strain_rate_xy, strain_rate_yy] =
            self.split_columns();
        ColumnsMut {
            x,
            y,
            vx,
            vy,
            mass,
            mass0,
            volume,
            volume0,
            temperature,
            tau_xx,
            tau_xy,
            tau_yy,
            strain_rate_xx,
            strain_rate_xy,
            strain_rate_yy,
        }
    }

    fn split_columns(&mut self) -> [&mut [f64]; N_COLUMNS] {
        let (len, stride) = (self.len, self.stride);
        let mut rest: &mut [f64] = &mut self.data;
        std::array::from_fn(|_| {
            let taken = std::mem::take(&mut rest);
            let (col, tail) = taken.split_at_mut(stride.min(taken.len()));
            rest = tail;
            &mut col[..len]
        })
    }

    /// Appends one particle at zero stress and strain rate, with `mass0 = mass`,
    /// `volume0 = volume`.
    pub fn push(&mut self, pos: [f64; 2], vel: [f64; 2], mass: f64, volume: f64, temperature: f64) {
        self.push_row([
            pos[0],
            pos[1],
            vel[0],
            vel[1],
            mass,
            mass,
            volume,
            volume,
            temperature,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ]);
    }

    /// Ensures room for `additional` more particles (re-lays out the columns if needed).
    pub fn reserve(&mut self, additional: usize) {
        let need = self.len + additional;
        if need <= self.stride {
            return;
        }
        let stride = stride_for(need.max(2 * self.stride));
        let mut data = vec![0.0; N_COLUMNS * stride];
        for c in 0..N_COLUMNS {
            data[c * stride..c * stride + self.len].copy_from_slice(self.column(c));
        }
        self.data = data;
        self.stride = stride;
    }

    pub(crate) fn push_row(&mut self, r: Row) {
        self.reserve(1);
        let (p, s) = (self.len, self.stride);
        for (c, v) in r.into_iter().enumerate() {
            self.data[c * s + p] = v;
        }
        self.len += 1;
    }

    #[cfg(test)]
    pub(crate) fn row(&self, p: usize) -> Row {
        assert!(p < self.len);
        std::array::from_fn(|c| self.data[c * self.stride + p])
    }

    /// Seeds `per_dir × per_dir` particles in every cell for which `state(cell)` gives a
    /// [`CellSeed`], at the centres of an even `per_dir × per_dir` subdivision of the
    /// cell. Each particle gets mass `ρs θs V_cell / per_dir²` and volume `mass / ρs`.
    /// Cells are visited in storage order, so the particles come out sorted by cell.
    ///
    /// # Errors
    /// [`PicError::BadParameter`] if `per_dir == 0` or a seed has a non-finite or
    /// non-positive density or temperature, or a solid fraction outside `(0, 1]`.
    pub fn seed(
        grid: &Grid,
        per_dir: usize,
        mut state: impl FnMut(usize) -> Option<CellSeed>,
    ) -> Result<Self, PicError> {
        if per_dir == 0 {
            return Err(PicError::BadParameter {
                field: "per_dir",
                problem: "must be >= 1",
                value: 0.0,
            });
        }
        let n2 = (per_dir * per_dir) as f64;
        let seeds: Vec<Option<CellSeed>> = (0..grid.n_cells()).map(&mut state).collect();
        let count = seeds.iter().filter(|s| s.is_some()).count() * per_dir * per_dir;
        let mut out = Self::with_capacity(count);
        for (c, s) in seeds.into_iter().enumerate() {
            let Some(s) = s else { continue };
            s.validate()?;
            let (i, j) = grid.cell_ij(c);
            let mass = s.density * s.solid_fraction * grid.cell_volume() / n2;
            let volume = mass / s.density;
            let [x0, y0] = grid.origin();
            for b in 0..per_dir {
                for a in 0..per_dir {
                    let x = x0 + (i as f64 + (a as f64 + 0.5) / per_dir as f64) * grid.dx();
                    let y = y0 + (j as f64 + (b as f64 + 0.5) / per_dir as f64) * grid.dy();
                    out.push([x, y], s.velocity, mass, volume, s.temperature);
                }
            }
        }
        Ok(out)
    }

    /// [`Particles::seed`] with the same `seed` in every cell whose centre lies in the
    /// rectangle `[lo, hi]` (m).
    ///
    /// # Errors
    /// As [`Particles::seed`].
    pub fn seed_rect(
        grid: &Grid,
        per_dir: usize,
        lo: [f64; 2],
        hi: [f64; 2],
        seed: CellSeed,
    ) -> Result<Self, PicError> {
        Self::seed(grid, per_dir, |c| {
            let [x, y] = grid.cell_center(c);
            (x >= lo[0] && x <= hi[0] && y >= lo[1] && y <= hi[1]).then_some(seed)
        })
    }

    /// Sums of mass, momentum, m·T, kinetic energy and volume, in particle order
    /// (sequential: deterministic).
    pub fn totals(&self) -> Totals {
        let p = self.columns();
        let mut t = Totals::default();
        for k in 0..self.len {
            let m = p.mass[k];
            t.mass += m;
            t.momentum[0] += m * p.vx[k];
            t.momentum[1] += m * p.vy[k];
            t.mass_temperature += m * p.temperature[k];
            t.kinetic_energy += 0.5 * m * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]);
            t.volume += p.volume[k];
        }
        t
    }

    /// Sets each particle's volume to `mass / ρs` of the cell holding it
    /// (`density` is a per-cell field, kg/m³; e.g. the solid EOS (11) at the cell's
    /// pressure and solid temperature).
    ///
    /// # Panics
    /// If `density` does not have one value per cell.
    pub fn set_volume_from_cell_density(&mut self, grid: &Grid, density: &[f64]) {
        assert_eq!(
            density.len(),
            grid.n_cells(),
            "density must be a cell field"
        );
        let g = Geometry::new(grid);
        let c = self.columns_mut();
        let (x, y, m) = (&*c.x, &*c.y, &*c.mass);
        c.volume
            .par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(p, v)| *v = m[p] / density[g.cell_of(x[p], y[p])]);
    }

    /// Adds a per-cell temperature increment to every particle, nearest cell:
    /// `T_p += ΔT[cell(p)]` (for a solver that updates temperatures on cells).
    ///
    /// # Panics
    /// If `delta` does not have one value per cell.
    pub fn add_cell_temperature_increment(&mut self, grid: &Grid, delta: &[f64]) {
        assert_eq!(delta.len(), grid.n_cells(), "delta must be a cell field");
        let g = Geometry::new(grid);
        let c = self.columns_mut();
        let (x, y) = (&*c.x, &*c.y);
        c.temperature
            .par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(p, t)| *t += delta[g.cell_of(x[p], y[p])]);
    }

    /// Keeps the particles with `keep[p]`, in order. Column by column; no allocation.
    ///
    /// # Panics
    /// If `keep.len() != self.len()`.
    pub(crate) fn retain_mask(&mut self, keep: &[bool]) {
        assert_eq!(keep.len(), self.len);
        let mut kept = 0;
        for col in self.split_columns() {
            let mut w = 0;
            for r in 0..col.len() {
                if keep[r] {
                    col[w] = col[r];
                    w += 1;
                }
            }
            kept = w;
        }
        self.len = kept;
    }

    /// Parallel iterator over chunks of `size` particles, all arrays at once.
    pub(crate) fn par_chunks_mut(
        &mut self,
        size: usize,
    ) -> impl IndexedParallelIterator<Item = ColumnsMut<'_>> {
        let [x, y, vx, vy, mass, mass0, volume, volume0, temperature, tau_xx, tau_xy, tau_yy, sxx, sxy, syy] =
            self.split_columns();
        (
            (
                x.par_chunks_mut(size),
                y.par_chunks_mut(size),
                vx.par_chunks_mut(size),
                vy.par_chunks_mut(size),
                mass.par_chunks_mut(size),
                mass0.par_chunks_mut(size),
                volume.par_chunks_mut(size),
                volume0.par_chunks_mut(size),
            ),
            (
                temperature.par_chunks_mut(size),
                tau_xx.par_chunks_mut(size),
                tau_xy.par_chunks_mut(size),
                tau_yy.par_chunks_mut(size),
                sxx.par_chunks_mut(size),
                sxy.par_chunks_mut(size),
                syy.par_chunks_mut(size),
            ),
        )
            .into_par_iter()
            .map(
                |(
                    (x, y, vx, vy, mass, mass0, volume, volume0),
                    (
                        temperature,
                        tau_xx,
                        tau_xy,
                        tau_yy,
                        strain_rate_xx,
                        strain_rate_xy,
                        strain_rate_yy,
                    ),
                )| ColumnsMut {
                    x,
                    y,
                    vx,
                    vy,
                    mass,
                    mass0,
                    volume,
                    volume0,
                    temperature,
                    tau_xx,
                    tau_xy,
                    tau_yy,
                    strain_rate_xx,
                    strain_rate_xy,
                    strain_rate_yy,
                },
            )
    }
}

/// The serialised form: named arrays.
#[derive(Serialize)]
struct ParticlesRef<'a> {
    x: &'a [f64],
    y: &'a [f64],
    vx: &'a [f64],
    vy: &'a [f64],
    mass: &'a [f64],
    mass0: &'a [f64],
    volume: &'a [f64],
    volume0: &'a [f64],
    temperature: &'a [f64],
    tau_xx: &'a [f64],
    tau_xy: &'a [f64],
    tau_yy: &'a [f64],
    strain_rate_xx: &'a [f64],
    strain_rate_xy: &'a [f64],
    strain_rate_yy: &'a [f64],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParticlesOwned {
    x: Vec<f64>,
    y: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
    mass: Vec<f64>,
    mass0: Vec<f64>,
    volume: Vec<f64>,
    volume0: Vec<f64>,
    temperature: Vec<f64>,
    tau_xx: Vec<f64>,
    tau_xy: Vec<f64>,
    tau_yy: Vec<f64>,
    strain_rate_xx: Vec<f64>,
    strain_rate_xy: Vec<f64>,
    strain_rate_yy: Vec<f64>,
}

impl Serialize for Particles {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let c = self.columns();
        ParticlesRef {
            x: c.x,
            y: c.y,
            vx: c.vx,
            vy: c.vy,
            mass: c.mass,
            mass0: c.mass0,
            volume: c.volume,
            volume0: c.volume0,
            temperature: c.temperature,
            tau_xx: c.tau_xx,
            tau_xy: c.tau_xy,
            tau_yy: c.tau_yy,
            strain_rate_xx: c.strain_rate_xx,
            strain_rate_xy: c.strain_rate_xy,
            strain_rate_yy: c.strain_rate_yy,
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for Particles {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let o = ParticlesOwned::deserialize(d)?;
        let cols = [
            o.x,
            o.y,
            o.vx,
            o.vy,
            o.mass,
            o.mass0,
            o.volume,
            o.volume0,
            o.temperature,
            o.tau_xx,
            o.tau_xy,
            o.tau_yy,
            o.strain_rate_xx,
            o.strain_rate_xy,
            o.strain_rate_yy,
        ];
        Particles::from_columns(cols).map_err(serde::de::Error::custom)
    }
}

impl Particles {
    /// Builds particles from the 15 arrays in the order of [`COLUMN_NAMES`].
    ///
    /// # Errors
    /// [`PicError::InconsistentArrays`] if the arrays differ in length.
    pub fn from_columns(cols: [Vec<f64>; N_COLUMNS]) -> Result<Self, PicError> {
        let n = cols[0].len();
        for (c, col) in cols.iter().enumerate() {
            if col.len() != n {
                return Err(PicError::InconsistentArrays {
                    array: COLUMN_NAMES[c],
                    got: col.len(),
                    expected: n,
                });
            }
        }
        let mut p = Self::with_capacity(n);
        p.len = n;
        for (c, col) in cols.iter().enumerate() {
            p.column_mut(c).copy_from_slice(col);
        }
        Ok(p)
    }
}

impl CellSeed {
    fn validate(&self) -> Result<(), PicError> {
        let bad = |field, problem, value| PicError::BadParameter {
            field,
            problem,
            value,
        };
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(bad("density", "must be finite and > 0 kg/m3", self.density));
        }
        if !(self.solid_fraction > 0.0 && self.solid_fraction <= 1.0) {
            return Err(bad(
                "solid_fraction",
                "must be in (0, 1]",
                self.solid_fraction,
            ));
        }
        if !(self.temperature.is_finite() && self.temperature > 0.0) {
            return Err(bad(
                "temperature",
                "must be finite and > 0 K",
                self.temperature,
            ));
        }
        for v in self.velocity {
            if !v.is_finite() {
                return Err(bad("velocity", "must be finite", v));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeding_puts_the_cell_mass_on_n_squared_particles() {
        let grid = Grid::new(4, 3, 2.0, 1.5, [0.0, 0.0]).unwrap();
        let seed = CellSeed {
            density: 1800.0,
            solid_fraction: 0.98,
            temperature: 300.0,
            velocity: [1.0, -2.0],
        };
        let p = Particles::seed_rect(&grid, 3, [0.0, 0.0], [1.0, 1.5], seed).unwrap();
        // Cells with centres x in {0.25, 0.75}: 2 columns × 3 rows, 9 particles each.
        assert_eq!(p.len(), 6 * 9);
        let t = p.totals();
        let exact = 1800.0 * 0.98 * 6.0 * grid.cell_volume();
        assert!((t.mass - exact).abs() < 1e-12 * exact);
        assert!((t.volume - 0.98 * 6.0 * grid.cell_volume()).abs() < 1e-12);
        assert!((t.momentum[1] + 2.0 * exact).abs() < 1e-9);
        // Every particle lies strictly inside its cell, sorted by cell.
        let g = Geometry::new(&grid);
        let cells: Vec<usize> = (0..p.len())
            .map(|k| g.cell_of(p.x()[k], p.y()[k]))
            .collect();
        assert!(cells.windows(2).all(|w| w[0] <= w[1]));
        assert!(Particles::seed(&grid, 0, |_| Some(seed)).is_err());
        let bad = CellSeed {
            solid_fraction: 1.5,
            ..seed
        };
        assert!(Particles::seed(&grid, 2, |_| Some(bad)).is_err());
    }

    #[test]
    fn retain_push_and_serde_round_trip() {
        let mut p = Particles::default();
        for k in 0..700 {
            p.push(
                [k as f64, 0.5],
                [0.1, -0.2],
                1.0 + k as f64,
                1.0,
                300.0 + k as f64,
            );
        }
        assert_eq!(p.len(), 700);
        assert_eq!(p.temperature()[699], 999.0);
        assert_eq!(p.mass0()[3], 4.0);
        let keep: Vec<bool> = (0..700).map(|k| k % 3 != 1).collect();
        p.retain_mask(&keep);
        assert_eq!(p.len(), 467);
        assert_eq!(&p.mass()[..3], &[1.0, 3.0, 4.0]);
        assert_eq!(&p.x()[..3], &[0.0, 2.0, 3.0]);
        assert_eq!(p.row(2), {
            let mut r = [0.0; N_COLUMNS];
            r[..9].copy_from_slice(&[3.0, 0.5, 0.1, -0.2, 4.0, 4.0, 1.0, 1.0, 303.0]);
            r
        });
        p.tau_xy_mut()[5] = std::f64::consts::PI * 1e-7;
        let json = serde_json::to_string(&p).unwrap();
        let back: Particles = serde_json::from_str(&json).unwrap();
        assert_eq!(back, p);
        assert!((0..N_COLUMNS).all(|c| back
            .column(c)
            .iter()
            .zip(p.column(c))
            .all(|(a, b)| a.to_bits() == b.to_bits())));
        let bad = json.replacen("\"vy\":[-0.2,", "\"vy\":[", 1);
        assert_ne!(bad, json);
        let err = serde_json::from_str::<Particles>(&bad)
            .unwrap_err()
            .to_string();
        assert!(err.contains("vy"), "{err}");
    }
}
