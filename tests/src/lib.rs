//! End-to-end verification tests of ignis live in `tests/tests/`; this library holds
//! helpers they share.
