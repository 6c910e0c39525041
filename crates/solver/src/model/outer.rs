//! Stage 6 of the step: the outer (Newton) iterations on the volume constraint, with
//! Anderson mixing of the updates (docs/numerics.md, stage 6).

use super::*;

impl Model {
    pub(super) fn solve_pressure(
        &mut self,
        dt: f64,
        stages: &mut StageSeconds,
        timers: bool,
    ) -> Result<(usize, f64, usize, bool), StepError> {
        self.w.trial.pressure.copy_from_slice(&self.gas.pressure);
        self.anderson.reset();
        let mut lin_iters = 0;
        let mut direct = false;
        let mut last = f64::INFINITY;
        for it in 0..=self.params.max_outer_iterations {
            let t0 = timers.then(Instant::now);
            let (res, cell) = self.evaluate(dt, true);
            if let Some(t0) = t0 {
                stages.pressure_assembly += t0.elapsed().as_secs_f64();
            }
            if res <= self.params.outer_tolerance {
                return Ok((it, res, lin_iters, direct));
            }
            if it == self.params.max_outer_iterations
                || !res.is_finite()
                || (it > 3 && res > 1e3 * last)
            {
                return Err(StepError::OuterIterations {
                    time: self.time,
                    cell,
                    iterations: it,
                    value: res,
                });
            }
            last = res;
            let t0 = timers.then(Instant::now);
            // J δp = −G with G = V − Σ Mk/ρk: resid holds G.
            for (r, g) in self
                .w
                .trial
                .newton_rhs
                .iter_mut()
                .zip(&self.w.trial.residual)
            {
                *r = -g;
            }
            let info = self
                .system
                .solve(
                    &mut self.w.trial.newton_rhs,
                    self.params.linear_solver,
                    self.params.cg_tolerance,
                    self.params.cg_max_iterations,
                )
                .map_err(|source| StepError::LinearSolver {
                    time: self.time,
                    source,
                })?;
            lin_iters += info.iterations;
            direct = info.direct;
            // Anderson mixing of the Newton updates (crate::anderson), unless a cell
            // needs the positivity safeguard below (the mixing assumes p + δ).
            let n = self.grid.n_cells();
            let guarded =
                (0..n).any(|c| self.w.trial.newton_rhs[c] < -0.5 * self.w.trial.pressure[c]);
            if guarded {
                self.anderson.reset();
            } else {
                for c in 0..n {
                    self.anderson_weight[c] = 1.0 / self.w.trial.pressure[c];
                }
                self.anderson_plain
                    .copy_from_slice(&self.w.trial.newton_rhs);
                if self.anderson.mix(
                    &self.w.trial.pressure,
                    &mut self.w.trial.newton_rhs,
                    &self.anderson_weight,
                ) && (0..n).any(|c| self.w.trial.newton_rhs[c] < -0.5 * self.w.trial.pressure[c])
                {
                    self.w
                        .trial
                        .newton_rhs
                        .copy_from_slice(&self.anderson_plain);
                    self.anderson.reset();
                }
            }
            // Newton update, kept positive cell by cell: where the linearised step
            // would take a cell below half its pressure (a gas expanding into the space
            // the solid left, where the volume Mg/ρg ∝ 1/p makes the linearisation in p
            // overshoot into p < 0), that cell takes the Newton step in 1/p instead,
            // p' = p²/(p − δp) ∈ (0, 2p/3), which is exact for a cell of gas alone.
            // Every other cell takes the full step. (A common damping factor for the
            // whole grid, used before, let one near-vacuum cell that needs many halvings
            // hold back every other cell: a compacted corner cell then did not converge in
            // 30 iterations at any Δt, docs/numerics.md.)
            for c in 0..self.grid.n_cells() {
                let (p0, d) = (self.w.trial.pressure[c], self.w.trial.newton_rhs[c]);
                let p = if d < -0.5 * p0 {
                    p0 * p0 / (p0 - d)
                } else {
                    p0 + d
                };
                if !(p > 0.0 && p.is_finite()) {
                    return Err(StepError::OutOfRange {
                        time: self.time,
                        cell: c,
                        quantity: Quantity::Pressure,
                        value: p,
                    });
                }
                self.w.trial.pressure[c] = p;
            }
            if let Some(t0) = t0 {
                stages.pressure_solve += t0.elapsed().as_secs_f64();
            }
        }
        unreachable!("the loop returns")
    }
}
