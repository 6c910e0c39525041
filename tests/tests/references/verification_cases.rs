//! The verification cases of `cases/verification/`, run through `ignis run` (the driver
//! library) and compared with their exact solutions where the case can express one.
//!
//! - `stokes-wall.ron`: Stokes' first problem, `u(y, t) = U erfc(y / (2 √(ν t)))`,
//!   `ν = μg/ρg(p, T)`, read back from the run's `fields.nc` at 10 ms. Measured: max error
//!   2.7e-4 U (the solver's own test, at a tenth of the viscous bound instead of the case's
//!   default fifth, has 1.9e-4 U).
//! - The other three (shock tube, thermal explosion, vibrating bar) are compared with their
//!   exact solutions by the solver's tests (`solver_shock_tube`, `solver_burn`,
//!   `solver_elastic_stability`) on set-ups built in code; here they are only run.
//! - every case runs to its end time with exit status 0 and balanced mass (1e-12 of the
//!   initial mass).

use ignis::run::{execute, files, load_case, RunOptions};
use ignis_laws::special::erfc;
use netcdf3::FileReader;
use std::path::{Path, PathBuf};

fn case(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../cases/verification")
        .join(name)
}

#[test]
fn stokes_wall_case_matches_erfc() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let loaded = load_case::<&str>(&case("stokes-wall.ron"), &[]).unwrap();
    let out = execute(
        &loaded,
        &RunOptions {
            out_dir: Some(dir.clone()),
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap();
    let c = &loaded.case;
    let t_end = out.summary.t_end_s;
    assert_eq!(t_end, c.end_time);
    let m = c.material;
    let (p, t) = (c.initial.pressure, c.initial.temperature);
    let nu = m.mu_gas / m.gas_density(p, t);
    let u_wall = 6.0;
    let mut r = FileReader::open(dir.join(files::FIELDS)).unwrap();
    let last = r.data_set().num_records().unwrap() - 1;
    let times = r.read_var_f64("time").unwrap();
    assert!(
        (times[last] - t_end).abs() <= 1e-12 * t_end,
        "last record at {}",
        times[last]
    );
    let u = r.read_record_f64("velocity_gas_x", last).unwrap();
    let ny = c.grid.ny;
    let dy = c.grid.ly / ny as f64;
    let mut worst = 0.0f64;
    for (j, &uj) in u.iter().enumerate().take(ny) {
        let y = (j as f64 + 0.5) * dy;
        let exact = u_wall * erfc(y / (2.0 * (nu * t_end).sqrt()));
        worst = worst.max((uj - exact).abs());
    }
    eprintln!(
        "stokes-wall.ron: max |u − U erfc| = {:.3e} U",
        worst / u_wall
    );
    // About twice the measured error.
    assert!(
        worst <= 5.5e-4 * u_wall,
        "max error {} of U",
        worst / u_wall
    );
}

#[test]
fn every_verification_case_runs_to_its_end_with_balanced_mass() {
    for name in [
        "shock-tube.ron",
        "stokes-wall.ron",
        "thermal-explosion.ron",
        "vibrating-bar.ron",
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let loaded = load_case(&case(name), &["output.pictures=[]"]).unwrap();
        let out = execute(
            &loaded,
            &RunOptions {
                out_dir: Some(tmp.path().join("run")),
                quiet: true,
                ..Default::default()
            },
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        let s = &out.summary;
        let m0 = s.solid_mass_initial_kg_per_m + s.gas_mass_initial_kg_per_m;
        assert!(
            s.mass_balance_error.abs() <= 1e-12 * m0.max(1e-300),
            "{name}: mass balance error {}",
            s.mass_balance_error
        );
        assert!(
            s.t_end_s == loaded.case.end_time || s.ignition_time_s == Some(s.t_end_s),
            "{name}: ended at {} s",
            s.t_end_s
        );
    }
}
