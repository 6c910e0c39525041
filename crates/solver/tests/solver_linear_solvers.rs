//! The three linear solvers of the pressure correction — sparse Cholesky, the scalar
//! Jacobi-CG and faer's `matrix_free` CG — solve the same system: a heated, reacting
//! mixture box run for 100 steps at the elastic-CFL step ends in the same state with
//! each (up to the CG tolerance, 1e-12 relative residual per solve).

mod common;

use common::*;
use ignis_grid::Grid;
use ignis_solver::{LinearSolver, Params};

fn run(method: LinearSolver) -> (Vec<f64>, Vec<f64>, usize, bool) {
    let m = material();
    let n = 9;
    let grid = Grid::new(n, n, 9e-3, 9e-3, [0.0, 0.0]).unwrap();
    let (p, t0, theta_s) = (50.33e6, 300.0, 0.95);
    let params = Params {
        linear_solver: method,
        ..Params::default()
    };
    let mut model = mixture_model(
        grid,
        pressure_box(p, t0),
        m,
        params,
        theta_s,
        p,
        t0,
        [0.0; 2],
        [0.0; 2],
        2,
    );
    let mut q = vec![0.0; grid.n_cells()];
    q[grid.cell(4, 4)] = 1e13;
    model.set_heat_sources(&q, &vec![0.0; grid.n_cells()]);
    let mut dt = 1e-8;
    let mut iterations = 0;
    let mut direct = false;
    for _ in 0..100 {
        let info = model.step(dt).unwrap();
        dt = info.dt_next;
        iterations += info.linear_iterations;
        direct |= info.direct_solver;
    }
    (
        model.gas().pressure.clone(),
        model.gas().temperature.clone(),
        iterations,
        direct,
    )
}

#[test]
fn direct_scalar_cg_and_faer_cg_agree() {
    let (p_d, t_d, it_d, direct_d) = run(LinearSolver::Direct);
    let (p_c, t_c, it_c, direct_c) = run(LinearSolver::ConjugateGradient);
    let (p_f, t_f, it_f, direct_f) = run(LinearSolver::FaerConjugateGradient);
    assert!(direct_d && it_d == 0);
    assert!(!direct_c && !direct_f && it_c > 0);
    // Same algorithm: the same number of iterations within one per solve of ~200.
    assert!(
        it_c.abs_diff(it_f) <= it_c / 20,
        "scalar CG {it_c} vs faer CG {it_f} iterations"
    );
    let p_scale = p_d.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    // The heated cell's pressure rises by ~1e-3 relative over the run; the solvers
    // must agree far below that: 1e-9 relative in p, 1e-9 K in Tg.
    let mut p_rise = 0.0f64;
    let mut worst = [0.0f64; 4];
    for k in 0..p_d.len() {
        worst[0] = worst[0].max((p_c[k] - p_d[k]).abs() / p_scale);
        worst[1] = worst[1].max((p_f[k] - p_d[k]).abs() / p_scale);
        worst[2] = worst[2].max((t_c[k] - t_d[k]).abs());
        worst[3] = worst[3].max((t_f[k] - t_d[k]).abs());
        p_rise = p_rise.max((p_d[k] - 50.33e6).abs() / p_scale);
        for (name, p, t) in [("scalar CG", &p_c, &t_c), ("faer CG", &p_f, &t_f)] {
            let dp = (p[k] - p_d[k]).abs() / p_scale;
            let dt = (t[k] - t_d[k]).abs();
            assert!(dp < 1e-9, "{name}: cell {k} pressure differs by {dp:e}");
            assert!(dt < 1e-9, "{name}: cell {k} Tg differs by {dt:e} K");
        }
    }
    eprintln!(
        "CG iterations: scalar {it_c}, faer {it_f}; max relative pressure rise {p_rise:.2e}; \
         vs Cholesky: p {:.1e} / {:.1e}, Tg {:.1e} / {:.1e} K (scalar / faer)",
        worst[0], worst[1], worst[2], worst[3]
    );
    assert!(p_rise > 1e-6, "the test must move the pressure: {p_rise:e}");
}
