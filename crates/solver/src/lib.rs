//! The coupled two-phase time step of ignis (DESIGN.md "Recommended time step").

pub mod exchange;
pub mod pressure;
