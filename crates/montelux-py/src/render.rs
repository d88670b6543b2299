//! `montelux.render`, its result `Render` and the per-pass `RenderProgress`.
//!
//! Rendering runs with the GIL released on the engine's thread pool. After every pass the
//! GIL is re-acquired on the calling thread to call the user's callback and to check for
//! signals, so Ctrl-C (KeyboardInterrupt) stops a render cleanly after the current pass.

use std::path::PathBuf;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyKeyboardInterrupt, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use montelux::image::{self as img, WriteOptions};
use montelux::mc::estimate::fmt_sig;
use montelux::render::bands::{render_band, BandRunner};
use montelux::render::film::Reconstruction;
use montelux::render::lanes::Kernel;
use montelux::render::record::{record_attributes, settings as record_settings, RenderRecord, SampleRange};
use montelux::render::render_loop::render_with;
use montelux::render::{Progress, RenderOutput, RenderRequest, SamplerType, StopReason};

use crate::args::{check_scene_integrator, method_choice, positive_u32, seed_of};
use crate::errors::value_error;
use crate::scene::with_world;

// ---------------------------------------------------------------------------------------
// progress

/// The state of a render after a pass, as given to ``render(callback=...)``.
///
/// Not constructed directly. ``progress.as_dict()`` gives the fields as a dict.
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> seen = []
/// >>> r = ml.render(ml.Scene.cornell_box(res=16), spp=4, callback=seen.append)
/// >>> p = seen[-1]
/// >>> p.spp, p.spp_goal, p.samples == r.samples
/// (4.0, 4, True)
#[pyclass(name = "RenderProgress", module = "montelux", frozen)]
pub struct PyProgress {
    /// Passes done so far (1 after the first).
    #[pyo3(get, name = "pass")]
    pass_: u32,
    /// Image samples per pixel so far, the mean over pixels (a float).
    #[pyo3(get)]
    spp: f64,
    /// The per-pixel goal: `spp`, or `max_spp` under a target error.
    #[pyo3(get)]
    spp_goal: u32,
    /// Camera samples drawn so far, all pixels.
    #[pyo3(get)]
    samples: u64,
    /// Seconds since the render started.
    #[pyo3(get)]
    elapsed: f64,
    /// Camera samples per second so far.
    #[pyo3(get)]
    samples_per_second: f64,
    /// Under a target error, the fraction of pixels that reached it (else None).
    #[pyo3(get)]
    converged: Option<f64>,
    /// Estimated seconds left to the goal (or to the time limit).
    #[pyo3(get)]
    eta: f64,
}

#[pymethods]
impl PyProgress {
    /// The fields as a dict.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``pass``, ``spp``, ``spp_goal``, ``samples``, ``elapsed``,
    ///     ``samples_per_second``, ``converged`` and ``eta``.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> seen = []
    /// >>> r = ml.render(ml.Scene.cornell_box(res=16), spp=2, callback=seen.append)
    /// >>> sorted(seen[0].as_dict())[:3]
    /// ['converged', 'elapsed', 'eta']
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let d = pyo3::types::PyDict::new(py);
        d.set_item("pass", self.pass_)?;
        d.set_item("spp", self.spp)?;
        d.set_item("spp_goal", self.spp_goal)?;
        d.set_item("samples", self.samples)?;
        d.set_item("elapsed", self.elapsed)?;
        d.set_item("samples_per_second", self.samples_per_second)?;
        d.set_item("converged", self.converged)?;
        d.set_item("eta", self.eta)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        let conv = self.converged.map(|c| format!(", converged={:.1}%", 100.0 * c)).unwrap_or_default();
        format!(
            "RenderProgress(pass={}, spp={}/{}, samples={}, elapsed={:.2}s, {}/s{conv}, eta={:.1}s)",
            self.pass_,
            fmt_sig(self.spp, 4),
            self.spp_goal,
            self.samples,
            self.elapsed,
            fmt_sig(self.samples_per_second, 3),
            self.eta
        )
    }
}

impl From<&Progress> for PyProgress {
    fn from(p: &Progress) -> Self {
        PyProgress {
            pass_: p.pass,
            spp: p.spp,
            spp_goal: p.spp_goal,
            samples: p.samples,
            elapsed: p.elapsed,
            samples_per_second: p.samples_per_second,
            converged: p.converged,
            eta: p.eta,
        }
    }
}

/// Call the callback with the progress: Ok(false) when it asks to stop (returns a falsy
/// value other than None).
fn call_back(py: Python<'_>, callback: &Py<PyAny>, p: &Progress) -> PyResult<bool> {
    let r = callback.bind(py).call1((PyProgress::from(p),))?;
    Ok(r.is_none() || r.is_truthy()?)
}

// ---------------------------------------------------------------------------------------
// Render

fn stop_token(s: StopReason) -> &'static str {
    match s {
        StopReason::SamplesReached => "spp_reached",
        StopReason::TargetErrorReached => "target_error_reached",
        StopReason::MaxSamplesReached => "max_spp_reached",
        StopReason::TimeLimit => "time_limit",
        StopReason::Cancelled => "cancelled",
    }
}

/// A finished render: the image with its per-pixel standard error and sample count.
///
/// Not constructed directly: ``render`` returns it. In Jupyter it shows as the tone-mapped
/// image (PNG, sRGB, clamped). ``repr(r)`` summarises the render (size, method, spp,
/// samples, time, why it stopped, mean relative standard error).
///
/// See Also
/// --------
/// render : Makes it.
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> r = ml.render(ml.Scene.cornell_box(res=32), spp=4)
/// >>> r.image.shape, r.image.dtype, r.stderr.shape, r.spp.shape
/// ((32, 32, 3), dtype('float32'), (32, 32, 3), (32, 32))
/// >>> r.width, r.height, r.stop_reason, r.method
/// (32, 32, 'spp_reached', 'path (max_depth 8)')
/// >>> r.save("box.exr")
#[pyclass(name = "Render", module = "montelux", frozen)]
pub struct PyRender {
    out: RenderOutput,
    /// Which scene, settings and samples (render/record.rs): written into a saved EXR so
    /// that it can be resumed or merged; None for an integrator of several films.
    record: Option<(u64, String, Vec<SampleRange>)>,
    /// `method`'s text.
    method: String,
    image: Py<PyAny>,
    stderr: Py<PyAny>,
    spp: Py<PyAny>,
    /// `denoised`, once asked for (montelux/denoising.py).
    denoised: std::sync::OnceLock<Py<PyAny>>,
}

impl PyRender {
    fn with_record(mut self, record: Option<(u64, String, Vec<SampleRange>)>) -> PyRender {
        self.record = record;
        self
    }

    fn new(py: Python<'_>, out: RenderOutput) -> PyResult<PyRender> {
        let (w, h) = (out.film.width as usize, out.film.height as usize);
        let image = PyArray1::from_vec(py, out.film.mean_rgb()).reshape([h, w, 3])?.into_any().unbind();
        let stderr = PyArray1::from_vec(py, out.film.stderr_rgb()).reshape([h, w, 3])?.into_any().unbind();
        let spp = PyArray1::from_vec(py, out.film.counts()).reshape([h, w])?.into_any().unbind();
        let method = out.method.name();
        Ok(PyRender { out, record: None, method, image, stderr, spp, denoised: Default::default() })
    }

    fn mean_spp(&self) -> String {
        let m = self.out.film.total_samples() as f64 / (self.out.film.width as f64 * self.out.film.height as f64).max(1.0);
        if m.fract() == 0.0 {
            format!("{m}")
        } else {
            fmt_sig(m, 4)
        }
    }
}

#[pymethods]
impl PyRender {
    /// Mean radiance per pixel, (height, width, 3) float32, linear sRGB, top row first. The
    /// same array on every access (as are `stderr` and `spp`); `save` and `_repr_png_` use
    /// the render's own values, whatever is done to it.
    #[getter]
    fn image(&self, py: Python<'_>) -> Py<PyAny> {
        self.image.clone_ref(py)
    }
    /// Standard error of each pixel's mean, (height, width, 3) float32 (0 where a pixel has
    /// fewer than 2 samples).
    #[getter]
    fn stderr(&self, py: Python<'_>) -> Py<PyAny> {
        self.stderr.clone_ref(py)
    }
    /// Image samples per pixel, (height, width) uint32.
    #[getter]
    fn spp(&self, py: Python<'_>) -> Py<PyAny> {
        self.spp.clone_ref(py)
    }
    /// Every channel the render's EXR holds, by name: (height, width) float32 arrays.
    /// ``R G B`` (the image), for the ``aov`` and ``moment`` integrators their channels as
    /// Mitsuba 3 names them (``dd.y.T``, ``nn.X``, ``m2_<name>.X``, …), and, with error bars,
    /// ``stderr.<channel>`` for each and ``spp``. A new dict on every access.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> r = ml.render(ml.Scene.cornell_box(res=8), spp=2)
    /// >>> sorted(r.channels)
    /// ['B', 'G', 'R', 'spp', 'stderr.B', 'stderr.G', 'stderr.R']
    #[getter]
    fn channels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let image = self.out.to_image(self.out.film.has_error_bars()).map_err(|e| value_error(format!("the render's channels: {e}")))?;
        let (w, h, c) = (image.width, image.height, image.channels.len());
        let out = PyDict::new(py);
        for (k, name) in image.channels.iter().enumerate() {
            let plane: Vec<f32> = image.data.iter().skip(k).step_by(c).copied().collect();
            out.set_item(name, PyArray1::from_vec(py, plane).reshape([h, w])?)?;
        }
        Ok(out)
    }
    /// The render denoised by Open Image Denoise, guided by its albedo and normal films:
    /// BIASED (a ``Denoised``: ``.image``, and the trust map ``.error``, ``.z``,
    /// ``.untrusted``; see ``montelux.denoising``). Made once, on first access, for a render
    /// made with ``denoise=True``; ``save`` then also writes its EXR layer
    /// ``denoised_biased.*``. The render's own ``image`` and ``stderr`` are unchanged.
    ///
    /// Raises
    /// ------
    /// ImportError
    ///     Naming the extra, without ``pip install montelux[denoise]``.
    /// ValueError
    ///     For a render made without ``denoise=True`` (``ml.denoise(render, scene)`` renders
    ///     the feature films it needs).
    #[getter]
    fn denoised(slf: &Bound<'_, Self>) -> PyResult<Py<PyAny>> {
        let py = slf.py();
        if let Some(d) = slf.get().denoised.get() {
            return Ok(d.clone_ref(py));
        }
        let d = py.import("montelux.denoising")?.call_method1("denoise", (slf,))?.unbind();
        let _ = slf.get().denoised.set(d.clone_ref(py));
        Ok(d)
    }
    /// Image width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.out.film.width
    }
    /// Image height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.out.film.height
    }
    /// Wall-clock seconds the render took.
    #[getter]
    fn time(&self) -> f64 {
        self.out.seconds
    }
    /// Camera samples drawn (all pixels; under `adaptive`, the deciding samples included).
    #[getter]
    fn samples(&self) -> u64 {
        self.out.samples
    }
    /// Camera samples per second of wall-clock time.
    #[getter]
    fn samples_per_second(&self) -> f64 {
        self.out.samples_per_second()
    }
    /// Why the render stopped: "spp_reached", "target_error_reached", "max_spp_reached",
    /// "time_limit" or "cancelled".
    #[getter]
    fn stop_reason(&self) -> &'static str {
        stop_token(self.out.stop)
    }
    /// Number of passes the render took (the callback is called after each).
    #[getter]
    fn passes(&self) -> u32 {
        self.out.passes
    }
    /// Under a target error, the fraction of pixels that reached it; else None.
    #[getter]
    fn converged(&self) -> Option<f64> {
        self.out.converged
    }
    /// Mean over pixels of the relative standard error of luminance s_Y/Y (pixels with Y > 0).
    #[getter]
    fn mean_relative_stderr(&self) -> f64 {
        self.out.film.mean_relative_stderr()
    }
    /// The estimator used, e.g. "path (max_depth 8)" or "direct (mis)".
    #[getter]
    fn method(&self) -> String {
        self.method.clone()
    }
    /// The kernel that ran the camera samples: ``"lanes"`` (sixteen paths per instruction) or
    /// ``"scalar"`` (one path at a time); see ``render``'s ``kernel``.
    #[getter]
    fn kernel(&self) -> &'static str {
        self.out.kernel.name()
    }

    /// Write the render to an image file, atomically, in the format of its extension.
    ///
    /// ``.exr`` stores ``R G B`` plus ``stderr.R stderr.G stderr.B`` and ``spp`` (all
    /// float32; ``R G B`` only for a render made with ``error_bars=False``, as
    /// ``montelux render --no-error-bars`` writes it); ``.pfm`` the colour only; ``.png`` the colour multiplied by
    /// ``2**exposure``, sRGB-encoded and clamped to [0, 1].
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///     The file to write: ``.exr``, ``.pfm`` or ``.png``.
    /// exposure : float, default 0.0
    ///     PNG only: colour is multiplied by ``2**exposure``; finite.
    /// bit_depth : int, default 8
    ///     PNG only: 8 or 16 bits per sample.
    ///
    /// Returns
    /// -------
    /// None
    ///
    /// Raises
    /// ------
    /// OSError
    ///     Naming the file, when it cannot be written.
    /// ValueError
    ///     Naming the file, for an unknown extension or a bad ``bit_depth``; or for a
    ///     non-finite ``exposure``.
    ///
    /// Examples
    /// --------
    /// >>> import montelux as ml
    /// >>> r = ml.render(ml.Scene.cornell_box(res=16), spp=2)
    /// >>> r.save("box.exr")
    /// >>> ml.read_image("box.exr")[1]
    /// ['R', 'G', 'B', 'spp', 'stderr.R', 'stderr.G', 'stderr.B']
    /// >>> r.save("box.png", exposure=0.5)
    #[pyo3(signature = (path, exposure=0.0, bit_depth=8))]
    fn save(&self, py: Python<'_>, path: PathBuf, exposure: f32, bit_depth: u8) -> PyResult<()> {
        if !exposure.is_finite() {
            return Err(value_error(format!("`exposure` must be finite, got {exposure}")));
        }
        let exr = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("exr"));
        let with_error = exr && self.out.film.has_error_bars();
        let mut image = self.out.to_image(with_error).map_err(|e| value_error(format!("{}: {e}", path.display())))?;
        if let (true, Some(d)) = (exr, self.denoised.get()) {
            // the denoised layer beside the unbiased image (montelux/denoising.py)
            let mut channels = Vec::new();
            for (name, plane) in d.bind(py).getattr("channels")?.cast::<PyDict>()?.iter() {
                let plane = py.import("numpy")?.call_method1("ascontiguousarray", (plane, "float32"))?.call_method1("reshape", (-1,))?;
                let plane = plane.cast::<PyArray1<f32>>().map_err(|e| value_error(format!("the denoised layer: {e}")))?;
                channels.push((name.extract::<String>()?, plane.readonly().as_slice().map_err(|e| value_error(e.to_string()))?.to_vec()));
            }
            let denoised = montelux_cli::denoise::Denoised { channels, summary: String::new() };
            image = montelux_cli::denoise::with_channels(&image, &denoised).map_err(|e| value_error(format!("{}: {e}", path.display())))?.0;
        }
        let options = WriteOptions { exposure, png_bit_depth: bit_depth };
        let attributes = match (&self.record, exr) {
            (Some((scene, settings, samples)), true) => record_attributes(*scene, settings, samples, &self.out.film),
            _ => Vec::new(),
        };
        py.detach(|| img::write_images_with(&[(&path, &image, &options)], &attributes)).map_err(crate::image::to_py)
    }

    /// PNG bytes of the tone-mapped image: the engine's PNG, as `save("….png")` writes it
    /// (sRGB, clamped, 8 bits; a NaN pixel is a ValueError): how Jupyter displays a Render.
    fn _repr_png_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let name = std::path::Path::new("render.png");
        let image = self.out.to_image(false).map_err(|e| value_error(format!("cannot show the render as PNG: {e}")))?;
        let bytes = img::encode_png(name, &image, &WriteOptions::default()).map_err(|e| value_error(format!("cannot show the render as PNG: {e}")))?;
        Ok(PyBytes::new(py, &bytes))
    }

    fn __repr__(&self) -> String {
        let o = &self.out;
        let conv = o.converged.map(|c| format!(", {:.1}% of pixels at the target error", 100.0 * c)).unwrap_or_default();
        format!(
            "Render({}×{}, {}, {} spp (min {}), {} samples in {:.3} s ({} samples/s, {} passes), stopped: {}{conv}, mean relative stderr {:.3}%)",
            o.film.width,
            o.film.height,
            self.method,
            self.mean_spp(),
            o.film.min_spp(),
            o.samples,
            o.seconds,
            fmt_sig(o.samples_per_second(), 3),
            o.passes,
            o.stop.describe(),
            100.0 * o.film.mean_relative_stderr()
        )
    }
}

/// Render a scene by Monte Carlo; every pixel carries its own error bar.
///
/// Rendering runs in progressive passes on the engine's thread pool, without the GIL.
/// The image depends only on ``seed`` and the options, not on ``threads`` or timing.
/// Passes are never cut short, so a render stopped by a time limit, the callback or
/// Ctrl-C has its true per-pixel counts.
///
/// Parameters
/// ----------
/// scene : Scene, optional
///     The scene (``load_scene(path)`` or ``Scene.cornell_box()``). Default: the built-in
///     Cornell box.
/// spp : int, optional
///     Samples per pixel (≥ 1). Default: the scene's sample count; with ``time_limit``
///     and no ``spp``, the render goes on until the time is spent.
/// integrator : {"path", "direct", "volpath", "volpathmis", "ptracer"}, optional
///     ``"path"``: path tracing with next-event estimation, MIS and Russian roulette;
///     ``"direct"``: direct illumination only. Default: the scene's own, or ``"direct"``
///     when a ``strategy`` is given.
/// strategy : str, optional
///     How ``"direct"`` samples the light: ``"hemisphere-uniform"`` (pdf 1/2π),
///     ``"hemisphere-cosine"`` (cos θ/π), ``"bsdf"``, ``"light"`` (points on the
///     emitters) or ``"mis"`` (light + BSDF, power heuristic). Implies ``"direct"``;
///     default: the scene's, else ``"mis"``.
/// max_depth : int, optional
///     For ``"path"``: the longest path, Mitsuba's meaning (1: emitters only, 2: direct
///     light, −1: unbounded). Default: the scene's.
/// rr_depth : int, optional
///     For ``"path"``: the depth from which Russian roulette may end paths (≥ 1).
///     Default: the scene's.
/// seed : int, optional
///     Seed of the samples (an integer in [0, 2**64)). Default: the scene's sampler seed
///     (Mitsuba's default is 0).
/// sampler : {"independent", "sobol"}, optional
///     The camera samples: ``"independent"`` (i.i.d.) or ``"sobol"`` (Owen-scrambled
///     Sobol nets per pixel: lower error at equal spp; the error bars, which assume
///     independent samples, are then conservative). Default: the scene's sampler
///     (``independent`` → independent; ``stratified``, ``multijitter``, ``ldsampler``,
///     ``orthogonal`` → sobol).
/// threads : int, optional
///     Worker threads (≥ 1). Default: all cores.
/// target_error : float, optional
///     Stop when the 95% CI half-width of a pixel's luminance, relative to its value
///     (floor: 1% of the image mean), is at most this for ``target_fraction`` of the
///     pixels, or at ``max_spp``. E.g. 0.02 for ±2%. Convergence is tested at fixed
///     sample counts (16, then 25% more each time), not by the clock: the same seed gives
///     the same image, with or without ``adaptive``, on any number of threads.
/// target_fraction : float, optional
///     With ``target_error`` only: the fraction of pixels that must reach it, in (0, 1].
///     Default 0.95.
/// max_spp : int, optional
///     With ``target_error`` only: the most samples per pixel. Default: ``spp`` if given,
///     else 65536.
/// adaptive : bool, default False
///     With ``target_error`` only: converged pixels stop taking samples. To keep the image
///     unbiased, samples of odd index only decide convergence and the image is made of
///     the even ones.
/// reconstruction : {"splat", "sampled"}, optional
///     Default ``"splat"`` (``"sampled"`` with ``denoise``). ``"splat"`` (Mitsuba's film):
///     every sample is weighted into all pixels its filter
///     reaches, which lowers per-pixel noise but correlates neighbours (the per-pixel
///     ``stderr`` stays right; a sum over pixels has more variance than the sum of
///     theirs). ``"sampled"``: filter importance sampling, every pixel a plain mean of its
///     own samples, independent of its neighbours.
/// kernel : {"auto", "scalar", "lanes"}, default "auto"
///     Which kernel runs the camera samples. ``"lanes"``: sixteen paths per instruction
///     (AVX-512 or AVX2, picked at run time; portable SIMD elsewhere), for the ``path`` integrator and ``direct`` by
///     ``mis`` with one emitter and one bsdf sample (as the path of max_depth 2; any
///     sampler, adaptive or not, any sensor and scene: diffuse vertices on the SIMD lanes,
///     every other vertex by the scalar code for its lane), ``direct`` by light samples
///     only on lanes too, by its direction strategies with its camera rays on lanes and
///     its shading lane by lane, refused for other integrators; ``"scalar"``: one path at a time, every feature, the readable
///     reference. ``"auto"``: ``"lanes"`` for those renders where every light is sampled on lanes (constant area lights
///     on meshes) or is a point, spot or directional light, and half the view or more is
///     diffuse (or open sky without an environment), else ``"scalar"``. The two compute the same estimator from the same
///     random numbers (images equal to float rounding); ``Render.kernel`` says which ran.
/// time_limit : float, optional
///     A budget in seconds (> 0): without ``spp`` the render runs until it is spent, with
///     ``spp`` it stops at whichever comes first. The last pass is sized to end at the
///     limit; the image keeps its true per-pixel counts. Where the time stops a render
///     depends on the machine, so a render stopped by it (``stop_reason ==
///     "time_limit"``) is reproducible only up to where it stopped.
/// error_bars : bool, default True
///     ``False`` keeps only the film's first moments (32 bytes a pixel instead of 64, for
///     very large images): ``stderr`` is then NaN. A ``target_error`` render that is not
///     ``adaptive`` needs them and keeps them.
/// callback : callable, optional
///     Called after every pass with a ``RenderProgress``. Returning ``False`` (any falsy
///     value but ``None``) stops the render after that pass (``stop_reason ==
///     "cancelled"``); if it raises, the render stops and the exception propagates.
/// resume : str or path, optional
///     Go on with a render saved by ``Render.save`` (an EXR of the same scene, parameters
///     and settings): its seed and its next sample indices, up to ``spp`` (or for
///     ``time_limit``); the result holds all its samples. Renders of other scenes or
///     settings are refused, naming why.
/// denoise : bool, default False
///     (``montelux.render``) Also render the films a denoiser is guided by, after the image:
///     albedo and normal (at most 8 spp), the directly seen emission (the image's own
///     samples of it) and, with the ``sampled`` film, that emission converged at the
///     emitters' edges; ``Render.denoised`` then gives the image denoised by Open Image
///     Denoise, BIASED and labelled so, with a trust map (``montelux.denoising``). The image
///     itself is unchanged. ``reconstruction`` defaults to ``"sampled"`` then (the denoiser
///     keeps the splatting film's correlated noise as if it were texture). Needs ``pip
///     install montelux[denoise]``; ``error_bars=False`` is refused with it.
/// client : distributed.Client, optional
///     Render on a Dask cluster (``pip install montelux[distributed]``): each pass is cut
///     into bands of tile rows, rendered by the workers from the scene the client sends
///     them once (they need not share its files), and merged in a fixed order, so the
///     image, standard errors and spp equal those of the same call without ``client``, bit
///     for bit. A lost worker costs only its tasks (Dask runs them again); progress,
///     ``callback`` and Ctrl-C work as on one machine. ``threads`` is then refused (each
///     worker renders on its own threads).
///
/// Returns
/// -------
/// Render
///     ``.image``, ``.stderr`` (H, W, 3) and ``.spp`` (H, W), with ``.save()``,
///     ``.stop_reason``, ``.time`` and more.
///
/// Raises
/// ------
/// ValueError
///     Naming the parameter, for a bad option (e.g. ``max_spp`` or ``adaptive`` without
///     ``target_error``, ``strategy`` with ``integrator="path"``), and with the engine's
///     "... is not supported yet" for a scene the renderer cannot evaluate.
/// TypeError
///     If ``scene`` is not a ``Scene`` or ``callback`` is not callable.
/// KeyboardInterrupt
///     On Ctrl-C, after the current pass; the partial render is kept as the exception's
///     ``render`` attribute (in Jupyter: ``sys.last_value.render``).
///
/// See Also
/// --------
/// Scene.radiance : One radiance estimate instead of an image.
/// convergence : RMSE against spp and time.
/// compare : Direct-lighting strategies side by side.
///
/// Notes
/// -----
/// A progress bar with tqdm::
///
///     from tqdm.auto import tqdm
///     with tqdm(unit="spp") as bar:
///         def show(p):
///             bar.total = p.spp_goal
///             bar.update(p.spp - bar.n)
///         r = ml.render(scene, callback=show)
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> scene = ml.Scene.cornell_box(res=32)
/// >>> r = ml.render(scene, spp=4, seed=1)
/// >>> r.image.shape, r.stop_reason
/// ((32, 32, 3), 'spp_reached')
/// >>> r.save("box.exr")
///
/// Direct illumination by light sampling, stopping at a target error:
///
/// >>> r = ml.render(scene, strategy="light", target_error=0.5, max_spp=8, adaptive=True)
/// >>> r.method, r.stop_reason in ("target_error_reached", "max_spp_reached")
/// ('direct (light)', True)
#[pyfunction]
#[pyo3(signature = (scene=None, spp=None, *, integrator=None, strategy=None, max_depth=None, rr_depth=None, seed=None, sampler=None, threads=None, target_error=None, target_fraction=None, max_spp=None, adaptive=false, reconstruction="splat", time_limit=None, error_bars=true, callback=None, resume=None, features=false, kernel="auto", _runner=None))]
#[allow(clippy::too_many_arguments)]
fn render(
    py: Python<'_>,
    scene: Option<&Bound<'_, PyAny>>,
    spp: Option<i64>,
    integrator: Option<&str>,
    strategy: Option<&str>,
    max_depth: Option<i64>,
    rr_depth: Option<i64>,
    seed: Option<i128>,
    sampler: Option<&str>,
    threads: Option<i64>,
    target_error: Option<f64>,
    target_fraction: Option<f64>,
    max_spp: Option<i64>,
    adaptive: bool,
    reconstruction: &str,
    time_limit: Option<f64>,
    error_bars: bool,
    callback: Option<Bound<'_, PyAny>>,
    resume: Option<PathBuf>,
    features: bool,
    kernel: &str,
    _runner: Option<Bound<'_, PyAny>>,
) -> PyResult<PyRender> {
    // cheap checks first, before any scene work
    let spp = spp.map(|v| positive_u32("spp", v)).transpose()?;
    let max_spp = max_spp.map(|v| positive_u32("max_spp", v)).transpose()?;
    let threads = threads.map(|v| positive_u32("threads", v).map(|t| t as usize)).transpose()?;
    let seed = seed.map(seed_of).transpose()?;
    let reconstruction = Reconstruction::from_name(reconstruction)
        .ok_or_else(|| value_error(format!("`reconstruction` must be \"splat\" or \"sampled\", got {reconstruction:?}")))?;
    let sampler = sampler.map(|s| s.parse::<SamplerType>().map_err(|e| value_error(format!("`sampler`: {e}")))).transpose()?;
    let kernel = Kernel::from_name(kernel).ok_or_else(|| value_error(format!("`kernel` must be \"auto\", \"scalar\" or \"lanes\", got {kernel:?}")))?;
    let choice = method_choice(integrator, strategy, max_depth, rr_depth)?;
    if let Some(cb) = &callback {
        if !cb.is_callable() {
            return Err(PyTypeError::new_err("`callback` must be callable (it is called with a RenderProgress after every pass)"));
        }
    }
    let record = match &resume {
        Some(path) => Some(py.detach(|| RenderRecord::read(path)).map_err(|e| value_error(format!("`resume`: {e}")))?),
        None => None,
    };
    let request = RenderRequest {
        method: choice,
        spp,
        seed,
        sampler,
        threads,
        time_limit,
        target_error,
        target_fraction,
        max_spp,
        adaptive,
        reconstruction: Some(reconstruction),
        without_error_bars: !error_bars,
        features,
        kernel: Some(kernel),
    };
    let mut request = request;
    if let (Some(r), None) = (&record, request.seed) {
        request.seed = r.seed();
    }
    let fingerprint = scene_fingerprint(py, scene)?;

    with_world(py, scene, |world| {
        check_scene_integrator(world, &request.method)?;
        let options = request.resolve(world).map_err(|e| value_error(e.to_string()))?;
        let resume_film = match &record {
            Some(r) => Some(r.resume_film(fingerprint, world, &options).map_err(|e| value_error(format!("`resume`: {e}")))?),
            None => None,
        };
        let settings = record_settings(world, &options);

        let callback = callback.map(Bound::unbind);
        // the first exception of the callback or the runner, raised once the render is back
        let error: std::sync::Mutex<Option<PyErr>> = std::sync::Mutex::new(None);
        let runner = match &_runner {
            Some(r) => Some((r.getattr("bands")?.extract::<usize>()?, r.getattr("pass_seconds")?.extract::<f64>()?, r.clone().unbind())),
            None => None,
        };
        let request_text = request.to_text();
        let result = py.detach(|| {
            let mut progress = |p: &Progress| -> bool {
                Python::attach(|py| {
                    if let Some(cb) = &callback {
                        match call_back(py, cb, p) {
                            Ok(true) => {}
                            Ok(false) => return false,
                            Err(e) => {
                                error.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(e);
                                return false;
                            }
                        }
                    }
                    if let Err(e) = py.check_signals() {
                        error.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(e);
                        return false;
                    }
                    true
                })
            };
            match &runner {
                None => render_with(world, &options, None, resume_film, &mut progress),
                Some((bands, pass_seconds, runner)) => {
                    // each pass's band tasks go to the Python runner (the Dask client), which
                    // returns their results in order
                    let execute = |tasks: Vec<Vec<u8>>| -> Option<Vec<Vec<u8>>> {
                        Python::attach(|py| {
                            let list: Vec<Bound<'_, PyBytes>> = tasks.iter().map(|t| PyBytes::new(py, t)).collect();
                            let got = runner.call1(py, (request_text.as_str(), list)).and_then(|r| r.extract::<Vec<Vec<u8>>>(py));
                            match got {
                                Ok(results) => Some(results),
                                Err(e) => {
                                    error.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(e);
                                    None
                                }
                            }
                        })
                    };
                    let mut band_runner = BandRunner { bands: *bands, pass_seconds: *pass_seconds, execute };
                    render_with(world, &options, Some(&mut band_runner), resume_film, &mut progress)
                }
            }
        });
        let error = error.into_inner().unwrap_or_else(|p| p.into_inner());
        let out = result.map_err(|e| value_error(e.to_string()))?;
        let record = out.channels.is_radiance_only().then(|| {
            let until = if out.film.adaptive { out.film.tiles.iter().flat_map(|t| t.next_sample.iter().copied()).max().unwrap_or(0) } else { out.film.samples };
            (fingerprint, settings, vec![SampleRange { seed: options.seed, from: 0, until }])
        });
        let r = PyRender::new(py, out)?.with_record(record);
        match error {
            None => Ok(r),
            Some(e) => {
                if e.is_instance_of::<PyKeyboardInterrupt>(py) {
                    // best effort: keep the partial render on the exception
                    if let Ok(obj) = Bound::new(py, r) {
                        let _ = e.value(py).setattr("render", obj);
                    }
                }
                Err(e)
            }
        }
    })
}

/// The fingerprint of a `scene` argument (default: the built-in Cornell box).
fn scene_fingerprint(py: Python<'_>, scene: Option<&Bound<'_, PyAny>>) -> PyResult<u64> {
    let fp = match scene.and_then(|s| s.cast::<crate::scene::PyScene>().ok()) {
        Some(s) => {
            let scene = s.get();
            py.detach(|| scene.fingerprint())
        }
        None => montelux::scene::Scene::cornell_box_with(&[]).map_err(|e| e.to_string()).and_then(|s| s.fingerprint()),
    };
    fp.map_err(value_error)
}

/// Merge renders saved by montelux (EXR files of one scene and settings, made with other
/// seeds or disjoint sample ranges) into one, exactly.
///
/// The merged render is the render of all their samples: each pixel's estimate and standard
/// error are those of the union of the samples (the films' sums fold exactly, as the
/// renderer folds its own tiles), and its ``spp`` the sum. Renders of different scenes
/// (their files and parameters), of different settings (size, film, filter, sampler,
/// estimator) or holding the same samples twice are refused, naming why.
///
/// Parameters
/// ----------
/// *paths : str or path
///     Two or more EXR files written by ``Render.save`` or ``montelux render``.
/// output : str or path, optional
///     Where to write the merged render (an ``.exr``, which can be merged or resumed again).
///
/// Returns
/// -------
/// Render
///     The merged render (``time``, ``samples`` and ``passes`` are 0: nothing was rendered).
///
/// Raises
/// ------
/// ValueError
///     Naming the file and the reason, for a file montelux did not render or renders that
///     cannot be merged.
///
/// Examples
/// --------
/// >>> import montelux as ml
/// >>> scene = ml.Scene.cornell_box(res=16)
/// >>> ml.render(scene, spp=4, seed=1).save("a.exr")
/// >>> ml.render(scene, spp=4, seed=2).save("b.exr")
/// >>> m = ml.merge("a.exr", "b.exr", output="ab.exr")
/// >>> int(m.spp.min())
/// 8
#[pyfunction]
#[pyo3(signature = (*paths, output=None))]
fn merge(py: Python<'_>, paths: Vec<PathBuf>, output: Option<PathBuf>) -> PyResult<PyRender> {
    if paths.len() < 2 {
        return Err(value_error(format!("merge needs two or more renders, got {}", paths.len())));
    }
    let merged = py
        .detach(|| {
            let mut merged = RenderRecord::read(&paths[0])?;
            for p in &paths[1..] {
                let r = RenderRecord::read(p)?;
                merged.merge(&r).map_err(|e| format!("cannot merge {} into {}: {e}", p.display(), paths[0].display()))?;
            }
            Ok::<_, String>(merged)
        })
        .map_err(value_error)?;
    let record = (merged.scene, merged.settings.clone(), merged.samples.clone());
    let film = merged.film;
    let out = RenderOutput {
        film,
        stop: StopReason::SamplesReached,
        passes: 0,
        seconds: 0.0,
        samples: 0,
        converged: None,
        method: montelux::render::Method::Depth,
        films: Vec::new(),
        channels: Default::default(),
        kernel: montelux::render::lanes::Kernel::Scalar,
    };
    let mut r = PyRender::new(py, out)?.with_record(Some(record));
    r.method = format!("merged from {} renders", paths.len());
    if let Some(path) = output {
        r.save(py, path, 0.0, 8)?;
    }
    Ok(r)
}

/// Render one band task of a distributed render (montelux/render_distributed.py) on this
/// process: `request` is the render's request as text, `task` the band's bytes; returns the
/// result's bytes. Not part of the public API.
#[pyfunction]
#[pyo3(name = "_render_band", signature = (scene, request, task, threads=None))]
fn render_band_task<'py>(py: Python<'py>, scene: &Bound<'py, PyAny>, request: &str, task: &[u8], threads: Option<i64>) -> PyResult<Bound<'py, PyBytes>> {
    let threads = threads.map(|v| positive_u32("threads", v).map(|t| t as usize)).transpose()?;
    let request = RenderRequest::from_text(request).map_err(|e| value_error(e.to_string()))?;
    with_world(py, Some(scene), |world| {
        let options = request.resolve(world).map_err(|e| value_error(e.to_string()))?;
        let out = py.detach(|| render_band(world, &options, task, threads)).map_err(|e| value_error(e.to_string()))?;
        Ok(PyBytes::new(py, &out))
    })
}

/// The albedo and normal films of `scene` at `spp` (montelux/denoising.py, for a render that
/// has none): channel name → (height, width) float32. Not part of the public API.
#[pyfunction]
#[pyo3(name = "_render_features", signature = (scene, spp, seed=None, reconstruction="sampled"))]
fn render_features<'py>(py: Python<'py>, scene: &Bound<'py, PyAny>, spp: i64, seed: Option<i128>, reconstruction: &str) -> PyResult<Bound<'py, PyDict>> {
    let spp = positive_u32("spp", spp)?;
    let seed = seed.map(seed_of).transpose()?;
    let reconstruction = Reconstruction::from_name(reconstruction)
        .ok_or_else(|| value_error(format!("`reconstruction` must be \"splat\" or \"sampled\", got {reconstruction:?}")))?;
    with_world(py, Some(scene), |world| {
        let request = RenderRequest { spp: Some(spp), seed, reconstruction: Some(reconstruction), ..Default::default() };
        let mut options = request.resolve(world).map_err(|e| value_error(e.to_string()))?;
        options.channels = Default::default();
        let films = py.detach(|| montelux::render::render_loop::render_feature_films(world, &options, spp)).map_err(|e| value_error(e.to_string()))?;
        let out = PyDict::new(py);
        for (feature, film) in films {
            let (w, h) = (film.width as usize, film.height as usize);
            let mean = film.mean_rgb();
            for (k, suffix) in feature.suffixes().iter().enumerate() {
                let plane: Vec<f32> = mean.iter().skip(k).step_by(3).copied().collect();
                out.set_item(format!("{}.{suffix}", feature.layer()), PyArray1::from_vec(py, plane).reshape([h, w])?)?;
            }
        }
        Ok(out)
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(render_features, m)?)?;
    m.add_function(wrap_pyfunction!(render_band_task, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_class::<PyRender>()?;
    m.add_class::<PyProgress>()?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    Ok(())
}
