//! The ignis driver: case files, command line, run loop and output.

pub mod plotting;
pub mod checkpoint;
pub mod diagnostics;
pub mod output;
pub mod overrides;
