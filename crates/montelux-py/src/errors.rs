//! Engine errors as Python exceptions: ValueError with the engine's message (which names the
//! parameter), unless a user callback raised first, whose exception is re-raised unchanged;
//! and the check of a Python integer that must fit a u64.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use montelux::mc::McError;

/// An engine error as a Python exception. A callback's own exception, stashed by the
/// adaptor that called it, takes precedence.
pub(crate) fn to_py_err(e: McError, stashed: Option<PyErr>) -> PyErr {
    match stashed {
        Some(err) => err,
        None => PyValueError::new_err(e.to_string()),
    }
}

pub(crate) fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// A Python integer that must fit a u64 (seeds, counts, indices): ValueError naming it.
pub(crate) fn unsigned(name: &str, v: i128) -> PyResult<u64> {
    u64::try_from(v).map_err(|_| value_error(format!("`{name}` must be an integer in [0, 2**64), got {v}")))
}
