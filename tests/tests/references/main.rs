//! One test binary for the repository-wide reference checks: links and section references
//! of the documentation, the Python reference implementation of the laws, and the
//! verification cases of `cases/verification/` run end to end.

mod doc_references;
mod laws_reference;
mod verification_cases;
