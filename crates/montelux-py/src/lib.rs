//! PyO3 bindings of the montelux engine: conversions of arrays and errors only; every
//! computation lives in the engine. Engine errors become ValueError with the engine's
//! message (which names the parameter); an exception raised by a user callback is
//! re-raised unchanged.

use pyo3::prelude::*;

mod args;
mod arrays;
mod cli;
mod distributions;
mod errors;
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
