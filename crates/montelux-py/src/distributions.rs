//! Discrete (inverse CDF), Alias, Piecewise1D, Piecewise2D and the analytic densities,
//! each with vectorised `sample`, `pdf` and `invert`.

use glam::DVec2;
use numpy::PyArray1;
use pyo3::prelude::*;

use montelux::mc::distribution::{Alias, Analytic1D, Discrete, Piecewise1D, Piecewise2D};
use montelux::mc::integrate::Density;

use crate::arrays::{matrix, rows, to_array, vector};
use crate::{to_py_err, value_error};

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

/// Discrete(weights): the lecture's inverse CDF — choose i when P_{i−1} < u ≤ P_i.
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
    /// Indices for uniforms u in [0, 1] (a float or an array).
    fn sample<'py>(&self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (u, scalar) = uniforms(py, u, 1)?;
        check_unit(&u)?;
        indices(py, u.iter().map(|&x| self.inner.sample(x)).collect(), scalar)
    }
    fn pmf<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, (0..self.inner.len()).map(|i| self.inner.pmf(i)).collect())
    }
    /// The cumulative P_0 … P_{n−1}.
    fn cdf<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.cdf())
    }
    /// The interval (P_{i−1}, P_i] of uniforms that choose i.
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

/// Alias(weights): Walker's alias method, O(1) per sample.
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
    fn sample<'py>(&self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (u, scalar) = uniforms(py, u, 1)?;
        check_unit(&u)?;
        indices(py, u.iter().map(|&x| self.inner.sample(x)).collect(), scalar)
    }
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

/// Piecewise1D(weights, min=0, max=1): piecewise-constant density by inverse CDF.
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
    fn sample<'py>(&self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (u, scalar) = uniforms(py, u, 1)?;
        check_unit(&u)?;
        floats(py, u.iter().map(|&x| self.inner.sample(x).0).collect(), 1, scalar)
    }
    fn pdf<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, scalar) = uniforms(py, x, 1)?;
        floats(py, x.iter().map(|&v| self.inner.pdf(v)).collect(), 1, scalar)
    }
    /// u with sample(u) = x (NaN where x has zero density).
    fn invert<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, scalar) = uniforms(py, x, 1)?;
        floats(py, x.iter().map(|&v| self.inner.invert(v).unwrap_or(f64::NAN)).collect(), 1, scalar)
    }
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
}

/// Piecewise2D(image, domain=[(0,1),(0,1)]): marginal/conditional sampling of an image;
/// image[row, col], column along x (axis 0), row along y (axis 1).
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
                let d = crate::integrate::parse_domain(d)?;
                if d.len() != 2 {
                    return Err(value_error(format!("`domain` must have 2 axes, got {}", d.len())));
                }
                [d[0], d[1]]
            }
            None => [(0.0, 1.0), (0.0, 1.0)],
        };
        Ok(PyPiecewise2D { inner: Piecewise2D::new(&v, w, h, d).map_err(|e| to_py_err(e, None))? })
    }
    /// Points (n, 2) for uniforms u of shape (n, 2).
    fn sample<'py>(&self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (u, _) = rows(py, u, 2, "u")?;
        check_unit(&u)?;
        let out: Vec<f64> = u.chunks_exact(2).flat_map(|p| {
            let (x, _) = self.inner.sample(DVec2::new(p[0], p[1]));
            [x.x, x.y]
        }).collect();
        to_array(py, out, 2, false)
    }
    fn pdf<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, _) = rows(py, x, 2, "x")?;
        to_array(py, x.chunks_exact(2).map(|p| self.inner.pdf(DVec2::new(p[0], p[1]))).collect(), 1, true)
    }
    fn invert<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, _) = rows(py, x, 2, "x")?;
        let out: Vec<f64> = x.chunks_exact(2).flat_map(|p| {
            let u = self.inner.invert(DVec2::new(p[0], p[1])).unwrap_or(DVec2::splat(f64::NAN));
            [u.x, u.y]
        }).collect();
        to_array(py, out, 2, false)
    }
    #[getter]
    fn integral(&self) -> f64 {
        self.inner.integral()
    }
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.inner.height(), self.inner.width())
    }
    fn __repr__(&self) -> String {
        format!("Piecewise2D(shape=({}, {}))", self.inner.height(), self.inner.width())
    }
}

/// Analytic densities sampled by inverse CDF: Analytic.power(k), .exponential(rate, max), .linear(a, b).
#[pyclass(name = "Analytic", module = "montelux")]
pub struct PyAnalytic {
    inner: Analytic1D,
}

#[pymethods]
impl PyAnalytic {
    /// p(x) = (k+1) x^k on [0, 1] (the lecture's 5x⁴ is power(4)).
    #[staticmethod]
    fn power(exponent: f64) -> PyResult<Self> {
        Ok(PyAnalytic { inner: Analytic1D::power(exponent).map_err(|e| to_py_err(e, None))? })
    }
    /// p(x) ∝ e^(−rate·x) on [0, max] (max may be inf).
    #[staticmethod]
    #[pyo3(signature = (rate, max=f64::INFINITY))]
    fn exponential(rate: f64, max: f64) -> PyResult<Self> {
        Ok(PyAnalytic { inner: Analytic1D::exponential(rate, max).map_err(|e| to_py_err(e, None))? })
    }
    /// p(x) ∝ (1−x)a + x b on [0, 1].
    #[staticmethod]
    fn linear(a: f64, b: f64) -> PyResult<Self> {
        Ok(PyAnalytic { inner: Analytic1D::linear(a, b).map_err(|e| to_py_err(e, None))? })
    }
    fn sample<'py>(&self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (u, scalar) = uniforms(py, u, 1)?;
        check_unit(&u)?;
        floats(py, u.iter().map(|&x| self.inner.sample(x)).collect(), 1, scalar)
    }
    fn pdf<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, scalar) = uniforms(py, x, 1)?;
        floats(py, x.iter().map(|&v| self.inner.pdf(v)).collect(), 1, scalar)
    }
    fn cdf<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, scalar) = uniforms(py, x, 1)?;
        floats(py, x.iter().map(|&v| self.inner.cdf(v)).collect(), 1, scalar)
    }
    fn invert<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (x, scalar) = uniforms(py, x, 1)?;
        floats(py, x.iter().map(|&v| self.inner.invert(v)).collect(), 1, scalar)
    }
    fn __repr__(&self) -> String {
        format!("Analytic({:?})", self.inner)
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
        return Ok(Some(Box::new(d.borrow().inner.clone())));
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
