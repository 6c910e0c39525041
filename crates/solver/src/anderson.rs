//! Anderson acceleration of the pressure outer iterations (docs/numerics.md, stage 6).
//!
//! The outer iteration is the fixed-point map `p ↦ p + δ(p)`, `δ = −J̃⁻¹ G(p)` with the
//! symmetric approximate Jacobian `J̃` of the volume constraint. Where `J̃` misses part of
//! the true derivative (the face terms are symmetrised with the mean of the two cells'
//! densities; a hot gas cell next to a cool one then converges only linearly, with a
//! contraction that grows with Δt), the plain iteration needs many steps. Anderson
//! mixing of depth `m` (Walker & Ni 2011, "Anderson acceleration for fixed-point
//! iterations", type II) combines the last `m` iterates so that the linearised residual
//! is least-squares minimal — for a linear map it is equivalent to GMRES — without
//! changing what is solved: the residual `G` is still evaluated exactly and the
//! convergence test is unchanged.
//!
//! The least squares is weighted per cell by `1/p` (the updates are compared as relative
//! pressure changes, so that a 2 GPa compacted corner and a 0.1 MPa cavity count alike).

/// Mixing depth.
pub(crate) const DEPTH: usize = 4;

#[derive(Debug, Clone, Default)]
pub(crate) struct Anderson {
    /// Last iterate and its plain update.
    x_prev: Vec<f64>,
    f_prev: Vec<f64>,
    /// Differences of iterates and of plain updates (unweighted), ring of `DEPTH`.
    dx: Vec<Vec<f64>>,
    df: Vec<Vec<f64>>,
    len: usize,
    head: usize,
    have_prev: bool,
}

impl Anderson {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            x_prev: vec![0.0; n],
            f_prev: vec![0.0; n],
            dx: vec![vec![0.0; n]; DEPTH],
            df: vec![vec![0.0; n]; DEPTH],
            ..Self::default()
        }
    }

    /// Forgets the history (a new step, or an iterate the mixing must not use).
    pub(crate) fn reset(&mut self) {
        self.len = 0;
        self.head = 0;
        self.have_prev = false;
    }

    /// Given the iterate `p` and its update `delta` (the plain step would be `p + delta`),
    /// writes the mixed update into `delta`. `weight[c]` scales cell c in the least
    /// squares. Returns false (and leaves `delta` alone) when there is no history yet or
    /// the least-squares system is singular.
    pub(crate) fn mix(&mut self, p: &[f64], delta: &mut [f64], weight: &[f64]) -> bool {
        let n = p.len();
        if self.have_prev {
            let k = self.head;
            for c in 0..n {
                self.dx[k][c] = p[c] - self.x_prev[c];
                self.df[k][c] = delta[c] - self.f_prev[c];
            }
            self.head = (self.head + 1) % DEPTH;
            self.len = (self.len + 1).min(DEPTH);
        }
        self.x_prev.copy_from_slice(p);
        self.f_prev.copy_from_slice(delta);
        self.have_prev = true;
        let m = self.len;
        if m == 0 {
            return false;
        }
        // Normal equations (ΔFᵀW²ΔF) γ = ΔFᵀW² f with today's weights W (f the plain
        // update).
        let mut a = [[0.0f64; DEPTH]; DEPTH];
        let mut b = [0.0f64; DEPTH];
        for i in 0..m {
            for j in 0..=i {
                let s: f64 = self.df[i]
                    .iter()
                    .zip(&self.df[j])
                    .zip(weight)
                    .map(|((x, y), w)| x * y * w * w)
                    .sum();
                a[i][j] = s;
                a[j][i] = s;
            }
            b[i] = self.df[i]
                .iter()
                .zip(delta.iter().zip(weight))
                .map(|(x, (d, w))| x * d * w * w)
                .sum();
        }
        let Some(gamma) = cholesky_solve(&mut a, &mut b, m) else {
            self.reset();
            return false;
        };
        // delta ← f − (ΔX + ΔF) γ.
        for c in 0..n {
            let mut s = 0.0;
            for (i, g) in gamma.iter().enumerate().take(m) {
                s += g * (self.dx[i][c] + self.df[i][c]);
            }
            delta[c] -= s;
        }
        true
    }
}

/// Solves the `m × m` symmetric system by Cholesky with a relative ridge of 1e-12 on the
/// diagonal; `None` if it is not positive definite.
fn cholesky_solve(
    a: &mut [[f64; DEPTH]; DEPTH],
    b: &mut [f64; DEPTH],
    m: usize,
) -> Option<[f64; DEPTH]> {
    let scale = (0..m).map(|i| a[i][i]).fold(0.0f64, f64::max);
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    for (i, row) in a.iter_mut().enumerate().take(m) {
        row[i] += 1e-12 * scale;
    }
    for j in 0..m {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..m {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    let mut y = [0.0; DEPTH];
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * y[k];
        }
        y[i] = s / a[i][i];
    }
    let mut x = [0.0; DEPTH];
    for i in (0..m).rev() {
        let mut s = y[i];
        for k in i + 1..m {
            s -= a[k][i] * x[k];
        }
        x[i] = s / a[i][i];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Iterations of the map e ← rate·e per cell to 1e-10, plain or mixed.
    fn iterations(rates: &[f64], mix: bool) -> usize {
        let n = rates.len();
        let target: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let mut p = vec![0.0; n];
        let w = vec![1.0; n];
        let mut aa = Anderson::new(n);
        for it in 0..1000 {
            let mut delta: Vec<f64> = (0..n)
                .map(|c| (rates[c] - 1.0) * (p[c] - target[c]))
                .collect();
            if delta.iter().all(|d| d.abs() < 1e-10) {
                return it;
            }
            if mix {
                aa.mix(&p, &mut delta, &w);
            }
            for c in 0..n {
                p[c] += delta[c];
            }
        }
        1000
    }

    /// The pressure iterations' pattern: most cells converge fast, a few slowly (one
    /// overshooting with contraction −0.36, as the hot cell of docs/numerics.md, one at
    /// 0.8). Mixing removes the slow modes.
    #[test]
    fn mixing_removes_a_few_slow_modes() {
        let mut rates = vec![0.05; 30];
        rates[7] = -0.36;
        rates[19] = 0.8;
        let (plain, mixed) = (iterations(&rates, false), iterations(&rates, true));
        eprintln!("plain {plain}, mixed {mixed} iterations");
        assert!(
            plain > 100 && mixed * 5 <= plain,
            "plain {plain}, mixed {mixed}"
        );
    }
}
