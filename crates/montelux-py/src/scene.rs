//! `montelux.Scene` and `montelux.load_scene`: a loaded scene, its summary, and vectorised
//! ray queries against its BVH (built on first use; the GIL is released and rays are
//! traced on all cores).

use std::path::PathBuf;
use std::sync::OnceLock;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use montelux::geometry::Accel;
use montelux::render::World;
use montelux::scene::{load_file, Scene};

use crate::ray_query;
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
    /// Every column `intersect(…, fields=…)` can return.
    #[classattr]
    #[allow(non_snake_case)]
    fn INTERSECT_FIELDS() -> Vec<&'static str> {
        ray_query::FIELDS.to_vec()
    }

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
    /// miss), `shading_normal`, `uv`, `shape` and `prim` (−1 on a miss); `fields` picks
    /// which (also `bary`: the triangle barycentrics b₁, b₂). Float32 origins and
    /// directions give float32 columns and int32 ids, anything else float64 and int64.
    #[pyo3(signature = (origins, directions, t_max=None, fields=None))]
    fn intersect<'py>(&self, py: Python<'py>, origins: &Bound<'py, PyAny>, directions: &Bound<'py, PyAny>, t_max: Option<&Bound<'py, PyAny>>, fields: Option<Vec<String>>) -> PyResult<Bound<'py, PyDict>> {
        let fields = ray_query::parse_fields(fields)?;
        let accel = self.accel(py);
        if ray_query::is_float32(origins, directions) {
            ray_query::intersect::<f32>(py, accel, origins, directions, t_max, &fields)
        } else {
            ray_query::intersect::<f64>(py, accel, origins, directions, t_max, &fields)
        }
    }

    /// Whether each ray is blocked before t_max (the visibility V(x, y) of the area form).
    #[pyo3(signature = (origins, directions, t_max=None))]
    fn occluded<'py>(&self, py: Python<'py>, origins: &Bound<'py, PyAny>, directions: &Bound<'py, PyAny>, t_max: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let accel = self.accel(py);
        if ray_query::is_float32(origins, directions) {
            ray_query::occluded::<f32>(py, accel, origins, directions, t_max)
        } else {
            ray_query::occluded::<f64>(py, accel, origins, directions, t_max)
        }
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
