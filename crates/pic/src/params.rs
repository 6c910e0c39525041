//! Parameters of the solid model on the particles and of the transfers.

use serde::{Deserialize, Serialize};

/// Errors of this crate (data a caller or a case file can get wrong).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PicError {
    /// A parameter was outside its valid range.
    #[error("{field} {problem}, got {value}")]
    BadParameter {
        /// Field name, as in the case file.
        field: &'static str,
        /// What would be valid.
        problem: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Particle arrays of a (deserialised) [`crate::Particles`] differ in length.
    #[error("particle array `{array}` has {got} values, `x` has {expected}")]
    InconsistentArrays {
        /// The array that is off.
        array: &'static str,
        /// Its length.
        got: usize,
        /// The length of `x`.
        expected: usize,
    },
}

fn check(field: &'static str, value: f64, ok: bool, problem: &'static str) -> Result<(), PicError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(PicError::BadParameter {
            field,
            problem,
            value,
        })
    }
}

/// The solid's constitutive parameters on the particles: the paper's (6), (7), (22), (23).
///
/// Defaults are PBX 9501 (docs/equations.md §7; `yield_stress` is decision A5, the same value as
/// `ignis_laws::PBX9501`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolidParams {
    /// Shear modulus `G` of (7), (22), Pa. Default 3.5202e9 (`Es/(2(1+ν))`).
    pub shear_modulus: f64,
    /// Yield stress `Y` of the von Mises cap (23), compared with `|τ| = √(τ:τ)`, Pa.
    /// Default 40e6 (decision A5).
    pub yield_stress: f64,
    /// Bulk viscosity `μ2` of (6), Pa s. Default 500.
    pub bulk_viscosity: f64,
    /// Shear viscosity `μ` of (6), Pa s. Default 500.
    pub shear_viscosity: f64,
}

impl Default for SolidParams {
    fn default() -> Self {
        Self {
            shear_modulus: 9.575e9 / (2.0 * 1.36),
            yield_stress: 40e6,
            bulk_viscosity: 500.0,
            shear_viscosity: 500.0,
        }
    }
}

impl SolidParams {
    /// The solid parameters of a laws [`ignis_laws::Material`].
    pub fn from_material(m: &ignis_laws::Material) -> Self {
        Self {
            shear_modulus: m.shear_modulus(),
            yield_stress: m.yield_stress,
            bulk_viscosity: m.bulk_viscosity,
            shear_viscosity: m.shear_viscosity,
        }
    }

    /// Checks the ranges: `G > 0`, `Y > 0` (may be `+∞`: no cap), `μ2, μ ≥ 0`.
    ///
    /// # Errors
    /// [`PicError::BadParameter`] naming the first offending field.
    pub fn validate(&self) -> Result<(), PicError> {
        check(
            "shear_modulus",
            self.shear_modulus,
            self.shear_modulus > 0.0,
            "must be finite and > 0 Pa",
        )?;
        // NaN fails too; +inf (no cap) passes.
        if self.yield_stress.is_nan() || self.yield_stress <= 0.0 {
            return Err(PicError::BadParameter {
                field: "yield_stress",
                problem: "must be > 0 Pa (inf for no cap)",
                value: self.yield_stress,
            });
        }
        check(
            "bulk_viscosity",
            self.bulk_viscosity,
            self.bulk_viscosity >= 0.0,
            "must be finite and >= 0 Pa s",
        )?;
        check(
            "shear_viscosity",
            self.shear_viscosity,
            self.shear_viscosity >= 0.0,
            "must be finite and >= 0 Pa s",
        )
    }
}

/// Numerical parameters of the particle–grid transfers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TransferParams {
    /// PIC blend factor `α ∈ [0, 1]` of the grid-to-particle update:
    /// `u_p ← (1−α)(u_p + Σ Δu S) + α Σ u* S` (and likewise for temperature).
    /// 0 is the paper's pure FLIP increment (19). Default 0.
    pub pic_blend: f64,
    /// A particle whose mass falls below this fraction of its initial mass is deleted
    /// by [`crate::Transfer::burn`]; its remaining mass, momentum and energy go to the
    /// caller. In `[0, 1)`. Default 1e-3.
    pub spent_mass_fraction: f64,
    /// [`crate::Transfer::grid_to_particles`] re-sorts the particles by cell when more
    /// than this fraction of them are out of cell order after the move (keeps the
    /// scatter windows small and memory access local). In `(0, 1]`; 1 never sorts
    /// automatically. Default 0.1.
    pub sort_threshold: f64,
    /// The cell view of [`crate::Transfer::particles_to_cells`], the per-cell burn and
    /// [`crate::Transfer::add_cell_temperature_increment`]: `false` (default) the
    /// nearest cell (each particle belongs to the cell holding its centre); `true` the
    /// cell overlap (each particle is a square of its own area `V_p`, side `√V_p` capped
    /// at one cell, and belongs to the cells it overlaps in proportion to the overlap
    /// area, [`crate::shape`]'s `Geometry::overlap`), so a particle crossing a cell edge
    /// moves its share over continuously instead of all at once.
    pub cell_overlap: bool,
}

impl Default for TransferParams {
    fn default() -> Self {
        Self {
            pic_blend: 0.0,
            spent_mass_fraction: 1e-3,
            sort_threshold: 0.1,
            cell_overlap: false,
        }
    }
}

impl TransferParams {
    /// Checks the ranges given on each field.
    ///
    /// # Errors
    /// [`PicError::BadParameter`] naming the first offending field.
    pub fn validate(&self) -> Result<(), PicError> {
        check(
            "pic_blend",
            self.pic_blend,
            (0.0..=1.0).contains(&self.pic_blend),
            "must be in [0, 1]",
        )?;
        check(
            "spent_mass_fraction",
            self.spent_mass_fraction,
            (0.0..1.0).contains(&self.spent_mass_fraction),
            "must be in [0, 1)",
        )?;
        check(
            "sort_threshold",
            self.sort_threshold,
            self.sort_threshold > 0.0 && self.sort_threshold <= 1.0,
            "must be in (0, 1]",
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_match_laws() {
        assert!(SolidParams::default().validate().is_ok());
        assert!(TransferParams::default().validate().is_ok());
        let m = SolidParams::from_material(&ignis_laws::PBX9501);
        let d = SolidParams::default();
        assert!((m.shear_modulus - d.shear_modulus).abs() < 1e-6 * d.shear_modulus);
        assert_eq!(m.yield_stress, d.yield_stress);
        let bad = SolidParams {
            yield_stress: -1.0,
            ..d
        };
        assert!(matches!(
            bad.validate(),
            Err(PicError::BadParameter {
                field: "yield_stress",
                ..
            })
        ));
        let inf = SolidParams {
            yield_stress: f64::INFINITY,
            ..d
        };
        assert!(inf.validate().is_ok());
    }
}
