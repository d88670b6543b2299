//! `montelux.Scene` and `montelux.load_scene`: a loaded scene, its summary, and vectorised
//! ray queries against its BVH (built on first use; the GIL is released and rays are
//! traced on all cores).

use std::path::PathBuf;
use std::sync::OnceLock;

use glam::Vec3;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rayon::prelude::*;

use montelux::geometry::{Accel, Ray};
use montelux::render::World;
use montelux::scene::{load_file, Scene};

use crate::value_error;

#[pyclass(name = "Scene", module = "montelux", frozen)]
pub struct PyScene {
    scene: Scene,
    accel: OnceLock<Accel>,
    /// The scene compiled for rendering (render.rs), built on first use; Err: what the
    /// renderer cannot evaluate.
    world: OnceLock<Result<World, String>>,
}

impl PyScene {
    fn new(scene: Scene) -> PyScene {
        PyScene { scene, accel: OnceLock::new(), world: OnceLock::new() }
    }

    fn accel(&self, py: Python<'_>) -> &Accel {
        // the world's BVH is built from the same shapes in the same order: reuse it
        if let Some(Ok(w)) = self.world.get() {
            return &w.accel;
        }
        py.detach(|| self.accel.get_or_init(|| Accel::build(self.scene.shapes.iter().map(|s| s.shape.clone()).collect())))
    }

    /// The World for rendering and probes, built once (GIL released).
    pub(crate) fn world(&self, py: Python<'_>) -> PyResult<&World> {
        let w = py.detach(|| self.world.get_or_init(|| World::new(&self.scene).map_err(|e| e.to_string())));
        w.as_ref().map_err(|e| match &self.scene.source {
            Some(p) => value_error(format!("{}: {e}", p.display())),
            None => value_error(e.clone()),
        })
    }

    /// The scene file's `<sampler type=…>`.
    pub(crate) fn sampler_kind(&self) -> montelux::scene::SamplerKind {
        self.scene.sensor.sampler.kind
    }

    pub(crate) fn builtin_cornell_box() -> PyResult<PyScene> {
        Ok(PyScene::new(Scene::cornell_box_with(&[]).map_err(|e| value_error(e.to_string()))?))
    }
}

fn params_of(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, String)>> {
    let mut out = Vec::new();
    if let Some(k) = kwargs {
        for (key, value) in k.iter() {
            let key: String = key.extract()?;
            let value = if let Ok(b) = value.extract::<bool>() { b.to_string() } else { value.str()?.to_string() };
            out.push((key, value));
        }
    }
    Ok(out)
}

#[pymethods]
impl PyScene {
    /// The built-in Cornell box (Mitsuba 3's), with optional parameter overrides (spp=…, res=…).
    #[staticmethod]
    #[pyo3(signature = (**params))]
    fn cornell_box(params: Option<&Bound<'_, PyDict>>) -> PyResult<PyScene> {
        let p = params_of(params)?;
        let scene = Scene::cornell_box_with(&p).map_err(|e| value_error(e.to_string()))?;
        Ok(PyScene::new(scene))
    }

    /// A dict of the scene's counts and settings.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.scene.summary();
        let d = PyDict::new(py);
        d.set_item("source", s.source.map(|p| p.display().to_string()))?;
        d.set_item("shapes", s.shapes)?;
        d.set_item("shapes_by_kind", s.shapes_by_kind)?;
        d.set_item("triangles", s.triangles)?;
        d.set_item("vertices", s.vertices)?;
        d.set_item("emitters", s.emitters)?;
        d.set_item("emitters_by_kind", s.emitters_by_kind)?;
        d.set_item("bsdfs", s.bsdfs)?;
        d.set_item("textures", s.textures)?;
        d.set_item("camera", s.camera)?;
        d.set_item("camera_origin", s.camera_origin.to_vec())?;
        d.set_item("camera_direction", s.camera_direction.to_vec())?;
        d.set_item("fov", s.x_fov)?;
        d.set_item("width", s.width)?;
        d.set_item("height", s.height)?;
        d.set_item("rfilter", s.rfilter)?;
        d.set_item("sampler", s.sampler)?;
        d.set_item("spp", s.spp)?;
        d.set_item("integrator", s.integrator)?;
        d.set_item("max_depth", s.max_depth)?;
        Ok(d)
    }

    /// Statistics of the scene's BVH (built on first use).
    fn bvh_stats(&self, py: Python<'_>) -> String {
        self.accel(py).stats().to_string()
    }

    /// Nearest hits of rays (origins, directions: (n, 3) arrays; t_max optional (n,) or
    /// scalar): a dict of `t` (inf on a miss), `position` and `normal` (geometric, NaN on a
    /// miss), `shading_normal`, `uv`, `shape` and `prim` (−1 on a miss).
    #[pyo3(signature = (origins, directions, t_max=None))]
    fn intersect<'py>(&self, py: Python<'py>, origins: &Bound<'py, PyAny>, directions: &Bound<'py, PyAny>, t_max: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyDict>> {
        let rays = self.rays(py, origins, directions, t_max)?;
        let accel = self.accel(py);
        let n = rays.len();
        // numpy allocates the outputs; the engine fills them in place, in parallel, without the GIL.
        let t_a = PyArray1::<f64>::zeros(py, n, false);
        let pos_a = PyArray2::<f64>::zeros(py, [n, 3], false);
        let nrm_a = PyArray2::<f64>::zeros(py, [n, 3], false);
        let sn_a = PyArray2::<f64>::zeros(py, [n, 3], false);
        let uv_a = PyArray2::<f64>::zeros(py, [n, 2], false);
        let shape_a = PyArray1::<i64>::zeros(py, n, false);
        let prim_a = PyArray1::<i64>::zeros(py, n, false);
        {
            let (mut t, mut pos, mut nrm, mut sn) = (t_a.readwrite(), pos_a.readwrite(), nrm_a.readwrite(), sn_a.readwrite());
            let (mut uv, mut shape, mut prim) = (uv_a.readwrite(), shape_a.readwrite(), prim_a.readwrite());
            let slice = |e: numpy::AsSliceError| value_error(format!("intersect: {e}"));
            let out = HitArrays {
                t: t.as_slice_mut().map_err(slice)?,
                position: pos.as_slice_mut().map_err(slice)?,
                normal: nrm.as_slice_mut().map_err(slice)?,
                shading_normal: sn.as_slice_mut().map_err(slice)?,
                uv: uv.as_slice_mut().map_err(slice)?,
                shape: shape.as_slice_mut().map_err(slice)?,
                prim: prim.as_slice_mut().map_err(slice)?,
            };
            py.detach(|| out.fill(accel, &rays));
        }
        let (t, pos, nrm, sn, uv, shape, prim) = (t_a, pos_a, nrm_a, sn_a, uv_a, shape_a, prim_a);
        let d = PyDict::new(py);
        d.set_item("t", t)?;
        d.set_item("position", pos)?;
        d.set_item("normal", nrm)?;
        d.set_item("shading_normal", sn)?;
        d.set_item("uv", uv)?;
        d.set_item("shape", shape)?;
        d.set_item("prim", prim)?;
        Ok(d)
    }

    /// Whether each ray is blocked before t_max (the visibility V(x, y) of the area form).
    #[pyo3(signature = (origins, directions, t_max=None))]
    fn occluded<'py>(&self, py: Python<'py>, origins: &Bound<'py, PyAny>, directions: &Bound<'py, PyAny>, t_max: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let rays = self.rays(py, origins, directions, t_max)?;
        let accel = self.accel(py);
        let v: Vec<bool> = py.detach(|| rays.par_iter().map(|r| accel.occluded(r)).collect());
        Ok(PyArray1::from_vec(py, v))
    }

    /// The radiance arriving at ``point`` from ``direction`` (along the ray point + t·direction,
    /// what a camera at ``point`` looking along ``direction`` measures), estimated from ``n``
    /// samples of the chosen estimator (as in ``render``: the scene's integrator by default).
    /// Returns an ``EstimateRGB``.
    #[pyo3(signature = (point, direction, n=1024, integrator=None, strategy=None, max_depth=None, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn radiance(&self, py: Python<'_>, point: &Bound<'_, PyAny>, direction: &Bound<'_, PyAny>, n: i64, integrator: Option<&str>, strategy: Option<&str>, max_depth: Option<i64>, seed: i128) -> PyResult<crate::render::PyEstimateRGB> {
        crate::render::radiance(py, self, point, direction, n, integrator, strategy, max_depth, seed)
    }

    /// The irradiance E = ∫ L cos θ dω from the lights at ``point`` on a surface facing
    /// ``normal``, by a direct-lighting ``strategy`` (``"hemisphere-uniform"``,
    /// ``"hemisphere-cosine"``, ``"bsdf"``, ``"light"``, ``"mis"``), from ``n`` samples.
    /// Returns an ``EstimateRGB``.
    #[pyo3(signature = (point, normal, n=1024, strategy="mis", seed=0))]
    fn irradiance(&self, py: Python<'_>, point: &Bound<'_, PyAny>, normal: &Bound<'_, PyAny>, n: i64, strategy: &str, seed: i128) -> PyResult<crate::render::PyEstimateRGB> {
        crate::render::irradiance(py, self, point, normal, n, strategy, seed)
    }

    #[getter]
    fn triangles(&self) -> usize {
        self.scene.summary().triangles
    }
    #[getter]
    fn source(&self) -> Option<String> {
        self.scene.source.as_ref().map(|p| p.display().to_string())
    }
    fn __repr__(&self) -> String {
        self.scene.summary().to_string()
    }
}

impl PyScene {
    fn rays<'py>(&self, py: Python<'py>, origins: &Bound<'py, PyAny>, directions: &Bound<'py, PyAny>, t_max: Option<&Bound<'py, PyAny>>) -> PyResult<Vec<Ray>> {
        let o_arr = float_rows(py, origins, 3, "origins")?;
        let d_arr = float_rows(py, directions, 3, "directions")?;
        let (n, m) = (o_arr.shape()[0], d_arr.shape()[0]);
        if n != m {
            return Err(value_error(format!("`origins` has {n} rows but `directions` has {m}")));
        }
        let t_arr = match t_max {
            Some(v) if v.extract::<f64>().is_err() => {
                let t = float_rows(py, v, 1, "t_max")?;
                if t.shape()[0] != n {
                    return Err(value_error(format!("`t_max` has {} values for {n} rays", t.shape()[0])));
                }
                Some(t)
            }
            _ => None,
        };
        let t_scalar = t_max.and_then(|v| v.extract::<f64>().ok()).unwrap_or(f64::INFINITY);
        let (o_ro, d_ro) = (o_arr.readonly(), d_arr.readonly());
        let t_ro = t_arr.as_ref().map(|t| t.readonly());
        let slice = |e: numpy::AsSliceError| value_error(format!("rays: {e}"));
        let (o, d) = (o_ro.as_slice().map_err(slice)?, d_ro.as_slice().map_err(slice)?);
        let t = match &t_ro {
            Some(t) => Some(t.as_slice().map_err(slice)?),
            None => None,
        };
        // Rays are built on all cores; if any is bad, the first bad one is reported.
        py.detach(|| {
            let t_of = |i: usize| t.map_or(t_scalar, |t| t[i]);
            let problem = |i: usize| -> Option<String> {
                let (oi, di) = (&o[3 * i..3 * i + 3], &d[3 * i..3 * i + 3]);
                if oi.iter().chain(di).any(|x| !x.is_finite()) {
                    return Some(format!("ray {i} has a non-finite origin or direction"));
                }
                if di.iter().all(|&x| x == 0.0) {
                    return Some(format!("`directions`: ray {i} has a zero direction"));
                }
                let ti = t_of(i);
                (ti.is_nan() || ti <= 0.0).then(|| format!("`t_max` must be positive, got {ti} for ray {i}"))
            };
            let rays: Vec<Ray> = (0..n)
                .into_par_iter()
                .with_min_len(4096)
                .map(|i| {
                    let v = |a: &[f64]| Vec3::new(a[3 * i] as f32, a[3 * i + 1] as f32, a[3 * i + 2] as f32);
                    Ray::with_t_max(v(o), v(d), t_of(i) as f32)
                })
                .collect();
            // A bad input row gives a ray that is not valid (f32 overflow alone does too).
            if rays.par_iter().with_min_len(4096).all(|r| r.is_valid()) {
                return Ok(rays);
            }
            match (0..n).find_map(problem) {
                Some(e) => Err(e),
                None => Ok(rays),
            }
        })
        .map_err(value_error)
    }
}

/// `obj` as a contiguous float64 array of shape (n, cols) (or (n,) when cols is 1),
/// without a copy when it already is one.
fn float_rows<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>, cols: usize, name: &str) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
    let arr = crate::integrate::as_float64(py, obj).map_err(|e| value_error(format!("`{name}` must be a numeric array: {e}")))?;
    match arr.shape() {
        [_] if cols == 1 => Ok(arr),
        [_, c] if *c == cols => Ok(arr),
        shape => Err(value_error(format!("`{name}` must have shape (n, {cols}), got {shape:?}"))),
    }
}

/// The outputs of `Scene.intersect`, row i for ray i (misses: t = ∞, NaN vectors, ids −1).
struct HitArrays<'a> {
    t: &'a mut [f64],
    position: &'a mut [f64],
    normal: &'a mut [f64],
    shading_normal: &'a mut [f64],
    uv: &'a mut [f64],
    shape: &'a mut [i64],
    prim: &'a mut [i64],
}

impl HitArrays<'_> {
    /// Rays per piece of work.
    const CHUNK: usize = 4096;

    /// Trace `rays` into the rows, halving the work across threads down to CHUNK rays.
    fn fill(self, accel: &Accel, rays: &[Ray]) {
        let n = rays.len();
        if n > Self::CHUNK {
            let mid = n / 2;
            let (a, b) = self.split_at(mid);
            let (ra, rb) = rays.split_at(mid);
            rayon::join(|| a.fill(accel, ra), || b.fill(accel, rb));
            return;
        }
        for (i, r) in rays.iter().enumerate() {
            let put = |out: &mut [f64], v: &[f32]| out.iter_mut().zip(v).for_each(|(o, &x)| *o = x as f64);
            let (v3, v2) = (3 * i..3 * i + 3, 2 * i..2 * i + 2);
            match accel.intersect(r) {
                Some(h) => {
                    self.t[i] = h.t as f64;
                    put(&mut self.position[v3.clone()], &h.p.to_array());
                    put(&mut self.normal[v3.clone()], &h.n_geo.to_array());
                    put(&mut self.shading_normal[v3], &h.n_shading.to_array());
                    put(&mut self.uv[v2], &h.uv.to_array());
                    self.shape[i] = h.shape as i64;
                    self.prim[i] = h.prim as i64;
                }
                None => {
                    self.t[i] = f64::INFINITY;
                    self.position[v3.clone()].fill(f64::NAN);
                    self.normal[v3.clone()].fill(f64::NAN);
                    self.shading_normal[v3].fill(f64::NAN);
                    self.uv[v2].fill(f64::NAN);
                    self.shape[i] = -1;
                    self.prim[i] = -1;
                }
            }
        }
    }

    fn split_at(self, mid: usize) -> (Self, Self) {
        let (t0, t1) = self.t.split_at_mut(mid);
        let (p0, p1) = self.position.split_at_mut(3 * mid);
        let (n0, n1) = self.normal.split_at_mut(3 * mid);
        let (s0, s1) = self.shading_normal.split_at_mut(3 * mid);
        let (u0, u1) = self.uv.split_at_mut(2 * mid);
        let (h0, h1) = self.shape.split_at_mut(mid);
        let (q0, q1) = self.prim.split_at_mut(mid);
        (
            HitArrays { t: t0, position: p0, normal: n0, shading_normal: s0, uv: u0, shape: h0, prim: q0 },
            HitArrays { t: t1, position: p1, normal: n1, shading_normal: s1, uv: u1, shape: h1, prim: q1 },
        )
    }
}

/// load_scene(path, **params): a Mitsuba 3 XML scene, with `$name` parameters overridden
/// (like `mitsuba -D spp=64`).
#[pyfunction]
#[pyo3(signature = (path, **params))]
fn load_scene(py: Python<'_>, path: PathBuf, params: Option<&Bound<'_, PyDict>>) -> PyResult<PyScene> {
    let p = params_of(params)?;
    let scene = py.detach(|| load_file(&path, &p)).map_err(|e| {
        if !path.exists() {
            pyo3::exceptions::PyFileNotFoundError::new_err((2, e.to_string(), path.display().to_string()))
        } else {
            value_error(e.to_string())
        }
    })?;
    Ok(PyScene::new(scene))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let _ = PyTuple::empty(m.py());
    m.add_class::<PyScene>()?;
    m.add_function(wrap_pyfunction!(load_scene, m)?)?;
    Ok(())
}
