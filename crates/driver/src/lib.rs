//! The ignis driver: case files, command line, run loop and output.

pub mod plotting;
pub mod laws_cmd;
pub mod checkpoint;
pub mod diagnostics;
pub mod output;
pub mod overrides;
