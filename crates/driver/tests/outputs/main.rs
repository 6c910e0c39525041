//! One test binary (one link) for the tests of the case reference (`docs/cases.md`), the
//! run trace, `ignis compare` and the VTK output.

mod case_reference;
mod compare_cli;
mod run_trace;
mod vtk_paraview;
