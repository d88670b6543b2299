//! Errors of the Monte Carlo toolkit: every one names the parameter or value at fault.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum McError {
    /// A parameter given by the caller is out of its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter { name: String, reason: String },
    /// The integrand (or a density) returned NaN or an infinity.
    #[error("{what} returned a non-finite value ({value}) at point {point:?}")]
    NonFinite { what: String, value: f64, point: Vec<f64> },
    /// A user-supplied callback failed (the message is the callback's own).
    #[error("{0}")]
    Callback(String),
}

impl McError {
    pub fn param(name: impl Into<String>, reason: impl Into<String>) -> Self {
        McError::InvalidParameter { name: name.into(), reason: reason.into() }
    }
}

pub type McResult<T> = Result<T, McError>;
