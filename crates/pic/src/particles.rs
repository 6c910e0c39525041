//! The solid material points: struct of arrays, seeding, totals.

use ignis_grid::Grid;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::params::PicError;
use crate::shape::Geometry;

/// Solid material points as a struct of arrays (one `Vec<f64>` per quantity, all of
/// the same length; index `p` is one particle throughout).
///
/// Plane strain, per unit depth. The stress carried is the 2-D deviator of MODEL.md
/// (7) with `nd = 2`: (22) keeps `τxx + τyy = 0` and gives `τzz ≡ 0`, so τzz is not
/// stored (see the crate docs). The strain rate (21) of the last
/// [`crate::Transfer::grid_to_particles`] is kept because the viscous part of the stress
/// (6) in the next force evaluation (24) needs it.
///
/// The order of particles is not stable: the transfers sort them by cell and remove
/// spent and escaped ones. Serde round-trips every `f64` bit-exactly with a format
/// that does (e.g. a binary one, or JSON with round-trip floats).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Particles {
    /// Position x (m).
    pub x: Vec<f64>,
    /// Position y (m).
    pub y: Vec<f64>,
    /// Velocity x (m/s).
    pub vx: Vec<f64>,
    /// Velocity y (m/s).
    pub vy: Vec<f64>,
    /// Mass (kg/m).
    pub mass: Vec<f64>,
    /// Mass at seeding (kg/m): the reference for deleting spent particles.
    pub mass0: Vec<f64>,
    /// Volume (m³/m).
    pub volume: Vec<f64>,
    /// Volume at seeding (m³/m).
    pub volume0: Vec<f64>,
    /// Temperature (K).
    pub temperature: Vec<f64>,
    /// Deviatoric stress τxx (Pa).
    pub tau_xx: Vec<f64>,
    /// Deviatoric stress τxy (Pa).
    pub tau_xy: Vec<f64>,
    /// Deviatoric stress τyy (Pa).
    pub tau_yy: Vec<f64>,
    /// Strain rate ε̇xx of the last update (1/s).
    pub strain_rate_xx: Vec<f64>,
    /// Strain rate ε̇xy of the last update (1/s).
    pub strain_rate_xy: Vec<f64>,
    /// Strain rate ε̇yy of the last update (1/s).
    pub strain_rate_yy: Vec<f64>,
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

/// One particle's values, in the order of the [`Particles`] fields.
pub(crate) type Row = [f64; N_ARRAYS];
pub(crate) const N_ARRAYS: usize = 15;

macro_rules! for_each_array {
    ($s:expr, $f:ident) => {{
        $f(&mut $s.x);
        $f(&mut $s.y);
        $f(&mut $s.vx);
        $f(&mut $s.vy);
        $f(&mut $s.mass);
        $f(&mut $s.mass0);
        $f(&mut $s.volume);
        $f(&mut $s.volume0);
        $f(&mut $s.temperature);
        $f(&mut $s.tau_xx);
        $f(&mut $s.tau_xy);
        $f(&mut $s.tau_yy);
        $f(&mut $s.strain_rate_xx);
        $f(&mut $s.strain_rate_xy);
        $f(&mut $s.strain_rate_yy);
    }};
}

/// Mutable views of one chunk of every particle array.
pub(crate) struct ChunkMut<'a> {
    pub x: &'a mut [f64],
    pub y: &'a mut [f64],
    pub vx: &'a mut [f64],
    pub vy: &'a mut [f64],
    pub mass: &'a mut [f64],
    pub mass0: &'a mut [f64],
    pub volume: &'a mut [f64],
    pub temperature: &'a mut [f64],
    pub tau_xx: &'a mut [f64],
    pub tau_xy: &'a mut [f64],
    pub tau_yy: &'a mut [f64],
    pub exx: &'a mut [f64],
    pub exy: &'a mut [f64],
    pub eyy: &'a mut [f64],
}

impl Particles {
    /// No particles, with room for `n` without reallocation.
    pub fn with_capacity(n: usize) -> Self {
        let mut p = Self::default();
        let reserve = |v: &mut Vec<f64>| v.reserve(n);
        for_each_array!(p, reserve);
        p
    }

    /// Number of particles.
    #[inline]
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Appends one particle at rest-stress (τ = 0, ε̇ = 0) with `mass0 = mass`,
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

    pub(crate) fn push_row(&mut self, r: Row) {
        let mut k = 0;
        let mut push = |v: &mut Vec<f64>| {
            v.push(r[k]);
            k += 1;
        };
        for_each_array!(self, push);
    }

    pub(crate) fn row(&self, p: usize) -> Row {
        [
            self.x[p],
            self.y[p],
            self.vx[p],
            self.vy[p],
            self.mass[p],
            self.mass0[p],
            self.volume[p],
            self.volume0[p],
            self.temperature[p],
            self.tau_xx[p],
            self.tau_xy[p],
            self.tau_yy[p],
            self.strain_rate_xx[p],
            self.strain_rate_xy[p],
            self.strain_rate_yy[p],
        ]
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
        let mut out = Self::default();
        for c in 0..grid.n_cells() {
            let Some(s) = state(c) else { continue };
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

    /// Checks that all arrays have the same length (e.g. after deserialising).
    ///
    /// # Errors
    /// [`PicError::InconsistentArrays`] naming the first array that differs from `x`.
    pub fn validate(&self) -> Result<(), PicError> {
        let n = self.x.len();
        let arrays: [(&'static str, usize); N_ARRAYS] = [
            ("x", self.x.len()),
            ("y", self.y.len()),
            ("vx", self.vx.len()),
            ("vy", self.vy.len()),
            ("mass", self.mass.len()),
            ("mass0", self.mass0.len()),
            ("volume", self.volume.len()),
            ("volume0", self.volume0.len()),
            ("temperature", self.temperature.len()),
            ("tau_xx", self.tau_xx.len()),
            ("tau_xy", self.tau_xy.len()),
            ("tau_yy", self.tau_yy.len()),
            ("strain_rate_xx", self.strain_rate_xx.len()),
            ("strain_rate_xy", self.strain_rate_xy.len()),
            ("strain_rate_yy", self.strain_rate_yy.len()),
        ];
        for (array, got) in arrays {
            if got != n {
                return Err(PicError::InconsistentArrays {
                    array,
                    got,
                    expected: n,
                });
            }
        }
        Ok(())
    }

    /// Sums of mass, momentum, m·T, kinetic energy and volume, in particle order
    /// (sequential: deterministic).
    pub fn totals(&self) -> Totals {
        let mut t = Totals::default();
        for p in 0..self.len() {
            let m = self.mass[p];
            t.mass += m;
            t.momentum[0] += m * self.vx[p];
            t.momentum[1] += m * self.vy[p];
            t.mass_temperature += m * self.temperature[p];
            t.kinetic_energy += 0.5 * m * (self.vx[p] * self.vx[p] + self.vy[p] * self.vy[p]);
            t.volume += self.volume[p];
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
        let (x, y, m) = (&self.x, &self.y, &self.mass);
        self.volume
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
        let (x, y) = (&self.x, &self.y);
        self.temperature
            .par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(p, t)| *t += delta[g.cell_of(x[p], y[p])]);
    }

    /// Keeps particles with `keep(p)`, in order; the others are passed to `gone(p)`
    /// first. Sequential (removal is rare); no allocation.
    pub(crate) fn retain(
        &mut self,
        mut keep: impl FnMut(&Self, usize) -> bool,
        mut gone: impl FnMut(&Self, usize),
    ) {
        let n = self.len();
        let mut w = 0;
        for r in 0..n {
            if keep(self, r) {
                if w != r {
                    let row = self.row(r);
                    self.set_row(w, row);
                }
                w += 1;
            } else {
                gone(self, r);
            }
        }
        let truncate = |v: &mut Vec<f64>| v.truncate(w);
        for_each_array!(self, truncate);
    }

    fn set_row(&mut self, p: usize, r: Row) {
        let mut k = 0;
        let mut set = |v: &mut Vec<f64>| {
            v[p] = r[k];
            k += 1;
        };
        for_each_array!(self, set);
    }

    /// Applies `f` to every array in turn (for permutations).
    pub(crate) fn for_each_array_mut(&mut self, mut f: impl FnMut(&mut Vec<f64>)) {
        for_each_array!(self, f);
    }

    /// Parallel iterator over chunks of `size` particles, all arrays at once.
    pub(crate) fn par_chunks_mut(
        &mut self,
        size: usize,
    ) -> impl IndexedParallelIterator<Item = ChunkMut<'_>> {
        (
            (
                self.x.par_chunks_mut(size),
                self.y.par_chunks_mut(size),
                self.vx.par_chunks_mut(size),
                self.vy.par_chunks_mut(size),
                self.mass.par_chunks_mut(size),
                self.mass0.par_chunks_mut(size),
                self.volume.par_chunks_mut(size),
            ),
            (
                self.temperature.par_chunks_mut(size),
                self.tau_xx.par_chunks_mut(size),
                self.tau_xy.par_chunks_mut(size),
                self.tau_yy.par_chunks_mut(size),
                self.strain_rate_xx.par_chunks_mut(size),
                self.strain_rate_xy.par_chunks_mut(size),
                self.strain_rate_yy.par_chunks_mut(size),
            ),
        )
            .into_par_iter()
            .map(
                |(
                    (x, y, vx, vy, mass, mass0, volume),
                    (temperature, tau_xx, tau_xy, tau_yy, exx, exy, eyy),
                )| ChunkMut {
                    x,
                    y,
                    vx,
                    vy,
                    mass,
                    mass0,
                    volume,
                    temperature,
                    tau_xx,
                    tau_xy,
                    tau_yy,
                    exx,
                    exy,
                    eyy,
                },
            )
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
        let cells: Vec<usize> = (0..p.len()).map(|k| g.cell_of(p.x[k], p.y[k])).collect();
        assert!(cells.windows(2).all(|w| w[0] <= w[1]));
        assert!(p.validate().is_ok());
        assert!(Particles::seed(&grid, 0, |_| Some(seed)).is_err());
        let bad = CellSeed {
            solid_fraction: 1.5,
            ..seed
        };
        assert!(Particles::seed(&grid, 2, |_| Some(bad)).is_err());
    }

    #[test]
    fn retain_keeps_order_and_reports_the_rest() {
        let mut p = Particles::default();
        for k in 0..5 {
            p.push([k as f64, 0.0], [0.0; 2], 1.0 + k as f64, 1.0, 300.0);
        }
        let mut gone = Vec::new();
        p.retain(
            |s, k| s.mass[k] != 2.0 && s.mass[k] != 4.0,
            |s, k| gone.push(s.mass[k]),
        );
        assert_eq!(p.mass, vec![1.0, 3.0, 5.0]);
        assert_eq!(p.x, vec![0.0, 2.0, 4.0]);
        assert_eq!(gone, vec![2.0, 4.0]);
        assert!(p.validate().is_ok());
        p.tau_xy.push(0.0);
        assert!(matches!(
            p.validate(),
            Err(PicError::InconsistentArrays {
                array: "tau_xy",
                ..
            })
        ));
    }
}
