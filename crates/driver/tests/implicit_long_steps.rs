//! The implicit solid stress at its own (long) steps: the cell solve's nodal increments
//! must see the stiffness of the step (`numerics.solver.stiff_increments`, docs/numerics.md
//! "The solid's stress, implicit").
//!
//! `hotspot-2pct` at 1140 K to 0.5 ms with `solid_stress: implicit`, Δt set by the
//! accuracy limits alone (no elastic CFL). Measured, smallest gas fraction at 0.5 ms
//! (initially 0.02 everywhere): 5.8e-8 in corner cell (0, 20) at 0.86 GPa without the
//! option (the run fails at 0.655 ms with that corner at 1.8 GPa), 9.4e-3 with it.
//! Asserted: with the option the smallest θg stays above 1e-3 and the run has no failure;
//! without it the smallest θg is below 1e-5 (the contrast that makes the test fail if
//! the option stops acting).

mod common;

/// Smallest gas fraction of the last record of a 0.5 ms run, and whether it failed.
fn smallest_gas_fraction(stiff: bool) -> (f64, bool) {
    let overrides = [
        "hot_spots.temperature=1140".to_owned(),
        "end_time=5e-4".to_owned(),
        "output.interval=5e-4".to_owned(),
        "numerics.solver.solid_stress=implicit".to_owned(),
        format!("numerics.solver.stiff_increments={stiff}"),
    ];
    let r = common::last_record("hotspot-2pct.ron", &overrides, "theta_g");
    let min = r.field.iter().fold(f64::INFINITY, |a, &t| a.min(t));
    (min, r.failure.is_some())
}

#[test]
fn stiff_increments_keep_the_corners_open_at_long_implicit_steps() {
    let (with, failed) = smallest_gas_fraction(true);
    assert!(!failed, "the run with stiff increments failed");
    assert!(with > 1e-3, "smallest θg {with:e} with stiff increments");
    let (without, _) = smallest_gas_fraction(false);
    assert!(
        without < 1e-5,
        "smallest θg {without:e} without stiff increments: the option should matter"
    );
}
