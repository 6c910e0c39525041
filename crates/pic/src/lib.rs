//! Solid explosive on material points: particles, shape functions and the
//! particle–grid transfers of docs/equations.md §6 (the paper's equations (19)–(24)).
//!
//! This crate owns the Lagrangian side of the two-phase model: where the solid is,
//! how fast it moves, its temperature and its deviatoric stress history. It knows
//! nothing of the gas, the pressure equation or the exchange laws — the solver takes
//! nodal and cell sums from here, advances the grid, and hands back new nodal
//! velocities (and temperatures) to interpolate onto the particles.
//!
//! Plane strain, per unit depth: every mass is kg/m, every volume m³/m = m².
//!
//! # Main types
//! | type | what |
//! |---|---|
//! | [`Particles`] | struct of arrays (columns `x, y, vx, vy, mass, mass0, volume, volume0, temperature, tau_xx, tau_xy, tau_yy, strain_rate_xx/_xy/_yy`), read with `p.x()`, write with `p.x_mut()`, several at once with [`Particles::columns`] / [`Particles::columns_mut`]; serde for checkpoints |
//! | [`CellSeed`], [`Particles::seed`], [`Particles::seed_rect`] | n × n particles per cell |
//! | [`ShapeFunction`], [`Bilinear`], [`Stencil`] | tensor-product shape functions, exact gradients |
//! | [`SolidParams`] | G, Y, μ2, μ of (6), (22), (23) |
//! | [`TransferParams`] | PIC blend α, spent-particle threshold, sort trigger |
//! | [`Transfer`] | the workspace: owns all scratch, runs every transfer; allocate once |
//! | [`NodeFields`] | nodal Σ m S, momentum, velocity (20), temperature, volume, force (24) |
//! | [`CellFields`] | per-cell solid mass, momentum, mass-weighted temperature, volume |
//! | [`NodeUpdate`] | the solver's new nodal velocity (and temperature) for (19) |
//! | [`CellSums`] | caller-owned per-cell sums of what left the particles (burnt, deleted, outflow) |
//! | [`BurnRate`] | per-cell, per-particle or uniform burn rate R (1/s) |
//! | [`stress`] | pointwise kernels: deviatoric update (22), von Mises cap (23), viscous stress |
//!
//! # One time step (the solver's call sequence)
//! ```text
//! set-up:   let mut particles = Particles::seed_rect(&grid, 2, lo, hi, seed)?;
//!           let mut pic = Transfer::new(&grid, &boundaries, solid, TransferParams::default())?;
//!           let mut nodes = NodeFields::new(&grid);  let mut cells = CellFields::new(&grid);
//!           let mut to_gas = CellSums::new(&grid);
//! each step:
//!  1. pic.particles_to_grid(&particles, &mut nodes);    // m, m·u, u (20), T, V, force (24)
//!     pic.nodes_to_cells(&nodes, &mut cells);           // or pic.particles_to_cells(..)
//!     // solver: θs = cells.mass / (ρs(p, cells.temperature) V); nodal accelerations
//!     //         from nodes.force / nodes.mass, drag, −θs∇p; new nodal velocity u*.
//!  2. to_gas.clear();
//!     pic.burn(&mut particles, BurnRate::PerCell(&r), dt, &mut to_gas);  // m ← m e^{−RΔt}
//!  3. pic.grid_to_particles(&mut particles, &nodes,
//!         &NodeUpdate { velocity_x: &ux, velocity_y: &uy, temperature: Some(&t_new) },
//!         dt, &mut to_gas);                              // (19), (21), (22)+(23), x += Δt u*
//!     // to_gas now holds, per cell, the mass, momentum, Σ m T and kinetic energy that
//!     // left the solid this step (burnt, spent particles deleted, outflow through open
//!     // sides): the solver adds them to the gas.
//!  4. particles.set_volume_from_cell_density(&grid, &rho_s_cell);  // V_p = m_p / ρs
//! ```
//! `burn` may equally come after `grid_to_particles`; both only add into `to_gas`.
//! Nothing in steps 1–4 allocates once the buffers have reached their high-water mark
//! (the first step; later only if the particles spread over more nodes per chunk than
//! ever before, which the automatic sort prevents).
//!
//! # Determinism
//! Every transfer gives the same bits for any number of rayon threads: particles are
//! processed in chunks of a fixed size ([`CHUNK`]); each chunk scatters into its own
//! window of the grid, and the windows are summed node by node in chunk order. No
//! atomics, no thread-count-dependent partition. See docs/numerics.md.
//!
//! # Conventions
//! - Deviatoric stress is the 2-D deviator of (7) (nd = 2): `τ = (τxx, τxy, τyy)`
//!   with `τxx + τyy = 0` preserved by (22); τzz is identically zero and not stored.
//! - Norm of the von Mises cap (23): `|τ| = √(τ:τ) = √(τxx² + τyy² + 2τxy²)`, compared with
//!   `Y` directly. (The 3-D von Mises stress `√(3/2 s:s)` would correspond to a uniaxial
//!   yield stress `√(3/2)·Y`.)
//! - Temperature is carried per particle; the transfers move `m·T`, which is the enthalpy
//!   up to the affine map (10) `h = h^f + Cp (T − T^f)`, so enthalpy is conserved with it.
//! - Viscous stress of (6) with the dissipative sign `+μ2 tr(ε̇) I + 2μ dev(ε̇)` (the paper
//!   prints `−μ2 tr ε̇`, which would feed energy in; see [`stress::viscous`]).
//! - Particle order is not stable: `burn` and `grid_to_particles` delete, remove and
//!   re-sort particles. Per-particle arrays a caller keeps (e.g. for
//!   [`BurnRate::PerParticle`]) must be rebuilt after those calls.
//! - Walls and pressure sides that hold the solid clamp particles onto the side; open
//!   sides (pressure sides with a free solid, A14) remove them into the caller's
//!   [`CellSums`].

pub mod burn;
pub mod implicit;
pub mod particles;
pub mod shape;
pub mod stress;
pub mod transfer;

mod params;
mod scatter;

pub use burn::{BurnInfo, BurnRate};
pub use implicit::{NodalStiffness, StressLinearisation};
pub use params::{PicError, SolidParams, TransferParams};
pub use particles::{CellSeed, Columns, ColumnsMut, Particles, Totals, COLUMN_NAMES, N_COLUMNS};
pub use scatter::CHUNK;
pub use shape::{Bilinear, ShapeFunction, Stencil};
pub use transfer::{node_share, CellFields, CellSums, G2pInfo, NodeFields, NodeUpdate, Transfer};
