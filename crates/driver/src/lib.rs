//! The ignis driver: case files, command line, run loop and output.

pub mod plotting;
