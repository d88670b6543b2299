//! numpy ⇄ Rust conversions with shape checks that raise ValueError naming the argument:
//! arrays (`as_float64`, rows, vectors, matrices) and integration domains (`parse_domain`).
//! Allocations sized by the caller fail as `MemoryError`, never as a Rust panic or abort:
//! new arrays come from `numpy.empty` (which raises it), copies from `try_reserve`.

use numpy::{Element, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use montelux::mc::integrand::check_domain;

use crate::errors::{to_py_err, value_error};

/// `obj` as a C-contiguous float64 numpy array (no copy when it already is one).
pub fn as_float64<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        if a.is_c_contiguous() {
            return Ok(a.clone());
        }
    }
    let np = py.import("numpy")?;
    // complex values would lose their imaginary part to the float64 cast (numpy only warns)
    if let Ok(kind) = obj.getattr("dtype").and_then(|d| d.getattr("kind")).and_then(|k| k.extract::<String>()) {
        if kind == "c" {
            return Err(value_error("it holds complex values (integrate the real and imaginary parts separately: np.real, np.imag)"));
        }
    }
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    let arr = np.call_method("ascontiguousarray", (obj,), Some(&kwargs))?;
    Ok(arr.cast_into::<PyArrayDyn<f64>>()?)
}

/// `domain` as a list of (a, b) pairs, validated.
pub fn parse_domain(domain: &Bound<'_, PyAny>) -> PyResult<Vec<(f64, f64)>> {
    let d: Vec<(f64, f64)> = domain.extract().map_err(|_| value_error("`domain` must be a sequence of (a, b) pairs, e.g. [(0, 1), (0, 1)]"))?;
    check_domain(&d).map_err(|e| to_py_err(e, None))?;
    Ok(d)
}

/// A float64 array viewed as n rows of `cols` values: shape (n, cols), or (n,) when cols == 1.
pub fn rows<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>, cols: usize, name: &str) -> PyResult<(Vec<f64>, usize)> {
    let arr = as_float64(py, obj).map_err(|e| value_error(format!("`{name}` must be a numeric array: {e}")))?;
    let shape: Vec<usize> = arr.shape().to_vec();
    let n = match shape.as_slice() {
        [n] if cols == 1 => *n,
        [n, c] if *c == cols => *n,
        _ => {
            return Err(value_error(format!("`{name}` must have shape (n, {cols}), got {shape:?}")));
        }
    };
    let ro = arr.readonly();
    let v = copy_of(ro.as_slice().map_err(|e| value_error(format!("`{name}`: {e}")))?, name)?;
    Ok((v, n))
}

/// A 1-D float64 array of any length.
pub fn vector<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj, "float64")).map_err(|e| value_error(format!("`{name}` must be a numeric array: {e}")))?;
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    if ndim != 1 {
        return Err(value_error(format!("`{name}` must be one-dimensional, got {ndim} dimensions")));
    }
    // C-contiguous and aligned (an array unpickled from an out-of-band buffer, as Dask
    // sends them, or made by frombuffer at an odd offset, may be misaligned)
    let arr = np.call_method1("require", (arr, py.None(), "CA"))?;
    let arr = arr.cast::<PyArray1<f64>>().map_err(|e| value_error(format!("`{name}`: {e}")))?;
    let ro = arr.readonly();
    copy_of(ro.as_slice().map_err(|e| value_error(format!("`{name}`: {e}")))?, name)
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
    let arr = np.call_method1("asarray", (obj, "float64")).map_err(|e| value_error(format!("`{name}` must be a numeric array: {e}")))?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let (h, w) = match shape.as_slice() {
        [h, w] => (*h, *w),
        _ => return Err(value_error(format!("`{name}` must be two-dimensional, got shape {shape:?}"))),
    };
    let arr = np.call_method1("require", (arr, py.None(), "CA"))?;
    let arr = arr.cast::<PyArray2<f64>>().map_err(|e| value_error(format!("`{name}`: {e}")))?;
    let ro = arr.readonly();
    let _ = ro.shape();
    Ok((copy_of(ro.as_slice().map_err(|e| value_error(format!("`{name}`: {e}")))?, name)?, h, w))
}

/// A new, uninitialised array of `shape` from `numpy.empty`: a size numpy cannot allocate
/// raises `MemoryError` (rust-numpy's own constructor would panic on the null pointer).
pub fn empty<'py, T: Element>(py: Python<'py>, shape: &[usize]) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let np = py.import("numpy")?;
    let dtype = numpy::dtype::<T>(py);
    let a = np.getattr("empty")?.call1((shape.to_vec(), dtype.into_any()))?;
    Ok(a.cast_into::<PyArrayDyn<T>>()?)
}

/// A (rows, cols) array from `numpy.empty`.
pub fn empty2<'py, T: Element>(py: Python<'py>, rows: usize, cols: usize) -> PyResult<Bound<'py, PyArray2<T>>> {
    Ok(empty::<T>(py, &[rows, cols])?.cast_into::<PyArray2<T>>()?)
}

/// `len` zeros, or `MemoryError`.
pub fn zeros_vec<T: Clone + Default>(len: usize, what: &str) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| memory_error(len, std::mem::size_of::<T>(), what))?;
    v.resize(len, T::default());
    Ok(v)
}

/// A copy of `data`, or `MemoryError`.
pub fn copy_of<T: Clone>(data: &[T], what: &str) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(data.len()).map_err(|_| memory_error(data.len(), std::mem::size_of::<T>(), what))?;
    v.extend_from_slice(data);
    Ok(v)
}

fn memory_error(len: usize, size: usize, what: &str) -> PyErr {
    let gib = len as f64 * size as f64 / (1u64 << 30) as f64;
    PyMemoryError::new_err(format!("cannot allocate {gib:.2} GiB for `{what}` ({len} values)"))
}
