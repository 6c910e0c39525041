//! Physics laws of the ignis model (MODEL.md §2–5, §7): equations of state, drag,
//! heat exchange and reaction, as pure functions of plain `f64` state on `Copy`
//! parameter structs. No grid, no linear algebra, no I/O.
