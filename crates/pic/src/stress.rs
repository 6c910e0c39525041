//! Pointwise solid-stress kernels: deviatoric update (22), von Mises cap (23) and the
//! viscous part of (6). Tensors are symmetric 2-D, stored `[xx, xy, yy]`.
//!
//! Plane strain with the 2-D deviator of (7) (nd = 2): `dev(ε̇) = ε̇ − ½ tr(ε̇) I₂`.
//! Starting from τ = 0, (22) keeps `τxx + τyy = 0` and τzz = 0, so only
//! `(τxx, τxy, τyy)` are carried.

/// `|τ| = √(τ:τ) = √(τxx² + τyy² + 2 τxy²)` (Pa): the norm the cap (23) compares with `Y`.
#[inline(always)]
pub fn norm(t: [f64; 3]) -> f64 {
    (t[0] * t[0] + t[2] * t[2] + 2.0 * t[1] * t[1]).sqrt()
}

/// The von Mises cap (23): if `|τ| > Y`, `τ ← τ · Y/|τ|` (radial return onto the yield
/// circle); otherwise `τ` unchanged. `Y = ∞` never caps.
#[inline(always)]
pub fn von_mises_cap(t: [f64; 3], yield_stress: f64) -> [f64; 3] {
    let n2 = t[0] * t[0] + t[2] * t[2] + 2.0 * t[1] * t[1];
    if n2 > yield_stress * yield_stress {
        let s = yield_stress / n2.sqrt();
        [t[0] * s, t[1] * s, t[2] * s]
    } else {
        t
    }
}

/// The deviatoric stress update (22) followed by the cap (23):
/// `τ ← cap(τ + 2G (ε̇ − ½ tr(ε̇) I) Δt)`. `eps = [ε̇xx, ε̇xy, ε̇yy]` (1/s), `G`, `Y` in Pa,
/// `dt` in s.
#[inline(always)]
pub fn update_deviatoric(
    t: [f64; 3],
    eps: [f64; 3],
    shear_modulus: f64,
    yield_stress: f64,
    dt: f64,
) -> [f64; 3] {
    let g2dt = 2.0 * shear_modulus * dt;
    let half_tr = 0.5 * (eps[0] + eps[2]);
    von_mises_cap(
        [
            t[0] + g2dt * (eps[0] - half_tr),
            t[1] + g2dt * eps[1],
            t[2] + g2dt * (eps[2] - half_tr),
        ],
        yield_stress,
    )
}

/// The viscous part of the solid stress (6), `μ2 tr(ε̇) I + 2μ (ε̇ − ½ tr(ε̇) I)` (Pa).
///
/// Sign: the paper prints `−[ps + μ2 tr ε̇] I`. With that sign the bulk term would *feed*
/// energy into the solid (`σ:ε̇ = −μ2 (tr ε̇)² < 0`) and amplify any expansion; the
/// dissipative sign `+μ2 tr ε̇` (the viscous pressure is `−μ2 tr ε̇`) is used here. The
/// dissipation `σ_v:ε̇ = μ2 (tr ε̇)² + 2μ |dev ε̇|²` is then never negative (tested).
#[inline(always)]
pub fn viscous(eps: [f64; 3], bulk_viscosity: f64, shear_viscosity: f64) -> [f64; 3] {
    let tr = eps[0] + eps[2];
    let half_tr = 0.5 * tr;
    let m2 = 2.0 * shear_viscosity;
    [
        bulk_viscosity * tr + m2 * (eps[0] - half_tr),
        m2 * eps[1],
        bulk_viscosity * tr + m2 * (eps[2] - half_tr),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cap_returns_to_the_circle_and_keeps_direction() {
        let t = [3.0, 2.0, -3.0];
        let n = norm(t);
        assert!((n - (9.0f64 + 9.0 + 8.0).sqrt()).abs() < 1e-14);
        let c = von_mises_cap(t, 1.0);
        assert!((norm(c) - 1.0).abs() < 1e-15);
        for k in 0..3 {
            assert!((c[k] * n - t[k]).abs() < 1e-14);
        }
        assert_eq!(von_mises_cap(t, 10.0), t);
        assert_eq!(von_mises_cap(t, f64::INFINITY), t);
    }

    #[test]
    fn update_is_traceless_and_linear() {
        let t = update_deviatoric([0.0; 3], [1.0, 0.3, -0.2], 2.0, f64::INFINITY, 0.5);
        // 2GΔt = 2; dev = (0.6, 0.3, -0.6).
        assert!((t[0] - 1.2).abs() < 1e-15 && (t[1] - 0.6).abs() < 1e-15);
        assert!((t[0] + t[2]).abs() < 1e-15);
    }

    #[test]
    fn viscous_stress_dissipates() {
        for eps in [
            [1.0, 0.0, 1.0],
            [1.0, -2.0, 0.5],
            [-3.0, 0.1, 2.0],
            [0.0, 1.0, 0.0],
        ] {
            let s = viscous(eps, 500.0, 300.0);
            let power = s[0] * eps[0] + 2.0 * s[1] * eps[1] + s[2] * eps[2];
            let tr = eps[0] + eps[2];
            let dev = [eps[0] - 0.5 * tr, eps[1], eps[2] - 0.5 * tr];
            let exact = 500.0 * tr * tr
                + 600.0 * (dev[0] * dev[0] + dev[2] * dev[2] + 2.0 * dev[1] * dev[1]);
            assert!(power >= 0.0);
            assert!((power - exact).abs() < 1e-10 * exact.max(1.0));
        }
    }
}
