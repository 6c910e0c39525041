//! The ignis driver: case files, command line, run loop and output.

pub mod case;
pub mod checkpoint;
pub mod compare_cmd;
pub mod diagnostics;
pub mod laws_cmd;
pub mod output;
pub mod overrides;
pub mod plotting;
pub mod run;
pub mod run_cmd;
