//! `ignis compare`: overlays the histories of two short runs; bad input exits 2 naming it.
//!
//! Set `IGNIS_KEEP_PICTURES=DIR` to keep the picture for looking at it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use ignis::compare_cmd::{PICTURE_PANEL_HEIGHT, PICTURE_TITLE_HEIGHT, PICTURE_WIDTH};
use ignis::plotting::PALETTE;

const BIN: &str = env!("CARGO_BIN_EXE_ignis");

fn ignis(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("ignis runs")
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn case() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/hotspot-coarse.ron")
}

/// One short run of the coarse case at hot-spot temperature `t` into `dir`.
fn run(dir: &Path, t: u32) {
    let o = ignis(&[
        "run",
        case().to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--quiet",
        "--set",
        &format!("hot_spots.temperature={t}"),
        "--set",
        "end_time=1e-3",
        "--set",
        "output.pictures=[]",
    ]);
    assert!(o.status.success(), "{}", text(&o));
}

/// The decoded picture: its size and whether it has pixels of exactly `colour`.
fn inspect(path: &Path, colours: &[plotters::style::RGBColor]) -> ((u32, u32), Vec<bool>) {
    let bytes = std::fs::read(path).unwrap();
    let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8();
    let has = colours
        .iter()
        .map(|c| img.pixels().any(|p| p.0 == [c.0, c.1, c.2]))
        .collect();
    (img.dimensions(), has)
}

#[test]
fn compare_overlays_runs_and_rejects_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let keep = std::env::var_os("IGNIS_KEEP_PICTURES").map(PathBuf::from);
    let pictures = keep.clone().unwrap_or_else(|| tmp.path().to_path_buf());
    std::fs::create_dir_all(&pictures).unwrap();
    let (a, b) = (tmp.path().join("cool"), tmp.path().join("hot"));
    run(&a, 700);
    run(&b, 1400);

    // Default variables: two panels, one colour per run.
    let png = pictures.join("compare.png");
    let o = ignis(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains(png.to_str().unwrap()));
    let (size, has) = inspect(&png, &PALETTE[..3]);
    assert_eq!(
        size,
        (
            PICTURE_WIDTH,
            PICTURE_TITLE_HEIGHT + 2 * PICTURE_PANEL_HEIGHT
        )
    );
    assert_eq!(has, [true, true, false], "two runs, two colours");

    // One variable: one panel.
    let one = tmp.path().join("one.png");
    let o = ignis(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        one.to_str().unwrap(),
        "--var",
        "max_tg_k",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let (size, _) = inspect(&one, &[]);
    assert_eq!(
        size,
        (PICTURE_WIDTH, PICTURE_TITLE_HEIGHT + PICTURE_PANEL_HEIGHT)
    );

    // A directory that is not a run directory: exit 2, named, no picture.
    let empty = tmp.path().join("not-a-run");
    std::fs::create_dir(&empty).unwrap();
    let bad_png = tmp.path().join("bad.png");
    let o = ignis(&[
        "compare",
        a.to_str().unwrap(),
        empty.to_str().unwrap(),
        "--out",
        bad_png.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(empty.to_str().unwrap()) && err.contains("not an ignis run directory"),
        "{}",
        text(&o)
    );
    assert!(!bad_png.exists());

    // An unknown variable: exit 2, with the valid names.
    let o = ignis(&[
        "compare",
        a.to_str().unwrap(),
        "--out",
        bad_png.to_str().unwrap(),
        "--var",
        "max_ts",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("`max_ts`") && err.contains("max_ts_k") && err.contains("burnt_fraction"),
        "{}",
        text(&o)
    );
}
