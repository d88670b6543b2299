//! The `montelux` command of the Python package (`pip install montelux` puts it on PATH):
//! the Rust command line itself (`montelux-cli`), run with the GIL released, so it has the
//! same subcommands and flags as the binary `cargo install --path crates/montelux-cli` gives.

use pyo3::prelude::*;

/// Run the montelux command line with ``argv`` (the program name first) and return its
/// exit status. Used by the ``montelux`` console script; not part of the library API.
#[pyfunction]
#[pyo3(name = "_cli_main")]
fn cli_main(py: Python<'_>, argv: Vec<String>) -> i32 {
    py.detach(|| montelux_cli::main_with_args(argv))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cli_main, m)?)
}
