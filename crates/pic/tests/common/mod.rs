//! Shared helpers of the ignis-pic integration tests.
#![allow(dead_code)]

use ignis_grid::{Boundaries, BoundaryCondition, Grid, SolidAtPressureSides};
use ignis_pic::Particles;

/// SplitMix64: a tiny deterministic generator for random layouts.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
}

/// `n` particles at random positions in the grid with random state.
pub fn random_particles(grid: &Grid, n: usize, rng: &mut Rng) -> Particles {
    let [x0, y0] = grid.origin();
    let [lx, ly] = grid.extent();
    let mut p = Particles::with_capacity(n);
    for _ in 0..n {
        let m = rng.range(0.5, 2.0);
        p.push(
            [x0 + lx * rng.unit(), y0 + ly * rng.unit()],
            [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)],
            m,
            m / 1800.0,
            rng.range(300.0, 900.0),
        );
    }
    for k in 0..n {
        p.tau_xx_mut()[k] = rng.range(-1e6, 1e6);
        p.tau_yy_mut()[k] = -p.tau_xx()[k];
        p.tau_xy_mut()[k] = rng.range(-1e6, 1e6);
        p.strain_rate_xx_mut()[k] = rng.range(-10.0, 10.0);
        p.strain_rate_xy_mut()[k] = rng.range(-10.0, 10.0);
        p.strain_rate_yy_mut()[k] = rng.range(-10.0, 10.0);
    }
    p
}

pub fn walls() -> Boundaries {
    Boundaries::all(BoundaryCondition::Wall)
}

/// Pressure on all sides, with the solid free to leave (A14 `free`).
pub fn open() -> Boundaries {
    Boundaries::all(BoundaryCondition::Pressure {
        pressure: 1e5,
        temperature: 300.0,
    })
    .with_solid_at_pressure_sides(SolidAtPressureSides::Free)
}

/// `|a − b| ≤ tol · scale`, with a message.
pub fn close(a: f64, b: f64, tol: f64, scale: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * scale,
        "{what}: {a} vs {b} (diff {:e}, allowed {:e})",
        (a - b).abs(),
        tol * scale
    );
}
