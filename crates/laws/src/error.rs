//! Errors of the law crate: parameters or states outside the domain of the laws.

use thiserror::Error;

/// A parameter or a state outside the domain where the laws are defined.
#[derive(Clone, Copy, Debug, PartialEq, Error)]
pub enum LawError {
    /// A [`crate::Material`] field is out of range.
    #[error("material parameter `{field}` = {value} is invalid: expected {expected}")]
    InvalidParameter {
        /// Field name, as in a case file.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What would be valid.
        expected: &'static str,
    },
    /// A [`crate::State`] field is out of range.
    #[error("state `{field}` = {value} is invalid: expected {expected}")]
    InvalidState {
        /// Field name.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What would be valid.
        expected: &'static str,
    },
}
