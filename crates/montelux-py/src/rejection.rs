//! `montelux.rejection_sample`: the lecture's rejection method with its acceptance statistics.

use pyo3::prelude::*;

use montelux::mc::rejection::{rejection_sample as mc_rejection, RejectionResult};

use crate::arrays::{parse_domain, to_array};
use crate::errors::{to_py_err, value_error};
use crate::integrate::PyIntegrand;

/// The result of ``rejection_sample``: the accepted points and the acceptance statistics.
///
/// Not constructed directly. It unpacks as ``samples, rate = result``.
///
/// See Also
/// --------
/// rejection_sample : Makes it.
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> r = ml.rejection_sample(lambda x: x[:, 0], 1.0, [(0, 1)], n=100, seed=2)
/// >>> samples, rate = r
/// >>> samples.shape, r.accepted, r.proposed >= r.accepted
/// ((100, 1), 100, True)
#[pyclass(name = "RejectionResult", module = "montelux")]
pub struct PyRejection {
    inner: RejectionResult,
    volume: f64,
    bound: f64,
}

#[pymethods]
impl PyRejection {
    /// The accepted points, float64 of shape (n, d), distributed with density f / ∫f.
    #[getter]
    fn samples<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_array(py, self.inner.samples.clone(), self.inner.dim, false)
    }
    /// Number of accepted points (n).
    #[getter]
    fn accepted(&self) -> u64 {
        self.inner.accepted
    }
    /// Number of proposals drawn until the n-th acceptance.
    #[getter]
    fn proposed(&self) -> u64 {
        self.inner.proposed
    }
    /// accepted / proposed, which estimates ∫f / (M·|box|) (M the bound).
    #[getter]
    fn acceptance_rate(&self) -> f64 {
        self.inner.acceptance_rate()
    }
    /// Binomial standard error of the acceptance rate, √(r(1 − r)/proposed).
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

/// Draw ``n`` points with density proportional to ``f`` on a box, by the rejection method.
///
/// Propose x uniform in the box and ξ uniform in [0, 1); accept x when ξ·M < f(x), with
/// M = ``bound``. Each proposal is accepted with probability r = ∫f / (M·|box|), so the
/// measured acceptance rate estimates that ratio and r·M·|box| estimates ∫f. A bound close
/// to max f needs fewer proposals (1/r per accepted point on average).
///
/// Parameters
/// ----------
/// f : callable
///     The vectorised, scalar, non-negative function: an array of shape (m, d) of points
///     (batches of up to 4096 proposals) to values of shape (m,), each in [0, ``bound``].
/// bound : float
///     M, finite and > 0, with f ≤ M on the whole box.
/// domain : sequence of (float, float)
///     The box as d pairs (a, b), finite with a < b.
/// n : int
///     Number of points to accept (≥ 1).
/// seed : int, default 0
///     Seed of the proposals (an integer in [0, 2**64)); the result depends only on it.
/// max_proposals : int, optional
///     Give up after this many proposals (default 1000·n + 10⁶).
///
/// Returns
/// -------
/// RejectionResult
///     ``.samples`` (n, d), ``.acceptance_rate`` and its ``.acceptance_stderr``,
///     ``.integral``, ``.accepted``, ``.proposed``; it unpacks as ``samples, rate``.
///
/// Raises
/// ------
/// ValueError
///     If ``bound`` is not finite and > 0, ``n`` < 1, the domain is bad, ``f`` is
///     negative, above ``bound``, NaN or infinite at a proposal, or returns more than one
///     value per point, or ``max_proposals`` are used before ``n`` are accepted.
/// Exception
///     An exception raised by ``f`` reaches the caller unchanged.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> disk = lambda x: (x[:, 0] ** 2 + x[:, 1] ** 2 <= 1).astype(float)
/// >>> samples, rate = ml.rejection_sample(disk, 1.0, [(-1, 1), (-1, 1)], n=1000, seed=0)
/// >>> samples.shape, bool(np.all(np.hypot(samples[:, 0], samples[:, 1]) <= 1))
/// ((1000, 2), True)
/// >>> r = ml.rejection_sample(disk, 1.0, [(-1, 1), (-1, 1)], n=1000, seed=0)
/// >>> bool(abs(r.integral - np.pi) < 4 * 4 * r.acceptance_stderr)   # ∫ = rate · M · |box|
/// True
#[pyfunction]
#[pyo3(signature = (f, bound, domain, n, seed=0, max_proposals=None))]
fn rejection_sample<'py>(
    py: Python<'py>,
    f: Bound<'py, PyAny>,
    bound: f64,
    domain: &Bound<'py, PyAny>,
    n: i64,
    seed: i128,
    max_proposals: Option<i128>,
) -> PyResult<PyRejection> {
    let seed = crate::errors::unsigned("seed", seed)?;
    let max_proposals = max_proposals.map(|m| crate::errors::unsigned("max_proposals", m)).transpose()?;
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
