//! Darcy flow through a fixed bed between two pressure boundaries.
//!
//! Steady, inertia-free gas momentum with the solid at rest:
//! 0 = −θg ∂p/∂x − θsθg Kgs ug, so ug = −∂p/∂x/(θs Kgs); with ρg = Bg p/T the mass
//! flux G = θg ρg ug is constant and integrates to
//! G = θg Bg (pL² − pR²) / (2 T θs Kgs L).

mod common;

use common::*;
use ignis_grid::{BoundaryCondition, Grid};
use ignis_solver::{Params, ReactionModel};

#[test]
fn fixed_bed_flux_matches_drag_law() {
    let m = material();
    // 290 K: cold regime of (17), Kgs = 8.6276e8 kg m⁻³ s⁻¹ independent of the slip.
    let (t, theta_s, p_l, p_r) = (290.0, 0.5, 1.1e6, 1.0e6);
    let (n, l) = (40, 0.01);
    let grid = Grid::new(n, 1, l, l / n as f64, [0.0, 0.0]).unwrap();
    let mut b = pressure_box(p_r, t);
    b.left = BoundaryCondition::Pressure {
        pressure: p_l,
        temperature: t,
    };
    b.bottom = BoundaryCondition::Wall;
    b.top = BoundaryCondition::Wall;
    let params = Params {
        solid_fixed: true,
        reaction: ReactionModel::Inert,
        ..Params::default()
    };
    let mut model = mixture_model(grid, b, m, params, theta_s, p_r, t, [0.0; 2], [0.0; 2], 2);
    let kgs = m.drag_coefficient(t, 1.0 - theta_s, 1.0, 0.0);
    let g_exact =
        (1.0 - theta_s) * m.eos_bg * (p_l * p_l - p_r * p_r) / (2.0 * t * theta_s * kgs * l);
    // Run with the model's own Δt control to 10 pressure-diffusion times
    // L² θs Kgs / p (≈ 0.04 s).
    let t_end = 10.0 * l * l * theta_s * kgs / p_r;
    let mut dt: f64 = 1e-6;
    let mut steps = 0;
    while model.time() < t_end {
        dt = model.step(dt.min(t_end - model.time())).unwrap().dt_next;
        steps += 1;
    }
    let (fx, _) = model.gas_mass_flux();
    let area = grid.dy();
    let mut worst = 0.0f64;
    for i in 0..=n {
        let g = fx[grid.xface(i, 0)] / area;
        worst = worst.max((g - g_exact).abs() / g_exact);
    }
    eprintln!(
        "Darcy: G exact {g_exact:.6e} kg/(m² s), worst face error {:.3e} ({steps} steps)",
        worst
    );
    // Issue 4: steady flux within 1 % of the drag-law value, on every face.
    assert!(worst <= 0.01, "worst relative flux error {worst}");
}
