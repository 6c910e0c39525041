//! The time-step error of the burnt-out hot cell under the two ways the pressure moves the
//! solid (`numerics.solver.solid_pressure_gradient`, docs/numerics.md "How the pressure
//! moves the solid").
//!
//! `hotspot-2pct` at 1140 K to 0.2 ms, at the default Δt and with every Δt limit at a
//! quarter (`time_step_factor = 0.25`); the gas temperature of the hot cell (10, 10) at the
//! end. Measured: `faces` 2041.5 K and 2016.9 K (1.2 %), `cells` 2533.2 K and 2063.9 K
//! (22.7 %, relative to the quarter-Δt value). Asserted: `faces` within 2.5 %, and `cells` at least five times as far apart
//! (the contrast that makes the test fail if the option stops changing the particles'
//! motion).

mod common;

/// Gas temperature of the hot cell at the end of a 0.2 ms run.
fn hot_cell_temperature(gradient: &str, factor: f64) -> f64 {
    let overrides = [
        "hot_spots.temperature=1140".to_owned(),
        "end_time=2e-4".to_owned(),
        "output.interval=2e-4".to_owned(),
        format!("numerics.solver.solid_pressure_gradient={gradient}"),
        format!("numerics.solver.time_step_factor={factor}"),
    ];
    let r = common::last_record("hotspot-2pct.ron", &overrides, "temperature_gas");
    assert!(r.failure.is_none(), "{:?}", r.failure);
    r.field[10 * r.nx + 10]
}

#[test]
fn faces_keep_the_hot_cell_within_the_time_step_error() {
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    let faces = rel(
        hot_cell_temperature("faces", 1.0),
        hot_cell_temperature("faces", 0.25),
    );
    let cells = rel(
        hot_cell_temperature("cells", 1.0),
        hot_cell_temperature("cells", 0.25),
    );
    assert!(faces < 0.025, "faces: the two Δt differ by {faces:.4}");
    assert!(
        cells > 5.0 * faces,
        "cells ({cells:.4}) should be far from its quarter-Δt value, faces ({faces:.4}) not"
    );
}
