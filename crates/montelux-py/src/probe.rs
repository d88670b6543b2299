//! The radiance probes behind `Scene.radiance` / `Scene.irradiance`, answered as an
//! `EstimateRGB`: the engine's `render::probe` estimators, run with the GIL released.

use glam::Vec3;
use numpy::PyArray1;
use pyo3::prelude::*;

use montelux::mc::estimate::fmt_sig;
use montelux::mc::EstimateN;
use montelux::render::{probe, Strategy, World};

use crate::args::{point_of, resolve_method, seed_of};
use crate::errors::value_error;
use crate::estimate::{interval, PyEstimate};

/// An RGB Monte Carlo estimate: mean, standard error and interval per channel.
///
/// A radiance or an irradiance, from one set of ``n`` samples. Not constructed directly:
/// ``Scene.radiance`` and ``Scene.irradiance`` return it. ``est[k]`` is channel k (0, 1, 2
/// or negative) as an ``Estimate``; ``len(est)`` is 3.
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> e = ml.Scene.cornell_box().irradiance([0, -0.99, 0], [0, 1, 0], n=256)
/// >>> e.mean.shape, e.n
/// ((3,), 256)
/// >>> red = e[0]
/// >>> bool(red.mean == e.mean[0])
/// True
/// >>> lo, hi = e.ci(0.99)
#[pyclass(name = "EstimateRGB", module = "montelux", frozen)]
pub struct PyEstimateRGB {
    inner: EstimateN<3>,
}

type Arrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

impl PyEstimateRGB {
    fn array<'py>(py: Python<'py>, v: [f64; 3]) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, v.to_vec())
    }
}

#[pymethods]
impl PyEstimateRGB {
    /// Samples behind the estimate.
    #[getter]
    fn n(&self) -> u64 {
        self.inner.count()
    }
    /// Samples behind the estimate (same as `n`).
    #[getter]
    fn count(&self) -> u64 {
        self.inner.count()
    }
    /// Mean R, G, B, shape (3,).
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Self::array(py, self.inner.mean())
    }
    /// Standard error of the mean per channel, s/√n, shape (3,).
    #[getter]
    fn std_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Self::array(py, self.inner.std_error())
    }
    /// Same as `std_error` (the name `Estimate` uses).
    #[getter]
    fn stderr<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Self::array(py, self.inner.std_error())
    }
    /// Unbiased sample variance per channel.
    #[getter]
    fn variance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Self::array(py, self.inner.variance())
    }
    /// std_error / |mean| per channel.
    #[getter]
    fn relative_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Self::array(py, std::array::from_fn(|k| self.inner.component(k).relative_error()))
    }

    /// Confidence interval for the mean of each channel.
    ///
    /// Parameters
    /// ----------
    /// level : float, default 0.95
    ///     Coverage probability, in (0, 1).
    /// kind : {"student", "normal"}, default "student"
    ///     ``"student"`` (or ``"t"``): Student-t on n − 1 degrees of freedom;
    ///     ``"normal"`` (or ``"z"``): the normal quantile.
    ///
    /// Returns
    /// -------
    /// tuple of numpy.ndarray
    ///     ``(lo, hi)``, each of shape (3,).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``level`` is not in (0, 1) or ``kind`` is unknown.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np
    /// >>> import montelux as ml
    /// >>> e = ml.Scene.cornell_box().irradiance([0, -0.99, 0], [0, 1, 0], n=256)
    /// >>> lo, hi = e.ci(0.95, kind="normal")
    /// >>> bool(np.all(lo <= e.mean) and np.all(e.mean <= hi))
    /// True
    #[pyo3(signature = (level=0.95, kind="student"))]
    fn ci<'py>(&self, py: Python<'py>, level: f64, kind: &str) -> PyResult<Arrays<'py>> {
        let mut ci = [(0.0, 0.0); 3];
        for (k, c) in ci.iter_mut().enumerate() {
            *c = interval(&self.inner.component(k), level, kind)?;
        }
        Ok((Self::array(py, ci.map(|c| c.0)), Self::array(py, ci.map(|c| c.1))))
    }

    /// Channel k (0, 1, 2 or −1 …) as an `Estimate`.
    fn __getitem__(&self, k: isize) -> PyResult<PyEstimate> {
        let i = if k < 0 { k + 3 } else { k };
        if !(0..3).contains(&i) {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!("EstimateRGB has channels 0, 1, 2; got index {k}")));
        }
        Ok(PyEstimate { inner: self.inner.component(i as usize) })
    }
    fn __len__(&self) -> usize {
        3
    }
    fn __repr__(&self) -> String {
        let m = self.inner.mean().map(|x| fmt_sig(x, 5));
        let s = self.inner.std_error().map(|x| fmt_sig(x, 2));
        format!("EstimateRGB(mean=[{}], stderr=[{}], n={})", m.join(", "), s.join(", "), self.inner.count())
    }
}

fn probe_n(n: i64) -> PyResult<u64> {
    if n < 1 {
        return Err(value_error(format!("`n` must be ≥ 1, got {n}")));
    }
    Ok(n as u64)
}

/// Scene.radiance: the radiance arriving at `point` from `direction`. `world` is the scene's
/// compiled World, asked for after the cheap checks of the arguments.
#[allow(clippy::too_many_arguments)]
pub(crate) fn radiance<'w>(
    py: Python<'_>,
    world: impl FnOnce() -> PyResult<&'w World>,
    point: &Bound<'_, PyAny>,
    direction: &Bound<'_, PyAny>,
    n: i64,
    integrator: Option<&str>,
    strategy: Option<&str>,
    max_depth: Option<i64>,
    seed: i128,
) -> PyResult<PyEstimateRGB> {
    let p = point_of(py, point, "point")?;
    let d = point_of(py, direction, "direction")?;
    if d == Vec3::ZERO {
        return Err(value_error("`direction` must be a non-zero vector"));
    }
    let n = probe_n(n)?;
    let seed = seed_of(seed)?;
    let world = world()?;
    let method = resolve_method(world, integrator, strategy, max_depth, None)?;
    let e = py.detach(|| probe::radiance(world, p, d, n, &method, seed)).map_err(|e| value_error(e.to_string()))?;
    Ok(PyEstimateRGB { inner: e })
}

/// Scene.irradiance: the irradiance at `point` on a surface facing `normal`.
pub(crate) fn irradiance<'w>(
    py: Python<'_>,
    world: impl FnOnce() -> PyResult<&'w World>,
    point: &Bound<'_, PyAny>,
    normal: &Bound<'_, PyAny>,
    n: i64,
    strategy: &str,
    seed: i128,
) -> PyResult<PyEstimateRGB> {
    let p = point_of(py, point, "point")?;
    let nrm = point_of(py, normal, "normal")?;
    if nrm == Vec3::ZERO {
        return Err(value_error("`normal` must be a non-zero vector"));
    }
    let n = probe_n(n)?;
    let seed = seed_of(seed)?;
    let strategy = Strategy::parse(strategy).map_err(|e| value_error(format!("`strategy`: {e}")))?;
    let world = world()?;
    let e = py.detach(|| probe::irradiance(world, p, nrm, n, strategy, seed)).map_err(|e| value_error(e.to_string()))?;
    Ok(PyEstimateRGB { inner: e })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEstimateRGB>()?;
    Ok(())
}
