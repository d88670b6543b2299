//! `montelux.integrate`, `montelux.quadrature` and `montelux.points`: Python integrands are
//! vectorised (called with an (n, d) array, returning (n,) or (n, k)) and called in batches.

use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use montelux::mc::error::{McError, McResult};
use montelux::mc::estimate::fmt_sig;
use montelux::mc::estimate::Estimate;
use montelux::mc::integrand::{Integrand, TakeBatch};
use montelux::mc::integrate::{integrate as mc_integrate, integrate_points, Batch, BatchEvaluator, Density, Integral, Options, Plan};
use montelux::mc::quadrature::{quadrature as mc_quadrature, Rule};
use montelux::mc::sequence::{PointSet, PointSetKind};

use crate::arrays::{as_float64, parse_domain, rows, to_array};
use crate::distributions::native_density;
use crate::errors::{to_py_err, value_error};

/// A Python callable as an engine integrand. The first exception it raises is kept so the
/// caller sees it unchanged.
pub struct PyIntegrand<'py> {
    py: Python<'py>,
    f: Bound<'py, PyAny>,
    dim: usize,
    outputs: usize,
    pub error: Option<PyErr>,
    name: &'static str,
    /// The array of the last batch's points, rewritten for the next batch of the same shape
    /// when nothing else holds a reference to it (or to a view of it): a fresh array per
    /// batch cost a page fault per 4 KiB in reused-then-trimmed heap, up to half the time
    /// of `integrate` on a cheap integrand.
    spare: Option<Bound<'py, PyArray2<f64>>>,
}

impl<'py> PyIntegrand<'py> {
    /// Wrap `f`; its output width is learned by one call at `probe` (a point of the domain).
    pub fn new(py: Python<'py>, f: Bound<'py, PyAny>, dim: usize, probe: &[f64], name: &'static str) -> PyResult<Self> {
        if !f.is_callable() {
            return Err(value_error(format!("`{name}` must be callable")));
        }
        let mut me = PyIntegrand { py, f, dim, outputs: 1, error: None, name, spare: None };
        me.outputs = me.call(probe, None)?;
        Ok(me)
    }

    /// Call f on count × dim points, writing its values into `out` when given (one copy;
    /// none on the way out when f returns a contiguous float64 array); returns the number
    /// of values per point.
    fn call(&mut self, points: &[f64], out: Option<&mut [f64]>) -> PyResult<usize> {
        let count = points.len() / self.dim;
        let x = self.points_array(count, &mut |buf| buf.copy_from_slice(points))?;
        let (y, k) = self.apply(&x, count)?;
        if let Some(out) = out {
            let ro = y.readonly();
            let values = ro.as_slice().map_err(|e| value_error(format!("`{}`: {e}", self.name)))?;
            if values.len() != out.len() {
                return Err(value_error(format!("`{}` returned {k} values per point, earlier {}", self.name, out.len() / count.max(1))));
            }
            out.copy_from_slice(values);
        }
        drop(y);
        self.spare = Some(x);
        Ok(k)
    }

    /// f(x) as a C-contiguous float64 array, checked to have shape (count,) or (count, k);
    /// returns it and k.
    fn apply(&self, x: &Bound<'py, PyArray2<f64>>, count: usize) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, usize)> {
        let y = self.f.call1((x,))?;
        let y = as_float64(self.py, &y).map_err(|e| value_error(format!("`{}` must return a numeric array: {e}", self.name)))?;
        let k = match y.shape() {
            [n] if *n == count => 1,
            [n, k] if *n == count && *k > 0 => *k,
            [] if count == 1 => 1,
            shape => {
                return Err(value_error(format!(
                    "`{}` was called with an array of shape ({count}, {}) and must return shape ({count},) or ({count}, k), got {shape:?}",
                    self.name, self.dim
                )))
            }
        };
        Ok((y, k))
    }

    /// A (count, dim) array that `fill` has written every element of: the spare one
    /// rewritten when only we hold it (a reference count of 1: f kept neither it nor a
    /// view, whose base would count), else a new uninitialised one.
    fn points_array(&mut self, count: usize, fill: &mut dyn FnMut(&mut [f64])) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if let Some(a) = self.spare.take() {
            // SAFETY: `a` is a live object (we hold a reference); reading its count is sound.
            let refs = unsafe { pyo3::ffi::Py_REFCNT(a.as_ptr()) };
            if refs == 1 && a.shape() == [count, self.dim] {
                if let Ok(mut rw) = a.try_readwrite() {
                    if let Ok(buf) = rw.as_slice_mut() {
                        fill(buf);
                        drop(rw);
                        return Ok(a);
                    }
                }
            }
        }
        // `fill` writes every element (count rows of dim) before the array is shared.
        let a = crate::arrays::empty2::<f64>(self.py, count, self.dim)?;
        // A new C-contiguous array we alone hold: readable, writable and unborrowed.
        if let Ok(mut rw) = a.try_readwrite() {
            if let Ok(buf) = rw.as_slice_mut() {
                fill(buf);
                drop(rw);
                return Ok(a);
            }
        }
        let mut v = crate::arrays::zeros_vec(count.saturating_mul(self.dim), "points")?;
        fill(&mut v);
        PyArray1::from_vec(self.py, v).reshape([count, self.dim])
    }

    fn stash(&mut self, e: PyErr) -> McError {
        let msg = e.to_string();
        self.error = Some(e);
        McError::Callback(msg)
    }
}

impl Integrand for PyIntegrand<'_> {
    fn dim(&self) -> usize {
        self.dim
    }
    fn outputs(&self) -> usize {
        self.outputs
    }
    fn eval_batch(&mut self, points: &[f64], out: &mut [f64]) -> McResult<()> {
        match self.call(points, Some(out)) {
            Ok(_) => Ok(()),
            Err(e) => Err(self.stash(e)),
        }
    }
    /// The engine writes the points into the array f is called with, and sums the values
    /// where f returned them (a contiguous float64 array is read as it is).
    fn eval_in_place(&mut self, count: usize, fill: &mut dyn FnMut(&mut [f64]), take: &mut TakeBatch<'_>) -> Option<McResult<()>> {
        let x = match self.points_array(count, fill) {
            Ok(x) => x,
            Err(e) => return Some(Err(self.stash(e))),
        };
        let (y, k) = match self.apply(&x, count) {
            Ok(r) => r,
            Err(e) => return Some(Err(self.stash(e))),
        };
        if k != self.outputs {
            let e = value_error(format!("`{}` returned {k} values per point, earlier {}", self.name, self.outputs));
            return Some(Err(self.stash(e)));
        }
        let result = {
            // Shared borrows only (y may be a view of x); f has returned, no Python runs
            // while they live.
            match (x.try_readonly(), y.try_readonly()) {
                (Ok(xr), Ok(yr)) => match (xr.as_slice(), yr.as_slice()) {
                    (Ok(points), Ok(values)) => take(points, values),
                    (Err(e), _) | (_, Err(e)) => Err(self.stash(value_error(format!("`{}`: {e}", self.name)))),
                },
                (Err(e), _) | (_, Err(e)) => Err(self.stash(value_error(format!("`{}`: {e}", self.name)))),
            }
        };
        drop(y);
        self.spare = Some(x);
        Some(result)
    }
}

/// A Python object with vectorised `sample(u) -> x` and `pdf(x) -> p` as a density.
struct PyDensity<'py> {
    py: Python<'py>,
    obj: Bound<'py, PyAny>,
    dim: usize,
    error: Option<PyErr>,
}

impl PyDensity<'_> {
    fn call(&self, method: &str, arg: &[f64], cols: usize, out_cols: usize) -> PyResult<Vec<f64>> {
        let count = arg.len() / cols;
        let a = PyArray1::from_slice(self.py, arg).reshape([count, cols])?;
        let a: Bound<'_, PyAny> = if cols == 1 { a.call_method1("reshape", (-1,))? } else { a.into_any() };
        let y = self.obj.call_method1(method, (a,))?;
        let (v, n) = rows(self.py, &y, out_cols, &format!("density.{method}(...)"))?;
        if n != count {
            return Err(value_error(format!("density.{method} returned {n} rows for {count} inputs")));
        }
        Ok(v)
    }
    fn stash<T>(&mut self, r: PyResult<T>) -> McResult<T> {
        r.map_err(|e| {
            let msg = e.to_string();
            self.error = Some(e);
            McError::Callback(msg)
        })
    }
}

impl Density for PyDensity<'_> {
    fn dim(&self) -> usize {
        self.dim
    }
    fn sample_batch(&mut self, u: &[f64], x: &mut [f64], pdf: &mut [f64]) -> McResult<()> {
        let xs = self.call("sample", u, self.dim, self.dim);
        let xs = self.stash(xs)?;
        x.copy_from_slice(&xs);
        self.pdf_batch(&xs, pdf)
    }
    fn pdf_batch(&mut self, x: &[f64], pdf: &mut [f64]) -> McResult<()> {
        let p = self.call("pdf", x, self.dim, 1);
        let p = self.stash(p)?;
        pdf.copy_from_slice(&p);
        Ok(())
    }
}

fn midpoint(domain: &[(f64, f64)]) -> Vec<f64> {
    domain.iter().map(|(a, b)| 0.5 * (a + b)).collect()
}

/// The result of ``integrate``: the estimate of an integral and its error bar.
///
/// Not constructed directly. For a scalar integrand the numbers are floats; for one that
/// returns k values per point they are arrays of shape (k,), one entry per component.
/// ``str(result)`` reads ``mean ± stderr (95% CI [lo, hi], n=N)`` (with the number of
/// replicates for randomised QMC).
///
/// See Also
/// --------
/// integrate : Makes it.
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> r = ml.integrate(lambda x: 5 * x[:, 0] ** 4, domain=[(0, 1)], n=10_000, seed=1)
/// >>> r.n, r.units, r.method, r.converged
/// (10000, 10000, 'independent', None)
/// >>> lo, hi = r.ci(0.99)
/// >>> bool(lo < r.mean < hi) and r.stderr > 0
/// True
#[pyclass(name = "Integral", module = "montelux")]
pub struct PyIntegral {
    inner: Integral,
}

impl PyIntegral {
    fn per_component<'py>(&self, py: Python<'py>, f: impl Fn(usize) -> f64) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = (0..self.inner.outputs()).map(f).collect();
        if v.len() == 1 {
            Ok(v[0].into_pyobject(py)?.into_any())
        } else {
            Ok(PyArray1::from_vec(py, v).into_any())
        }
    }
}

#[pymethods]
impl PyIntegral {
    /// The estimate of the integral (a float, or an array of shape (k,) for k components).
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.per_component(py, |k| self.inner.mean(k))
    }
    /// Its standard error: s/√n over the points for independent sampling, s_R/√R over the
    /// R replicate means for randomised QMC (a float or an array of shape (k,)).
    #[getter]
    fn stderr<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.per_component(py, |k| self.inner.std_error(k))
    }
    /// Variance per sample, n·stderr²: the sample variance of f/p for independent sampling,
    /// so strategies compare at equal n (a float or an array of shape (k,)).
    #[getter]
    fn variance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.per_component(py, |k| self.inner.n as f64 * self.inner.std_error(k).powi(2))
    }
    /// Standard error relative to the estimate, stderr / |mean| (a float or an array).
    #[getter]
    fn relative_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.per_component(py, |k| self.inner.estimates[k].relative_error())
    }
    /// Integrand evaluations behind the estimate.
    #[getter]
    fn n(&self) -> u64 {
        self.inner.n
    }
    /// Integrand evaluations in all (a target-error run may discard earlier rounds).
    #[getter]
    fn evaluations(&self) -> u64 {
        self.inner.evaluations
    }
    /// Independent units behind the error bar (n, or the number of RQMC replicates).
    #[getter]
    fn units(&self) -> u64 {
        self.inner.units
    }
    /// The point set used, by its canonical name (``"independent"``, ``"stratified"``,
    /// ``"latin-hypercube"``, ``"halton"``, ``"sobol"``, ``"sobol-lms"``); ``"independent"``
    /// for given ``points``.
    #[getter]
    fn method(&self) -> &'static str {
        self.inner.method.name()
    }
    /// Whether the target error was met; None when no target was set.
    #[getter]
    fn converged(&self) -> Option<bool> {
        self.inner.converged
    }
    /// Wall-clock seconds the integration took.
    #[getter]
    fn seconds(&self) -> f64 {
        self.inner.seconds
    }
    /// Student-t confidence interval, on ``units`` − 1 degrees of freedom.
    ///
    /// Parameters
    /// ----------
    /// level : float, default 0.95
    ///     Coverage probability, in (0, 1).
    ///
    /// Returns
    /// -------
    /// tuple
    ///     ``(lo, hi)``: floats, or arrays of shape (k,) for a vector-valued integrand.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``level`` is not in (0, 1).
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> r = ml.integrate(lambda x: x[:, 0], domain=[(0, 1)], n=1000)
    /// >>> lo, hi = r.ci(0.99)
    /// >>> bool(lo < 0.5 < hi)
    /// True
    #[pyo3(signature = (level=0.95))]
    fn ci<'py>(&self, py: Python<'py>, level: f64) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        if !(level > 0.0 && level < 1.0) {
            return Err(value_error(format!("`level` must lie in (0, 1), got {level}")));
        }
        Ok((self.per_component(py, |k| self.inner.ci(k, level).0)?, self.per_component(py, |k| self.inner.ci(k, level).1)?))
    }
    /// The per-component estimates over the units, as ``Estimate`` objects.
    ///
    /// The units are the primary estimates f(x)/p(x) at the points for independent
    /// sampling, the replicate means for randomised QMC; their mean is the integral and
    /// their standard error its error.
    ///
    /// Returns
    /// -------
    /// list of Estimate
    ///     One per component of the integrand.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> r = ml.integrate(lambda x: x[:, 0], domain=[(0, 1)], n=1024, method="sobol")
    /// >>> [e.n for e in r.estimates()]
    /// [8]
    fn estimates(&self) -> Vec<crate::estimate::PyEstimate> {
        self.inner.estimates.iter().map(|e| crate::estimate::PyEstimate { inner: *e }).collect()
    }
    fn __str__(&self) -> String {
        let parts: Vec<String> = (0..self.inner.outputs())
            .map(|k| {
                let (lo, hi) = self.inner.ci(k, 0.95);
                format!("{} ± {} (95% CI [{}, {}]", fmt_sig(self.inner.mean(k), 5), fmt_sig(self.inner.std_error(k), 2), fmt_sig(lo, 5), fmt_sig(hi, 5))
            })
            .collect();
        let tail =
            if self.inner.units != self.inner.n { format!(", n={}, {} replicates)", self.inner.n, self.inner.units) } else { format!(", n={})", self.inner.n) };
        if parts.len() == 1 {
            format!("{}{tail}", parts[0])
        } else {
            format!("[{}]{tail}", parts.iter().map(|p| format!("{p})")).collect::<Vec<_>>().join(", "))
        }
    }
    fn __repr__(&self) -> String {
        format!("Integral({}, method={})", self.__str__(), self.inner.method.name())
    }
}

/// The engine of ``montelux.integrate``, which documents it (python/montelux/__init__.py:
/// the same parameters and ``client``, to run the batches on a Dask cluster).
#[pyfunction]
#[pyo3(signature = (f, domain, n=100_000, method="independent", seed=0, replicates=8, target_abs_error=None, target_rel_error=None, max_n=None, density=None, points=None, batch=65_536))]
#[allow(clippy::too_many_arguments)]
fn integrate<'py>(
    py: Python<'py>,
    f: Bound<'py, PyAny>,
    domain: &Bound<'py, PyAny>,
    n: i64,
    method: &str,
    seed: i128,
    replicates: i64,
    target_abs_error: Option<f64>,
    target_rel_error: Option<f64>,
    max_n: Option<i64>,
    density: Option<Bound<'py, PyAny>>,
    points: Option<Bound<'py, PyAny>>,
    batch: i64,
) -> PyResult<PyIntegral> {
    let domain = parse_domain(domain)?;
    let dim = domain.len();
    let opts = parse_options(n, method, seed, replicates, target_abs_error, target_rel_error, max_n, batch)?;
    let given = match &points {
        Some(p) => Some(rows(py, p, dim, "points")?),
        None => None,
    };
    let probe = match &given {
        Some((v, _)) if !v.is_empty() => v[..dim].to_vec(),
        _ => midpoint(&domain),
    };
    let mut integrand = PyIntegrand::new(py, f, dim, &probe, "f")?;
    let mut density = DensityArg::new(py, density.as_ref(), dim)?;
    let result = match given {
        Some((v, _)) => integrate_points(&mut integrand, &domain, density.as_dyn(), &v),
        None => mc_integrate(&mut integrand, &domain, density.as_dyn(), &opts),
    };
    match result {
        Ok(inner) => Ok(PyIntegral { inner }),
        Err(e) => {
            let stashed = integrand.error.take().or_else(|| density.error());
            Err(to_py_err(e, stashed))
        }
    }
}

/// The options of ``integrate`` (and of ``_IntegratePlan``), checked as ``integrate``
/// checks them.
#[allow(clippy::too_many_arguments)]
fn parse_options(
    n: i64,
    method: &str,
    seed: i128,
    replicates: i64,
    target_abs_error: Option<f64>,
    target_rel_error: Option<f64>,
    max_n: Option<i64>,
    batch: i64,
) -> PyResult<Options> {
    let seed = crate::errors::unsigned("seed", seed)?;
    let kind: PointSetKind = method.parse().map_err(|e| to_py_err(e, None))?;
    if n < 1 {
        return Err(value_error(format!("`n` must be at least 1, got {n}")));
    }
    if replicates < 1 {
        return Err(value_error(format!("`replicates` must be at least 1, got {replicates}")));
    }
    if batch < 1 {
        return Err(value_error(format!("`batch` must be at least 1, got {batch}")));
    }
    let max_n = match max_n {
        Some(m) if m < 1 => return Err(value_error(format!("`max_n` must be at least 1, got {m}"))),
        Some(m) => m as u64,
        None if target_abs_error.is_some() || target_rel_error.is_some() => (1u64 << 30).max(n as u64),
        None => n as u64,
    };
    Ok(Options { method: kind, n: n as u64, seed, replicates: replicates as u64, target_abs_error, target_rel_error, max_n, batch: batch as usize })
}

/// The ``density`` argument: a native distribution, a Python object with ``sample`` and
/// ``pdf``, or none.
struct DensityArg<'py> {
    native: Option<Box<dyn Density>>,
    python: Option<PyDensity<'py>>,
}

impl<'py> DensityArg<'py> {
    fn new(py: Python<'py>, density: Option<&Bound<'py, PyAny>>, dim: usize) -> PyResult<Self> {
        let Some(d) = density else {
            return Ok(DensityArg { native: None, python: None });
        };
        if let Some(native) = native_density(d)? {
            return Ok(DensityArg { native: Some(native), python: None });
        }
        for m in ["sample", "pdf"] {
            if !d.hasattr(m)? {
                return Err(value_error(format!(
                    "`density` must be a montelux distribution or have vectorised `sample(u)` and `pdf(x)` methods; it has no `{m}`"
                )));
            }
        }
        Ok(DensityArg { native: None, python: Some(PyDensity { py, obj: d.clone(), dim, error: None }) })
    }
    fn as_dyn(&mut self) -> Option<&mut dyn Density> {
        match (&mut self.native, &mut self.python) {
            (Some(d), _) => Some(d.as_mut()),
            (None, Some(d)) => Some(d as &mut dyn Density),
            _ => None,
        }
    }
    /// The exception a Python density raised, if any.
    fn error(&mut self) -> Option<PyErr> {
        self.python.as_mut().and_then(|d| d.error.take())
    }
}

/// Bytes per estimate in the results of ``_integrate_batches``: its count (u64), mean
/// and M2 (f64), little-endian.
const ESTIMATE_BYTES: usize = 24;

fn encode_estimates(batches: &[Vec<Estimate>]) -> Vec<u8> {
    let mut out = Vec::with_capacity(batches.iter().map(|b| b.len() * ESTIMATE_BYTES).sum());
    for e in batches.iter().flatten() {
        out.extend_from_slice(&e.count().to_le_bytes());
        out.extend_from_slice(&e.mean().to_le_bytes());
        out.extend_from_slice(&e.m2().to_le_bytes());
    }
    out
}

fn decode_estimates(bytes: &[u8], batches: usize) -> PyResult<Vec<Vec<Estimate>>> {
    let per_batch = bytes.len().checked_div(batches).unwrap_or(0);
    if batches == 0 || per_batch == 0 || !per_batch.is_multiple_of(ESTIMATE_BYTES) || per_batch * batches != bytes.len() {
        return Err(value_error(format!("`results`: {} bytes are not the estimates of {batches} batches", bytes.len())));
    }
    // e is ESTIMATE_BYTES (24) long, checked above: three 8-byte words
    let word = |b: &[u8]| -> [u8; 8] {
        let mut w = [0u8; 8];
        w.copy_from_slice(&b[..8]);
        w
    };
    Ok(bytes
        .chunks_exact(per_batch)
        .map(|batch| {
            batch
                .chunks_exact(ESTIMATE_BYTES)
                .map(|e| Estimate::from_parts(u64::from_le_bytes(word(&e[..8])), f64::from_le_bytes(word(&e[8..16])), f64::from_le_bytes(word(&e[16..]))))
                .collect()
        })
        .collect())
}

/// A batch as ``integrate``'s plan hands it out: ``(design_size, seed, replicate, start,
/// count)``.
type BatchTuple = (u64, u64, u64, u64, u64);

fn batch_tuple(b: &Batch) -> BatchTuple {
    (b.design_size, b.seed, b.replicate, b.start, b.count)
}

/// The rounds of ``integrate`` without the integrand, for ``montelux.integrate_distributed``:
/// ``next_round()`` lists the batches to evaluate (``_integrate_batches``), ``absorb``
/// takes their estimates in that order, ``result()`` is the ``Integral``. The same plan
/// runs inside ``integrate``, so the result is the same to the bit.
#[pyclass(name = "_IntegratePlan", module = "montelux._core")]
pub struct PyIntegratePlan {
    plan: Plan,
    method: String,
    start: std::time::Instant,
}

#[pymethods]
impl PyIntegratePlan {
    #[new]
    #[pyo3(signature = (domain, n=100_000, method="independent", seed=0, replicates=8, target_abs_error=None, target_rel_error=None, max_n=None, batch=65_536))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        domain: &Bound<'_, PyAny>,
        n: i64,
        method: &str,
        seed: i128,
        replicates: i64,
        target_abs_error: Option<f64>,
        target_rel_error: Option<f64>,
        max_n: Option<i64>,
        batch: i64,
    ) -> PyResult<Self> {
        let domain = parse_domain(domain)?;
        let opts = parse_options(n, method, seed, replicates, target_abs_error, target_rel_error, max_n, batch)?;
        let plan = Plan::new(domain.len(), &opts).map_err(|e| to_py_err(e, None))?;
        Ok(PyIntegratePlan { plan, method: opts.method.name().to_string(), start: std::time::Instant::now() })
    }
    /// The point set's canonical name, as ``_integrate_batches`` takes it.
    #[getter]
    fn method(&self) -> &str {
        &self.method
    }
    /// The next round's batches, ``(design_size, seed, replicate, start, count)`` each, in
    /// merge order; None when the integration is done.
    fn next_round(&mut self) -> PyResult<Option<Vec<BatchTuple>>> {
        let round = self.plan.next_round().map_err(|e| to_py_err(e, None))?;
        Ok(round.map(|r| r.iter().map(batch_tuple).collect()))
    }
    /// The round's results: the bytes of ``_integrate_batches`` for its batches, in order
    /// (concatenated).
    fn absorb(&mut self, results: &[u8]) -> PyResult<()> {
        let batches = self.plan.next_round().map_err(|e| to_py_err(e, None))?.map_or(0, |r| r.len());
        let estimates = decode_estimates(results, batches)?;
        self.plan.absorb(&estimates).map_err(|e| to_py_err(e, None))
    }
    /// The ``Integral`` (its ``seconds`` since the plan was made); ValueError before the
    /// last round is absorbed.
    fn result(&self) -> PyResult<PyIntegral> {
        match self.plan.result() {
            Some(r) => {
                let mut inner = r.clone();
                inner.seconds = self.start.elapsed().as_secs_f64();
                Ok(PyIntegral { inner })
            }
            None => Err(value_error("the integration is not finished: absorb the results of every round of next_round() first")),
        }
    }
}

/// The estimates of f at some batches of a plan (what a worker of
/// ``integrate(..., client=)`` runs): bytes for ``_IntegratePlan.absorb``, for each batch
/// in turn and each output of f its count, mean and M2.
#[pyfunction]
#[pyo3(signature = (f, domain, method, batches, density=None))]
fn _integrate_batches<'py>(
    py: Python<'py>,
    f: Bound<'py, PyAny>,
    domain: &Bound<'py, PyAny>,
    method: &str,
    batches: Vec<BatchTuple>,
    density: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyBytes>> {
    let domain = parse_domain(domain)?;
    let dim = domain.len();
    let kind: PointSetKind = method.parse().map_err(|e| to_py_err(e, None))?;
    let mut integrand = PyIntegrand::new(py, f, dim, &midpoint(&domain), "f")?;
    let mut density = DensityArg::new(py, density.as_ref(), dim)?;
    let results = (|| -> McResult<Vec<Vec<Estimate>>> {
        let mut evaluator = BatchEvaluator::new(&mut integrand, &domain, density.as_dyn(), kind)?;
        batches.iter().map(|&(design_size, seed, replicate, start, count)| evaluator.eval(&Batch { design_size, seed, replicate, start, count })).collect()
    })();
    match results {
        Ok(r) => Ok(PyBytes::new(py, &encode_estimates(&r))),
        Err(e) => {
            let stashed = integrand.error.take().or_else(|| density.error());
            Err(to_py_err(e, stashed))
        }
    }
}

/// The result of ``quadrature``: the value of the rule, with no error estimate.
///
/// Not constructed directly. ``float(result)`` is the value of a scalar integrand.
///
/// See Also
/// --------
/// quadrature : Makes it.
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> r = ml.quadrature(lambda x: x[:, 0] * x[:, 1], domain=[(0, 1), (0, 2)], n=4)
/// >>> round(float(r), 12), r.evaluations, r.nodes_per_axis, r.rule
/// (1.0, 16, 4, 'gauss-legendre')
#[pyclass(name = "QuadratureResult", module = "montelux")]
pub struct PyQuadrature {
    value: Vec<f64>,
    /// Integrand evaluations, nodes_per_axis ** d.
    #[pyo3(get)]
    evaluations: u64,
    /// The rule, as it was named in the call.
    #[pyo3(get)]
    rule: String,
    /// Nodes per axis (cells, for the midpoint rule).
    #[pyo3(get)]
    nodes_per_axis: usize,
}

#[pymethods]
impl PyQuadrature {
    /// The quadrature value (a float, or an array of shape (k,) for k components).
    #[getter]
    fn value<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        if self.value.len() == 1 {
            Ok(self.value[0].into_pyobject(py)?.into_any())
        } else {
            Ok(PyArray1::from_vec(py, self.value.clone()).into_any())
        }
    }
    fn __float__(&self) -> PyResult<f64> {
        if self.value.len() == 1 {
            Ok(self.value[0])
        } else {
            Err(value_error("a vector-valued quadrature has no single float value"))
        }
    }
    fn __repr__(&self) -> String {
        let v: Vec<String> = self.value.iter().map(|v| fmt_sig(*v, 12)).collect();
        format!("QuadratureResult(value={}, rule={}, nodes_per_axis={}, evaluations={})", v.join(", "), self.rule, self.nodes_per_axis, self.evaluations)
    }
}

/// Integrate ``f`` over a box by a deterministic tensor-product rule.
///
/// The yardstick for Monte Carlo: the 1-D rule with ``n`` nodes is applied on every axis:
/// n^d evaluations in all (at most 2**40), with the error of the 1-D rule per axis.
///
/// Parameters
/// ----------
/// f : callable
///     The vectorised integrand, as for ``integrate``: an array of shape (m, d) of points
///     (at most 65536 per call) to values of shape (m,) or (m, k).
/// domain : sequence of (float, float)
///     The box as d pairs (a, b), finite with a < b.
/// n : int, default 16
///     Nodes per axis (cells, for the midpoint rule). ``"trapezoid"`` needs n ≥ 2 and
///     ``"simpson"`` an odd n ≥ 3.
/// rule : str, default "gauss-legendre"
///     ``"midpoint"`` (composite, error O(h²)), ``"trapezoid"`` (O(h²)), ``"simpson"``
///     (O(h⁴)) or ``"gauss-legendre"`` (also ``"gauss"``, ``"gl"``: exact for polynomials
///     of degree ≤ 2n − 1 on each axis).
///
/// Returns
/// -------
/// QuadratureResult
///     ``.value`` (a float, or an array of shape (k,)), ``.evaluations``,
///     ``.nodes_per_axis``, ``.rule``.
///
/// Raises
/// ------
/// ValueError
///     For a bad domain, an unknown rule, an ``n`` the rule cannot take, more than 2**40
///     evaluations, or ``f`` returning the wrong shape or a NaN or infinite value.
/// Exception
///     An exception raised by ``f`` reaches the caller unchanged.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> r = ml.quadrature(lambda x: np.exp(-x[:, 0] * x[:, 1]), domain=[(0, 1)] * 2, n=32)
/// >>> round(r.value, 10)
/// 0.7965995993
/// >>> ml.quadrature(lambda x: x[:, 0] ** 2, domain=[(0, 3)], n=3, rule="simpson").value
/// 9.0
#[pyfunction]
#[pyo3(signature = (f, domain, n=16, rule="gauss-legendre"))]
fn quadrature<'py>(py: Python<'py>, f: Bound<'py, PyAny>, domain: &Bound<'py, PyAny>, n: i64, rule: &str) -> PyResult<PyQuadrature> {
    let domain = parse_domain(domain)?;
    let rule_kind: Rule = rule.parse().map_err(|e| to_py_err(e, None))?;
    if n < 1 {
        return Err(value_error(format!("`n` must be at least 1, got {n}")));
    }
    let mut integrand = PyIntegrand::new(py, f, domain.len(), &midpoint(&domain), "f")?;
    match mc_quadrature(&mut integrand, &domain, n as usize, rule_kind) {
        Ok(r) => Ok(PyQuadrature { value: r.value, evaluations: r.evaluations, rule: rule.to_string(), nodes_per_axis: r.nodes_per_axis }),
        Err(e) => Err(to_py_err(e, integrand.error.take())),
    }
}

/// The point sets behind ``integrate``: points of the unit cube [0, 1)^dim.
///
/// Every point is uniform on the cube; each ``(seed, replicate)`` is an independent
/// randomisation of the construction, and a point depends only on (seed, replicate,
/// index), so a sequence can be generated in pieces with ``start``.
///
/// Parameters
/// ----------
/// n : int
///     Number of points (≥ 1).
/// dim : int
///     Dimension (≥ 1; at most 1000 for the Sobol methods).
/// method : str, default "sobol"
///     ``"independent"``, ``"stratified"``, ``"lhs"``, ``"halton"``, ``"sobol"`` or
///     ``"sobol-lms"``, as for ``integrate``.
/// seed : int, default 0
///     Seed of the randomisation (an integer in [0, 2**64)).
/// replicate : int, default 0
///     Which independent randomisation (``integrate`` uses 0 … replicates − 1).
/// start : int, default 0
///     Index of the first point, to continue a sequence: ``points(n, d, start=s)`` are
///     rows s … s + n − 1 of the sequence.
///
/// Returns
/// -------
/// numpy.ndarray
///     float64 of shape (n, dim); for ``"stratified"``, (m, dim) with m ≤ n the largest
///     grid of at most n cells (one jittered point per cell).
///
/// Raises
/// ------
/// ValueError
///     If ``n`` or ``dim`` < 1, ``method`` is unknown, or the construction cannot give
///     that many dimensions or points.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> x = ml.points(1024, 3, seed=7)
/// >>> x.shape, bool(x.min() >= 0 and x.max() < 1)
/// ((1024, 3), True)
/// >>> bool(np.array_equal(ml.points(512, 3, seed=7, start=512), x[512:]))
/// True
/// >>> ml.points(10, 2, method="stratified").shape
/// (9, 2)
#[pyfunction]
#[pyo3(signature = (n, dim, method="sobol", seed=0, replicate=0, start=0))]
fn points<'py>(py: Python<'py>, n: i64, dim: i64, method: &str, seed: i128, replicate: i128, start: i128) -> PyResult<Bound<'py, PyAny>> {
    let (seed, replicate, start) =
        (crate::errors::unsigned("seed", seed)?, crate::errors::unsigned("replicate", replicate)?, crate::errors::unsigned("start", start)?);
    let kind: PointSetKind = method.parse().map_err(|e| to_py_err(e, None))?;
    if n < 1 {
        return Err(value_error(format!("`n` must be at least 1, got {n}")));
    }
    if dim < 1 {
        return Err(value_error(format!("`dim` must be at least 1, got {dim}")));
    }
    let (n, dim) = (n as u64, dim as usize);
    let end = start.checked_add(n).ok_or_else(|| value_error(format!("`start` + `n` must be below 2**64, got {start} + {n}")))?;
    let set = PointSet::new(kind, dim, n.max(end), seed).map_err(|e| to_py_err(e, None))?;
    let len = set.design_len().map_or(n, |l| l.min(n));
    // numpy allocates (large arrays get transparent huge pages from its allocator, so
    // first-touch page faults stay cheap); the engine fills it in place without the GIL.
    // Not zeroed first (np.empty, not np.zeros): a reused heap block would be cleared only
    // to be overwritten, which cost 14 % of a 2^16-point call.
    // `fill` writes all len·dim elements (len rows of dim, no partial row) before anything
    // reads them, and f64 has no invalid bit patterns; a size numpy cannot allocate raises
    // MemoryError.
    let len = usize::try_from(len).map_err(|_| pyo3::exceptions::PyMemoryError::new_err(format!("cannot allocate {len} points")))?;
    let array = crate::arrays::empty2::<f64>(py, len, dim)?;
    {
        let mut rw = array.readwrite();
        let out = rw.as_slice_mut().map_err(|e| value_error(format!("points: {e}")))?;
        py.detach(|| set.fill(replicate, start, out));
    }
    Ok(array.into_any())
}

/// convergence_study(f, domain, truth, ns, method="independent", seeds=16, replicates=8)
/// -> dict of ns, rmse, reported_error, seconds, slope, estimates (the engine's study).
#[pyfunction]
#[pyo3(signature = (f, domain, truth, ns, method="independent", seeds=16, replicates=8))]
#[allow(clippy::too_many_arguments)]
fn convergence_study<'py>(
    py: Python<'py>,
    f: Bound<'py, PyAny>,
    domain: &Bound<'py, PyAny>,
    truth: f64,
    ns: Vec<i64>,
    method: &str,
    seeds: i64,
    replicates: i64,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let domain = parse_domain(domain)?;
    let kind: PointSetKind = method.parse().map_err(|e| to_py_err(e, None))?;
    if ns.iter().any(|&n| n < 1) {
        return Err(value_error("`ns` must hold positive sample counts"));
    }
    if seeds < 2 || replicates < 1 {
        return Err(value_error(format!("`seeds` must be ≥ 2 and `replicates` ≥ 1, got {seeds} and {replicates}")));
    }
    let mut integrand = PyIntegrand::new(py, f, domain.len(), &midpoint(&domain), "f")?;
    let ns: Vec<u64> = ns.into_iter().map(|n| n as u64).collect();
    let base = Options { method: kind, replicates: replicates as u64, ..Options::default() };
    let s = montelux::mc::convergence::study(&mut integrand, &domain, truth, &ns, seeds as u64, &base).map_err(|e| to_py_err(e, integrand.error.take()))?;
    let d = pyo3::types::PyDict::new(py);
    d.set_item("ns", PyArray1::from_vec(py, s.ns))?;
    d.set_item("rmse", PyArray1::from_vec(py, s.rmse))?;
    d.set_item("reported_error", PyArray1::from_vec(py, s.reported_error))?;
    d.set_item("seconds", PyArray1::from_vec(py, s.seconds))?;
    d.set_item("slope", s.slope)?;
    let cols = seeds as usize;
    d.set_item("estimates", to_array(py, s.estimates.concat(), cols, false)?)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(convergence_study, m)?)?;
    m.add_class::<PyIntegral>()?;
    m.add_class::<PyQuadrature>()?;
    m.add_function(wrap_pyfunction!(integrate, m)?)?;
    m.add_class::<PyIntegratePlan>()?;
    m.add_function(wrap_pyfunction!(_integrate_batches, m)?)?;
    m.add_function(wrap_pyfunction!(quadrature, m)?)?;
    m.add_function(wrap_pyfunction!(points, m)?)?;
    Ok(())
}
