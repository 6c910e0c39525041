//! Library half of `cargo xtask`: the study logic, kept apart from the command line so
//! that it can be tested with synthetic verdict functions.

pub mod bisect;
pub mod cache;
pub mod plots;
pub mod report;
pub mod robustness;
pub mod study;
pub mod sweep;
pub mod tasks;
