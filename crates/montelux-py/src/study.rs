//! Studies of a scene's render, behind `montelux.convergence` (RMSE against spp and time,
//! with the fitted log–log slopes) and `montelux.compare` (direct-lighting strategies at
//! equal spp and equal time). The numbers, tables, CSV and the side-by-side image are the
//! engine's (`montelux::render::{convergence, compare}`); this file checks the arguments,
//! reads the reference and converts the results to numpy arrays and dicts, which the
//! pure-Python `montelux.render_study` wraps (plots included).
//!
//! Every argument is checked before the first sample; bad input raises ValueError naming
//! the parameter. The studies run with the GIL released; they have no progress hook, so
//! Ctrl-C is noticed only when a study returns.

use std::path::PathBuf;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use montelux::image as img;
use montelux::render::compare::compare_with;
use montelux::render::convergence::{convergence as engine_convergence, Reference, REFERENCE_FACTOR};
use montelux::render::{Method, Strategy};

use crate::args::{resolve_method, seed_of};
use crate::errors::value_error;
use crate::render::PyRender;
use crate::scene::with_world;
use montelux::render::MAX_THREADS;

// ---------------------------------------------------------------------------------------
// argument checks (as render.rs; the thread limit is the engine's, as for `render` and the CLI)

fn threads_of(threads: Option<i64>) -> PyResult<Option<usize>> {
    match threads {
        None => Ok(None),
        Some(t) if (1..=MAX_THREADS as i64).contains(&t) => Ok(Some(t as usize)),
        Some(t) => Err(value_error(format!("`threads` must lie in [1, {MAX_THREADS}], got {t}"))),
    }
}

fn spp_levels(obj: &Bound<'_, PyAny>) -> PyResult<Vec<u32>> {
    let bad = |why: String| value_error(format!("`spp` must be a non-empty sequence of integers ≥ 1 (e.g. (1, 4, 16, 64)){why}"));
    if obj.is_instance_of::<PyString>() {
        return Err(bad(format!(", got the string {:?}", obj.to_string())));
    }
    let values: Vec<i128> = if let Ok(n) = obj.extract::<i128>() {
        vec![n]
    } else {
        let items: Vec<Bound<'_, PyAny>> =
            obj.try_iter().map_err(|_| bad(format!(", got {}", type_name(obj))))?.collect::<PyResult<_>>().map_err(|e| bad(format!(": {e}")))?;
        items.iter().map(|v| v.extract::<i128>().map_err(|_| bad(format!(", got the element {}", repr_of(v))))).collect::<PyResult<_>>()?
    };
    if values.is_empty() {
        return Err(bad(", got an empty sequence".into()));
    }
    values
        .iter()
        .map(|&n| {
            if n < 1 {
                Err(value_error(format!("`spp` levels must be ≥ 1, got {n}")))
            } else {
                u32::try_from(n).map_err(|_| value_error(format!("`spp` levels must be at most {}, got {n}", u32::MAX)))
            }
        })
        .collect()
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "an object".into())
}

fn repr_of(obj: &Bound<'_, PyAny>) -> String {
    let r = obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| type_name(obj));
    if r.chars().count() > 60 {
        format!("{}…", r.chars().take(60).collect::<String>())
    } else {
        r
    }
}

/// The strategies: a sequence of names (or one name), none twice.
fn strategies_of(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Strategy>> {
    let names: Vec<String> = if let Ok(s) = obj.extract::<String>() {
        vec![s]
    } else {
        let items: Vec<Bound<'_, PyAny>> = obj
            .try_iter()
            .map_err(|_| value_error(format!("`strategies` must be a sequence of strategy names, got {}", type_name(obj))))?
            .collect::<PyResult<_>>()?;
        items
            .iter()
            .map(|v| v.extract::<String>().map_err(|_| value_error(format!("`strategies` must hold strategy names (strings), got {}", repr_of(v)))))
            .collect::<PyResult<_>>()?
    };
    if names.is_empty() {
        return Err(value_error(format!("`strategies` must name at least one strategy (from {})", Strategy::ALL.map(|s| s.name()).join(", "))));
    }
    let mut out: Vec<Strategy> = Vec::with_capacity(names.len());
    for n in &names {
        let s = Strategy::parse(n.trim()).map_err(|e| value_error(format!("`strategies`: {e}")))?;
        if out.contains(&s) {
            return Err(value_error(format!("`strategies` lists \"{}\" twice", s.name())));
        }
        out.push(s);
    }
    Ok(out)
}

/// A reference supplied by the caller: R G B values (H × W × 3, row-major) and a dict
/// saying where they came from.
struct GivenReference {
    data: Vec<f32>,
    kind: &'static str,
    path: Option<String>,
}

fn reference_of(py: Python<'_>, obj: &Bound<'_, PyAny>, width: u32, height: u32) -> PyResult<GivenReference> {
    let (w, h) = (width as usize, height as usize);
    // a path (str or os.PathLike)
    if obj.is_instance_of::<PyString>() || obj.hasattr("__fspath__")? {
        let path: PathBuf = obj.extract().map_err(|e| value_error(format!("`reference`: not a usable path: {e}")))?;
        let shown = path.display().to_string();
        let image = py.detach(|| img::read_image(&path)).map_err(|e| {
            let e = e.to_string();
            value_error(if e.contains(&shown) { format!("`reference`: cannot read it: {e}") } else { format!("`reference`: cannot read {shown}: {e}") })
        })?;
        let image = image.select(&["R", "G", "B"]).map_err(|e| value_error(format!("`reference` {shown}: needs channels R G B: {e}")))?;
        if (image.width, image.height) != (w, h) {
            return Err(value_error(format!(
                "`reference` {shown}: the image is {}×{} pixels, the render {w}×{h} (set the render's size with the scene's parameters, e.g. res=…)",
                image.width, image.height
            )));
        }
        return Ok(GivenReference { data: image.data, kind: "path", path: Some(shown) });
    }
    // a Render: its image
    let (array, kind) = if obj.cast::<PyRender>().is_ok() { (obj.getattr("image")?, "Render") } else { (obj.clone(), "array") };
    let np = py.import("numpy")?;
    let what = "`reference` must be None, a path to an EXR/PFM image, an (H, W, 3) array or a Render";
    let arr = np.call_method1("asarray", (&array, "float32")).map_err(|e| value_error(format!("{what}; got {}: {e}", type_name(obj))))?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if shape != [h, w, 3] {
        return Err(value_error(format!(
            "`reference` must have shape (H, W, 3) = ({h}, {w}, 3) to match the render, got ({})",
            shape.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ")
        )));
    }
    let arr = np.call_method1("ascontiguousarray", (arr,))?;
    let arr = arr.cast::<numpy::PyArrayDyn<f32>>().map_err(|e| value_error(format!("`reference`: {e}")))?;
    let data = arr.readonly().as_slice().map_err(|e| value_error(format!("`reference`: {e}")))?.to_vec();
    Ok(GivenReference { data, kind, path: None })
}

fn image_array<'py>(py: Python<'py>, data: Vec<f32>, width: usize, height: usize) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, data).reshape([height, width, 3])?.into_any())
}

// ---------------------------------------------------------------------------------------
// convergence

/// The engine's convergence study of a render, as a dict of arrays and numbers (wrapped by
/// ``montelux.convergence``).
#[pyfunction]
#[pyo3(signature = (scene=None, spp=None, reference=None, integrator=None, strategy=None, max_depth=None, hide_emitters=None, seed=0, threads=None))]
#[allow(clippy::too_many_arguments)]
fn _render_convergence<'py>(
    py: Python<'py>,
    scene: Option<&Bound<'py, PyAny>>,
    spp: Option<&Bound<'py, PyAny>>,
    reference: Option<&Bound<'py, PyAny>>,
    integrator: Option<&str>,
    strategy: Option<&str>,
    max_depth: Option<i64>,
    hide_emitters: Option<bool>,
    seed: i128,
    threads: Option<i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let levels = match spp {
        Some(s) => spp_levels(s)?,
        None => (0..=8).map(|k| 1u32 << k).collect(),
    };
    let largest = levels.iter().max().copied().unwrap_or(1);
    if largest.checked_mul(REFERENCE_FACTOR).is_none() && reference.is_none() {
        return Err(value_error(format!(
            "`spp`: a self-rendered reference takes {REFERENCE_FACTOR} × the largest level, and {REFERENCE_FACTOR} × {largest} overflows; pass a `reference`"
        )));
    }
    let seed = seed_of(seed)?;
    let threads = threads_of(threads)?;
    with_world(py, scene, |world| {
        let mut method = resolve_method(world, integrator, strategy, max_depth, None)?;
        if let Some(hide) = hide_emitters {
            match &mut method {
                Method::Path { hide_emitters, .. } | Method::Direct { hide_emitters, .. } => *hide_emitters = hide,
                Method::VolPath(v) => v.hide_emitters = hide,
                _ => return Err(value_error("`hide_emitters` applies to the path, direct, volpath and volpathmis integrators")),
            }
        }
        let (width, height) = world.size();
        let given = reference.map(|r| reference_of(py, r, width, height)).transpose()?;
        let reference_data = given.as_ref().map(|g| g.data.clone());
        let d = py.detach(|| engine_convergence(world, method, reference_data.as_deref(), &levels, seed, threads)).map_err(|e| {
            let m = e.to_string();
            value_error(if m.contains("the reference") { format!("`reference`: {m}") } else { m })
        })?;

        let out = PyDict::new(py);
        out.set_item("spp", PyArray1::from_vec(py, d.spp.iter().map(|&n| n as i64).collect::<Vec<_>>()))?;
        out.set_item("seconds", PyArray1::from_vec(py, d.seconds.clone()))?;
        out.set_item("rmse", PyArray1::from_vec(py, d.rmse.clone()))?;
        out.set_item("slope_spp", d.slope_spp)?;
        out.set_item("slope_time", d.slope_time)?;
        out.set_item("method", d.method.name())?;
        out.set_item("width", d.width)?;
        out.set_item("height", d.height)?;
        out.set_item("seed", d.seed)?;
        out.set_item("csv", d.to_csv())?;
        let info = PyDict::new(py);
        let mut summary = d.summary();
        match (&d.reference, &given) {
            (Reference::Rendered { spp, seed, seconds, rms_stderr, image }, _) => {
                info.set_item("source", "rendered")?;
                info.set_item("spp", *spp)?;
                info.set_item("factor", REFERENCE_FACTOR)?;
                info.set_item("seed", *seed)?;
                info.set_item("seconds", *seconds)?;
                info.set_item("rms_stderr", *rms_stderr)?;
                out.set_item("reference_image", image_array(py, image.clone(), width as usize, height as usize)?)?;
            }
            (Reference::Given, Some(g)) => {
                info.set_item("source", "given")?;
                info.set_item("kind", g.kind)?;
                info.set_item("path", g.path.clone())?;
                let described = match &g.path {
                    Some(p) => format!("reference: given ({p})"),
                    None => format!("reference: given (an {})", if g.kind == "Render" { "ml.Render" } else { "array" }),
                };
                summary = summary.replacen("reference: given", &described, 1);
                out.set_item("reference_image", image_array(py, g.data.clone(), width as usize, height as usize)?)?;
            }
            (Reference::Given, None) => info.set_item("source", "given")?,
        }
        info.set_item("description", summary.lines().next().unwrap_or_default())?;
        out.set_item("reference_info", info)?;
        out.set_item("summary", summary)?;
        Ok(out)
    })
}

// ---------------------------------------------------------------------------------------
// compare

/// The engine's comparison of direct-lighting strategies, as a dict (wrapped by
/// ``montelux.compare``).
#[pyfunction]
#[pyo3(signature = (scene=None, strategies=None, spp=16, seed=0, threads=None, show_emitters=false))]
fn _render_compare<'py>(
    py: Python<'py>,
    scene: Option<&Bound<'py, PyAny>>,
    strategies: Option<&Bound<'py, PyAny>>,
    spp: i64,
    seed: i128,
    threads: Option<i64>,
    show_emitters: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let strategies = match strategies {
        Some(s) => strategies_of(s)?,
        None => vec![Strategy::HemisphereUniform, Strategy::HemisphereCosine, Strategy::Light, Strategy::Mis],
    };
    if spp < 2 {
        return Err(value_error(format!("`spp` must be ≥ 2 (a variance needs two samples per pixel), got {spp}")));
    }
    let spp = u32::try_from(spp).map_err(|_| value_error(format!("`spp` must be at most {}, got {spp}", u32::MAX)))?;
    let seed = seed_of(seed)?;
    let threads = threads_of(threads)?;
    with_world(py, scene, |world| {
        type Images = Vec<(Vec<f32>, Vec<f32>)>;
        let (c, images, side): (_, Images, _) = py
            .detach(|| {
                let c = compare_with(world, &strategies, spp, seed, threads, show_emitters)?;
                let images = c.equal_spp.iter().map(|r| (r.film.mean_rgb(), r.film.stderr_rgb())).collect();
                let side = c.side_by_side();
                Ok::<_, montelux::render::RenderError>((c, images, side))
            })
            .map_err(|e| value_error(e.to_string()))?;
        let (w, h) = (c.width as usize, c.height as usize);
        let out = PyDict::new(py);
        out.set_item("table", c.table())?;
        out.set_item("csv", c.to_csv())?;
        out.set_item("width", c.width)?;
        out.set_item("height", c.height)?;
        out.set_item("spp", c.spp)?;
        out.set_item("seed", c.seed)?;
        out.set_item("show_emitters", c.show_emitters)?;
        out.set_item("time_budget", c.time_budget)?;
        let rows = PyList::empty(py);
        for r in &c.results {
            let d = PyDict::new(py);
            d.set_item("strategy", r.strategy.name())?;
            d.set_item("spp", r.spp)?;
            d.set_item("seconds", r.seconds)?;
            d.set_item("samples", r.samples)?;
            d.set_item("samples_per_second", r.samples_per_second)?;
            d.set_item("variance_of_mean", r.variance_of_mean)?;
            d.set_item("variance_per_sample", r.variance_per_sample)?;
            d.set_item("efficiency", r.efficiency)?;
            d.set_item("relative_efficiency", r.relative_efficiency)?;
            d.set_item("equal_time_budget", c.time_budget)?;
            d.set_item("equal_time_seconds", r.equal_time_seconds)?;
            d.set_item("equal_time_spp", r.equal_time_spp)?;
            d.set_item("equal_time_variance_of_mean", r.equal_time_variance_of_mean)?;
            d.set_item("equal_time_relative_efficiency", r.equal_time_relative_efficiency)?;
            rows.append(d)?;
        }
        out.set_item("rows", rows)?;
        let (means, errors) = (PyList::empty(py), PyList::empty(py));
        for (mean, err) in images {
            means.append(image_array(py, mean, w, h)?)?;
            errors.append(image_array(py, err, w, h)?)?;
        }
        out.set_item("images", means)?;
        out.set_item("stderr", errors)?;
        out.set_item("side_by_side", image_array(py, side.data, side.width, side.height)?)?;
        Ok(out)
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_render_convergence, m)?)?;
    m.add_function(wrap_pyfunction!(_render_compare, m)?)?;
    Ok(())
}
