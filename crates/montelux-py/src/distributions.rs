//! Discrete (inverse CDF), Alias, Piecewise1D, Piecewise2D and the analytic densities,
//! each with vectorised `sample`, `pdf` and `invert`.

use glam::DVec2;
use numpy::PyArray1;
use pyo3::prelude::*;

use montelux::mc::distribution::{Alias, Analytic1D, Discrete, Piecewise1D, Piecewise2D};
use montelux::mc::integrate::Density;

use crate::arrays::{matrix, rows, to_array, vector};
use crate::errors::{to_py_err, value_error};

/// What `__reduce__` gives pickle: a callable that makes the object again, and its arguments.
type Reduced<'py, Args> = (Bound<'py, PyAny>, Args);
/// The domain of a 2-D density, as its constructor takes it.
type Domain2 = Vec<(f64, f64)>;

fn uniforms(py: Python<'_>, u: &Bound<'_, PyAny>, cols: usize) -> PyResult<(Vec<f64>, bool)> {
    if let Ok(x) = u.extract::<f64>() {
        return Ok((vec![x], true));
    }
    Ok((rows(py, u, cols, "u")?.0, false))
}

fn indices(py: Python<'_>, v: Vec<usize>, scalar: bool) -> PyResult<Bound<'_, PyAny>> {
    if scalar {
        return Ok(v[0].into_pyobject(py)?.into_any());
    }
    Ok(PyArray1::from_vec(py, v.into_iter().map(|i| i as i64).collect()).into_any())
}

fn floats(py: Python<'_>, v: Vec<f64>, cols: usize, scalar: bool) -> PyResult<Bound<'_, PyAny>> {
    if scalar && cols == 1 {
        return Ok(v[0].into_pyobject(py)?.into_any());
    }
    if scalar {
        return Ok(PyArray1::from_vec(py, v).into_any());
    }
    to_array(py, v, cols, true)
}

fn check_unit(u: &[f64]) -> PyResult<()> {
    match u.iter().position(|x| !(0.0..=1.0).contains(x)) {
        Some(i) => Err(value_error(format!("`u` must lie in [0, 1], got {} at index {i}", u[i]))),
        None => Ok(()),
    }
}

/// A discrete distribution on the indices 0 … n−1, sampled by the inverse CDF.
///
/// P(i) = wᵢ / Σw. ``sample(u)`` chooses i when P₍ᵢ₋₁₎ < u ≤ Pᵢ (the cumulative sums), by
/// binary search, O(log n) per sample: the lecture's method. Indices of zero weight are
/// never chosen. ``len(d)`` is n.
///
/// Parameters
/// ----------
/// weights : array_like
///     One-dimensional, finite and ≥ 0, not all zero; they need not sum to 1.
///
/// Raises
/// ------
/// ValueError
///     If ``weights`` is empty, not one-dimensional, has a negative or non-finite entry,
///     or sums to zero (or to infinity).
///
/// See Also
/// --------
/// Alias : O(1) sampling of the same distribution.
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> d = ml.Discrete([1, 2, 1])
/// >>> d.pmf()
/// array([0.25, 0.5 , 0.25])
/// >>> d.cdf()
/// array([0.25, 0.75, 1.  ])
/// >>> d.sample([0.1, 0.25, 0.26, 0.9])
/// array([0, 0, 1, 2])
/// >>> d.sample(0.5), d.invert(1)
/// (1, (0.25, 0.75))
#[pyclass(name = "Discrete", module = "montelux")]
pub struct PyDiscrete {
    inner: Discrete,
}

#[pymethods]
impl PyDiscrete {
    #[new]
    fn new(py: Python<'_>, weights: &Bound<'_, PyAny>) -> PyResult<Self> {
        let w = vector(py, weights, "weights")?;
        Ok(PyDiscrete { inner: Discrete::new(&w).map_err(|e| to_py_err(e, None))? })
    }
    /// The index chosen by each uniform: i with P₍ᵢ₋₁₎ < u ≤ Pᵢ.
    ///
    /// Parameters
    /// ----------
    /// u : float or array_like
    ///     Uniforms in [0, 1]: a float, or an array of shape (m,) (or (m, 1)).
    ///
    /// Returns
    /// -------
    /// int or numpy.ndarray
    ///     An int for a float ``u``, else an int64 array of shape (m,).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If a ``u`` lies outside [0, 1] (or is NaN) or has the wrong shape.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Discrete([3, 1]).sample([0.7, 0.8])
    /// array([0, 1])
    fn sample<'py>(&self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (u, scalar) = uniforms(py, u, 1)?;
        check_unit(&u)?;
        indices(py, u.iter().map(|&x| self.inner.sample(x)).collect(), scalar)
    }
    /// The probabilities P(i) = wᵢ / Σw.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     float64 of shape (n,), summing to 1.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Discrete([3, 1]).pmf()
    /// array([0.75, 0.25])
    fn pmf<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, (0..self.inner.len()).map(|i| self.inner.pmf(i)).collect())
    }
    /// The cumulative probabilities P₀ … Pₙ₋₁ (the last is 1).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     float64 of shape (n,).
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Discrete([3, 1]).cdf()
    /// array([0.75, 1.  ])
    fn cdf<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.cdf())
    }
    /// The interval (P₍ᵢ₋₁₎, Pᵢ] of uniforms that choose index i.
    ///
    /// Parameters
    /// ----------
    /// i : int
    ///     An index in 0 … n−1.
    ///
    /// Returns
    /// -------
    /// tuple of float
    ///     ``(lo, hi)``, with lo = 0 for i = 0 (empty when wᵢ = 0).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``i`` ≥ n.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Discrete([3, 1]).invert(1)
    /// (0.75, 1.0)
    fn invert(&self, i: usize) -> PyResult<(f64, f64)> {
        if i >= self.inner.len() {
            return Err(value_error(format!("`i` = {i} is out of range for {} entries", self.inner.len())));
        }
        Ok(self.inner.invert(i))
    }
    fn __len__(&self) -> usize {
        self.inner.len()
    }
    fn __repr__(&self) -> String {
        format!("Discrete(n={})", self.inner.len())
    }
}

/// A discrete distribution on 0 … n−1 sampled by Walker's alias method, O(1) per sample.
///
/// P(i) = wᵢ / Σw, as for ``Discrete``, but from one uniform u: column ⌊u·n⌋ of the alias
/// table, which keeps its index or gives its alias by the fraction u·n − ⌊u·n⌋ (the table
/// is built by Vose's algorithm). The index chosen by a given u differs from
/// ``Discrete``'s, and there is no inverse. ``len(a)`` is n.
///
/// Parameters
/// ----------
/// weights : array_like
///     One-dimensional, finite and ≥ 0, not all zero; they need not sum to 1.
///
/// Raises
/// ------
/// ValueError
///     If ``weights`` is empty, not one-dimensional, has a negative or non-finite entry,
///     or sums to zero (or to infinity).
///
/// See Also
/// --------
/// Discrete : Inverse-CDF sampling, with ``invert``.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> a = ml.Alias([1, 2, 1])
/// >>> a.pmf()
/// array([0.25, 0.5 , 0.25])
/// >>> i = a.sample(np.random.default_rng(0).random(10_000))
/// >>> bool(np.allclose(np.bincount(i, minlength=3) / 10_000, a.pmf(), atol=0.02))
/// True
#[pyclass(name = "Alias", module = "montelux")]
pub struct PyAlias {
    inner: Alias,
}

#[pymethods]
impl PyAlias {
    #[new]
    fn new(py: Python<'_>, weights: &Bound<'_, PyAny>) -> PyResult<Self> {
        let w = vector(py, weights, "weights")?;
        Ok(PyAlias { inner: Alias::new(&w).map_err(|e| to_py_err(e, None))? })
    }
    /// The index chosen by each uniform, in O(1).
    ///
    /// Parameters
    /// ----------
    /// u : float or array_like
    ///     Uniforms in [0, 1]: a float, or an array of shape (m,) (or (m, 1)).
    ///
    /// Returns
    /// -------
    /// int or numpy.ndarray
    ///     An int for a float ``u``, else an int64 array of shape (m,).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If a ``u`` lies outside [0, 1] (or is NaN) or has the wrong shape.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Alias([0, 1, 0]).sample([0.0, 0.5, 1.0])
    /// array([1, 1, 1])
    fn sample<'py>(&self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (u, scalar) = uniforms(py, u, 1)?;
        check_unit(&u)?;
        indices(py, u.iter().map(|&x| self.inner.sample(x)).collect(), scalar)
    }
    /// The probabilities P(i) = wᵢ / Σw.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     float64 of shape (n,).
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Alias([3, 1]).pmf()
    /// array([0.75, 0.25])
    fn pmf<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, (0..self.inner.len()).map(|i| self.inner.pmf(i)).collect())
    }
    fn __len__(&self) -> usize {
        self.inner.len()
    }
    fn __repr__(&self) -> String {
        format!("Alias(n={})", self.inner.len())
    }
}

/// A piecewise-constant density on [min, max], sampled by the inverse CDF.
///
/// The step function f with n equal bins of width Δ = (max − min)/n and heights
/// ``weights`` is normalised: p(x) = f(x) / ∫f, ∫f = Σ wᵢ Δ. ``sample`` finds the bin by
/// the inverse CDF and places x linearly within it; bins of zero weight are never
/// sampled. It can be the ``density`` of ``integrate`` (a 1-D domain). ``len(p)`` is n.
///
/// Parameters
/// ----------
/// weights : array_like
///     The bin heights: one-dimensional, finite and ≥ 0, not all zero.
/// min : float, default 0.0
///     Left end of the support; finite.
/// max : float, default 1.0
///     Right end of the support; finite and > ``min``.
///
/// Raises
/// ------
/// ValueError
///     For bad ``weights`` (as for ``Discrete``) or ``min``, ``max`` not finite with
///     min < max.
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> p = ml.Piecewise1D([1, 3], min=0, max=2)
/// >>> p.integral
/// 4.0
/// >>> p.pdf([0.5, 1.5, 3.0])
/// array([0.25, 0.75, 0.  ])
/// >>> x = p.sample([0.1, 0.5])
/// >>> p.invert(x)
/// array([0.1, 0.5])
/// >>> r = ml.integrate(lambda x: x[:, 0], domain=[(0, 2)], n=1000, density=p)
#[pyclass(name = "Piecewise1D", module = "montelux")]
pub struct PyPiecewise1D {
    inner: Piecewise1D,
}

#[pymethods]
impl PyPiecewise1D {
    #[new]
    #[pyo3(signature = (weights, min=0.0, max=1.0))]
    fn new(py: Python<'_>, weights: &Bound<'_, PyAny>, min: f64, max: f64) -> PyResult<Self> {
        let w = vector(py, weights, "weights")?;
        Ok(PyPiecewise1D { inner: Piecewise1D::new(&w, min, max).map_err(|e| to_py_err(e, None))? })
    }
    /// Points x = F⁻¹(u) of [min, max], distributed with density p.
    ///
    /// Parameters
    /// ----------
    /// u : float or array_like
    ///     Uniforms in [0, 1]: a float, or an array of shape (m,) (or (m, 1)).
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     A float for a float ``u``, else float64 of shape (m,).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If a ``u`` lies outside [0, 1] (or is NaN) or has the wrong shape.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Piecewise1D([1, 1], min=0, max=2).sample(0.25)
    /// 0.5
    fn sample<'py>(&self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (u, scalar) = uniforms(py, u, 1)?;
        check_unit(&u)?;
        floats(py, u.iter().map(|&x| self.inner.sample(x).0).collect(), 1, scalar)
    }
    /// The density p(x) = f(x) / ∫f: 0 outside [min, max] and in bins of zero weight.
    ///
    /// Parameters
    /// ----------
    /// x : float or array_like
    ///     A float, or points of shape (m,) (or (m, 1)).
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     A float for a float ``x``, else float64 of shape (m,).
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Piecewise1D([1, 3]).pdf([0.25, 0.75, 2.0])
    /// array([0.5, 1.5, 0. ])
    fn pdf<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, scalar) = uniforms(py, x, 1)?;
        floats(py, x.iter().map(|&v| self.inner.pdf(v)).collect(), 1, scalar)
    }
    /// The uniforms u with ``sample(u) = x``: the inverse of ``sample``.
    ///
    /// Parameters
    /// ----------
    /// x : float or array_like
    ///     A float, or points of shape (m,) (or (m, 1)).
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     u in [0, 1) (a float for a float ``x``, else shape (m,)); NaN outside
    ///     [min, max] and in bins of zero weight.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Piecewise1D([1, 1], min=0, max=2).invert([0.5, 5.0])
    /// array([0.25,  nan])
    fn invert<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, scalar) = uniforms(py, x, 1)?;
        floats(py, x.iter().map(|&v| self.inner.invert(v).unwrap_or(f64::NAN)).collect(), 1, scalar)
    }
    /// ∫f = Σ wᵢ Δ, the integral of the step function (before normalisation).
    #[getter]
    fn integral(&self) -> f64 {
        self.inner.integral()
    }
    fn __len__(&self) -> usize {
        self.inner.len()
    }
    fn __repr__(&self) -> String {
        format!("Piecewise1D(n={}, range=[{}, {}])", self.inner.len(), self.inner.min(), self.inner.max())
    }
    /// Pickling (Dask sends a density to its workers so): the weights and interval it was
    /// made from, which make the same density again.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, (Bound<'py, PyAny>, f64, f64)>> {
        let me = slf.borrow();
        let weights = PyArray1::from_slice(slf.py(), me.inner.func()).into_any();
        Ok((slf.get_type().into_any(), (weights, me.inner.min(), me.inner.max())))
    }
}

/// A piecewise-constant density on a rectangle, e.g. an image or an environment map.
///
/// It is sampled by marginal and conditional inverse CDFs. ``image[row, col]`` is the step
/// function f on an h × w grid of equal cells: columns run along x (axis 0, over
/// ``domain[0]``), rows along y (axis 1, over ``domain[1]``), row 0 at the low end of y.
/// p(x, y) = f(x, y) / ∫∫f, with respect to area. ``sample`` draws the row from the
/// marginal density of y with u[:, 1], then the column within that row with u[:, 0]. Cells
/// of zero value are never sampled. It can be the ``density`` of ``integrate`` (a 2-D
/// domain).
///
/// Parameters
/// ----------
/// image : array_like
///     Two-dimensional (h, w) values, finite and ≥ 0, not all zero.
/// domain : sequence of two (float, float), optional
///     The rectangle [(x0, x1), (y0, y1)], finite with x0 < x1, y0 < y1. Default
///     ``[(0, 1), (0, 1)]``.
///
/// Raises
/// ------
/// ValueError
///     If ``image`` is not two-dimensional or has a negative or non-finite entry or sums
///     to zero, or ``domain`` is not two valid intervals.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> d = ml.Piecewise2D(np.array([[1.0, 0.0], [0.0, 3.0]]))
/// >>> d.shape, d.integral
/// ((2, 2), 1.0)
/// >>> d.pdf([[0.25, 0.25], [0.75, 0.75], [0.75, 0.25]])
/// array([1., 3., 0.])
/// >>> x = d.sample(ml.points(8, 2, seed=1))
/// >>> bool(np.all(d.pdf(x) > 0))
/// True
#[pyclass(name = "Piecewise2D", module = "montelux")]
pub struct PyPiecewise2D {
    inner: Piecewise2D,
}

#[pymethods]
impl PyPiecewise2D {
    #[new]
    #[pyo3(signature = (image, domain=None))]
    fn new(py: Python<'_>, image: &Bound<'_, PyAny>, domain: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let (v, h, w) = matrix(py, image, "image")?;
        let d = match domain {
            Some(d) => {
                let d = crate::arrays::parse_domain(d)?;
                if d.len() != 2 {
                    return Err(value_error(format!("`domain` must have 2 axes, got {}", d.len())));
                }
                [d[0], d[1]]
            }
            None => [(0.0, 1.0), (0.0, 1.0)],
        };
        Ok(PyPiecewise2D { inner: Piecewise2D::new(&v, w, h, d).map_err(|e| to_py_err(e, None))? })
    }
    /// Points (x, y) of the domain, distributed with density p.
    ///
    /// Parameters
    /// ----------
    /// u : array_like
    ///     Uniforms in [0, 1]² of shape (m, 2): u[:, 1] picks the row, u[:, 0] the column.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     float64 of shape (m, 2).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``u`` does not have shape (m, 2) or has an entry outside [0, 1].
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Piecewise2D([[1.0, 1.0], [1.0, 1.0]]).sample([[0.25, 0.75]])
    /// array([[0.25, 0.75]])
    fn sample<'py>(&self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (u, _) = rows(py, u, 2, "u")?;
        check_unit(&u)?;
        let out: Vec<f64> = u
            .chunks_exact(2)
            .flat_map(|p| {
                let (x, _) = self.inner.sample(DVec2::new(p[0], p[1]));
                [x.x, x.y]
            })
            .collect();
        to_array(py, out, 2, false)
    }
    /// The density p(x, y) = f(x, y) / ∫∫f: 0 outside the domain and in cells of zero value.
    ///
    /// Parameters
    /// ----------
    /// x : array_like
    ///     Points of shape (m, 2).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     float64 of shape (m,).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``x`` does not have shape (m, 2).
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Piecewise2D([[1.0, 3.0]]).pdf([[0.25, 0.5], [0.75, 0.5]])
    /// array([0.5, 1.5])
    fn pdf<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, _) = rows(py, x, 2, "x")?;
        to_array(py, x.chunks_exact(2).map(|p| self.inner.pdf(DVec2::new(p[0], p[1]))).collect(), 1, true)
    }
    /// The uniforms u with ``sample(u) = x``: the inverse of ``sample``.
    ///
    /// Parameters
    /// ----------
    /// x : array_like
    ///     Points of shape (m, 2).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     float64 of shape (m, 2); rows of NaN outside the domain and in cells of zero
    ///     value.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``x`` does not have shape (m, 2).
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np
    /// >>> import montelux as ml
    /// >>> d = ml.Piecewise2D(np.array([[1.0, 2.0], [3.0, 4.0]]))
    /// >>> u = ml.points(4, 2, seed=3)
    /// >>> bool(np.allclose(d.invert(d.sample(u)), u))
    /// True
    fn invert<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, _) = rows(py, x, 2, "x")?;
        let out: Vec<f64> = x
            .chunks_exact(2)
            .flat_map(|p| {
                let u = self.inner.invert(DVec2::new(p[0], p[1])).unwrap_or(DVec2::splat(f64::NAN));
                [u.x, u.y]
            })
            .collect();
        to_array(py, out, 2, false)
    }
    /// ∫∫f over the domain, the integral of the step function (before normalisation).
    #[getter]
    fn integral(&self) -> f64 {
        self.inner.integral()
    }
    /// The grid's shape (h, w), as the image's.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.inner.height(), self.inner.width())
    }
    fn __repr__(&self) -> String {
        format!("Piecewise2D(shape=({}, {}))", self.inner.height(), self.inner.width())
    }
    /// Pickling: the image and domain it was made from.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, (Bound<'py, PyAny>, Domain2)>> {
        let me = slf.borrow();
        let image = to_array(slf.py(), me.inner.values().to_vec(), me.inner.width(), false)?;
        Ok((slf.get_type().into_any(), (image, me.inner.domain().to_vec())))
    }
}

/// A one-dimensional density with a closed-form inverse CDF.
///
/// Not constructed directly: made by ``Analytic.power(k)`` (p ∝ xᵏ on [0, 1]),
/// ``Analytic.exponential(rate, max)`` (p ∝ e^(−rate·x) on [0, max]) or
/// ``Analytic.linear(a, b)`` (p ∝ (1 − x)a + xb on [0, 1]). ``sample(u)`` is x = F⁻¹(u).
/// It can be the ``density`` of ``integrate`` (a 1-D domain).
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> p = ml.Analytic.power(4)
/// >>> p.pdf(0.5), p.cdf(0.5)
/// (0.3125, 0.03125)
/// >>> round(p.sample(0.03125), 12)
/// 0.5
#[pyclass(name = "Analytic", module = "montelux")]
pub struct PyAnalytic {
    inner: Analytic1D,
}

#[pymethods]
impl PyAnalytic {
    /// The power density p(x) = (k + 1) xᵏ on [0, 1] (the lecture's 5x⁴ is ``power(4)``).
    ///
    /// Parameters
    /// ----------
    /// exponent : float
    ///     k, finite and > −1.
    ///
    /// Returns
    /// -------
    /// Analytic
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``exponent`` is not finite or ≤ −1.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Analytic.power(1).pdf([0.25, 0.5])
    /// array([0.5, 1. ])
    #[staticmethod]
    fn power(exponent: f64) -> PyResult<Self> {
        Ok(PyAnalytic { inner: Analytic1D::power(exponent).map_err(|e| to_py_err(e, None))? })
    }
    /// The exponential density on [0, max] (truncated when max is finite).
    ///
    /// p(x) = rate·e^(−rate·x) / (1 − e^(−rate·max)).
    ///
    /// Parameters
    /// ----------
    /// rate : float
    ///     Finite and > 0.
    /// max : float, default inf
    ///     End of the support, > 0 (``inf``: the whole half-line).
    ///
    /// Returns
    /// -------
    /// Analytic
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``rate`` is not finite and > 0, ``max`` ≤ 0, or rate·max is too small to
    ///     normalise.
    ///
    /// Examples
    /// --------
    /// >>> import math
    /// >>> import montelux as ml
    /// >>> p = ml.Analytic.exponential(2.0)
    /// >>> math.isclose(p.cdf(1.0), 1 - math.exp(-2.0))
    /// True
    #[staticmethod]
    #[pyo3(signature = (rate, max=f64::INFINITY))]
    fn exponential(rate: f64, max: f64) -> PyResult<Self> {
        Ok(PyAnalytic { inner: Analytic1D::exponential(rate, max).map_err(|e| to_py_err(e, None))? })
    }
    /// The linear density p(x) = 2((1 − x)a + xb) / (a + b) on [0, 1].
    ///
    /// Parameters
    /// ----------
    /// a : float
    ///     Relative density at x = 0; finite and ≥ 0.
    /// b : float
    ///     Relative density at x = 1; finite and ≥ 0, with a + b > 0.
    ///
    /// Returns
    /// -------
    /// Analytic
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``a`` or ``b`` is negative or not finite, or a + b = 0.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Analytic.linear(1, 3).pdf([0.0, 1.0])
    /// array([0.5, 1.5])
    #[staticmethod]
    fn linear(a: f64, b: f64) -> PyResult<Self> {
        Ok(PyAnalytic { inner: Analytic1D::linear(a, b).map_err(|e| to_py_err(e, None))? })
    }
    /// Points x = F⁻¹(u) of the support, distributed with density p.
    ///
    /// Parameters
    /// ----------
    /// u : float or array_like
    ///     Uniforms in [0, 1]: a float, or an array of shape (m,) (or (m, 1)).
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     A float for a float ``u``, else float64 of shape (m,).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If a ``u`` lies outside [0, 1] (or is NaN) or has the wrong shape.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Analytic.linear(1, 1).sample([0.0, 0.5, 1.0])
    /// array([0. , 0.5, 1. ])
    fn sample<'py>(&self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (u, scalar) = uniforms(py, u, 1)?;
        check_unit(&u)?;
        floats(py, u.iter().map(|&x| self.inner.sample(x)).collect(), 1, scalar)
    }
    /// The density p(x), 0 outside the support.
    ///
    /// Parameters
    /// ----------
    /// x : float or array_like
    ///     A float, or points of shape (m,) (or (m, 1)).
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     A float for a float ``x``, else float64 of shape (m,).
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Analytic.power(4).pdf([0.5, 2.0])
    /// array([0.3125, 0.    ])
    fn pdf<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, scalar) = uniforms(py, x, 1)?;
        floats(py, x.iter().map(|&v| self.inner.pdf(v)).collect(), 1, scalar)
    }
    /// The cumulative distribution F(x) = P(X ≤ x): 0 below the support, 1 above it.
    ///
    /// Parameters
    /// ----------
    /// x : float or array_like
    ///     A float, or points of shape (m,) (or (m, 1)).
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     A float for a float ``x``, else float64 of shape (m,).
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.Analytic.power(1).cdf([-1.0, 0.5, 2.0])
    /// array([0.  , 0.25, 1.  ])
    fn cdf<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, scalar) = uniforms(py, x, 1)?;
        floats(py, x.iter().map(|&v| self.inner.cdf(v)).collect(), 1, scalar)
    }
    /// The uniforms u with ``sample(u) = x``: the inverse of ``sample``, which is the CDF.
    ///
    /// Parameters
    /// ----------
    /// x : float or array_like
    ///     A float, or points of shape (m,) (or (m, 1)).
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     ``cdf(x)``: a float for a float ``x``, else float64 of shape (m,).
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> p = ml.Analytic.exponential(1.0, max=2.0)
    /// >>> round(p.invert(p.sample(0.3)), 12)
    /// 0.3
    fn invert<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, scalar) = uniforms(py, x, 1)?;
        floats(py, x.iter().map(|&v| self.inner.invert(v)).collect(), 1, scalar)
    }
    fn __repr__(&self) -> String {
        format!("Analytic({:?})", self.inner)
    }
    /// Pickling: the constructor and the parameters it was made with.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, Bound<'py, pyo3::types::PyTuple>>> {
        let (name, args) = match slf.borrow().inner {
            Analytic1D::Power { exponent } => ("power", vec![exponent]),
            Analytic1D::Exponential { rate, max } => ("exponential", vec![rate, max]),
            Analytic1D::Linear { a, b } => ("linear", vec![a, b]),
        };
        Ok((slf.get_type().getattr(name)?, pyo3::types::PyTuple::new(slf.py(), args)?))
    }
}

/// The engine density behind a montelux distribution object, if it is one.
pub fn native_density(obj: &Bound<'_, PyAny>) -> PyResult<Option<Box<dyn Density>>> {
    if let Ok(d) = obj.cast::<PyPiecewise1D>() {
        return Ok(Some(Box::new(d.borrow().inner.clone())));
    }
    if let Ok(d) = obj.cast::<PyPiecewise2D>() {
        return Ok(Some(Box::new(d.borrow().inner.clone())));
    }
    if let Ok(d) = obj.cast::<PyAnalytic>() {
        return Ok(Some(Box::new(d.borrow().inner)));
    }
    Ok(None)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDiscrete>()?;
    m.add_class::<PyAlias>()?;
    m.add_class::<PyPiecewise1D>()?;
    m.add_class::<PyPiecewise2D>()?;
    m.add_class::<PyAnalytic>()?;
    Ok(())
}
