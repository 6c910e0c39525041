//! The thinned history a run returns ([`ignis::run::RunTrace`]), against the `history.csv`
//! the same run writes and its summary.

use ignis::output::history::read_history;
use ignis::output::summary::Verdict;
use ignis::run::{execute, files, load_case, RunOptions, TRACE_POINTS};

#[test]
fn trace_agrees_with_history_csv_and_ends_at_the_verdict() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let case =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/hotspot-coarse.ron");
    // The coarse closed box at 1400 K ignites near 2 ms (README); 2.5 ms leaves it room.
    let loaded = load_case(
        &case,
        &[
            "hot_spots.temperature=1400",
            "end_time=2.5e-3",
            "output.pictures=[]",
        ],
    )
    .unwrap();
    let threshold = 1.0 - loaded.case.verdict.solid_fraction;
    let out = execute(
        &loaded,
        &RunOptions {
            out_dir: Some(dir.clone()),
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap();
    let tr = &out.trace;
    let n = tr.time_s.len();
    assert!(n > TRACE_POINTS / 2 && n <= TRACE_POINTS + 3, "{n} points");
    assert_eq!((tr.max_ts_k.len(), tr.burnt_fraction.len()), (n, n));
    assert!(tr.time_s.windows(2).all(|w| w[0] < w[1]), "times increase");
    assert_eq!(tr.time_s[0], 0.0);
    assert_eq!(tr.burnt_fraction[0], 0.0);
    assert_eq!(*tr.time_s.last().unwrap(), out.summary.t_end_s);
    // The last point is the state of the verdict: GO there (stop_on_go), past the threshold,
    // and only there.
    assert_eq!(out.summary.verdict, Verdict::Go);
    assert_eq!(out.summary.ignition_time_s, Some(out.summary.t_end_s));
    assert!(*tr.burnt_fraction.last().unwrap() > threshold);
    assert!(tr.burnt_fraction[..n - 1].iter().all(|&b| b <= threshold));
    // Where history.csv has a row at a trace time, the two agree; the closed box loses no
    // solid through its sides, so the burnt fraction is 1 − m_s/m_s(0) of the history.
    let rows = read_history(&dir.join(files::HISTORY)).unwrap();
    let m0 = rows[0].solid_mass_kg_per_m;
    let mut matched = 0;
    for r in &rows {
        if let Some(k) = tr.time_s.iter().position(|&t| t == r.time_s) {
            matched += 1;
            assert_eq!(tr.max_ts_k[k], r.max_ts_k, "t = {}", r.time_s);
            let b = 1.0 - r.solid_mass_kg_per_m / m0;
            assert!(
                (tr.burnt_fraction[k] - b).abs() <= 1e-12,
                "t = {}: {} vs {b}",
                r.time_s,
                tr.burnt_fraction[k]
            );
        }
    }
    assert!(matched >= 2, "only {matched} history rows at trace times");
}
