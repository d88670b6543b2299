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
use montelux::scene::{load_file_with, Interrupt, LoadOptions, Scene};

use crate::errors::value_error;
use crate::probe::{self, PyEstimateRGB};
use crate::ray_query;

/// A loaded scene, with vectorised ray queries against its BVH.
///
/// Shapes, materials, emitters, camera and film. Made by ``load_scene`` (a Mitsuba 3 XML
/// file) or ``Scene.cornell_box()``; not constructed directly. ``repr(scene)`` is a summary
/// (shapes, triangles, emitters, camera, film). The BVH is built on first use (on all
/// cores, without the GIL), and ray queries trace on all cores; what the renderer needs is
/// also built once, on the first ``render``, ``radiance`` or ``irradiance``.
///
/// Attributes
/// ----------
/// INTERSECT_FIELDS : list of str
///     Every column ``intersect(..., fields=...)`` can return: ``t``, ``position``,
///     ``normal``, ``shading_normal``, ``uv``, ``bary``, ``shape``, ``prim``.
///
/// See Also
/// --------
/// load_scene : Load a Mitsuba 3 XML scene.
/// render : Render it.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> scene = ml.Scene.cornell_box(res=32, spp=4)
/// >>> scene.triangles, scene.source
/// (36, None)
/// >>> hits = scene.intersect([[0.0, 0.8, 0.0]], [[-1.0, 0.0, 0.0]])
/// >>> np.round(hits["t"], 4), hits["shape"] >= 0
/// (array([1.]), array([ True]))
#[pyclass(name = "Scene", module = "montelux", frozen)]
pub struct PyScene {
    scene: Scene,
    /// How it was made, for another process to make it again (`_recipe`): the parameters
    /// given, and whether it is the built-in Cornell box.
    params: Vec<(String, String)>,
    builtin: bool,
    /// The scene's fingerprint (scene/fingerprint.rs), computed on first use.
    fingerprint: OnceLock<Result<u64, String>>,
    accel: OnceLock<Accel>,
    /// The scene compiled for rendering (render.rs), built on first use; Err: what the
    /// renderer cannot evaluate.
    world: OnceLock<Result<World, String>>,
}

impl PyScene {
    fn new(scene: Scene) -> PyScene {
        PyScene { scene, params: Vec::new(), builtin: false, fingerprint: OnceLock::new(), accel: OnceLock::new(), world: OnceLock::new() }
    }

    /// The scene's fingerprint, computed once (it reads the scene's files again).
    pub(crate) fn fingerprint(&self) -> Result<u64, String> {
        self.fingerprint.get_or_init(|| self.scene.fingerprint()).clone()
    }

    fn made_by(mut self, params: Vec<(String, String)>, builtin: bool) -> PyScene {
        (self.params, self.builtin) = (params, builtin);
        self
    }

    fn accel(&self, py: Python<'_>) -> &Accel {
        // the world's BVH is built from the same shapes in the same order: reuse it
        if let Some(Ok(w)) = self.world.get() {
            return &w.accel;
        }
        py.detach(|| self.accel.get_or_init(|| self.scene.build_accel()))
    }

    /// The World for rendering and probes, built once (GIL released).
    pub(crate) fn world(&self, py: Python<'_>) -> PyResult<&World> {
        let w = py.detach(|| self.world.get_or_init(|| World::new(&self.scene).map_err(|e| e.to_string())));
        w.as_ref().map_err(|e| match &self.scene.source {
            Some(p) => value_error(format!("{}: {e}", p.display())),
            None => value_error(e.clone()),
        })
    }

    pub(crate) fn builtin_cornell_box() -> PyResult<PyScene> {
        Ok(PyScene::new(Scene::cornell_box_with(&[]).map_err(|e| value_error(e.to_string()))?).made_by(Vec::new(), true))
    }
}

/// The World of a `scene` argument (default: the built-in Cornell box), built once with the
/// GIL released, handed to `f`; TypeError for anything but a Scene (render and the studies).
pub(crate) fn with_world<T>(py: Python<'_>, scene: Option<&Bound<'_, PyAny>>, f: impl FnOnce(&World) -> PyResult<T>) -> PyResult<T> {
    match scene {
        None => {
            let owned = PyScene::builtin_cornell_box()?;
            let world = owned.world(py)?;
            f(world)
        }
        Some(s) => match s.cast::<PyScene>() {
            Ok(s) => {
                let world = s.get().world(py)?;
                f(world)
            }
            Err(_) => {
                let t = s.get_type().name().map(|n| n.to_string()).unwrap_or_default();
                Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "`scene` must be a montelux.Scene (ml.load_scene(path) or ml.Scene.cornell_box()), got {t}"
                )))
            }
        },
    }
}

/// The spp levels: a sequence of integers ≥ 1 (or one integer), not empty.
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

    /// The built-in Cornell box (Mitsuba 3's), with its defaults optionally overridden.
    ///
    /// By default 256 × 256 pixels, 64 samples per pixel, the path tracer with max_depth 8
    /// and the independent sampler, as Mitsuba 3's ``cornell_box()``.
    ///
    /// Parameters
    /// ----------
    /// **params
    ///     Overrides of the scene's ``<default>`` values, as for ``load_scene``: ``spp``,
    ///     ``res`` (the width and height) and ``max_depth`` (−1: unbounded); any other name
    ///     is a ValueError.
    ///
    /// Returns
    /// -------
    /// Scene
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     If a value does not suit its parameter, or a name is none of the three.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> s = ml.Scene.cornell_box(res=64, spp=16)
    /// >>> s.summary()["width"], s.summary()["spp"]
    /// (64, 16)
    #[staticmethod]
    #[pyo3(signature = (**params))]
    fn cornell_box(params: Option<&Bound<'_, PyDict>>) -> PyResult<PyScene> {
        let p = params_of(params)?;
        let scene = Scene::cornell_box_with(&p).map_err(|e| value_error(e.to_string()))?;
        Ok(PyScene::new(scene).made_by(p, true))
    }

    /// How to make this scene again elsewhere (the distributed render packs it): a dict of
    /// ``builtin`` (bool), ``params`` (list of (name, value)), ``source`` (the scene file or
    /// None) and ``files`` (every file the load read, the scene file first). Not part of the
    /// public API.
    fn _recipe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("builtin", self.builtin)?;
        d.set_item("params", self.params.clone())?;
        d.set_item("source", self.scene.source.as_ref().map(|p| p.display().to_string()))?;
        d.set_item("files", self.scene.files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>())?;
        Ok(d)
    }

    /// The scene's counts and settings.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``source`` (the file, or None), ``shapes``, ``shapes_by_kind`` (a dict),
    ///     ``groups`` (how many ``shapegroup``s), ``grouped_shapes_by_kind`` (their shapes,
    ///     each group counted once however often it is instanced), ``triangles``, ``vertices``, ``emitters``, ``emitters_by_kind``, ``bsdfs``,
    ///     ``textures``, ``media_by_kind`` (participating media), ``camera`` (its kind), ``camera_origin``, ``camera_direction``
    ///     (lists of 3 floats), ``fov`` (horizontal field of view in degrees; None for an
    ///     orthographic camera), ``width``, ``height``, ``rfilter``, ``sampler``, ``spp``,
    ///     ``integrator`` and ``max_depth``.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> d = ml.Scene.cornell_box().summary()
    /// >>> d["shapes"], d["emitters_by_kind"], d["integrator"], d["max_depth"]
    /// (8, {'area': 1}, 'path', 8)
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.scene.summary();
        let d = PyDict::new(py);
        d.set_item("source", s.source.map(|p| p.display().to_string()))?;
        d.set_item("shapes", s.shapes)?;
        d.set_item("shapes_by_kind", s.shapes_by_kind)?;
        d.set_item("groups", s.groups)?;
        d.set_item("grouped_shapes_by_kind", s.grouped_shapes_by_kind)?;
        d.set_item("triangles", s.triangles)?;
        d.set_item("vertices", s.vertices)?;
        d.set_item("emitters", s.emitters)?;
        d.set_item("emitters_by_kind", s.emitters_by_kind)?;
        d.set_item("bsdfs", s.bsdfs)?;
        d.set_item("textures", s.textures)?;
        d.set_item("media_by_kind", s.media_by_kind)?;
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

    /// Statistics of the scene's BVH (built on first use), as text.
    ///
    /// Returns
    /// -------
    /// str
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> text = ml.Scene.cornell_box().bvh_stats()
    fn bvh_stats(&self, py: Python<'_>) -> String {
        self.accel(py).stats().to_string()
    }

    /// The nearest hit of each ray origin + t·direction, 0 < t < t_max.
    ///
    /// Rays are traced in single precision, on all cores, without the GIL. Float32
    /// ``origins`` and ``directions`` give float32 columns and int32 ids (and are read
    /// without a copy); anything else gives float64 columns and int64 ids.
    ///
    /// Parameters
    /// ----------
    /// origins : array_like
    ///     Ray origins, shape (n, 3).
    /// directions : array_like
    ///     Ray directions, shape (n, 3), non-zero; not normalised (t is in units of their
    ///     length).
    /// t_max : float or array_like, optional
    ///     The end of each ray: a float for all, or shape (n,); positive. Default: inf.
    /// fields : sequence of str, optional
    ///     The columns to return, in this order (any of ``Scene.INTERSECT_FIELDS``).
    ///     Default: all but ``bary``. Asking for fewer saves time: ``t``, ``normal``,
    ///     ``bary``, ``shape`` and ``prim`` alone skip the shading computations.
    ///
    /// Returns
    /// -------
    /// dict of numpy.ndarray
    ///     One entry per field, row i for ray i: ``t`` (n,) the hit distance (inf on a
    ///     miss); ``position`` (n, 3); ``normal`` (n, 3) the geometric normal;
    ///     ``shading_normal`` (n, 3); ``uv`` (n, 2) the surface coordinates; ``bary``
    ///     (n, 2) the triangle barycentrics (b₁, b₂); ``shape`` (n,) the shape's index and
    ///     ``prim`` (n,) the primitive's (triangle's) index within it. On a miss vectors
    ///     are NaN and ids −1.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     For arrays of the wrong shape, different row counts, a ray with a non-finite
    ///     origin or direction, a zero direction, a ``t_max`` ≤ 0 or NaN, a ray out of
    ///     single-precision range (naming the first bad row; no partial result), or an
    ///     unknown field.
    ///
    /// See Also
    /// --------
    /// occluded : Only whether each ray is blocked (faster).
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np
    /// >>> import montelux as ml
    /// >>> scene = ml.Scene.cornell_box()
    /// >>> o = np.array([[0.0, 0.8, 0.0], [0.0, 0.0, 0.0]])
    /// >>> d = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])   # the second leaves the box
    /// >>> h = scene.intersect(o, d, fields=["t", "normal", "shape"])
    /// >>> np.round(h["t"], 4), h["shape"]
    /// (array([ 1., inf]), array([ 5, -1]))
    #[pyo3(signature = (origins, directions, t_max=None, fields=None))]
    fn intersect<'py>(
        &self,
        py: Python<'py>,
        origins: &Bound<'py, PyAny>,
        directions: &Bound<'py, PyAny>,
        t_max: Option<&Bound<'py, PyAny>>,
        fields: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let fields = ray_query::parse_fields(fields)?;
        let accel = self.accel(py);
        if ray_query::is_float32(origins, directions) {
            ray_query::intersect::<f32>(py, accel, origins, directions, t_max, &fields)
        } else {
            ray_query::intersect::<f64>(py, accel, origins, directions, t_max, &fields)
        }
    }

    /// Whether each ray origin + t·direction hits anything with 0 < t < t_max.
    ///
    /// The complement of the visibility V(x, y) of the area form, for a segment from x
    /// towards y with t_max = 1 and direction y − x. Traced in single precision, on all
    /// cores, without the GIL.
    ///
    /// Parameters
    /// ----------
    /// origins : array_like
    ///     Ray origins, shape (n, 3).
    /// directions : array_like
    ///     Ray directions, shape (n, 3), non-zero; not normalised.
    /// t_max : float or array_like, optional
    ///     The end of each ray: a float for all, or shape (n,); positive. Default: inf.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     bool of shape (n,): True where the ray is blocked.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     As for ``intersect``.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> scene = ml.Scene.cornell_box()
    /// >>> scene.occluded([[0.0, 0.8, 0.0], [0.0, 0.8, 0.0]], [[-1.0, 0.0, 0.0]] * 2, [0.5, 2.0])
    /// array([False,  True])
    #[pyo3(signature = (origins, directions, t_max=None))]
    fn occluded<'py>(
        &self,
        py: Python<'py>,
        origins: &Bound<'py, PyAny>,
        directions: &Bound<'py, PyAny>,
        t_max: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let accel = self.accel(py);
        if ray_query::is_float32(origins, directions) {
            ray_query::occluded::<f32>(py, accel, origins, directions, t_max)
        } else {
            ray_query::occluded::<f64>(py, accel, origins, directions, t_max)
        }
    }

    /// The radiance arriving at ``point`` from ``direction``, estimated from ``n`` samples.
    ///
    /// That is the radiance along the ray point + t·direction: what a camera at ``point``
    /// looking along ``direction`` measures. The estimator is chosen as in ``render``.
    ///
    /// Parameters
    /// ----------
    /// point : array_like
    ///     Shape (3,), finite.
    /// direction : array_like
    ///     Shape (3,), non-zero (normalised here).
    /// n : int, default 1024
    ///     Number of samples (≥ 1).
    /// integrator : {"path", "direct", "volpath", "volpathmis"}, optional
    ///     The estimator. Default: the scene's own, or ``"direct"`` when a ``strategy`` is
    ///     given. ``"volpath"`` / ``"volpathmis"`` see through participating media,
    ///     starting in the medium ``point`` is in.
    /// strategy : str, optional
    ///     How ``"direct"`` samples the light: ``"hemisphere-uniform"``,
    ///     ``"hemisphere-cosine"``, ``"bsdf"``, ``"light"`` or ``"mis"`` (default: the
    ///     scene's, else ``"mis"``).
    /// max_depth : int, optional
    ///     For ``"path"``, ``"volpath"`` and ``"volpathmis"``: the longest path (1: emitters
    ///     only, 2: direct light and single scattering, −1: unbounded). Default: the scene's.
    /// seed : int, default 0
    ///     Seed of the samples (an integer in [0, 2**64)).
    ///
    /// Returns
    /// -------
    /// EstimateRGB
    ///     Mean, standard error and confidence interval per channel.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     For a bad option (naming it), a ``strategy`` or ``max_depth`` that does not fit
    ///     the integrator, or a scene the renderer cannot evaluate.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> scene = ml.Scene.cornell_box()
    /// >>> L = scene.radiance([0, 0, 3.9], [0, 0, -1], n=64)
    /// >>> L.mean.shape, L.n
    /// ((3,), 64)
    #[pyo3(signature = (point, direction, n=1024, integrator=None, strategy=None, max_depth=None, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn radiance(
        &self,
        py: Python<'_>,
        point: &Bound<'_, PyAny>,
        direction: &Bound<'_, PyAny>,
        n: i64,
        integrator: Option<&str>,
        strategy: Option<&str>,
        max_depth: Option<i64>,
        seed: i128,
    ) -> PyResult<PyEstimateRGB> {
        probe::radiance(py, || self.world(py), point, direction, n, integrator, strategy, max_depth, seed)
    }

    /// The irradiance from the lights at ``point`` on a surface facing ``normal``.
    ///
    /// E = ∫ L cos θ dω, estimated from ``n`` samples of a direct-lighting strategy as π
    /// times the reflected radiance of a virtual white Lambertian surface at ``point``:
    /// light reaching it directly from the emitters, with visibility. In a scene with
    /// participating media, that light is attenuated by the media it crosses (and passes
    /// ``null`` surfaces), from the medium ``point`` is in; light scattered by the media
    /// is not counted.
    ///
    /// Parameters
    /// ----------
    /// point : array_like
    ///     Shape (3,), finite.
    /// normal : array_like
    ///     Shape (3,), non-zero (normalised here).
    /// n : int, default 1024
    ///     Number of samples (≥ 1).
    /// strategy : str, default "mis"
    ///     ``"hemisphere-uniform"``, ``"hemisphere-cosine"``, ``"bsdf"``, ``"light"`` or
    ///     ``"mis"`` (light and BSDF sampling, power heuristic). All estimate the same E.
    /// seed : int, default 0
    ///     Seed of the samples (an integer in [0, 2**64)).
    ///
    /// Returns
    /// -------
    /// EstimateRGB
    ///     Mean, standard error and confidence interval per channel.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     For a bad option (naming it) or a scene the renderer cannot evaluate.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np
    /// >>> import montelux as ml
    /// >>> scene = ml.Scene.cornell_box()
    /// >>> a = scene.irradiance([0, -0.99, 0], [0, 1, 0], n=256, strategy="light")
    /// >>> b = scene.irradiance([0, -0.99, 0], [0, 1, 0], n=256, strategy="mis")
    /// >>> bool(np.all(np.abs(a.mean - b.mean) < 5 * np.hypot(a.stderr, b.stderr)))
    /// True
    #[pyo3(signature = (point, normal, n=1024, strategy="mis", seed=0))]
    fn irradiance(&self, py: Python<'_>, point: &Bound<'_, PyAny>, normal: &Bound<'_, PyAny>, n: i64, strategy: &str, seed: i128) -> PyResult<PyEstimateRGB> {
        probe::irradiance(py, || self.world(py), point, normal, n, strategy, seed)
    }

    /// Number of triangles in the scene's meshes (analytic shapes not counted).
    #[getter]
    fn triangles(&self) -> usize {
        self.scene.summary().triangles
    }
    /// The scene file it was loaded from (None for the built-in Cornell box).
    #[getter]
    fn source(&self) -> Option<String> {
        self.scene.source.as_ref().map(|p| p.display().to_string())
    }
    fn __repr__(&self) -> String {
        self.scene.summary().to_string()
    }
}

/// Load a Mitsuba 3 XML scene file, with its ``$name`` parameters overridden.
///
/// Reads Mitsuba 3 XML (and the 2.x files Mitsuba 3 reads) with the meshes it refers to
/// (OBJ, PLY, serialized), resolving paths relative to the file. Parsing runs without the
/// GIL. The README's "Scene support" lists what is read; anything else is an error.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The ``.xml`` file.
/// **params
///     Values for the file's ``$name`` parameters, overriding its ``<default>``s (like
///     ``mitsuba -D spp=64``): e.g. ``spp=64, res=512``. Values are converted with
///     ``str()`` (booleans to ``true`` / ``false``). Each name must be one the file uses:
///     declared by a ``<default>`` or substituted as ``$name`` (as in Mitsuba 3, a
///     mistyped name is an error, not silently ignored).
///
/// Returns
/// -------
/// Scene
///
/// Raises
/// ------
/// FileNotFoundError
///     If ``path`` does not exist.
/// ValueError
///     For a file that cannot be read as a scene, naming the file, line and element (e.g.
///     an unsupported plugin such as ``heightfield``, or an unknown ``$name``), and for a
///     parameter the file does not use, naming it and the file's ``<default>`` names.
/// KeyboardInterrupt
///     On Ctrl-C while loading (the loader checks every few thousand elements).
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> xml = '''<scene version="3.0.0">
/// ...     <default name="r" value="1"/>
/// ...     <shape type="sphere"><float name="radius" value="$r"/></shape>
/// ... </scene>'''
/// >>> with open("sphere.xml", "w") as f:
/// ...     _ = f.write(xml)
/// >>> scene = ml.load_scene("sphere.xml", r=2)
/// >>> scene.summary()["shapes_by_kind"]
/// {'sphere': 1}
/// >>> float(scene.intersect([[0.0, 0.0, -5.0]], [[0.0, 0.0, 1.0]], fields=["t"])["t"][0])
/// 3.0
#[pyfunction]
#[pyo3(signature = (path, **params))]
fn load_scene(py: Python<'_>, path: PathBuf, params: Option<&Bound<'_, PyDict>>) -> PyResult<PyScene> {
    let p = params_of(params)?;
    // The load runs without the GIL; its interrupt check takes the GIL back (every few
    // thousand elements) to run Python's signal handlers, and stops the load when one raises.
    let (loaded, raised) = py.detach(|| {
        let raised: std::cell::RefCell<Option<PyErr>> = std::cell::RefCell::new(None);
        let check = || {
            Python::attach(|py| match py.check_signals() {
                Ok(()) => false,
                Err(e) => {
                    *raised.borrow_mut() = Some(e);
                    true
                }
            })
        };
        let loaded = load_file_with(&path, &LoadOptions { params: &p, interrupt: Interrupt::call(&check) });
        (loaded, raised.into_inner())
    });
    if let Some(e) = raised {
        // a KeyboardInterrupt says where the load stopped; other exceptions pass unchanged
        return Err(match &loaded {
            Err(stop) if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) => pyo3::exceptions::PyKeyboardInterrupt::new_err(stop.to_string()),
            _ => e,
        });
    }
    let scene = loaded.map_err(|e| {
        if !path.exists() {
            pyo3::exceptions::PyFileNotFoundError::new_err((2, e.to_string(), path.display().to_string()))
        } else {
            value_error(e.to_string())
        }
    })?;
    Ok(PyScene::new(scene).made_by(p, false))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let _ = PyTuple::empty(m.py());
    m.add_class::<PyScene>()?;
    m.add_function(wrap_pyfunction!(load_scene, m)?)?;
    Ok(())
}
