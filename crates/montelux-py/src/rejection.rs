//! `montelux.rejection_sample`: the lecture's rejection method with its acceptance statistics.

use pyo3::prelude::*;

use montelux::mc::rejection::{rejection_sample as mc_rejection, RejectionResult};

use crate::arrays::to_array;
use crate::integrate::{parse_domain, PyIntegrand};
use crate::{to_py_err, value_error};

/// Accepted samples and the measured acceptance rate (unpacks as `samples, rate`).
#[pyclass(name = "RejectionResult", module = "montelux")]
pub struct PyRejection {
    inner: RejectionResult,
    volume: f64,
    bound: f64,
}

#[pymethods]
impl PyRejection {
    /// The accepted points, shape (n, d).
    #[getter]
    fn samples<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_array(py, self.inner.samples.clone(), self.inner.dim, false)
    }
    #[getter]
    fn accepted(&self) -> u64 {
        self.inner.accepted
    }
    #[getter]
    fn proposed(&self) -> u64 {
        self.inner.proposed
    }
    /// accepted / proposed, which estimates A(f) / A(box).
    #[getter]
    fn acceptance_rate(&self) -> f64 {
        self.inner.acceptance_rate()
    }
    /// Binomial standard error of the acceptance rate.
    #[getter]
    fn acceptance_stderr(&self) -> f64 {
        self.inner.acceptance_stderr()
    }
    /// rate · M · |box|: an estimate of ∫ f.
    #[getter]
    fn integral(&self) -> f64 {
        self.inner.area_estimate(self.volume, self.bound)
    }
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = (self.samples(py)?, self.acceptance_rate()).into_pyobject(py)?;
        t.try_iter().map(|i| i.into_any())
    }
    fn __repr__(&self) -> String {
        format!(
            "RejectionResult(accepted={}, proposed={}, acceptance_rate={:.6} ± {:.2e})",
            self.inner.accepted,
            self.inner.proposed,
            self.inner.acceptance_rate(),
            self.inner.acceptance_stderr()
        )
    }
}

/// rejection_sample(f, bound, domain, n, seed=0, max_proposals=None)
#[pyfunction]
#[pyo3(signature = (f, bound, domain, n, seed=0, max_proposals=None))]
fn rejection_sample<'py>(
    py: Python<'py>,
    f: Bound<'py, PyAny>,
    bound: f64,
    domain: &Bound<'py, PyAny>,
    n: i64,
    seed: u64,
    max_proposals: Option<u64>,
) -> PyResult<PyRejection> {
    let domain = parse_domain(domain)?;
    if n < 1 {
        return Err(value_error(format!("`n` must be at least 1, got {n}")));
    }
    let mid: Vec<f64> = domain.iter().map(|(a, b)| 0.5 * (a + b)).collect();
    let mut integrand = PyIntegrand::new(py, f, domain.len(), &mid, "f")?;
    let volume = domain.iter().map(|(a, b)| b - a).product();
    match mc_rejection(&mut integrand, bound, &domain, n as usize, seed, max_proposals) {
        Ok(inner) => Ok(PyRejection { inner, volume, bound }),
        Err(e) => Err(to_py_err(e, integrand.error.take())),
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRejection>()?;
    m.add_function(wrap_pyfunction!(rejection_sample, m)?)?;
    Ok(())
}
