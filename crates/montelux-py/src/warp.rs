//! `montelux.warp`: the square-to-domain warps, vectorised over rows, each with its pdf
//! and inverse: `name(u)`, `name_pdf(x)`, `name_invert(x)`.

use glam::{DVec2, DVec3};
use pyo3::prelude::*;

use montelux::mc::warp as w;

use crate::arrays::{rows, to_array};
use crate::errors::value_error;

/// Apply `f` to each row of `input` (shape (n, in_cols)), giving an (n, out_cols) array
/// ((n,) when out_cols == 1). The GIL is released while computing.
fn map_rows<'py>(
    py: Python<'py>,
    input: &Bound<'py, PyAny>,
    name: &str,
    in_cols: usize,
    out_cols: usize,
    f: impl Fn(&[f64], &mut [f64]) + Send + Sync,
) -> PyResult<Bound<'py, PyAny>> {
    let (x, n) = rows(py, input, in_cols, name)?;
    let mut out = crate::arrays::zeros_vec::<f64>(n.saturating_mul(out_cols), name)?;
    let out = py.detach(|| {
        x.chunks_exact(in_cols).zip(out.chunks_exact_mut(out_cols)).for_each(|(a, b)| f(a, b));
        out
    });
    to_array(py, out, out_cols, true)
}

fn unit_square(py: Python<'_>, u: &Bound<'_, PyAny>) -> PyResult<()> {
    let (v, _) = rows(py, u, 2, "u")?;
    match v.iter().position(|x| !(0.0..=1.0).contains(x)) {
        Some(i) => Err(value_error(format!("`u` must lie in [0, 1]², got {} at flat index {i}", v[i]))),
        None => Ok(()),
    }
}

fn v2(a: &[f64]) -> DVec2 {
    DVec2::new(a[0], a[1])
}
fn v3(a: &[f64]) -> DVec3 {
    DVec3::new(a[0], a[1], a[2])
}
fn put2(b: &mut [f64], v: DVec2) {
    b[0] = v.x;
    b[1] = v.y;
}
fn put3(b: &mut [f64], v: DVec3) {
    b[0] = v.x;
    b[1] = v.y;
    b[2] = v.z;
}

/// Defines name(u) -> (n,3), name_pdf(w) -> (n,), name_invert(w) -> (n,2) for a direction warp,
/// each with the doc comments written before its `fn name;`.
macro_rules! direction_warp {
    ($(#[doc = $doc:literal])* fn $name:ident; $(#[doc = $pdf_doc:literal])* fn $pdf:ident; $(#[doc = $inv_doc:literal])* fn $inv:ident;) => {
        $(#[doc = $doc])*
        #[pyfunction]
        fn $name<'py>(py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
            unit_square(py, u)?;
            map_rows(py, u, "u", 2, 3, |a, b| put3(b, w::$name(v2(a))))
        }
        $(#[doc = $pdf_doc])*
        #[pyfunction]
        fn $pdf<'py>(py: Python<'py>, d: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
            map_rows(py, d, "w", 3, 1, |a, b| b[0] = w::$pdf(v3(a)))
        }
        $(#[doc = $inv_doc])*
        #[pyfunction]
        fn $inv<'py>(py: Python<'py>, d: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
            map_rows(py, d, "w", 3, 2, |a, b| put2(b, w::$inv(v3(a))))
        }
    };
}

direction_warp! {
    /// Uniform directions on the upper (+z) hemisphere: z = u₀, φ = 2πu₁.
    ///
    /// Parameters
    /// ----------
    /// u : array_like
    ///     Uniforms in [0, 1]², shape (n, 2).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Unit directions, float64 of shape (n, 3).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``u`` does not have shape (n, 2) or has an entry outside [0, 1].
    ///
    /// See Also
    /// --------
    /// uniform_hemisphere_pdf : Their density, 1/(2π).
    /// uniform_hemisphere_invert : The inverse map.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np
    /// >>> import montelux as ml
    /// >>> w = ml.warp.uniform_hemisphere(ml.points(256, 2, seed=1))
    /// >>> w.shape, bool(np.all(w[:, 2] >= 0))
    /// ((256, 3), True)
    fn uniform_hemisphere;
    /// The density of ``uniform_hemisphere``'s directions.
    ///
    /// 1/(2π) for z ≥ 0, else 0 (solid angle measure).
    ///
    /// Parameters
    /// ----------
    /// d : array_like
    ///     Unit directions, shape (n, 3).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     float64 of shape (n,).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``d`` does not have shape (n, 3).
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.warp.uniform_hemisphere_pdf([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    /// array([0.15915494, 0.        ])
    fn uniform_hemisphere_pdf;
    /// The inverse of ``uniform_hemisphere``: the uniforms that map to the given directions.
    ///
    /// Parameters
    /// ----------
    /// d : array_like
    ///     Unit directions of the warp's support, shape (n, 3).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Uniforms in [0, 1]², float64 of shape (n, 2).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``d`` does not have shape (n, 3).
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np
    /// >>> import montelux as ml
    /// >>> u = ml.points(16, 2, seed=2)
    /// >>> bool(np.allclose(ml.warp.uniform_hemisphere_invert(ml.warp.uniform_hemisphere(u)), u))
    /// True
    fn uniform_hemisphere_invert;
}
direction_warp! {
    /// Cosine-weighted directions on the upper (+z) hemisphere, by Malley's method.
    ///
    /// A point of the concentric disk map, lifted vertically onto the hemisphere.
    ///
    /// Parameters
    /// ----------
    /// u : array_like
    ///     Uniforms in [0, 1]², shape (n, 2).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Unit directions, float64 of shape (n, 3).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``u`` does not have shape (n, 2) or has an entry outside [0, 1].
    ///
    /// See Also
    /// --------
    /// cosine_hemisphere_pdf : Their density, cos θ/π.
    /// cosine_hemisphere_invert : The inverse map.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np
    /// >>> import montelux as ml
    /// >>> w = ml.warp.cosine_hemisphere(ml.points(256, 2, seed=1))
    /// >>> w.shape, bool(np.all(w[:, 2] >= 0))
    /// ((256, 3), True)
    fn cosine_hemisphere;
    /// The density of ``cosine_hemisphere``'s directions.
    ///
    /// cos θ/π for z ≥ 0, else 0 (solid angle measure; θ the angle to +z).
    ///
    /// Parameters
    /// ----------
    /// d : array_like
    ///     Unit directions, shape (n, 3).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     float64 of shape (n,).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``d`` does not have shape (n, 3).
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.warp.cosine_hemisphere_pdf([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    /// array([0.31830989, 0.        ])
    fn cosine_hemisphere_pdf;
    /// The inverse of ``cosine_hemisphere``: the uniforms that map to the given directions.
    ///
    /// Parameters
    /// ----------
    /// d : array_like
    ///     Unit directions of the warp's support, shape (n, 3).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Uniforms in [0, 1]², float64 of shape (n, 2).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``d`` does not have shape (n, 3).
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np
    /// >>> import montelux as ml
    /// >>> u = ml.points(16, 2, seed=2)
    /// >>> bool(np.allclose(ml.warp.cosine_hemisphere_invert(ml.warp.cosine_hemisphere(u)), u))
    /// True
    fn cosine_hemisphere_invert;
}
direction_warp! {
    /// Uniform directions on the unit sphere: z = 1 − 2u₀, φ = 2πu₁.
    ///
    /// Parameters
    /// ----------
    /// u : array_like
    ///     Uniforms in [0, 1]², shape (n, 2).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Unit directions, float64 of shape (n, 3).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``u`` does not have shape (n, 2) or has an entry outside [0, 1].
    ///
    /// See Also
    /// --------
    /// uniform_sphere_pdf : Their density, 1/(4π).
    /// uniform_sphere_invert : The inverse map.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np
    /// >>> import montelux as ml
    /// >>> w = ml.warp.uniform_sphere(ml.points(256, 2, seed=1))
    /// >>> w.shape, bool(np.allclose(np.linalg.norm(w, axis=1), 1))
    /// ((256, 3), True)
    fn uniform_sphere;
    /// The density of ``uniform_sphere``'s directions.
    ///
    /// 1/(4π) everywhere (solid angle measure).
    ///
    /// Parameters
    /// ----------
    /// d : array_like
    ///     Unit directions, shape (n, 3).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     float64 of shape (n,).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``d`` does not have shape (n, 3).
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> ml.warp.uniform_sphere_pdf([[0.0, 0.0, -1.0]])
    /// array([0.07957747])
    fn uniform_sphere_pdf;
    /// The inverse of ``uniform_sphere``: the uniforms that map to the given directions.
    ///
    /// Parameters
    /// ----------
    /// d : array_like
    ///     Unit directions of the warp's support, shape (n, 3).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     Uniforms in [0, 1]², float64 of shape (n, 2).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If ``d`` does not have shape (n, 3).
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np
    /// >>> import montelux as ml
    /// >>> u = ml.points(16, 2, seed=2)
    /// >>> bool(np.allclose(ml.warp.uniform_sphere_invert(ml.warp.uniform_sphere(u)), u))
    /// True
    fn uniform_sphere_invert;
}

/// Uniform points on the unit disk, by the concentric map of the square.
///
/// Shirley and Chiu's map: area-preserving up to the factor π, with low distortion.
///
/// Parameters
/// ----------
/// u : array_like
///     Uniforms in [0, 1]², shape (n, 2).
///
/// Returns
/// -------
/// numpy.ndarray
///     Points of the closed unit disk, float64 of shape (n, 2).
///
/// Raises
/// ------
/// ValueError
///     If ``u`` does not have shape (n, 2) or has an entry outside [0, 1].
///
/// See Also
/// --------
/// uniform_disk_pdf : Their density, 1/π.
/// uniform_disk_invert : The inverse map.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> p = ml.warp.uniform_disk(ml.points(256, 2, seed=1))
/// >>> p.shape, bool(np.all(np.hypot(p[:, 0], p[:, 1]) <= 1))
/// ((256, 2), True)
#[pyfunction]
fn uniform_disk<'py>(py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    unit_square(py, u)?;
    map_rows(py, u, "u", 2, 2, |a, b| put2(b, w::uniform_disk(v2(a))))
}
/// The density of ``uniform_disk``'s points: 1/π inside the unit disk, else 0.
///
/// The disk is closed; the density is with respect to area.
///
/// Parameters
/// ----------
/// p : array_like
///     Points of the plane, shape (n, 2).
///
/// Returns
/// -------
/// numpy.ndarray
///     float64 of shape (n,).
///
/// Raises
/// ------
/// ValueError
///     If ``p`` does not have shape (n, 2).
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> ml.warp.uniform_disk_pdf([[0.0, 0.5], [1.0, 1.0]])
/// array([0.31830989, 0.        ])
#[pyfunction]
fn uniform_disk_pdf<'py>(py: Python<'py>, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    map_rows(py, p, "p", 2, 1, |a, b| b[0] = w::uniform_disk_pdf(v2(a)))
}
/// The inverse of ``uniform_disk``: the uniforms that map to the given points.
///
/// Parameters
/// ----------
/// p : array_like
///     Points of the unit disk, shape (n, 2).
///
/// Returns
/// -------
/// numpy.ndarray
///     Uniforms in [0, 1]², float64 of shape (n, 2).
///
/// Raises
/// ------
/// ValueError
///     If ``p`` does not have shape (n, 2).
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> u = ml.points(16, 2, seed=2)
/// >>> bool(np.allclose(ml.warp.uniform_disk_invert(ml.warp.uniform_disk(u)), u))
/// True
#[pyfunction]
fn uniform_disk_invert<'py>(py: Python<'py>, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    map_rows(py, p, "p", 2, 2, |a, b| put2(b, w::uniform_disk_invert(v2(a))))
}

/// Uniform barycentric coordinates (b₀, b₁) on a triangle, by Heitz's map (2019).
///
/// b₂ = 1 − b₀ − b₁; the low-distortion map folds the square along its diagonal. A point of
/// the triangle (a, b, c) is then b₀·a + b₁·b + b₂·c, uniform in its area.
///
/// Parameters
/// ----------
/// u : array_like
///     Uniforms in [0, 1]², shape (n, 2).
///
/// Returns
/// -------
/// numpy.ndarray
///     (b₀, b₁) with b₀, b₁ ≥ 0 and b₀ + b₁ ≤ 1, float64 of shape (n, 2).
///
/// Raises
/// ------
/// ValueError
///     If ``u`` does not have shape (n, 2) or has an entry outside [0, 1].
///
/// See Also
/// --------
/// uniform_triangle_pdf : Their density, 2.
/// uniform_triangle_invert : The inverse map.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> b = ml.warp.uniform_triangle(ml.points(256, 2, seed=1))
/// >>> b.shape, bool(np.all(b >= 0) and np.all(b.sum(axis=1) <= 1))
/// ((256, 2), True)
#[pyfunction]
fn uniform_triangle<'py>(py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    unit_square(py, u)?;
    map_rows(py, u, "u", 2, 2, |a, b| put2(b, w::uniform_triangle(v2(a))))
}
/// The density of ``uniform_triangle``'s barycentrics: 2 inside the triangle, else 0.
///
/// Inside: b₀, b₁ ≥ 0 and b₀ + b₁ ≤ 1; the density is with respect to area in
/// barycentric coordinates.
///
/// Parameters
/// ----------
/// p : array_like
///     Barycentrics (b₀, b₁), shape (n, 2).
///
/// Returns
/// -------
/// numpy.ndarray
///     float64 of shape (n,).
///
/// Raises
/// ------
/// ValueError
///     If ``p`` does not have shape (n, 2).
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> ml.warp.uniform_triangle_pdf([[0.25, 0.25], [0.75, 0.75]])
/// array([2., 0.])
#[pyfunction]
fn uniform_triangle_pdf<'py>(py: Python<'py>, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    map_rows(py, p, "b", 2, 1, |a, b| b[0] = w::uniform_triangle_pdf(v2(a)))
}
/// The inverse of ``uniform_triangle``: the uniforms that map to the given barycentrics.
///
/// Parameters
/// ----------
/// p : array_like
///     Barycentrics (b₀, b₁) of the triangle, shape (n, 2).
///
/// Returns
/// -------
/// numpy.ndarray
///     Uniforms in [0, 1]², float64 of shape (n, 2).
///
/// Raises
/// ------
/// ValueError
///     If ``p`` does not have shape (n, 2).
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> u = ml.points(16, 2, seed=2)
/// >>> bool(np.allclose(ml.warp.uniform_triangle_invert(ml.warp.uniform_triangle(u)), u))
/// True
#[pyfunction]
fn uniform_triangle_invert<'py>(py: Python<'py>, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    map_rows(py, p, "b", 2, 2, |a, b| put2(b, w::uniform_triangle_invert(v2(a))))
}

fn check_cos_max(c: f64) -> PyResult<()> {
    if (-1.0..1.0).contains(&c) {
        Ok(())
    } else {
        Err(value_error(format!("`cos_theta_max` must lie in [-1, 1), got {c}")))
    }
}

/// Uniform directions in the cone of half-angle θmax about +z (a spherical cap).
///
/// cos θ = 1 − u₀(1 − cos θmax), φ = 2πu₁.
///
/// Parameters
/// ----------
/// u : array_like
///     Uniforms in [0, 1]², shape (n, 2).
/// cos_theta_max : float
///     cos θmax of the cone's half-angle θmax, in [−1, 1).
///
/// Returns
/// -------
/// numpy.ndarray
///     Unit directions, float64 of shape (n, 3).
///
/// Raises
/// ------
/// ValueError
///     If ``u`` does not have shape (n, 2) or has an entry outside [0, 1], or
///     ``cos_theta_max`` is outside [−1, 1).
///
/// See Also
/// --------
/// uniform_cone_pdf : Their density, 1/(2π(1 − cos θmax)).
/// uniform_cone_invert : The inverse map.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> w = ml.warp.uniform_cone(ml.points(256, 2, seed=1), 0.5)
/// >>> w.shape, bool(np.all(w[:, 2] >= 0.5 - 1e-12))
/// ((256, 3), True)
#[pyfunction]
fn uniform_cone<'py>(py: Python<'py>, u: &Bound<'py, PyAny>, cos_theta_max: f64) -> PyResult<Bound<'py, PyAny>> {
    check_cos_max(cos_theta_max)?;
    unit_square(py, u)?;
    map_rows(py, u, "u", 2, 3, |a, b| put3(b, w::uniform_cone(v2(a), cos_theta_max)))
}
/// The density of ``uniform_cone``'s directions.
///
/// 1/(2π(1 − cos θmax)) inside the cone, else 0 (solid angle measure).
///
/// Parameters
/// ----------
/// d : array_like
///     Unit directions, shape (n, 3).
/// cos_theta_max : float
///     cos θmax of the cone's half-angle θmax, in [−1, 1).
///
/// Returns
/// -------
/// numpy.ndarray
///     float64 of shape (n,).
///
/// Raises
/// ------
/// ValueError
///     If ``d`` does not have shape (n, 3) or ``cos_theta_max`` is outside [−1, 1).
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> ml.warp.uniform_cone_pdf([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]], 0.5)
/// array([0.31830989, 0.        ])
#[pyfunction]
fn uniform_cone_pdf<'py>(py: Python<'py>, d: &Bound<'py, PyAny>, cos_theta_max: f64) -> PyResult<Bound<'py, PyAny>> {
    check_cos_max(cos_theta_max)?;
    map_rows(py, d, "w", 3, 1, |a, b| b[0] = w::uniform_cone_pdf(v3(a), cos_theta_max))
}
/// The inverse of ``uniform_cone``: the uniforms that map to the given directions.
///
/// Parameters
/// ----------
/// d : array_like
///     Unit directions of the warp's support, shape (n, 3).
/// cos_theta_max : float
///     cos θmax of the cone's half-angle θmax, in [−1, 1).
///
/// Returns
/// -------
/// numpy.ndarray
///     Uniforms in [0, 1]², float64 of shape (n, 2).
///
/// Raises
/// ------
/// ValueError
///     If ``d`` does not have shape (n, 3) or ``cos_theta_max`` is outside [−1, 1).
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> u = ml.points(16, 2, seed=2)
/// >>> bool(np.allclose(ml.warp.uniform_cone_invert(ml.warp.uniform_cone(u, 0.5), 0.5), u))
/// True
#[pyfunction]
fn uniform_cone_invert<'py>(py: Python<'py>, d: &Bound<'py, PyAny>, cos_theta_max: f64) -> PyResult<Bound<'py, PyAny>> {
    check_cos_max(cos_theta_max)?;
    map_rows(py, d, "w", 3, 2, |a, b| put2(b, w::uniform_cone_invert(v3(a), cos_theta_max)))
}

fn check_exponent(n: f64) -> PyResult<()> {
    if n >= 0.0 && n.is_finite() {
        Ok(())
    } else {
        Err(value_error(format!("`exponent` must be finite and ≥ 0, got {n}")))
    }
}

/// Directions from the lobe ∝ cosⁿθ about +z (the upper hemisphere).
///
/// cos θ = u₀^(1/(n+1)), φ = 2πu₁.
///
/// Parameters
/// ----------
/// u : array_like
///     Uniforms in [0, 1]², shape (n, 2).
/// exponent : float
///     The lobe's exponent n, finite and ≥ 0 (0: uniform on the hemisphere, 1: cosine).
///
/// Returns
/// -------
/// numpy.ndarray
///     Unit directions, float64 of shape (n, 3).
///
/// Raises
/// ------
/// ValueError
///     If ``u`` does not have shape (n, 2) or has an entry outside [0, 1], or
///     ``exponent`` is negative or not finite.
///
/// See Also
/// --------
/// power_cosine_pdf : Their density, (n+1)/(2π)·cosⁿθ.
/// power_cosine_invert : The inverse map.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> w = ml.warp.power_cosine(ml.points(256, 2, seed=1), 8.0)
/// >>> w.shape, bool(np.all(w[:, 2] >= 0))
/// ((256, 3), True)
#[pyfunction]
fn power_cosine<'py>(py: Python<'py>, u: &Bound<'py, PyAny>, exponent: f64) -> PyResult<Bound<'py, PyAny>> {
    check_exponent(exponent)?;
    unit_square(py, u)?;
    map_rows(py, u, "u", 2, 3, |a, b| put3(b, w::power_cosine(v2(a), exponent)))
}
/// The density of ``power_cosine``'s directions.
///
/// (n + 1)/(2π)·cosⁿθ for z ≥ 0, else 0 (solid angle measure).
///
/// Parameters
/// ----------
/// d : array_like
///     Unit directions, shape (n, 3).
/// exponent : float
///     The lobe's exponent n, finite and ≥ 0 (0: uniform on the hemisphere, 1: cosine).
///
/// Returns
/// -------
/// numpy.ndarray
///     float64 of shape (n,).
///
/// Raises
/// ------
/// ValueError
///     If ``d`` does not have shape (n, 3) or ``exponent`` is negative or not finite.
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> ml.warp.power_cosine_pdf([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]], 1.0)
/// array([0.31830989, 0.        ])
#[pyfunction]
fn power_cosine_pdf<'py>(py: Python<'py>, d: &Bound<'py, PyAny>, exponent: f64) -> PyResult<Bound<'py, PyAny>> {
    check_exponent(exponent)?;
    map_rows(py, d, "w", 3, 1, |a, b| b[0] = w::power_cosine_pdf(v3(a), exponent))
}
/// The inverse of ``power_cosine``: the uniforms that map to the given directions.
///
/// Parameters
/// ----------
/// d : array_like
///     Unit directions of the warp's support, shape (n, 3).
/// exponent : float
///     The lobe's exponent n, finite and ≥ 0 (0: uniform on the hemisphere, 1: cosine).
///
/// Returns
/// -------
/// numpy.ndarray
///     Uniforms in [0, 1]², float64 of shape (n, 2).
///
/// Raises
/// ------
/// ValueError
///     If ``d`` does not have shape (n, 3) or ``exponent`` is negative or not finite.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> u = ml.points(16, 2, seed=2)
/// >>> bool(np.allclose(ml.warp.power_cosine_invert(ml.warp.power_cosine(u, 8.0), 8.0), u))
/// True
#[pyfunction]
fn power_cosine_invert<'py>(py: Python<'py>, d: &Bound<'py, PyAny>, exponent: f64) -> PyResult<Bound<'py, PyAny>> {
    check_exponent(exponent)?;
    map_rows(py, d, "w", 3, 2, |a, b| put2(b, w::power_cosine_invert(v3(a), exponent)))
}

/// The docstring of `montelux.warp`.
const MODULE_DOC: &str = "\
Warps of the unit square onto disks, triangles, hemispheres, spheres and cones.

Each warp ``name(u)`` maps uniforms ``u`` of shape (n, 2) in [0, 1]² to points of its
domain, one per row, and comes with ``name_pdf(x)``, the density of those points (0
outside the support), and ``name_invert(x)``, the uniforms that map to ``x``. Every map is
a bijection from the square (up to a null set) onto its support, so pdf = 1/|Jacobian|.
Directions are unit vectors (n, 3) with z up; θ is the angle to +z. The pdfs of
directions are with respect to solid angle, those of the disk and the triangle with
respect to area. All are vectorised over rows and run in Rust without the GIL.

uniform_disk(u)                  concentric map (Shirley–Chiu), pdf 1/π (area)
uniform_triangle(u)              barycentrics (Heitz 2019), pdf 2 (area)
uniform_hemisphere(u)            pdf 1/(2π)
cosine_hemisphere(u)             Malley's method, pdf cos θ/π
uniform_sphere(u)                pdf 1/(4π)
uniform_cone(u, cos_theta_max)   pdf 1/(2π(1 − cos θmax))
power_cosine(u, exponent)        pdf (n + 1)/(2π)·cosⁿθ

Examples
--------
>>> import numpy as np
>>> import montelux as ml
>>> u = ml.points(1024, 2, seed=0)
>>> w = ml.warp.cosine_hemisphere(u)
>>> pdf = ml.warp.cosine_hemisphere_pdf(w)
>>> bool(np.allclose(pdf, w[:, 2] / np.pi))
True
>>> bool(np.allclose(ml.warp.cosine_hemisphere_invert(w), u))
True
";

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.setattr("__doc__", MODULE_DOC)?;
    macro_rules! add {
        ($($f:ident),*) => { $( m.add_function(wrap_pyfunction!($f, m)?)?; )* };
    }
    add!(
        uniform_hemisphere,
        uniform_hemisphere_pdf,
        uniform_hemisphere_invert,
        cosine_hemisphere,
        cosine_hemisphere_pdf,
        cosine_hemisphere_invert,
        uniform_sphere,
        uniform_sphere_pdf,
        uniform_sphere_invert,
        uniform_disk,
        uniform_disk_pdf,
        uniform_disk_invert,
        uniform_triangle,
        uniform_triangle_pdf,
        uniform_triangle_invert,
        uniform_cone,
        uniform_cone_pdf,
        uniform_cone_invert,
        power_cosine,
        power_cosine_pdf,
        power_cosine_invert
    );
    Ok(())
}
