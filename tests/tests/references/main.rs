//! One test binary for the repository-wide reference checks: links and section references
//! of the documentation, and the Python reference implementation of the laws.

mod doc_references;
mod laws_reference;
