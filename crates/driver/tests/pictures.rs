//! PNG pictures: produced, decodable, of the requested size, and not blank.
//!
//! Set `IGNIS_KEEP_PICTURES=DIR` to keep the pictures for looking at them.

use std::path::{Path, PathBuf};

use ignis::output::history::HistoryRow;
use ignis::output::pictures::{
    draw_field, draw_history, draw_particles, draw_snapshot_field, FieldPicture, HistoryPicture,
    ParticleColour, ParticlePicture, PictureError,
};
use ignis::output::{FieldSnapshot, GridGeometry, ParticleSnapshot};

/// The paper's domain: a 2.54 cm square, 21 × 21 cells.
const GRID: GridGeometry = GridGeometry {
    nx: 21,
    ny: 21,
    dx: 0.0254 / 21.0,
    dy: 0.0254 / 21.0,
    origin: [0.0, 0.0],
};

fn out_dir() -> (Option<tempfile::TempDir>, PathBuf) {
    match std::env::var_os("IGNIS_KEEP_PICTURES") {
        Some(d) => {
            std::fs::create_dir_all(&d).unwrap();
            (None, PathBuf::from(d))
        }
        None => {
            let t = tempfile::tempdir().unwrap();
            let p = t.path().to_path_buf();
            (Some(t), p)
        }
    }
}

/// Decodes the PNG, checks its size, and returns the standard deviation of its luminance and
/// the number of distinct colours.
fn inspect(path: &Path, size: (u32, u32)) -> (f64, usize) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8();
    assert_eq!(img.dimensions(), size);
    let lum: Vec<f64> = img
        .pixels()
        .map(|p| 0.299 * p[0] as f64 + 0.587 * p[1] as f64 + 0.114 * p[2] as f64)
        .collect();
    let mean = lum.iter().sum::<f64>() / lum.len() as f64;
    let var = lum.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / lum.len() as f64;
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    (var.sqrt(), colours.len())
}

fn hot_spot(centre: f64, peak: f64, width: f64) -> Vec<f64> {
    let xs = GRID.x_centres();
    let ys = GRID.y_centres();
    let mut v = Vec::with_capacity(GRID.n_cells());
    for y in &ys {
        for x in &xs {
            let r2 = (x - centre).powi(2) + (y - centre).powi(2);
            v.push(300.0 + (peak - 300.0) * (-r2 / (width * width)).exp());
        }
    }
    v
}

#[test]
fn field_maps_for_gas_temperature_and_volume_fraction() {
    let (_keep, dir) = out_dir();
    let tg = hot_spot(0.0127, 650.0, 2e-3);
    let theta: Vec<f64> = tg
        .iter()
        .map(|t| 0.02 + 0.6 * (t - 300.0) / 350.0)
        .collect();
    let snap = FieldSnapshot::new(1.0e-4, GRID)
        .with("temperature_gas", &tg[..])
        .unwrap()
        .with("theta_g", &theta[..])
        .unwrap();
    for name in ["temperature_gas", "theta_g"] {
        let path = dir.join(format!("{name}.png"));
        draw_snapshot_field(&path, &snap, name).unwrap();
        let (sd, colours) = inspect(&path, FieldPicture::for_variable(name).size);
        assert!(sd > 20.0, "{name}: luminance sd {sd}");
        assert!(colours > 100, "{name}: {colours} colours");
    }
    // Pressure with a non-square domain and a fixed range.
    let tall = GridGeometry { ny: 42, ..GRID };
    let p: Vec<f64> = (0..tall.n_cells())
        .map(|k| 50.33e6 + k as f64 * 1e3)
        .collect();
    let mut style = FieldPicture::for_variable("pressure");
    style.range = Some((50.0, 51.0));
    style.size = (600, 900);
    let path = dir.join("pressure_tall.png");
    draw_field(&path, &tall, 2.5e-3, &p, &style).unwrap();
    let (sd, _) = inspect(&path, (600, 900));
    assert!(sd > 20.0);
    // A uniform field still draws (degenerate colour range).
    let path = dir.join("uniform.png");
    draw_field(
        &path,
        &GRID,
        0.0,
        &vec![300.0; GRID.n_cells()],
        &FieldPicture::for_variable("temperature_solid"),
    )
    .unwrap();
    inspect(&path, (820, 700));
}

#[test]
fn bad_field_input_is_an_error_not_a_panic() {
    let (_keep, dir) = out_dir();
    let path = dir.join("bad.png");
    let e = draw_field(
        &path,
        &GRID,
        0.0,
        &[1.0, 2.0],
        &FieldPicture::for_variable("theta_g"),
    );
    assert!(matches!(e, Err(PictureError::Input { .. })));
    let snap = FieldSnapshot::new(0.0, GRID);
    assert!(draw_snapshot_field(&path, &snap, "theta_g").is_err());
    assert!(draw_history(&path, &[], &HistoryPicture::default()).is_err());
    let nan = vec![f64::NAN; GRID.n_cells()];
    draw_field(
        &path,
        &GRID,
        0.0,
        &nan,
        &FieldPicture::for_variable("theta_g"),
    )
    .unwrap();
}

#[test]
fn particle_picture_with_mass_colours_and_arrows() {
    let (_keep, dir) = out_dir();
    // 2 × 2 particles per cell, a swirl of velocity, a burnt-down centre.
    let (mut x, mut y, mut m, mut vx, mut vy, mut t) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    let c = 0.0127;
    for j in 0..2 * GRID.ny {
        for i in 0..2 * GRID.nx {
            let px = (i as f64 + 0.5) * GRID.dx / 2.0;
            let py = (j as f64 + 0.5) * GRID.dy / 2.0;
            let r = ((px - c).powi(2) + (py - c).powi(2)).sqrt();
            if r < 1.5e-3 {
                continue; // burnt and deleted
            }
            x.push(px);
            y.push(py);
            m.push(6.7e-4 * (1.0 - (-r / 3e-3).exp()));
            vx.push(-(py - c) * 300.0);
            vy.push((px - c) * 300.0);
            t.push(300.0);
        }
    }
    let snap = ParticleSnapshot {
        time: 3.2e-3,
        x: x.into(),
        y: y.into(),
        mass: m.into(),
        vx: vx.into(),
        vy: vy.into(),
        temperature: t.into(),
    };
    let style = ParticlePicture {
        colour_by: ParticleColour::Mass,
        ..ParticlePicture::default()
    };
    let path = dir.join("particles.png");
    draw_particles(&path, &GRID, &snap, &style).unwrap();
    let (sd, colours) = inspect(&path, style.size);
    assert!(sd > 20.0, "sd {sd}");
    assert!(colours > 50, "{colours} colours");
    // All burnt: still a picture, with no arrows.
    let empty = ParticleSnapshot {
        time: 5e-3,
        ..Default::default()
    };
    let path = dir.join("particles_empty.png");
    draw_particles(&path, &GRID, &empty, &style).unwrap();
    inspect(&path, style.size);
}

#[test]
fn history_picture_of_an_ignition() {
    let (_keep, dir) = out_dir();
    let rows: Vec<HistoryRow> = (0..=400)
        .map(|k| {
            let t = k as f64 * 2.5e-5;
            let go = 1.0 / (1.0 + (-(t - 6e-3) / 1e-4).exp());
            HistoryRow {
                time_s: t,
                dt_s: 2.5e-5,
                dt_limiter: "cfl_solid".to_owned(),
                max_tg_k: 300.0 + 350.0 * (-t / 2e-3).exp() + 1100.0 * go,
                max_ts_k: 300.0 + 300.0 * (-t / 3e-3).exp() + 600.0 * go,
                solid_mass_kg_per_m: 1.18 * (1.0 - go),
                gas_mass_kg_per_m: 1e-3 + 1.18 * go,
                gas_outflow_kg_per_m: 0.0,
                energy_j_per_m: 0.0,
            }
        })
        .collect();
    let style = HistoryPicture::default();
    let path = dir.join("history.png");
    draw_history(&path, &rows, &style).unwrap();
    let (sd, _) = inspect(&path, style.size);
    assert!(sd > 10.0, "sd {sd}");
    // A NO GO history (0.2 % lost): the GO threshold line (orange) is still in the picture.
    let no_go: Vec<HistoryRow> = rows
        .iter()
        .map(|r| HistoryRow {
            solid_mass_kg_per_m: 1.18 * (1.0 - 0.002 * (r.time_s / 1e-2)),
            ..r.clone()
        })
        .collect();
    let path = dir.join("history_no_go.png");
    let count_orange = |path: &Path| {
        image::open(path)
            .unwrap()
            .to_rgb8()
            .pixels()
            .filter(|p| p.0 == [230, 120, 0])
            .count()
    };
    draw_history(&path, &no_go, &style).unwrap();
    let with_line = count_orange(&path);
    let none = HistoryPicture {
        go_threshold: None,
        ..HistoryPicture::default()
    };
    draw_history(&path, &no_go, &none).unwrap();
    assert!(with_line > 300, "{with_line} threshold pixels");
    assert_eq!(count_orange(&path), 0);
    // One row only: degenerate time axis.
    let path = dir.join("history_one.png");
    draw_history(&path, &rows[..1], &style).unwrap();
    inspect(&path, style.size);
}

/// Particles of equal mass (the paper's grid before any burning) are one flat colour when
/// coloured by mass; the default picture colours them by temperature and shows the hot spot.
#[test]
fn particle_picture_of_equal_masses_shows_the_temperature() {
    let (_keep, dir) = out_dir();
    let (mut x, mut y, mut t) = (vec![], vec![], vec![]);
    let c = 0.0127;
    for j in 0..2 * GRID.ny {
        for i in 0..2 * GRID.nx {
            let px = (i as f64 + 0.5) * GRID.dx / 2.0;
            let py = (j as f64 + 0.5) * GRID.dy / 2.0;
            let r2 = (px - c).powi(2) + (py - c).powi(2);
            x.push(px);
            y.push(py);
            t.push(300.0 + 700.0 * (-r2 / (3e-3f64).powi(2)).exp());
        }
    }
    let n = x.len();
    let snap = ParticleSnapshot {
        time: 1e-4,
        x: x.into(),
        y: y.into(),
        mass: vec![6.7e-4; n].into(),
        vx: vec![0.0; n].into(),
        vy: vec![0.0; n].into(),
        temperature: t.into(),
    };
    let by_t = ParticlePicture::default();
    assert_eq!(by_t.colour_by, ParticleColour::Temperature);
    let by_m = ParticlePicture {
        colour_by: ParticleColour::Mass,
        ..ParticlePicture::default()
    };
    let (pt, pm) = (dir.join("equal_mass_t.png"), dir.join("equal_mass_m.png"));
    draw_particles(&pt, &GRID, &snap, &by_t).unwrap();
    draw_particles(&pm, &GRID, &snap, &by_m).unwrap();
    let (_, colours_t) = inspect(&pt, by_t.size);
    let (_, colours_m) = inspect(&pm, by_m.size);
    // The text and the colour bar are the same in both; the dots add the temperature colours.
    assert!(
        colours_t > colours_m + 40,
        "by temperature {colours_t} colours, by mass {colours_m}"
    );
}
