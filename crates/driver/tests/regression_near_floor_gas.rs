//! Regression (fourth session): `hotspot-2pct` with the activation energy 10 % below the
//! default (a sensitivity-study variant) at 920 K failed at t = 7.585e-4 s with "the
//! recommended time step −5.2e3 s (Viscous) is below numerics.min_dt". Corner cell (20, 0)
//! held 3.4e-20 kg/m of gas, 2.3× the mass floor, and the burn's reconciliation (what the
//! particles actually gave up minus the cell prediction) handed it an enthalpy difference
//! that left it at −5.45 K: a negative gas density, a negative viscous Δt. A gas that
//! cannot hold the difference now takes the solid's state, as one below the floor did
//! already. The run must get past the old failure time without a numerical failure (it
//! ignites: GO at ~0.8 ms in a release build of the fixed code). Checked again after the
//! elastic limit moved to the deviatoric wave speed (fifth session, Δt ~2× larger): without
//! the fix the run still fails the same way, at 7.684e-4 s.

use std::path::Path;

use ignis::run::{execute, load_case, RunOptions};

#[test]
fn near_floor_gas_does_not_go_below_zero_kelvin() {
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/hotspot-2pct.ron");
    let loaded = load_case(
        &case,
        &[
            "material.activation_energy=134100",
            "hot_spots.temperature=920",
            "end_time=8e-4",
            "output.pictures=[]",
        ],
    )
    .unwrap();
    let outcome = execute(&loaded, &RunOptions::default());
    match outcome {
        Ok(o) => assert!(o.summary.failure.is_none(), "{:?}", o.summary.failure),
        Err(e) => panic!("the run failed: {e}"),
    }
}
