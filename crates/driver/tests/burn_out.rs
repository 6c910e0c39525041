//! Runs past GO to burn-out: the stop at `BURNOUT_CONSUMED`, the burn-out time, the peak
//! pressure and the apparent wave speed of `summary.json`, against a closed box burning at a
//! constant rate R, whose solid is exactly Ms(t) = Ms(0) e^{−R t} (the solver's burn is exact
//! for a constant rate: crates/solver/tests/solver_burn.rs).

use std::path::{Path, PathBuf};

use ignis::output::summary::{Summary, BURNOUT_CONSUMED, WAVE_WINDOW};
use ignis::run::{execute, load_case, resume, RunOptions};
use netcdf3::FileReader;

const RATE: f64 = 2000.0;

fn case_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/verification/thermal-explosion.ron")
}

/// The thermal-explosion box on `n × n` cells burning at the constant rate, run past GO, with
/// an inert hot spot (heated towards the initial temperature) in cell `(i, j)`.
fn sets(n: usize, spot: (usize, usize)) -> Vec<String> {
    vec![
        format!("grid.nx={n}"),
        format!("grid.ny={n}"),
        format!("grid.lx={}", 1e-3 * n as f64),
        format!("grid.ly={}", 1e-3 * n as f64),
        format!("numerics.solver.reaction=constant({RATE:?})"),
        "verdict.stop_on_go=false".into(),
        "end_time=0.02".into(),
        format!(
            "hot_spots=[(region: Cell(i: {}, j: {}), temperature: 680.0, heating_time: 1e-9)]",
            spot.0, spot.1
        ),
    ]
}

fn run(sets: &[String], out: Option<PathBuf>) -> Summary {
    let case = load_case(&case_path(), sets).unwrap();
    execute(
        &case,
        &RunOptions {
            out_dir: out,
            quiet: true,
            ..RunOptions::default()
        },
    )
    .unwrap()
    .summary
}

/// Time at which the consumed fraction 1 − e^{−R t} reaches `f`.
fn exact_time(f: f64) -> f64 {
    -(1.0 - f).ln() / RATE
}

#[test]
fn a_constant_rate_burn_stops_at_burn_out_with_its_time_peak_and_wave_speed() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let s = run(&sets(1, (0, 0)), Some(out.clone()));
    // The run stops at the first state past the burn-out fraction: the step that ends there
    // started before the exact time.
    let t_b = s.burnout_time_s.expect("burnt out");
    assert_eq!(t_b.to_bits(), s.t_end_s.to_bits());
    assert!(s.stopped_early && s.t_end_s < 0.02);
    let dt_last: f64 = {
        let text = std::fs::read_to_string(out.join("history.csv")).unwrap();
        let last = text.lines().last().unwrap();
        last.split(',').nth(1).unwrap().parse().unwrap()
    };
    let exact = exact_time(BURNOUT_CONSUMED);
    assert!(
        t_b >= exact * (1.0 - 1e-12) && t_b - dt_last < exact,
        "burn-out at {t_b} s after a step of {dt_last} s; exact {exact} s"
    );
    let left = s.solid_mass_final_kg_per_m / s.solid_mass_initial_kg_per_m;
    assert!(left <= 1.0 - BURNOUT_CONSUMED, "{left}");
    assert!(s.mass_balance_error <= 1e-12, "{}", s.mass_balance_error);

    // Peak pressure: the closed cell's pressure only grows, so the peak is the final state's
    // and no record exceeds it.
    let mut r = FileReader::open(out.join("fields.nc")).unwrap();
    let p = r.read_var_f64("pressure").unwrap();
    let peak = s.max_pressure_pa.unwrap();
    assert!(p.iter().all(|&q| q <= peak));
    assert_eq!(p.last().unwrap().to_bits(), peak.to_bits());
    assert_eq!(s.max_pressure_cell, Some([0, 0]));
    assert_eq!(s.max_pressure_time_s.map(f64::to_bits), Some(t_b.to_bits()));

    // Wave speed: a corner hot spot, so a quarter disc of area f·lx·ly, radius
    // √(4 f lx ly / π), between the exact crossing times.
    let radius = |f: f64| (4.0 * f * 1e-6 / std::f64::consts::PI).sqrt();
    let want = (radius(WAVE_WINDOW.1) - radius(WAVE_WINDOW.0))
        / (exact_time(WAVE_WINDOW.1) - exact_time(WAVE_WINDOW.0));
    let got = s.wave_speed_m_per_s.unwrap();
    assert!(
        ((got - want) / want).abs() < 1e-6,
        "wave speed {got} m/s, exact {want} m/s"
    );
}

#[test]
fn wave_speed_takes_a_whole_half_or_quarter_disc_by_the_hot_spots_place() {
    // The same uniform burn with the (inert) hot spot in the centre, on a side and in a
    // corner: the same crossing times, radii in the ratio 1 : √2 : 2.
    let speed = |spot| run(&sets(3, spot), None).wave_speed_m_per_s.unwrap();
    let centre = speed((1, 1));
    let side = speed((1, 0));
    let corner = speed((0, 0));
    assert!(
        ((side / centre) - 2f64.sqrt()).abs() < 1e-12,
        "{side} / {centre}"
    );
    assert!(
        ((corner / centre) - 2.0).abs() < 1e-12,
        "{corner} / {centre}"
    );
    // A hot spot two cells deep on the bottom side, (1, 0) and (1, 1): still a half disc.
    let mut deep = sets(3, (0, 0));
    deep.pop();
    deep.push(
        "hot_spots=[(region: Rect(x0: 1.2e-3, y0: 0.2e-3, x1: 1.8e-3, y1: 1.8e-3), \
         temperature: 680.0, heating_time: 1e-9)]"
            .into(),
    );
    let deep = run(&deep, None).wave_speed_m_per_s.unwrap();
    assert!(
        ((deep / centre) - 2f64.sqrt()).abs() < 1e-12,
        "{deep} / {centre}"
    );
    // Two hot spots: no single centre, no speed.
    let mut two = sets(3, (0, 0));
    two.pop();
    two.push(
        "hot_spots=[(region: Cell(i: 0, j: 0), temperature: 680.0, heating_time: 1e-9), \
         (region: Cell(i: 2, j: 2), temperature: 680.0, heating_time: 1e-9)]"
            .into(),
    );
    assert_eq!(run(&two, None).wave_speed_m_per_s, None);
}

/// A run stopped at 0.1 ms (before 5 % is consumed) and extended with `end_time` gives the
/// summary of a run straight to burn-out: the crossing times, the peak pressure and the
/// burn-out time go through the checkpoint. (0.1 ms is a multiple of `output.interval`, so
/// the straight run's steps end there too.) A burnt-out run extended again stays finished,
/// unless `verdict.stop_on_burnout` is set to false.
#[test]
fn an_extended_run_to_burn_out_equals_a_straight_one() {
    let tmp = tempfile::tempdir().unwrap();
    let straight = run(&sets(1, (0, 0)), Some(tmp.path().join("straight")));
    let dir = tmp.path().join("extended");
    let mut first = sets(1, (0, 0));
    first.push("end_time=1e-4".into());
    let early = run(&first, Some(dir.clone()));
    assert!(early.burnout_time_s.is_none() && early.wave_speed_m_per_s.is_none());
    let opts = |end: &str| RunOptions {
        out_dir: Some(dir.clone()),
        quiet: true,
        resume: true,
        resume_overrides: vec![format!("end_time={end}")],
        ..RunOptions::default()
    };
    let extended = resume(&dir, None, &opts("0.02"), std::time::Instant::now())
        .unwrap()
        .summary;
    let same = |mut s: Summary| {
        s.wall_time_s = 0.0;
        s
    };
    assert_eq!(same(extended.clone()), same(straight));
    let again = resume(&dir, None, &opts("0.03"), std::time::Instant::now())
        .unwrap()
        .summary;
    assert_eq!(again.t_end_s.to_bits(), extended.t_end_s.to_bits());
    assert_eq!(again.steps, extended.steps);
    // With `verdict.stop_on_burnout=false` it goes on to the end time, the burn-out time
    // kept.
    let mut on = opts("0.003");
    on.resume_overrides
        .push("verdict.stop_on_burnout=false".into());
    let on = resume(&dir, None, &on, std::time::Instant::now())
        .unwrap()
        .summary;
    assert_eq!(on.t_end_s, 0.003);
    assert_eq!(
        on.burnout_time_s.map(f64::to_bits),
        extended.burnout_time_s.map(f64::to_bits)
    );
    assert!(on.solid_mass_final_kg_per_m < extended.solid_mass_final_kg_per_m);
}
