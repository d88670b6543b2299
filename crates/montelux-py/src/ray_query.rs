//! Vectorised ray queries behind `Scene.intersect` and `Scene.occluded`.
//!
//! Rays are read straight from the caller's (n, 3) rows, float32 or float64 (no list of
//! rays is built: at 1M rays that list and every unused output column cost more in page
//! faults than tracing the rays does). A bad
//! row is an error naming it and no partial result (the rows are traced and checked in
//! one pass; on a bad one the outputs are dropped and the rows searched for it). Outputs are only the columns asked
//! for, in the inputs' precision (float32 rows give float32 columns and int32 ids, float64
//! rows float64 and int64); a query that needs no shading data (position, shading normal,
//! uv) uses the engine's lean `Accel::nearest`. Rays are traced two at a time
//! (`Accel::nearest_each` / `intersect_each`: interleaved traversals, the row reading and
//! column writing compiled into the same loop), and the work is split in halves across
//! the cores down to `CHUNK` rays.

use std::ops::Range;

use glam::Vec3;
use numpy::{Element, PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use montelux::geometry::{Accel, Batch, Hit, Nearest, Ray};

use crate::errors::value_error;

/// Rays per piece of work.
const CHUNK: usize = 4096;

/// The output columns of `intersect`, in the order they are documented.
pub(crate) const FIELDS: [&str; 8] = ["t", "position", "normal", "shading_normal", "uv", "bary", "shape", "prim"];
/// What `intersect` returns when no `fields` are given.
const DEFAULT_FIELDS: [&str; 7] = ["t", "position", "normal", "shading_normal", "uv", "shape", "prim"];
/// Values per row of each column of FIELDS.
const WIDTH: [usize; 8] = [1, 3, 3, 3, 2, 2, 1, 1];
/// Columns that need the full hit record (the others come from `Accel::nearest`).
const NEEDS_SURFACE: [bool; 8] = [false, true, false, true, true, false, false, false];

/// A float precision of the rows: f32 or f64, with the matching id type.
pub(crate) trait Real: Element + Copy + Send + Sync + 'static {
    type Id: Element + Copy + Send + Sync + 'static;
    const MISS_ID: Self::Id;
    fn of(x: f32) -> Self;
    fn id(x: u32) -> Self::Id;
    fn to_f32(self) -> f32;
    fn to_f64(self) -> f64;
    fn infinity() -> Self;
    fn nan() -> Self;
}

impl Real for f32 {
    type Id = i32;
    const MISS_ID: i32 = -1;
    fn of(x: f32) -> f32 {
        x
    }
    fn id(x: u32) -> i32 {
        x as i32
    }
    fn to_f32(self) -> f32 {
        self
    }
    fn to_f64(self) -> f64 {
        self as f64
    }
    fn infinity() -> f32 {
        f32::INFINITY
    }
    fn nan() -> f32 {
        f32::NAN
    }
}

impl Real for f64 {
    type Id = i64;
    const MISS_ID: i64 = -1;
    fn of(x: f32) -> f64 {
        x as f64
    }
    fn id(x: u32) -> i64 {
        x as i64
    }
    fn to_f32(self) -> f32 {
        self as f32
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn infinity() -> f64 {
        f64::INFINITY
    }
    fn nan() -> f64 {
        f64::NAN
    }
}

/// Rays as the caller's rows: origins and directions (3 values per ray), t_max per ray or
/// one for all.
pub(crate) struct Rays<'a, T> {
    o: &'a [T],
    d: &'a [T],
    t: Option<&'a [T]>,
    t_all: f64,
}

impl<T: Real> Rays<'_, T> {
    fn len(&self) -> usize {
        self.o.len() / 3
    }

    #[inline(always)]
    fn get(&self, i: usize) -> Ray {
        let v = |a: &[T]| Vec3::new(a[3 * i].to_f32(), a[3 * i + 1].to_f32(), a[3 * i + 2].to_f32());
        let t = self.t.map_or(self.t_all, |t| t[i].to_f64());
        Ray::with_t_max(v(self.o), v(self.d), t as f32)
    }

    /// What is wrong with row i, if anything.
    fn problem(&self, i: usize) -> Option<String> {
        let (o, d) = (&self.o[3 * i..3 * i + 3], &self.d[3 * i..3 * i + 3]);
        if o.iter().chain(d).any(|x| !x.to_f64().is_finite()) {
            return Some(format!("ray {i} has a non-finite origin or direction"));
        }
        if d.iter().all(|x| x.to_f64() == 0.0) {
            return Some(format!("`directions`: ray {i} has a zero direction"));
        }
        let t = self.t.map_or(self.t_all, |t| t[i].to_f64());
        if t.is_nan() || t <= 0.0 {
            return Some(format!("`t_max` must be positive, got {t} for ray {i}"));
        }
        (!self.get(i).is_valid()).then(|| format!("ray {i} is out of single-precision range"))
    }

    /// The error of the first bad row (there is one: a query met an invalid ray).
    fn first_problem(&self) -> String {
        (0..self.len()).find_map(|i| self.problem(i)).unwrap_or_else(|| "a ray is invalid".to_string())
    }
}

/// `obj` as a C-contiguous array of T with shape (n, cols) (or (n,) when cols is 1),
/// without a copy when it already is one.
fn rows_of<'py, T: Real>(py: Python<'py>, obj: &Bound<'py, PyAny>, cols: usize, name: &str) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let arr = match obj.cast::<PyArrayDyn<T>>() {
        Ok(a) if a.is_c_contiguous() => a.clone(),
        _ => {
            let np = py.import("numpy")?;
            let kwargs = PyDict::new(py);
            kwargs.set_item("dtype", T::get_dtype(py))?;
            np.call_method("ascontiguousarray", (obj,), Some(&kwargs))
                .and_then(|a| Ok(a.cast_into::<PyArrayDyn<T>>()?))
                .map_err(|e| value_error(format!("`{name}` must be a numeric array: {e}")))?
        }
    };
    match arr.shape() {
        [_] if cols == 1 => Ok(arr),
        [_, c] if *c == cols => Ok(arr),
        shape => Err(value_error(format!("`{name}` must have shape (n, {cols}), got {shape:?}"))),
    }
}

/// Whether origins and directions are both float32 arrays (then the query runs in f32).
pub(crate) fn is_float32(origins: &Bound<'_, PyAny>, directions: &Bound<'_, PyAny>) -> bool {
    origins.cast::<PyArrayDyn<f32>>().is_ok() && directions.cast::<PyArrayDyn<f32>>().is_ok()
}

/// The caller's arrays, converted where needed and their shapes checked.
struct RowArrays<'py, T: Real> {
    o: Bound<'py, PyArrayDyn<T>>,
    d: Bound<'py, PyArrayDyn<T>>,
    t: Option<Bound<'py, PyArrayDyn<T>>>,
    t_all: f64,
}

impl<'py, T: Real> RowArrays<'py, T> {
    fn new(py: Python<'py>, origins: &Bound<'py, PyAny>, directions: &Bound<'py, PyAny>, t_max: Option<&Bound<'py, PyAny>>) -> PyResult<Self> {
        let o = rows_of::<T>(py, origins, 3, "origins")?;
        let d = rows_of::<T>(py, directions, 3, "directions")?;
        let (n, m) = (o.shape()[0], d.shape()[0]);
        if n != m {
            return Err(value_error(format!("`origins` has {n} rows but `directions` has {m}")));
        }
        let t_all = t_max.and_then(|v| v.extract::<f64>().ok());
        let t = match (t_max, t_all) {
            (Some(v), None) => {
                let t = rows_of::<T>(py, v, 1, "t_max")?;
                if t.shape()[0] != n {
                    return Err(value_error(format!("`t_max` has {} values for {n} rays", t.shape()[0])));
                }
                Some(t)
            }
            _ => None,
        };
        Ok(RowArrays { o, d, t, t_all: t_all.unwrap_or(f64::INFINITY) })
    }

    fn len(&self) -> usize {
        self.o.shape()[0]
    }

    /// The rays handed to `run` (without the GIL), which traces them and says whether all
    /// were valid; if not, the error names the first bad row (and the outputs are dropped).
    fn with(&self, py: Python<'py>, run: impl FnOnce(&Rays<'_, T>) -> bool + Send) -> PyResult<()> {
        let (o_ro, d_ro) = (self.o.readonly(), self.d.readonly());
        let t_ro = self.t.as_ref().map(|t| t.readonly());
        let slice = |e: numpy::AsSliceError| value_error(format!("rays: {e}"));
        let rays = Rays {
            o: o_ro.as_slice().map_err(slice)?,
            d: d_ro.as_slice().map_err(slice)?,
            t: match &t_ro {
                Some(t) => Some(t.as_slice().map_err(slice)?),
                None => None,
            },
            t_all: self.t_all,
        };
        py.detach(|| if run(&rays) { Ok(()) } else { Err(rays.first_problem()) }).map_err(value_error)
    }
}

/// The requested columns (indices into FIELDS, in the caller's order), or an error naming
/// the unknown one.
pub(crate) fn parse_fields(fields: Option<Vec<String>>) -> PyResult<Vec<usize>> {
    let names: Vec<String> = match fields {
        None => DEFAULT_FIELDS.iter().map(|s| s.to_string()).collect(),
        Some(f) => f,
    };
    let mut out = Vec::with_capacity(names.len());
    for name in &names {
        match FIELDS.iter().position(|f| f == name) {
            Some(k) if !out.contains(&k) => out.push(k),
            Some(_) => {}
            None => return Err(value_error(format!("`fields`: unknown field {name:?}; the fields are {}", FIELDS.join(", ")))),
        }
    }
    Ok(out)
}

/// Output columns, row i for ray i (misses: t = ∞, NaN vectors, ids −1); None where not
/// asked for.
struct Columns<'a, T: Real> {
    floats: [Option<&'a mut [T]>; 6],
    ids: [Option<&'a mut [T::Id]>; 2],
    surface: bool,
}

impl<'a, T: Real> Columns<'a, T> {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let mut a: [Option<&'a mut [T]>; 6] = Default::default();
        let mut b: [Option<&'a mut [T]>; 6] = Default::default();
        for (k, col) in self.floats.into_iter().enumerate() {
            if let Some(c) = col {
                let (x, y) = c.split_at_mut(WIDTH[k] * mid);
                (a[k], b[k]) = (Some(x), Some(y));
            }
        }
        let mut ia: [Option<&'a mut [T::Id]>; 2] = Default::default();
        let mut ib: [Option<&'a mut [T::Id]>; 2] = Default::default();
        for (k, col) in self.ids.into_iter().enumerate() {
            if let Some(c) = col {
                let (x, y) = c.split_at_mut(mid);
                (ia[k], ib[k]) = (Some(x), Some(y));
            }
        }
        (Columns { floats: a, ids: ia, surface: self.surface }, Columns { floats: b, ids: ib, surface: self.surface })
    }

    /// Trace rays `range` into the rows; false if any ray was invalid. On one thread the
    /// calling thread does it all (no hop into the pool).
    fn fill(self, accel: &Accel, rays: &Rays<'_, T>, range: Range<usize>) -> bool {
        if range.len() > CHUNK && rayon::current_num_threads() > 1 {
            let mid = range.len() / 2;
            let (a, b) = self.split_at(mid);
            let m = range.start + mid;
            let (x, y) = rayon::join(|| a.fill(accel, rays, range.start..m), || b.fill(accel, rays, m..range.end));
            return x && y;
        }
        let mut query = Query { rays, start: range.start, cols: self };
        if query.cols.surface {
            accel.intersect_each(range.len(), &mut query)
        } else {
            accel.nearest_each(range.len(), &mut query)
        }
    }

    /// Write one column's row (w values).
    #[inline(always)]
    fn put_floats(&mut self, k: usize, row: usize, v: &[f32]) {
        if let Some(c) = &mut self.floats[k] {
            let w = WIDTH[k];
            c[w * row..w * row + w].iter_mut().zip(v).for_each(|(o, &x)| *o = T::of(x));
        }
    }

    /// Write row `row` from a full hit record (or a miss).
    #[inline(always)]
    fn put_hit(&mut self, row: usize, hit: Option<&Hit>) {
        if let Some(h) = hit {
            self.put_floats(1, row, &h.p.to_array());
            self.put_floats(3, row, &h.n_shading.to_array());
            self.put_floats(4, row, &h.uv.to_array());
        }
        self.put(row, hit.map(|h| h.nearest()));
    }

    /// Write row `row`'s lean columns, and on a miss all of them.
    #[inline(always)]
    fn put(&mut self, row: usize, found: Option<Nearest>) {
        match found {
            Some(h) => {
                self.put_floats(0, row, &[h.t]);
                self.put_floats(2, row, &h.n_geo.to_array());
                self.put_floats(5, row, &h.bary.to_array());
                for (col, id) in self.ids.iter_mut().zip([h.shape, h.prim]) {
                    if let Some(c) = col {
                        c[row] = T::id(id);
                    }
                }
            }
            None => {
                if let Some(c) = &mut self.floats[0] {
                    c[row] = T::infinity();
                }
                for k in 1..6 {
                    if let Some(c) = &mut self.floats[k] {
                        c[WIDTH[k] * row..WIDTH[k] * (row + 1)].fill(T::nan());
                    }
                }
                for c in self.ids.iter_mut().flatten() {
                    c[row] = T::MISS_ID;
                }
            }
        }
    }
}

/// A piece of an intersect query: rays from `start` on, their rows written from 0 in
/// `cols`. Its methods are compiled into the engine's loop (`Accel::nearest_each`).
struct Query<'r, 'c, T: Real> {
    rays: &'r Rays<'r, T>,
    start: usize,
    cols: Columns<'c, T>,
}

impl<T: Real> Batch<Nearest> for Query<'_, '_, T> {
    #[inline(always)]
    fn ray(&mut self, i: usize) -> Ray {
        self.rays.get(self.start + i)
    }
    #[inline(always)]
    fn found(&mut self, i: usize, result: Option<Nearest>) {
        self.cols.put(i, result)
    }
}

impl<T: Real> Batch<Hit> for Query<'_, '_, T> {
    #[inline(always)]
    fn ray(&mut self, i: usize) -> Ray {
        self.rays.get(self.start + i)
    }
    #[inline(always)]
    fn found(&mut self, i: usize, result: Option<Hit>) {
        self.cols.put_hit(i, result.as_ref())
    }
}

/// A piece of an occluded query: rays from `start` on, row i's answer in `out[i]`.
struct Blocked<'r, 'o, T: Real> {
    rays: &'r Rays<'r, T>,
    start: usize,
    out: &'o mut [bool],
}

impl<T: Real> Batch<()> for Blocked<'_, '_, T> {
    #[inline(always)]
    fn ray(&mut self, i: usize) -> Ray {
        self.rays.get(self.start + i)
    }
    #[inline(always)]
    fn found(&mut self, i: usize, result: Option<()>) {
        self.out[i] = result.is_some();
    }
}

/// `Scene.intersect`: a dict of the requested columns (indices into FIELDS).
pub(crate) fn intersect<'py, T: Real>(
    py: Python<'py>,
    accel: &Accel,
    origins: &Bound<'py, PyAny>,
    directions: &Bound<'py, PyAny>,
    t_max: Option<&Bound<'py, PyAny>>,
    fields: &[usize],
) -> PyResult<Bound<'py, PyDict>> {
    let rows = RowArrays::<T>::new(py, origins, directions, t_max)?;
    let n = rows.len();
    // numpy allocates the columns asked for, uninitialised: `fill` writes every row of
    // each (hit or miss), and on an error they are dropped unread.
    let dims = |w: usize| if w == 1 { vec![n] } else { vec![n, w] };
    // numpy.empty: a size it cannot allocate raises MemoryError
    let floats: Vec<Option<Bound<'py, PyArrayDyn<T>>>> =
        (0..6).map(|k| fields.contains(&k).then(|| crate::arrays::empty::<T>(py, &dims(WIDTH[k]))).transpose()).collect::<PyResult<_>>()?;
    let ids: Vec<Option<Bound<'py, PyArrayDyn<T::Id>>>> =
        (6..8).map(|k| fields.contains(&k).then(|| crate::arrays::empty::<T::Id>(py, &dims(1))).transpose()).collect::<PyResult<_>>()?;
    {
        let mut float_rw: Vec<_> = floats.iter().map(|a| a.as_ref().map(|a| a.readwrite())).collect();
        let mut id_rw: Vec<_> = ids.iter().map(|a| a.as_ref().map(|a| a.readwrite())).collect();
        let slice = |e: numpy::AsSliceError| value_error(format!("intersect: {e}"));
        let mut cols = Columns::<T> { floats: Default::default(), ids: Default::default(), surface: fields.iter().any(|&k| NEEDS_SURFACE[k]) };
        for (k, rw) in float_rw.iter_mut().enumerate() {
            if let Some(rw) = rw {
                cols.floats[k] = Some(rw.as_slice_mut().map_err(slice)?);
            }
        }
        for (k, rw) in id_rw.iter_mut().enumerate() {
            if let Some(rw) = rw {
                cols.ids[k] = Some(rw.as_slice_mut().map_err(slice)?);
            }
        }
        rows.with(py, |rays| cols.fill(accel, rays, 0..rays.len()))?;
    }
    let d = PyDict::new(py);
    let (mut floats, mut ids) = (floats, ids);
    for &k in fields {
        if k < 6 {
            d.set_item(FIELDS[k], floats[k].take())?;
        } else {
            d.set_item(FIELDS[k], ids[k - 6].take())?;
        }
    }
    Ok(d)
}

/// `Scene.occluded`: whether each ray is blocked before its t_max.
pub(crate) fn occluded<'py, T: Real>(
    py: Python<'py>,
    accel: &Accel,
    origins: &Bound<'py, PyAny>,
    directions: &Bound<'py, PyAny>,
    t_max: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<bool>>> {
    let rows = RowArrays::<T>::new(py, origins, directions, t_max)?;
    let n = rows.len();
    let out = crate::arrays::empty::<bool>(py, &[n])?.cast_into::<PyArray1<bool>>()?;
    {
        // numpy.empty (MemoryError when it cannot allocate); every element is written below
        out.readwrite().as_slice_mut().map_err(|e| value_error(format!("occluded: {e}")))?.fill(false);
        let mut rw = out.readwrite();
        let v = rw.as_slice_mut().map_err(|e| value_error(format!("occluded: {e}")))?;
        rows.with(py, |rays| {
            if rayon::current_num_threads() == 1 {
                return accel.occluded_each(v.len(), &mut Blocked { rays, start: 0, out: v });
            }
            v.par_chunks_mut(CHUNK).enumerate().all(|(c, chunk)| {
                let n = chunk.len();
                accel.occluded_each(n, &mut Blocked { rays, start: c * CHUNK, out: chunk })
            })
        })?;
    }
    Ok(out)
}
