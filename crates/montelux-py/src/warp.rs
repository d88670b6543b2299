//! `montelux.warp`: the square-to-domain warps, vectorised over rows, each with its pdf
//! and inverse: `name(u)`, `name_pdf(x)`, `name_invert(x)`.

use glam::{DVec2, DVec3};
use pyo3::prelude::*;

use montelux::mc::warp as w;

use crate::arrays::{rows, to_array};
use crate::value_error;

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
    let out = py.detach(|| {
        let mut out = vec![0.0; n * out_cols];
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

/// Defines name(u) -> (n,3), name_pdf(w) -> (n,), name_invert(w) -> (n,2) for a direction warp.
macro_rules! direction_warp {
    ($name:ident, $pdf:ident, $inv:ident, $doc:literal) => {
        #[doc = $doc]
        #[pyfunction]
        fn $name<'py>(py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
            unit_square(py, u)?;
            map_rows(py, u, "u", 2, 3, |a, b| put3(b, w::$name(v2(a))))
        }
        #[pyfunction]
        fn $pdf<'py>(py: Python<'py>, d: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
            map_rows(py, d, "w", 3, 1, |a, b| b[0] = w::$pdf(v3(a)))
        }
        #[pyfunction]
        fn $inv<'py>(py: Python<'py>, d: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
            map_rows(py, d, "w", 3, 2, |a, b| put2(b, w::$inv(v3(a))))
        }
    };
}

direction_warp!(uniform_hemisphere, uniform_hemisphere_pdf, uniform_hemisphere_invert, "Uniform directions on the +z hemisphere, pdf 1/(2π).");
direction_warp!(cosine_hemisphere, cosine_hemisphere_pdf, cosine_hemisphere_invert, "Cosine-weighted hemisphere (Malley), pdf cos θ/π.");
direction_warp!(uniform_sphere, uniform_sphere_pdf, uniform_sphere_invert, "Uniform directions on the sphere, pdf 1/(4π).");

/// Concentric map of the square onto the unit disk (Shirley–Chiu), pdf 1/π.
#[pyfunction]
fn uniform_disk<'py>(py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    unit_square(py, u)?;
    map_rows(py, u, "u", 2, 2, |a, b| put2(b, w::uniform_disk(v2(a))))
}
#[pyfunction]
fn uniform_disk_pdf<'py>(py: Python<'py>, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    map_rows(py, p, "p", 2, 1, |a, b| b[0] = w::uniform_disk_pdf(v2(a)))
}
#[pyfunction]
fn uniform_disk_invert<'py>(py: Python<'py>, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    map_rows(py, p, "p", 2, 2, |a, b| put2(b, w::uniform_disk_invert(v2(a))))
}

/// Uniform barycentrics (b0, b1) on a triangle, pdf 2 in barycentric measure.
#[pyfunction]
fn uniform_triangle<'py>(py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    unit_square(py, u)?;
    map_rows(py, u, "u", 2, 2, |a, b| put2(b, w::uniform_triangle(v2(a))))
}
#[pyfunction]
fn uniform_triangle_pdf<'py>(py: Python<'py>, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    map_rows(py, p, "b", 2, 1, |a, b| b[0] = w::uniform_triangle_pdf(v2(a)))
}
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

/// Uniform directions in the cone of half-angle θmax about +z, pdf 1/(2π(1 − cos θmax)).
#[pyfunction]
fn uniform_cone<'py>(py: Python<'py>, u: &Bound<'py, PyAny>, cos_theta_max: f64) -> PyResult<Bound<'py, PyAny>> {
    check_cos_max(cos_theta_max)?;
    unit_square(py, u)?;
    map_rows(py, u, "u", 2, 3, |a, b| put3(b, w::uniform_cone(v2(a), cos_theta_max)))
}
#[pyfunction]
fn uniform_cone_pdf<'py>(py: Python<'py>, d: &Bound<'py, PyAny>, cos_theta_max: f64) -> PyResult<Bound<'py, PyAny>> {
    check_cos_max(cos_theta_max)?;
    map_rows(py, d, "w", 3, 1, |a, b| b[0] = w::uniform_cone_pdf(v3(a), cos_theta_max))
}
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

/// Power-cosine lobe about +z, pdf (n+1)/(2π) cosⁿθ.
#[pyfunction]
fn power_cosine<'py>(py: Python<'py>, u: &Bound<'py, PyAny>, exponent: f64) -> PyResult<Bound<'py, PyAny>> {
    check_exponent(exponent)?;
    unit_square(py, u)?;
    map_rows(py, u, "u", 2, 3, |a, b| put3(b, w::power_cosine(v2(a), exponent)))
}
#[pyfunction]
fn power_cosine_pdf<'py>(py: Python<'py>, d: &Bound<'py, PyAny>, exponent: f64) -> PyResult<Bound<'py, PyAny>> {
    check_exponent(exponent)?;
    map_rows(py, d, "w", 3, 1, |a, b| b[0] = w::power_cosine_pdf(v3(a), exponent))
}
#[pyfunction]
fn power_cosine_invert<'py>(py: Python<'py>, d: &Bound<'py, PyAny>, exponent: f64) -> PyResult<Bound<'py, PyAny>> {
    check_exponent(exponent)?;
    map_rows(py, d, "w", 3, 2, |a, b| put2(b, w::power_cosine_invert(v3(a), exponent)))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    macro_rules! add {
        ($($f:ident),*) => { $( m.add_function(wrap_pyfunction!($f, m)?)?; )* };
    }
    add!(
        uniform_hemisphere, uniform_hemisphere_pdf, uniform_hemisphere_invert,
        cosine_hemisphere, cosine_hemisphere_pdf, cosine_hemisphere_invert,
        uniform_sphere, uniform_sphere_pdf, uniform_sphere_invert,
        uniform_disk, uniform_disk_pdf, uniform_disk_invert,
        uniform_triangle, uniform_triangle_pdf, uniform_triangle_invert,
        uniform_cone, uniform_cone_pdf, uniform_cone_invert,
        power_cosine, power_cosine_pdf, power_cosine_invert
    );
    Ok(())
}
