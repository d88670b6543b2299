//! `montelux.Estimate`: the mergeable running estimate (count, mean, variance, errors).

use pyo3::prelude::*;
use pyo3::types::PyTuple;

use montelux::mc::Estimate;

use crate::arrays::vector;
use crate::errors::value_error;

/// A running Monte Carlo estimate of a scalar mean: count, mean, spread and errors.
///
/// Samples accumulate in float64 (Welford's update for one sample; an array is summarised
/// by two-pass pairwise sums and merged). Two estimates of the same quantity merge exactly
/// (Chan's formula), so estimates made separately, on other threads or machines, combine:
/// ``a.merge(b)`` or ``a + b``. Estimates can be pickled. ``len(est)`` is the sample count
/// and ``str(est)`` reads ``mean ± stderr (95% CI [lo, hi], n=N)``.
///
/// Parameters
/// ----------
/// values : float or array_like, optional
///     Initial samples (any shape; flattened). Default: none, an empty estimate.
///
/// Raises
/// ------
/// ValueError
///     If ``values`` is not numeric or has a NaN or infinite entry.
///
/// See Also
/// --------
/// Estimate.from_parts : An estimate from its count, mean and M2.
/// integrate : Integrals, whose ``Integral.estimates()`` are Estimates.
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> a = ml.Estimate([1.0, 2.0, 3.0])
/// >>> a.n, a.mean, a.variance
/// (3, 2.0, 1.0)
/// >>> a.add([4.0, 5.0])
/// >>> b = ml.Estimate([6.0, 7.0])
/// >>> print(a + b)
/// 4.0000 ± 0.82 (95% CI [2.0021, 5.9979], n=7)
/// >>> lo, hi = (a + b).ci(0.99, kind="normal")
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

/// The interval `ci(level, kind)` of `e` (for `Estimate.ci` and each channel of
/// `EstimateRGB.ci`): "student" / "t" or "normal" / "z".
pub(crate) fn interval(e: &Estimate, level: f64, kind: &str) -> PyResult<(f64, f64)> {
    check_level(level)?;
    match kind {
        "student" | "t" => Ok(e.ci_student(level)),
        "normal" | "z" => Ok(e.ci_normal(level)),
        other => Err(value_error(format!("`kind` must be \"student\" or \"normal\", got {other:?}"))),
    }
}

#[pymethods]
impl PyEstimate {
    #[new]
    #[pyo3(signature = (values=None))]
    fn new(py: Python<'_>, values: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let mut e = PyEstimate { inner: Estimate::new() };
        if let Some(v) = values {
            e.add(py, v)?;
        }
        Ok(e)
    }

    /// An estimate rebuilt from its sufficient statistics (as ``n``, ``mean``, ``m2`` give).
    ///
    /// Parameters
    /// ----------
    /// n : int
    ///     The sample count (≥ 0).
    /// mean : float
    ///     The sample mean; finite.
    /// m2 : float
    ///     The sum of squared deviations Σ (x − x̄)²; finite and ≥ 0.
    ///
    /// Returns
    /// -------
    /// Estimate
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``mean`` or ``m2`` is not finite, or ``m2`` < 0.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> e = ml.Estimate.from_parts(3, 2.0, 2.0)
    /// >>> e.variance, e.mean
    /// (1.0, 2.0)
    #[staticmethod]
    fn from_parts(n: i128, mean: f64, m2: f64) -> PyResult<Self> {
        let n = crate::errors::unsigned("n", n)?;
        if !mean.is_finite() || !m2.is_finite() || m2 < 0.0 {
            return Err(value_error(format!("`mean` must be finite and `m2` finite and ≥ 0, got mean={mean}, m2={m2}")));
        }
        Ok(PyEstimate { inner: Estimate::from_parts(n, mean, m2) })
    }

    /// Add one sample or an array of samples, in place.
    ///
    /// Parameters
    /// ----------
    /// values : float or array_like
    ///     The samples (any shape; flattened).
    ///
    /// Returns
    /// -------
    /// None
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``values`` is not numeric or has a NaN or infinite entry (nothing is added).
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> e = ml.Estimate()
    /// >>> e.add(1.5)
    /// >>> e.add([[2.5, 3.5]])
    /// >>> e.n, e.mean
    /// (3, 2.5)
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

    /// Merge another estimate of the same quantity into this one, in place.
    ///
    /// The merge is exact (Chan's formula): the result equals the estimate of both sets of
    /// samples, up to rounding.
    ///
    /// Parameters
    /// ----------
    /// other : Estimate
    ///     The estimate to add in (unchanged).
    ///
    /// Returns
    /// -------
    /// None
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> a, b = ml.Estimate([1.0, 2.0]), ml.Estimate([3.0])
    /// >>> a.merge(b)
    /// >>> a.n, a.mean
    /// (3, 2.0)
    fn merge(&mut self, other: &PyEstimate) {
        self.inner.merge(&other.inner);
    }

    /// A new estimate combining both.
    fn __add__(&self, other: &PyEstimate) -> PyEstimate {
        PyEstimate { inner: self.inner.merged(&other.inner) }
    }

    /// Number of samples.
    #[getter]
    fn n(&self) -> u64 {
        self.inner.count()
    }
    /// Sample mean (NaN when empty).
    #[getter]
    fn mean(&self) -> f64 {
        self.inner.mean()
    }
    /// Sum of squared deviations from the mean, M2 = Σ (x − x̄)².
    #[getter]
    fn m2(&self) -> f64 {
        self.inner.m2()
    }
    /// Unbiased sample variance s² = M2 / (n − 1) (NaN for fewer than two samples).
    #[getter]
    fn variance(&self) -> f64 {
        self.inner.variance()
    }
    /// Sample standard deviation s (NaN for fewer than two samples).
    #[getter]
    fn std_dev(&self) -> f64 {
        self.inner.std_dev()
    }
    /// Standard error of the mean, s/√n (NaN for fewer than two samples).
    #[getter]
    fn stderr(&self) -> f64 {
        self.inner.std_error()
    }
    /// Standard error relative to the mean, stderr / |mean|.
    #[getter]
    fn relative_error(&self) -> f64 {
        self.inner.relative_error()
    }

    /// Confidence interval for the mean.
    ///
    /// Parameters
    /// ----------
    /// level : float, default 0.95
    ///     Coverage probability, in (0, 1).
    /// kind : {"student", "normal"}, default "student"
    ///     ``"student"`` (or ``"t"``): mean ± t₍ₙ₋₁₎·stderr, exact for normal samples;
    ///     ``"normal"`` (or ``"z"``): mean ± z·stderr.
    ///
    /// Returns
    /// -------
    /// tuple of float
    ///     ``(lo, hi)``; NaN for fewer than two samples.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``level`` is not in (0, 1) or ``kind`` is unknown.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> lo, hi = ml.Estimate([1.0, 2.0, 3.0, 4.0]).ci(0.9)
    /// >>> bool(lo < 2.5 < hi)
    /// True
    #[pyo3(signature = (level=0.95, kind="student"))]
    fn ci(&self, level: f64, kind: &str) -> PyResult<(f64, f64)> {
        interval(&self.inner, level, kind)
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
