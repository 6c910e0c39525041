//! Case files: one RON document describing one run.
//!
//! A case is the crates' own parameter structs put together ([`ignis_laws::Material`],
//! [`ignis_grid::Boundaries`], [`ignis_solver::Params`]), plus what only a run has: the
//! grid size, the initial state, hot spots, the end time, the output schedule and the
//! GO/NO-GO criterion. Every struct denies unknown fields, so a misspelt field is an
//! error, not a silently ignored setting. Fields with a default may be omitted.
//!
//! Stable paths (scripts and `--set` depend on them): `initial.theta_g`,
//! `initial.temperature`, `initial.pressure`, `end_time`, `hot_spots.temperature`
//! (the target temperature of every hot spot).
//!
//! # Initial state
//! `initial` is uniform over the domain, except in its `regions` (applied in order, a later
//! region wins where they overlap), each of which may override the pressure, temperature,
//! gas volume fraction and velocities of the cells whose centres it contains (a shock tube's
//! two states). A gas volume fraction of exactly 1 means *no solid* in those cells (no
//! particles are seeded): `theta_g: 1.0` everywhere gives a gas-only problem. Otherwise θg must
//! lie in (0, 1).
//!
//! # Validation
//! [`Case::validate`] returns every semantic problem as a
//! [`crate::diagnostics::ValidationError`] (field path and what is allowed);
//! [`crate::run::load_case`] turns them into `FILE:LINE:COL: message` diagnostics.

use ignis_grid::{Boundaries, BoundaryCondition, Grid, Side};
use ignis_laws::Material;
use ignis_solver::Params;
use serde::{Deserialize, Serialize};

use crate::diagnostics::{ValidationError, Validator};

/// A whole case file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Free-text title, shown in pictures and file metadata. Default empty.
    #[serde(default)]
    pub title: String,
    /// Grid and domain.
    pub grid: GridSpec,
    /// Material parameters; any field may be overridden, the rest default to PBX 9501.
    #[serde(default)]
    pub material: Material,
    /// Initial state.
    pub initial: Initial,
    /// Boundary conditions per side and reduced-coupling layers (decision A9).
    pub boundaries: Boundaries,
    /// Hot spots heated at the start of the run (decision A8). Default none.
    #[serde(default)]
    pub hot_spots: Vec<HotSpot>,
    /// Simulated time at which the run ends (s), > 0.
    pub end_time: f64,
    /// What is written, and when.
    #[serde(default)]
    pub output: OutputSpec,
    /// Numerical parameters.
    #[serde(default)]
    pub numerics: Numerics,
    /// The GO/NO-GO criterion (decision A11).
    #[serde(default)]
    pub verdict: VerdictSpec,
}

/// Grid size and domain extent; the origin is the lower-left corner `(0, 0)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Cells along x, >= 1 (the paper's "22 × 22 grid nodes" are 21 × 21 cells).
    pub nx: usize,
    /// Cells along y, >= 1.
    pub ny: usize,
    /// Domain width (m), > 0.
    pub lx: f64,
    /// Domain height (m), > 0.
    pub ly: f64,
}

/// The initial state: uniform, except in `regions`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// Pressure (Pa), shared by both phases, > 0.
    pub pressure: f64,
    /// Temperature of both phases (K), > 0.
    pub temperature: f64,
    /// Gas volume fraction θg, in (0, 1); exactly 1 means no solid (gas only).
    pub theta_g: f64,
    /// Gas velocity (m/s). Default (0, 0).
    #[serde(default)]
    pub velocity_gas: [f64; 2],
    /// Solid velocity (m/s). Default (0, 0).
    #[serde(default)]
    pub velocity_solid: [f64; 2],
    /// Regions where the state differs from the uniform one, applied in order. Default none.
    #[serde(default)]
    pub regions: Vec<InitialRegion>,
}

/// A part of the domain with its own initial state; unset fields keep the value of the
/// uniform state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialRegion {
    /// The cells concerned.
    pub region: Region,
    /// Pressure (Pa), > 0. Default: `initial.pressure`.
    #[serde(default)]
    pub pressure: Option<f64>,
    /// Temperature of both phases (K), > 0. Default: `initial.temperature`.
    #[serde(default)]
    pub temperature: Option<f64>,
    /// Gas volume fraction, in (0, 1], 1 = no solid. Default: `initial.theta_g`.
    #[serde(default)]
    pub theta_g: Option<f64>,
    /// Gas velocity (m/s). Default: `initial.velocity_gas`.
    #[serde(default)]
    pub velocity_gas: Option<[f64; 2]>,
    /// Solid velocity (m/s). Default: `initial.velocity_solid`.
    #[serde(default)]
    pub velocity_solid: Option<[f64; 2]>,
}

/// A set of cells.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Region {
    /// One cell, by index (`i` along x, `j` along y, from 0 at the lower left).
    Cell {
        /// Column, `0..nx`.
        i: usize,
        /// Row, `0..ny`.
        j: usize,
    },
    /// Every cell whose centre lies in the rectangle `[x0, x1] × [y0, y1]` (m, in domain
    /// coordinates with the origin at the lower-left corner; the rectangle must lie in the
    /// domain and contain at least one cell centre).
    Rect {
        /// Left edge (m).
        x0: f64,
        /// Bottom edge (m).
        y0: f64,
        /// Right edge (m).
        x1: f64,
        /// Top edge (m).
        y1: f64,
    },
    /// Every cell whose centre lies in the rectangle of size `size` (m) centred on `centre`
    /// (m, domain coordinates): a region given in metres, which stays put and keeps its size
    /// when the grid changes (e.g. `Box(centre: (0.0127, 0.0127), size: (1.2e-3, 1.2e-3))`
    /// is the centre cell on 21 × 21 cells of a 25.4 mm square and the four centre cells on
    /// 42 × 42). It must lie in the domain and contain at least one cell centre.
    Box {
        /// Centre `(x, y)` (m).
        centre: [f64; 2],
        /// Width and height `(w, h)` (m), > 0.
        size: [f64; 2],
    },
}

impl Region {
    /// The region as a rectangle `(x0, y0, x1, y1)` in metres, if it is given in metres.
    pub fn rectangle(&self) -> Option<(f64, f64, f64, f64)> {
        match *self {
            Region::Cell { .. } => None,
            Region::Rect { x0, y0, x1, y1 } => Some((x0, y0, x1, y1)),
            Region::Box { centre, size } => Some((
                centre[0] - 0.5 * size[0],
                centre[1] - 0.5 * size[1],
                centre[0] + 0.5 * size[0],
                centre[1] + 0.5 * size[1],
            )),
        }
    }
}

fn default_heating_time() -> f64 {
    1e-4
}

/// A hot spot: cells heated from `t = 0` to `heating_time` so that, without reaction
/// or exchange with the surroundings, they would reach `temperature` (decision A8:
/// volumetric source `q_k = θk ρk Cpk (T_hot − T0)/t_heat` in each phase, with T0 the cell's
/// initial temperature and θk ρk the phase's mass per volume in the cell at the start of each
/// step: each phase heats at the rate `(T_hot − T0)/t_heat`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HotSpot {
    /// The heated cells.
    pub region: Region,
    /// Target ("initial hot-spot") temperature (K), > 0. A value below the initial
    /// temperature cools the cells.
    pub temperature: f64,
    /// Heating duration (s), > 0. Default 1e-4 (paper).
    #[serde(default = "default_heating_time")]
    pub heating_time: f64,
}

/// Output schedule. The initial and final states are always written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputSpec {
    /// Interval between field records in `fields.nc` (s), > 0. Default 5e-4. Steps are
    /// shortened to end exactly on every multiple of it.
    pub interval: f64,
    /// Extra times at which fields are written (s), >= 0. Default none.
    pub times: Vec<f64>,
    /// Times at which PNG pictures are drawn (s), >= 0: θg, Tg and the particles
    /// (coloured by temperature, with velocity arrows). Default none; the final state is always
    /// drawn.
    pub pictures: Vec<f64>,
    /// Whether particle snapshots (`particles.nc`) are written with each field record.
    /// Default true.
    pub particles: bool,
    /// A `history.csv` row every this many steps, >= 1 (plus one at every field record and
    /// one at the end). Default 10.
    pub history_every: u64,
    /// Interval between checkpoints for `--resume` and `--restart-at` (s of simulated time),
    /// positive and at least `end_time / 1000`; a checkpoint is written at t = 0, after the
    /// first step that reaches each multiple, and at the end, and every one is kept in
    /// `checkpoints/`. Default 1e-3.
    pub checkpoint_interval: f64,
    /// VTK files for ParaView written with each field record (`particles.pvd` +
    /// `vtk/particles_NNNNNN.vtu`, and with `all` also `fields.pvd` + `vtk/fields_NNNNNN.vti`):
    /// `none`, `particles` or `all`. Default `none`.
    #[serde(default)]
    pub vtk: crate::output::vtk::VtkOutput,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            interval: 5e-4,
            times: Vec::new(),
            pictures: Vec::new(),
            particles: true,
            history_every: 10,
            checkpoint_interval: 1e-3,
            vtk: crate::output::vtk::VtkOutput::None,
        }
    }
}

/// Numerical parameters of the run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Numerics {
    /// Particles per cell along each axis (n × n per cell), in 1..=8. Default 2.
    pub particles_per_cell: usize,
    /// First time step (s), > 0. Default `None`: a tenth of the smallest of the elastic
    /// CFL, advective CFL and viscous bounds of the initial state (the solver's growth limit
    /// then ramps Δt up to its own recommendation within a few tens of steps).
    pub initial_dt: Option<f64>,
    /// Upper bound on every time step (s), > 0. Default `None` (no bound).
    pub max_dt: Option<f64>,
    /// Smallest acceptable time step (s), > 0: when the solver recommends less (a collapsing
    /// Δt), the run fails (exit 3) instead of crawling on. Default 1e-15.
    pub min_dt: f64,
    /// Largest number of steps; more is a failure (exit 3). Default `None` (no limit).
    pub max_steps: Option<u64>,
    /// How many times a rejected step is retried with half the Δt before the run fails
    /// (exit 3), in 0..=60. Default 12.
    pub max_retries: u32,
    /// Which solid mass sizes the hot-spot source on the solid (decision A8, docs/model.md).
    /// Default [`HotSpotSolidMass::Smooth`].
    pub hot_spot_solid_mass: HotSpotSolidMass,
    /// The solver's own parameters ([`ignis_solver::Params`]: linear solver, tolerances,
    /// CFL factors, advection scheme, reaction model, ...). Default: the solver's defaults.
    pub solver: Params,
}

/// Which solid mass of a hot-spot cell sizes its solid source `q_s = (Ms/V) Cps (T_hot −
/// T0)/t_heat` (decision A8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HotSpotSolidMass {
    /// The smooth (node → cell) solid of the volume fraction. Default. Where the cell has
    /// no particles of its own but smooth solid — the hot cell once it has burnt out — the
    /// exchange has no solid to heat and gives the source to the cell's gas.
    #[default]
    Smooth,
    /// The solid the exchange heats (the particles in the cell view): the solid heats at
    /// exactly (T_hot − T0)/t_heat and a cell without particles gets no solid source.
    Exchange,
}

impl Default for Numerics {
    fn default() -> Self {
        Self {
            particles_per_cell: 2,
            initial_dt: None,
            max_dt: None,
            min_dt: 1e-15,
            max_steps: None,
            max_retries: 12,
            hot_spot_solid_mass: HotSpotSolidMass::Smooth,
            solver: Params::default(),
        }
    }
}

/// The GO/NO-GO criterion (decision A11).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VerdictSpec {
    /// GO once the solid not consumed by the reaction (in the domain plus what left through
    /// open sides) is below this fraction of the initial solid mass, in (0, 1). Default
    /// 0.98: GO once 2 % has burnt, about nine cells' worth on the 21 × 21 paper grid
    /// (decision A11).
    pub solid_fraction: f64,
    /// Stop the run as soon as the verdict is GO (it cannot change afterwards). With false
    /// the run goes on to burn-out (99 % of the initial solid consumed, with
    /// `stop_on_burnout`) or `end_time`. Default true.
    pub stop_on_go: bool,
    /// Stop a run past GO at burn-out (99 % of the initial solid consumed); with false it
    /// goes on to `end_time` (the burn-out time is reported either way). Default true.
    pub stop_on_burnout: bool,
    /// Which solid the criterion counts. Default `total` (the paper's: all the solid).
    pub basis: VerdictBasis,
}

/// The solid the GO criterion counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VerdictBasis {
    /// All the solid: GO once `1 − solid_fraction` of the initial solid has been consumed
    /// (the paper's criterion). A hot spot that holds that much solid meets it on its own,
    /// without any spread; [`Case::warnings`] says so.
    #[default]
    Total,
    /// Only the solid outside the hot-spot cells: GO once the solid in the cells that are not
    /// heated (plus what left through open sides) is below `solid_fraction` of its initial
    /// mass, so the hot spot's own burning never counts, whatever its size.
    OutsideHotSpots,
}

impl Default for VerdictSpec {
    fn default() -> Self {
        Self {
            solid_fraction: 0.98,
            stop_on_go: true,
            stop_on_burnout: true,
            basis: VerdictBasis::Total,
        }
    }
}

/// The initial state of one cell, after the regions are applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellState {
    /// Pressure (Pa).
    pub pressure: f64,
    /// Temperature of both phases (K).
    pub temperature: f64,
    /// Gas volume fraction (1 = no solid).
    pub theta_g: f64,
    /// Gas velocity (m/s).
    pub velocity_gas: [f64; 2],
    /// Solid velocity (m/s).
    pub velocity_solid: [f64; 2],
}

fn region_errors(v: &mut Validator, path: &str, region: &Region, g: &GridSpec) {
    match *region {
        Region::Cell { i, j } => v.check(i < g.nx && j < g.ny, path, || {
            format!(
                "cell ({i}, {j}) is outside the grid: valid i is 0..={}, j is 0..={} \
                 (a region in metres, `Box(centre: (x, y), size: (w, h))`, stays put when the grid changes)",
                g.nx.saturating_sub(1),
                g.ny.saturating_sub(1)
            )
        }),
        Region::Box { size, .. } if !(size[0] > 0.0 && size[1] > 0.0) => {
            v.check(false, path, || {
                format!(
                    "size ({}, {}) m: width and height must be > 0",
                    size[0], size[1]
                )
            });
        }
        Region::Rect { .. } | Region::Box { .. } => {
            let (x0, y0, x1, y1) = region.rectangle().expect("a region in metres");
            let inside = |x: f64, l: f64| x.is_finite() && (0.0..=l).contains(&x);
            if !(inside(x0, g.lx) && inside(x1, g.lx) && inside(y0, g.ly) && inside(y1, g.ly)) {
                v.check(false, path, || {
                    format!(
                        "rectangle [{x0}, {x1}] × [{y0}, {y1}] m must lie in the domain [0, {}] × [0, {}] m",
                        g.lx, g.ly
                    )
                });
            } else if x1 <= x0 || y1 <= y0 {
                v.check(false, path, || "needs x1 > x0 and y1 > y0".into());
            } else if region_cells(region, g).is_empty() {
                v.check(false, path, || {
                    format!(
                        "contains no cell centre (the cells are {:e} m × {:e} m, their centres at odd multiples of half of that)",
                        g.lx / g.nx as f64,
                        g.ly / g.ny as f64
                    )
                });
            }
        }
    }
}

/// The cells (`i + nx·j`) of `region` on grid `g` (empty if it lies outside).
pub fn region_cells(region: &Region, g: &GridSpec) -> Vec<usize> {
    match *region {
        Region::Cell { i, j } => {
            if i < g.nx && j < g.ny {
                vec![i + g.nx * j]
            } else {
                Vec::new()
            }
        }
        Region::Rect { .. } | Region::Box { .. } => {
            let (x0, y0, x1, y1) = region.rectangle().expect("a region in metres");
            let (dx, dy) = (g.lx / g.nx as f64, g.ly / g.ny as f64);
            let mut cells = Vec::new();
            for j in 0..g.ny {
                for i in 0..g.nx {
                    let (xc, yc) = ((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dy);
                    if (x0..=x1).contains(&xc) && (y0..=y1).contains(&yc) {
                        cells.push(i + g.nx * j);
                    }
                }
            }
            cells
        }
    }
}

impl Case {
    /// The grid the case describes.
    ///
    /// # Errors
    /// A [`ValidationError`] at `grid` for an invalid size (validated cases never fail).
    pub fn make_grid(&self) -> Result<Grid, ValidationError> {
        Grid::new(
            self.grid.nx,
            self.grid.ny,
            self.grid.lx,
            self.grid.ly,
            [0.0, 0.0],
        )
        .map_err(|e| ValidationError::new("grid", e.to_string()))
    }

    /// Every semantic problem of the case, in field order (`Ok` if it is valid).
    ///
    /// # Errors
    /// The list of problems, each a field path and what is allowed.
    pub fn validate(&self) -> Result<(), Vec<ValidationError>> {
        let mut v = Validator::new();
        let g = &self.grid;
        v.check(g.nx >= 1, "grid.nx", || {
            format!("must be >= 1 cell, got {}", g.nx)
        });
        v.check(g.ny >= 1, "grid.ny", || {
            format!("must be >= 1 cell, got {}", g.ny)
        });
        v.check(g.nx.saturating_mul(g.ny) <= 4_000_000, "grid", || {
            format!("nx × ny must be at most 4e6 cells, got {} × {}", g.nx, g.ny)
        });
        v.positive("grid.lx", g.lx, "m");
        v.positive("grid.ly", g.ly, "m");
        if let Err(e) = self.material.validate() {
            match e {
                ignis_laws::LawError::InvalidParameter {
                    field,
                    value,
                    expected,
                } => v.check(false, format!("material.{field}"), || {
                    format!("must be {expected}, got {value}")
                }),
                other => v.check(false, "material", || other.to_string()),
            }
        }
        let i = &self.initial;
        v.positive("initial.pressure", i.pressure, "Pa");
        v.positive("initial.temperature", i.temperature, "K");
        check_theta(&mut v, "initial.theta_g", i.theta_g);
        for (name, u) in [
            ("initial.velocity_gas", i.velocity_gas),
            ("initial.velocity_solid", i.velocity_solid),
        ] {
            v.check(u.iter().all(|x| x.is_finite()), name, || {
                format!("must be finite, got {u:?}")
            });
        }
        for (k, r) in i.regions.iter().enumerate() {
            let p = |f: &str| format!("initial.regions[{k}].{f}");
            region_errors(&mut v, &p("region"), &r.region, g);
            if let Some(x) = r.pressure {
                v.positive(p("pressure"), x, "Pa");
            }
            if let Some(x) = r.temperature {
                v.positive(p("temperature"), x, "K");
            }
            if let Some(x) = r.theta_g {
                check_theta(&mut v, &p("theta_g"), x);
            }
            for (name, u) in [
                ("velocity_gas", r.velocity_gas),
                ("velocity_solid", r.velocity_solid),
            ] {
                if let Some(u) = u {
                    v.check(u.iter().all(|x| x.is_finite()), p(name), || {
                        format!("must be finite, got {u:?}")
                    });
                }
            }
        }
        if let Err((field, message)) = self.boundaries.validate() {
            v.check(false, format!("boundaries.{field}"), || message);
        }
        for (k, layer) in self.boundaries.reduced_coupling.iter().enumerate() {
            let across = match layer.side {
                Side::Left | Side::Right => g.nx,
                Side::Bottom | Side::Top => g.ny,
            };
            v.check(
                layer.layers <= across,
                format!("boundaries.reduced_coupling[{k}].layers"),
                || {
                    format!(
                        "must be at most {across} (the cells across the grid), got {}",
                        layer.layers
                    )
                },
            );
        }
        for (k, h) in self.hot_spots.iter().enumerate() {
            let p = |f: &str| format!("hot_spots[{k}].{f}");
            v.positive(p("temperature"), h.temperature, "K");
            v.positive(p("heating_time"), h.heating_time, "s");
            region_errors(&mut v, &p("region"), &h.region, g);
        }
        v.positive("end_time", self.end_time, "s");
        let o = &self.output;
        v.positive("output.interval", o.interval, "s");
        v.positive("output.checkpoint_interval", o.checkpoint_interval, "s");
        if o.interval.is_finite() && o.interval > 0.0 && self.end_time.is_finite() {
            v.check(self.end_time / o.interval <= 1e6, "output.interval", || {
                format!(
                    "gives more than 1e6 records before end_time = {} s",
                    self.end_time
                )
            });
        }
        if o.checkpoint_interval.is_finite()
            && o.checkpoint_interval > 0.0
            && self.end_time.is_finite()
        {
            // Every checkpoint is kept (for --restart-at): bound their number.
            v.check(
                self.end_time / o.checkpoint_interval <= 1000.0,
                "output.checkpoint_interval",
                || {
                    format!(
                        "gives more than 1000 checkpoints before end_time = {} s (each is kept; a 21 × 21 one is ~0.6 MB); use at least {:e} s",
                        self.end_time,
                        self.end_time / 1000.0
                    )
                },
            );
        }
        if self.verdict.basis == VerdictBasis::OutsideHotSpots && !self.hot_spots.is_empty() {
            let cells = g.nx.saturating_mul(g.ny);
            let hot = self.hot_spot_cells_all().len();
            v.check(hot < cells, "verdict.basis", || {
                "`outside_hot_spots` needs cells outside the hot spots, but the hot spots cover every cell; use `total`".into()
            });
        }
        v.check(o.history_every >= 1, "output.history_every", || {
            format!("must be >= 1 step, got {}", o.history_every)
        });
        for (name, list) in [("output.times", &o.times), ("output.pictures", &o.pictures)] {
            for (k, &t) in list.iter().enumerate() {
                v.check(t.is_finite() && t >= 0.0, format!("{name}[{k}]"), || {
                    format!("must be >= 0 s, got {t}")
                });
            }
        }
        let n = &self.numerics;
        v.check(
            (1..=8).contains(&n.particles_per_cell),
            "numerics.particles_per_cell",
            || format!("must be in 1..=8, got {}", n.particles_per_cell),
        );
        if let Some(dt) = n.initial_dt {
            v.positive("numerics.initial_dt", dt, "s");
        }
        if let Some(dt) = n.max_dt {
            v.positive("numerics.max_dt", dt, "s");
        }
        v.positive("numerics.min_dt", n.min_dt, "s");
        v.check(n.max_retries <= 60, "numerics.max_retries", || {
            format!("must be in 0..=60, got {}", n.max_retries)
        });
        if let Err(e) = n.solver.validate() {
            match e {
                ignis_solver::SetupError::InvalidParameter {
                    field,
                    value,
                    expected,
                } => v.check(false, format!("numerics.solver.{field}"), || {
                    format!("must be {expected}, got {value}")
                }),
                other => v.check(false, "numerics.solver", || other.to_string()),
            }
        }
        v.in_open_range(
            "verdict.solid_fraction",
            self.verdict.solid_fraction,
            0.0,
            1.0,
            "",
        );
        v.finish()
    }

    /// Whether the GO criterion's burnt fraction equals the solid lost, 1 − m_s/m_s(0) of the
    /// solid in the domain (what `history.csv` gives): with `verdict.basis: total` and no
    /// solid leaving through open sides (`solid_at_pressure_sides: confined`, or no pressure
    /// side). Only then do pictures draw the GO threshold over the solid lost.
    pub fn go_fraction_is_solid_lost(&self) -> bool {
        self.verdict.basis == VerdictBasis::Total
            && !(self.has_open_side()
                && self.boundaries.solid_at_pressure_sides
                    == ignis_grid::SolidAtPressureSides::Free)
    }

    /// The cells of all hot spots (cell indices `i + nx·j`), sorted, each once.
    pub fn hot_spot_cells_all(&self) -> Vec<usize> {
        let mut all: Vec<usize> = (0..self.hot_spots.len())
            .flat_map(|k| self.hot_spot_cells(k))
            .collect();
        all.sort_unstable();
        all.dedup();
        all
    }

    /// Problems of a valid case that do not stop it but may not be what is meant, one
    /// sentence each: a hot spot holding at least `1 − verdict.solid_fraction` of the solid
    /// with `verdict.basis: total` (its own burning is GO without any spread).
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.verdict.basis == VerdictBasis::Total && !self.hot_spots.is_empty() {
            // Solid volume per cell, 1 − θg (the solid density is uniform initially).
            let cells = self.initial_cells();
            let solid: Vec<f64> = cells.iter().map(|c| 1.0 - c.theta_g).collect();
            let total: f64 = solid.iter().sum();
            let hot: f64 = self.hot_spot_cells_all().iter().map(|&c| solid[c]).sum();
            let need = 1.0 - self.verdict.solid_fraction;
            if total > 0.0 && hot >= need * total {
                out.push(format!(
                    "verdict: the hot-spot cells hold {:.2} % of the solid, at least the {:.2} % \
                     whose consumption is GO: the hot spot burning on its own is GO without any spread; \
                     `verdict: (basis: outside_hot_spots)` counts only the solid outside it",
                    100.0 * hot / total,
                    100.0 * need
                ));
            }
        }
        out
    }

    /// The cells of hot spot `k` (cell indices `i + nx·j`).
    ///
    /// # Panics
    /// Panics if `k` is out of range.
    pub fn hot_spot_cells(&self, k: usize) -> Vec<usize> {
        region_cells(&self.hot_spots[k].region, &self.grid)
    }

    /// The initial state of every cell (storage order `i + nx·j`), regions applied.
    pub fn initial_cells(&self) -> Vec<CellState> {
        let i = &self.initial;
        let uniform = CellState {
            pressure: i.pressure,
            temperature: i.temperature,
            theta_g: i.theta_g,
            velocity_gas: i.velocity_gas,
            velocity_solid: i.velocity_solid,
        };
        let mut cells = vec![uniform; self.grid.nx * self.grid.ny];
        for r in &i.regions {
            for c in region_cells(&r.region, &self.grid) {
                let s = &mut cells[c];
                s.pressure = r.pressure.unwrap_or(s.pressure);
                s.temperature = r.temperature.unwrap_or(s.temperature);
                s.theta_g = r.theta_g.unwrap_or(s.theta_g);
                s.velocity_gas = r.velocity_gas.unwrap_or(s.velocity_gas);
                s.velocity_solid = r.velocity_solid.unwrap_or(s.velocity_solid);
            }
        }
        cells
    }

    /// Whether any side is open (a constant-pressure boundary).
    pub fn has_open_side(&self) -> bool {
        Side::ALL
            .iter()
            .any(|&s| matches!(self.boundaries.side(s), BoundaryCondition::Pressure { .. }))
    }
}

fn check_theta(v: &mut Validator, path: &str, x: f64) {
    v.check(x > 0.0 && x <= 1.0, path, || {
        format!("must be in (0, 1) (or exactly 1 for a cell without solid), got {x}")
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> GridSpec {
        GridSpec {
            nx: n,
            ny: n,
            lx: 0.0254,
            ly: 0.0254,
        }
    }

    /// A box in metres covers the same area on every grid: the centre cell of 21², the four
    /// centre cells of 42², the nine of 63² (a cell index would move off-centre instead).
    #[test]
    fn a_box_in_metres_stays_put_when_the_grid_changes() {
        let w = 0.0254 / 21.0;
        let b = Region::Box {
            centre: [0.0127, 0.0127],
            size: [w, w],
        };
        for (n, expect) in [(21usize, 1usize), (42, 4), (63, 9), (11, 1)] {
            let cells = region_cells(&b, &grid(n));
            assert_eq!(cells.len(), expect, "{n}²: {cells:?}");
            // Every chosen cell centre is inside the box, and their mean is its centre.
            let dx = 0.0254 / n as f64;
            let (mut sx, mut sy) = (0.0, 0.0);
            for &c in &cells {
                let (xc, yc) = (
                    (c % n) as f64 * dx + 0.5 * dx,
                    (c / n) as f64 * dx + 0.5 * dx,
                );
                assert!((xc - 0.0127).abs() <= 0.5 * w && (yc - 0.0127).abs() <= 0.5 * w);
                sx += xc;
                sy += yc;
            }
            let k = cells.len() as f64;
            assert!((sx / k - 0.0127).abs() < 1e-12 && (sy / k - 0.0127).abs() < 1e-12);
        }
    }

    #[test]
    fn a_box_without_cell_centres_or_outside_the_domain_is_rejected() {
        let mut v = Validator::new();
        let tiny = Region::Box {
            centre: [0.0, 0.0127],
            size: [1e-5, 1e-5],
        };
        region_errors(&mut v, "hot_spots[0].region", &tiny, &grid(21));
        let zero = Region::Box {
            centre: [0.0127, 0.0127],
            size: [0.0, 1e-3],
        };
        region_errors(&mut v, "hot_spots[1].region", &zero, &grid(21));
        let errors = v.finish().unwrap_err();
        assert_eq!(errors.len(), 2, "{errors:?}");
        assert!(
            errors[0].message.contains("must lie in the domain"),
            "{errors:?}"
        );
        assert!(errors[1].message.contains("must be > 0"), "{errors:?}");
        let mut v = Validator::new();
        let between = Region::Box {
            centre: [0.0127 + 0.0254 / 42.0, 0.0127],
            size: [1e-5, 1e-5],
        };
        region_errors(&mut v, "r", &between, &grid(21));
        let e = v.finish().unwrap_err();
        assert!(e[0].message.contains("contains no cell centre"), "{e:?}");
    }
}
