//! Repository-wide tests of ignis. They live in `tests/tests/`:
//!
//! - `doc_references.rs`: no link or section reference in the repository points to a file,
//!   heading or section that is not in it;
//! - `laws_reference.rs`: every law of ignis-laws (the values `ignis laws --json` prints)
//!   against the independent Python implementation `tests/reference/laws_reference.py`;
//! - `verification_cases.rs`: the cases of `cases/verification/` run through the driver,
//!   `stokes-wall.ron` against its exact solution.
//!
//! The tests of each crate's own behaviour are in that crate's `tests/` directory. This
//! library holds no code of its own.
