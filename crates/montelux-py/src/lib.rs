//! PyO3 bindings of the montelux engine: conversions of arrays and errors only; every
//! computation lives in the engine. Engine errors become ValueError with the engine's
//! message (which names the parameter); an exception raised by a user callback is
//! re-raised unchanged.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use montelux::mc::McError;

mod args;
mod arrays;
mod cli;
mod distributions;
mod estimate;
mod image;
mod integrate;
mod probe;
mod ray_query;
mod rejection;
mod render;
mod scene;
mod study;
mod warp;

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

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    estimate::register(m)?;
    integrate::register(m)?;
    distributions::register(m)?;
    rejection::register(m)?;
    image::register(m)?;
    scene::register(m)?;
    probe::register(m)?;
    render::register(m)?;
    study::register(m)?;
    cli::register(m)?;
    let w = PyModule::new(m.py(), "warp")?;
    warp::register(&w)?;
    m.add_submodule(&w)?;
    Ok(())
}
