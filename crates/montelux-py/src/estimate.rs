//! `montelux.Estimate`: the mergeable running estimate (count, mean, variance, errors).

use pyo3::prelude::*;
use pyo3::types::PyTuple;

use montelux::mc::Estimate;

use crate::arrays::vector;
use crate::value_error;

#[pyclass(name = "Estimate", module = "montelux", from_py_object)]
#[derive(Clone)]
pub struct PyEstimate {
    pub inner: Estimate,
}

fn check_level(level: f64) -> PyResult<()> {
    if level > 0.0 && level < 1.0 {
        Ok(())
    } else {
        Err(value_error(format!("`level` must lie in (0, 1), got {level}")))
    }
}

#[pymethods]
impl PyEstimate {
    /// Estimate(values=None): an empty estimate, or one of the given samples.
    #[new]
    #[pyo3(signature = (values=None))]
    fn new(py: Python<'_>, values: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let mut e = PyEstimate { inner: Estimate::new() };
        if let Some(v) = values {
            e.add(py, v)?;
        }
        Ok(e)
    }

    /// Estimate.from_parts(n, mean, m2): rebuild from sufficient statistics (M2 = Σ(x−x̄)²).
    #[staticmethod]
    fn from_parts(n: u64, mean: f64, m2: f64) -> PyResult<Self> {
        if !mean.is_finite() || !m2.is_finite() || m2 < 0.0 {
            return Err(value_error(format!("`mean` must be finite and `m2` finite and ≥ 0, got mean={mean}, m2={m2}")));
        }
        Ok(PyEstimate { inner: Estimate::from_parts(n, mean, m2) })
    }

    /// Add one sample or an array of samples. NaN and infinities are refused.
    fn add(&mut self, py: Python<'_>, values: &Bound<'_, PyAny>) -> PyResult<()> {
        let v: Vec<f64> = if let Ok(x) = values.extract::<f64>() {
            vec![x]
        } else {
            let np = py.import("numpy")?;
            let flat = np.call_method1("ravel", (values,))?;
            vector(py, &flat, "values")?
        };
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(value_error(format!("`values` has a non-finite entry {} at index {i}", v[i])));
        }
        self.inner.add_all(&v);
        Ok(())
    }

    /// Merge another estimate of the same quantity into this one (exact, Chan's formula).
    fn merge(&mut self, other: &PyEstimate) {
        self.inner.merge(&other.inner);
    }

    /// A new estimate combining both.
    fn __add__(&self, other: &PyEstimate) -> PyEstimate {
        PyEstimate { inner: self.inner.merged(&other.inner) }
    }

    #[getter]
    fn n(&self) -> u64 {
        self.inner.count()
    }
    #[getter]
    fn mean(&self) -> f64 {
        self.inner.mean()
    }
    /// Σ (x − x̄)².
    #[getter]
    fn m2(&self) -> f64 {
        self.inner.m2()
    }
    /// Unbiased sample variance.
    #[getter]
    fn variance(&self) -> f64 {
        self.inner.variance()
    }
    #[getter]
    fn std_dev(&self) -> f64 {
        self.inner.std_dev()
    }
    /// Standard error of the mean, s/√n.
    #[getter]
    fn stderr(&self) -> f64 {
        self.inner.std_error()
    }
    #[getter]
    fn relative_error(&self) -> f64 {
        self.inner.relative_error()
    }

    /// Confidence interval (lo, hi) at `level`; kind "student" (default) or "normal".
    #[pyo3(signature = (level=0.95, kind="student"))]
    fn ci(&self, level: f64, kind: &str) -> PyResult<(f64, f64)> {
        check_level(level)?;
        match kind {
            "student" | "t" => Ok(self.inner.ci_student(level)),
            "normal" | "z" => Ok(self.inner.ci_normal(level)),
            other => Err(value_error(format!("`kind` must be \"student\" or \"normal\", got {other:?}"))),
        }
    }

    fn __len__(&self) -> usize {
        self.inner.count() as usize
    }
    fn __str__(&self) -> String {
        self.inner.to_string()
    }
    fn __repr__(&self) -> String {
        format!("Estimate({})", self.inner)
    }
    fn __getnewargs__(&self) -> (Option<u8>,) {
        (None,)
    }
    fn __getstate__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, [self.inner.count() as f64, self.inner.mean(), self.inner.m2()])
    }
    fn __setstate__(&mut self, state: (f64, f64, f64)) {
        self.inner = Estimate::from_parts(state.0 as u64, state.1, state.2);
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEstimate>()
}
