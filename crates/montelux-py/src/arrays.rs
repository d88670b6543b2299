//! numpy ⇄ Rust conversions with shape checks that raise ValueError naming the argument.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::value_error;

/// A float64 array viewed as n rows of `cols` values: shape (n, cols), or (n,) when cols == 1.
pub fn rows<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>, cols: usize, name: &str) -> PyResult<(Vec<f64>, usize)> {
    let arr = crate::integrate::as_float64(py, obj).map_err(|e| value_error(format!("`{name}` must be a numeric array: {e}")))?;
    let shape: Vec<usize> = arr.shape().to_vec();
    let n = match shape.as_slice() {
        [n] if cols == 1 => *n,
        [n, c] if *c == cols => *n,
        _ => {
            return Err(value_error(format!("`{name}` must have shape (n, {cols}), got {shape:?}")));
        }
    };
    let v = arr.readonly().as_slice().map(<[f64]>::to_vec).map_err(|e| value_error(format!("`{name}`: {e}")))?;
    Ok((v, n))
}

/// A 1-D float64 array of any length.
pub fn vector<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj, "float64"))
        .map_err(|e| value_error(format!("`{name}` must be a numeric array: {e}")))?;
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    if ndim != 1 {
        return Err(value_error(format!("`{name}` must be one-dimensional, got {ndim} dimensions")));
    }
    let arr = np.call_method1("ascontiguousarray", (arr,))?;
    let arr = arr.cast::<PyArray1<f64>>().map_err(|e| value_error(format!("`{name}`: {e}")))?;
    Ok(arr.readonly().as_slice().map_err(|e| value_error(format!("`{name}`: {e}")))?.to_vec())
}

/// Rows of `cols` values as an (n, cols) array, or a 1-D array when cols == 1 and `squeeze`.
pub fn to_array<'py>(py: Python<'py>, data: Vec<f64>, cols: usize, squeeze: bool) -> PyResult<Bound<'py, PyAny>> {
    let n = data.len() / cols.max(1);
    if squeeze && cols == 1 {
        return Ok(PyArray1::from_vec(py, data).into_any());
    }
    let a = PyArray1::from_vec(py, data);
    Ok(a.reshape([n, cols])?.into_any())
}

/// A 2-D array (rows × cols) into a row-major Vec.
pub fn matrix<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>, name: &str) -> PyResult<(Vec<f64>, usize, usize)> {
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj, "float64"))
        .map_err(|e| value_error(format!("`{name}` must be a numeric array: {e}")))?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let (h, w) = match shape.as_slice() {
        [h, w] => (*h, *w),
        _ => return Err(value_error(format!("`{name}` must be two-dimensional, got shape {shape:?}"))),
    };
    let arr = np.call_method1("ascontiguousarray", (arr,))?;
    let arr = arr.cast::<PyArray2<f64>>().map_err(|e| value_error(format!("`{name}`: {e}")))?;
    let ro = arr.readonly();
    let _ = ro.shape();
    Ok((ro.as_slice().map_err(|e| value_error(format!("`{name}`: {e}")))?.to_vec(), h, w))
}
