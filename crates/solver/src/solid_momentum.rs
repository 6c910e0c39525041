//! The implicit nodal momentum of the solid (docs/numerics.md, "The solid's stress,
//! implicit"): `(M/Δt + K) u* = M uⁿ/Δt + fτ` on the nodes that hold solid, with the
//! walls' velocities as Dirichlet values, solved by a conjugate gradient preconditioned
//! with the inverse of each node's 2 × 2 diagonal block.
//!
//! `M` is the lumped nodal mass of the P2G, `K` the stiffness of the stress the particles
//! will carry at the end of the step ([`ignis_pic::NodalStiffness`]), `fτ` the force of
//! the stress they carry now. A node without mass is held at zero. The operator restricted
//! to the free components is symmetric positive definite (`M/Δt` positive, `K` positive
//! semi-definite), so CG converges for any Δt; the cost grows like `√(1 + (c_G Δt/h)²)`
//! iterations.

use ignis_pic::NodalStiffness;

/// Workspace of the solid momentum solve; allocate once per grid.
#[derive(Debug, Clone)]
pub(crate) struct SolidMomentum {
    /// The unknown nodal velocity (in: initial guess and Dirichlet values; out: u*).
    pub x: Vec<[f64; 2]>,
    /// Right-hand side `M uⁿ/Δt + fτ`.
    pub rhs: Vec<[f64; 2]>,
    /// Whether each component is free (false: Dirichlet, its value in `x`).
    pub free: Vec<[bool; 2]>,
    r: Vec<[f64; 2]>,
    z: Vec<[f64; 2]>,
    p: Vec<[f64; 2]>,
    q: Vec<[f64; 2]>,
    inv_diag: Vec<[f64; 4]>,
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SolveInfo {
    pub iterations: usize,
    /// `‖r‖/‖b‖` at the end.
    pub residual: f64,
    pub converged: bool,
}

#[inline(always)]
fn dot(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| x[0] * y[0] + x[1] * y[1])
        .sum()
}

impl SolidMomentum {
    pub(crate) fn new(n_nodes: usize) -> Self {
        let z = vec![[0.0; 2]; n_nodes];
        Self {
            x: z.clone(),
            rhs: z.clone(),
            free: vec![[true; 2]; n_nodes],
            r: z.clone(),
            z: z.clone(),
            p: z.clone(),
            q: z,
            inv_diag: vec![[0.0; 4]; n_nodes],
        }
    }

    /// `out = (M/Δt + K) v` on the free components, 0 on the fixed ones.
    fn apply(&self, k: &NodalStiffness, mass_dt: &[f64], v: &[[f64; 2]], out: &mut [[f64; 2]]) {
        k.apply(v, out);
        for (((o, f), m), v) in out.iter_mut().zip(&self.free).zip(mass_dt).zip(v) {
            for c in 0..2 {
                o[c] = if f[c] { o[c] + m * v[c] } else { 0.0 };
            }
        }
    }

    /// Solves for `x` (see the module text). `mass_dt` is `M/Δt` per node.
    pub(crate) fn solve(
        &mut self,
        k: &NodalStiffness,
        mass_dt: &[f64],
        tolerance: f64,
        max_iterations: usize,
    ) -> SolveInfo {
        let nn = self.x.len();
        // Block-Jacobi preconditioner on the free components.
        for n in 0..nn {
            let d = k.diagonal(n);
            let (a, b, c, e) = (d[0] + mass_dt[n], d[1], d[2], d[3] + mass_dt[n]);
            self.inv_diag[n] = match self.free[n] {
                [true, true] => {
                    let det = a * e - b * c;
                    [e / det, -b / det, -c / det, a / det]
                }
                [true, false] => [1.0 / a, 0.0, 0.0, 0.0],
                [false, true] => [0.0, 0.0, 0.0, 1.0 / e],
                [false, false] => [0.0; 4],
            };
        }
        // r = b − A x on the free components (A x includes the coupling to the fixed
        // values, which K sees through x).
        let mut q = std::mem::take(&mut self.q);
        k.apply(&self.x, &mut q);
        // The reference of the tolerance: the right-hand side of the free components with
        // the Dirichlet values moved to it, ‖b − A_fD x_D‖, or the initial residual if that
        // is larger (a moving wall starting from rest has b = 0).
        let mut bnorm2 = 0.0;
        let mut r0 = 0.0;
        for n in 0..nn {
            for c in 0..2 {
                if self.free[n][c] {
                    self.r[n][c] = self.rhs[n][c] - q[n][c] - mass_dt[n] * self.x[n][c];
                    bnorm2 += self.rhs[n][c] * self.rhs[n][c];
                    r0 += self.r[n][c] * self.r[n][c];
                } else {
                    self.r[n][c] = 0.0;
                }
            }
        }
        let bnorm = bnorm2.max(r0).sqrt();
        let precondition = |inv: &[[f64; 4]], r: &[[f64; 2]], z: &mut [[f64; 2]]| {
            for ((zi, ri), d) in z.iter_mut().zip(r).zip(inv) {
                *zi = [d[0] * ri[0] + d[1] * ri[1], d[2] * ri[0] + d[3] * ri[1]];
            }
        };
        let target = tolerance * bnorm;
        let mut rnorm = dot(&self.r, &self.r).sqrt();
        if rnorm <= target || bnorm == 0.0 {
            self.q = q;
            return SolveInfo {
                iterations: 0,
                residual: if bnorm > 0.0 { rnorm / bnorm } else { 0.0 },
                converged: true,
            };
        }
        precondition(&self.inv_diag, &self.r, &mut self.z);
        self.p.copy_from_slice(&self.z);
        let mut rz = dot(&self.r, &self.z);
        let mut it = 0;
        while it < max_iterations {
            it += 1;
            self.apply(k, mass_dt, &self.p, &mut q);
            let pq = dot(&self.p, &q);
            if pq.is_nan() || pq <= 0.0 {
                break;
            }
            let alpha = rz / pq;
            for (((x, r), p), q) in self.x.iter_mut().zip(&mut self.r).zip(&self.p).zip(&q) {
                for c in 0..2 {
                    x[c] += alpha * p[c];
                    r[c] -= alpha * q[c];
                }
            }
            rnorm = dot(&self.r, &self.r).sqrt();
            if rnorm <= target {
                break;
            }
            precondition(&self.inv_diag, &self.r, &mut self.z);
            let rz_new = dot(&self.r, &self.z);
            let beta = rz_new / rz;
            rz = rz_new;
            for (p, z) in self.p.iter_mut().zip(&self.z) {
                for c in 0..2 {
                    p[c] = z[c] + beta * p[c];
                }
            }
        }
        self.q = q;
        SolveInfo {
            iterations: it,
            residual: rnorm / bnorm,
            converged: rnorm <= target,
        }
    }
}
