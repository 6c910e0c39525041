//! The face velocity's memory (`Params::face_velocity_memory`): a steady flow is a fixed
//! point of the step whatever its length.
//!
//! The predicted face velocity is the mean of its two cells' `û`, and the old velocity
//! enters `û` with the weight `c = b/(b + d)` of the drag solve (`b = Mg/Δt`), close to 1
//! for a step short against the drag time `ρg/(θs Kgs)` and close to 0 for a long one. A
//! cell's velocity is updated with the centred pressure gradient, a face's with the
//! compact difference: without memory a short step pulls the face velocity towards the
//! mean of the cell velocities, so the steady state of a long step is not one of a short
//! step. With memory the old part is taken at the face's own last velocity, and the
//! steady Darcy flow stays put.

mod common;

use common::*;
use ignis_solver::{Model, Params};

/// The bed of `common::darcy_bed` with or without the memory, run to ten
/// pressure-diffusion times with steps of 1e-6 s; returns the model, that Δt and the
/// exact Darcy mass flux.
fn steady_bed(memory: bool) -> (Model, f64, f64) {
    let (mut model, kgs, g_exact) = darcy_bed(Params {
        face_velocity_memory: memory,
        ..Params::default()
    });
    let t_end = 10.0 * DARCY_L * DARCY_L * DARCY_THETA_S * kgs / DARCY_P_R;
    // Steps of 1e-6 s: long against the drag time (the old velocity's weight in û is
    // 0.03), short enough that the momentum transport of a step stays small.
    let dt = 1e-6;
    while model.time() < t_end {
        model.step(dt).unwrap();
    }
    (model, dt, g_exact)
}

/// Largest change between two sets of face fluxes, relative to `scale`.
fn max_change(a: &[f64], b: &[f64], scale: f64) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (&x, &y)| m.max((y - x).abs() / scale))
}

fn fluxes(model: &Model) -> Vec<f64> {
    let g = *model.grid();
    let (fx, _) = model.gas_mass_flux();
    (0..=DARCY_N).map(|i| fx[g.xface(i, 0)] / g.dy()).collect()
}

/// Largest relative change of the face mass fluxes over 20 steps of `dt_short` taken
/// from the steady state, and the steady state's largest error against the exact flux.
fn drift_under_short_steps(memory: bool) -> (f64, f64, f64, f64) {
    let (mut model, dt_long, g_exact) = steady_bed(memory);
    // More steps of the same length until the fluxes stop changing (backward
    // Euler at these steps damps the last of the transient by only ~2 per step).
    let mut before = fluxes(&model);
    for _ in 0..2000 {
        model.step(dt_long).unwrap();
        let now = fluxes(&model);
        let change = max_change(&before, &now, g_exact);
        before = now;
        if change < 1e-13 {
            break;
        }
    }
    let err = before
        .iter()
        .fold(0.0f64, |a, &g| a.max((g - g_exact).abs() / g_exact));
    // Steps short against the drag time ρg/(θs Kgs) ≈ 2.6e-8 s, where the old
    // velocity's weight in û is close to 1 (0.96 at 1e-9 s).
    let dt_short = 1e-9;
    for _ in 0..20 {
        model.step(dt_short).unwrap();
    }
    let drift = max_change(&before, &fluxes(&model), g_exact);
    (drift, err, dt_long, dt_short)
}

#[test]
fn a_steady_flow_stays_steady_under_short_steps_with_memory() {
    let (with, err_with, dt_long, dt_short) = drift_under_short_steps(true);
    let (without, err_without, _, _) = drift_under_short_steps(false);
    eprintln!(
        "steady Darcy bed, 20 steps of {dt_short:.3e} s after steps of {dt_long:.3e} s: flux \
         drift {with:.3e} with memory, {without:.3e} without; steady error against exact \
         {err_with:.3e} with, {err_without:.3e} without"
    );
    // With memory the steady state of the long steps is one of the short steps, to
    // within about twice the measured 9.3e-7. That remainder is uniform over the faces
    // and grows with the long step (9.7e-6 after steps of 1e-5 s): a first-order effect
    // of the long step other than the face velocity, not studied here.
    assert!(with <= 2e-6, "drift with memory {with}");
    // Without it the short steps move the flow: the test can tell the two apart.
    assert!(
        without >= 100.0 * with.max(1e-12),
        "drift without memory {without}"
    );
    // The memory does not change the steady answer's accuracy (the bound of
    // `solver_darcy.rs`).
    assert!(err_with <= 2.5e-3, "steady error with memory {err_with}");
}
