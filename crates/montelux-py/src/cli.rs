//! The `montelux` command of the Python package (`pip install montelux` puts it on PATH):
//! the Rust command line itself (`montelux-cli`), run with the GIL released, so it has the
//! same subcommands and flags as the binary `cargo install --path crates/montelux-cli` gives.
//! It adds what only Python has: `render --scheduler` runs its passes on a Dask cluster
//! through `montelux.render_distributed` (a hook the command line calls, cluster.rs).

use pyo3::prelude::*;
use pyo3::types::PyDict;

use montelux::image::Image;
use montelux::render::bands::BandRunner;
use montelux::render::film::Film;
use montelux::render::flushes::Flushes;
use montelux::render::options::RenderOptions;
use montelux::render::spans::PassRunner;
use montelux::render::RenderError;
use montelux_cli::cluster::{set_hook, ClusterRender};
use montelux_cli::denoise::Denoised;

/// A `--scheduler` render's passes, handed to the Python runner (`_DaskRunner`).
struct PyClusterRunner {
    runner: Py<PyAny>,
    request: String,
    bands: usize,
    pass_seconds: f64,
}

impl PassRunner for PyClusterRunner {
    fn run(&mut self, options: &RenderOptions, film_index: usize, film: &mut Film, flushes: &Flushes, from: u32, until: u32) -> Result<u64, RenderError> {
        let mut failure: Option<String> = None;
        let (runner, request) = (&self.runner, self.request.as_str());
        let execute = |tasks: Vec<Vec<u8>>| -> Option<Vec<Vec<u8>>> {
            Python::attach(|py| {
                let list: Vec<Bound<'_, pyo3::types::PyBytes>> = tasks.iter().map(|t| pyo3::types::PyBytes::new(py, t)).collect();
                match runner.call1(py, (request, list)).and_then(|r| r.extract::<Vec<Vec<u8>>>(py)) {
                    Ok(results) => Some(results),
                    Err(e) => {
                        failure = Some(e.to_string());
                        None
                    }
                }
            })
        };
        let mut bands = BandRunner { bands: self.bands, pass_seconds: self.pass_seconds, execute };
        let result = bands.run(options, film_index, film, flushes, from, until);
        match (result, failure) {
            (Err(RenderError::Cancelled), Some(e)) => Err(RenderError::InvalidArgument(format!("the cluster failed: {e}"))),
            (r, _) => r,
        }
    }

    fn pass_seconds(&self) -> f64 {
        self.pass_seconds
    }
}

fn cluster_runner(render: &ClusterRender) -> Result<Box<dyn PassRunner>, String> {
    Python::attach(|py| -> PyResult<Box<dyn PassRunner>> {
        let recipe = PyDict::new(py);
        recipe.set_item("builtin", render.builtin)?;
        recipe.set_item("params", render.params.to_vec())?;
        recipe.set_item("source", render.scene.source.as_ref().map(|p| p.display().to_string()))?;
        recipe.set_item("files", render.scene.files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>())?;
        let runner = py.import("montelux.render_distributed")?.call_method1("cli_runner", (render.address, recipe))?;
        let bands = runner.getattr("bands")?.extract::<usize>()?;
        let pass_seconds = runner.getattr("pass_seconds")?.extract::<f64>()?;
        Ok(Box::new(PyClusterRunner { runner: runner.unbind(), request: render.request.clone(), bands, pass_seconds }))
    })
    .map_err(|e| e.to_string())
}

/// `--denoise`: whether the denoiser is installed (montelux/denoising.py).
fn denoise_check() -> Result<(), String> {
    Python::attach(|py| py.import("montelux.denoising")?.call_method0("available").map(|_| ())).map_err(|e: PyErr| e.to_string())
}

/// `--denoise`: the denoised layer of the rendered image (montelux/denoising.py).
fn denoise_image(image: &Image) -> Result<Denoised, String> {
    Python::attach(|py| -> PyResult<Denoised> {
        let data = numpy::PyArray1::from_slice(py, &image.data);
        let got = py.import("montelux.denoising")?.call_method1("_cli_denoise", (image.channels.clone(), image.width, image.height, data))?;
        let (channels, summary): (Vec<(String, Vec<f32>)>, String) = got.extract()?;
        Ok(Denoised { channels, summary })
    })
    .map_err(|e| e.to_string())
}

/// Run the montelux command line with ``argv`` (the program name first) and return its
/// exit status. Used by the ``montelux`` console script; not part of the library API.
#[pyfunction]
#[pyo3(name = "_cli_main")]
fn cli_main(py: Python<'_>, argv: Vec<String>) -> i32 {
    set_hook(Box::new(cluster_runner));
    montelux_cli::denoise::set_hook(montelux_cli::denoise::DenoiseHook { check: Box::new(denoise_check), denoise: Box::new(denoise_image) });
    py.detach(|| montelux_cli::main_with_args(argv))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cli_main, m)?)
}
