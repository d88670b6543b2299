"""Denoising with Intel's Open Image Denoise on the CPU (``pip install montelux[denoise]``
brings the ``pyoidn`` wheel, which bundles the library and its trained weights), guided by
the render's albedo and normal films, and a trust map that says where the result can be
believed.

A denoised image is **biased**: it trades the render's noise for an error that its standard
errors do not describe. So it is kept apart from the render and labelled wherever it goes:
the class is ``Denoised`` (its repr says BIASED), the EXR layer ``denoised_biased.*``, the PNG
``<stem>.denoised_biased.png``. The render's own image and error bars are never changed.

The denoiser is given the image less its directly seen emission (the ``emission`` film: the
image's own samples of the emitters and environment met before the first non-specular
surface, so the difference is exact sample for sample) and the emission is added back from
the ``emission_fine`` film (the same, converged at an emitter's antialiased edges): emitters
never pass through the network, which would blur their brightness into their neighbours.

The trust map compares the denoised value d with the render's unbiased estimate x, in
luminance, against the pixel's standard error s (the error bar of x): x = truth + noise of
spread s, so z = (d − x)/s is N(0, 1)-like where the denoiser is right and large where it
moved the pixel further than the noise can explain. From it:

* ``error``: an estimate of |d − truth|, √max(0, (d − x)² − s²) (the expected (d − x)² is
  the denoiser's squared error plus s² when the two are independent);
* ``z``: the signed z-score;
* ``untrusted``: |z| > ``Z_UNTRUSTED`` (2): the denoiser moved the pixel by more than twice
  its error bar. Where the denoiser is right about 5% of pixels are flagged by their noise
  alone; where its error is 3 error bars or more, about 85% or more are.

The luminance's standard error is taken as Σ ℓ_c s_c (the bound for fully correlated
channels, which a path's R, G, B nearly are), and floored at 10⁻³ of the pixel's value (or
of 1% of the image's mean) so that a noise-free pixel (s = 0: a constant background) is not
flagged for the denoiser's rounding.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: The EXR layer and PNG suffix of a denoised image.
LAYER = "denoised_biased"
#: A pixel is untrusted when |z| exceeds this.
Z_UNTRUSTED = 2.0

_LUMINANCE = np.array([0.212671, 0.715160, 0.072169], dtype=np.float64)
_EXTRA = "pip install montelux[denoise]"


def _oidn() -> Any:
    try:
        import pyoidn
    except ImportError as e:
        raise ImportError(f"denoising needs Open Image Denoise's Python wheel: {_EXTRA} (it brings pyoidn)") from e
    return pyoidn


def available() -> None:
    """Raise ImportError naming the extra when the denoiser is not installed."""
    _oidn()


@dataclass(frozen=True, repr=False)
class Denoised:
    """A denoised render: BIASED, with a trust map (module ``montelux.denoising``).

    Made by ``denoise(render)`` or ``Render.denoised``; the render itself is unchanged.

    Attributes
    ----------
    image : ndarray
        (H, W, 3) float32, the denoised colour, linear sRGB. Biased.
    error : ndarray
        (H, W) float32, the estimated |denoised − truth| of luminance.
    z : ndarray
        (H, W) float32, (denoised − unbiased) / standard error, in luminance.
    untrusted : ndarray
        (H, W) bool, where |z| > 2: the denoiser moved the pixel further than its error bar
        allows.
    seconds : float
        Seconds the denoiser took (its prefilters included).
    how : str
        How it was made, e.g. "Open Image Denoise 2.5.1, albedo + normal (prefiltered)".
    channels : dict
        The EXR layer ``denoised_biased.R/G/B/error/z/untrusted``: name → (H, W) float32.

    Examples
    --------
    >>> import montelux as ml
    >>> d = ml.render(ml.Scene.cornell_box(res=16), spp=4, denoise=True).denoised
    >>> d.image.shape, "BIASED" in repr(d)
    ((16, 16, 3), True)
    >>> sorted(d.channels)[:3]
    ['denoised_biased.B', 'denoised_biased.G', 'denoised_biased.R']
    """

    image: np.ndarray
    error: np.ndarray
    z: np.ndarray
    untrusted: np.ndarray
    #: Seconds the denoiser took (prefilters included).
    seconds: float
    #: How it was made, e.g. "Open Image Denoise 2.5.1, albedo + normal, prefiltered".
    how: str
    #: Extra channels, as written to an EXR.
    channels: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def untrusted_fraction(self) -> float:
        """Fraction of pixels the trust map flags untrusted (a float in [0, 1])."""
        return float(self.untrusted.mean()) if self.untrusted.size else 0.0

    def __repr__(self) -> str:
        h, w = self.untrusted.shape
        return (
            f"Denoised({w}×{h}, BIASED — {self.how}; trust map: "
            f"{100 * self.untrusted_fraction:.1f}% of pixels untrusted; {self.seconds:.3f} s)"
        )

    def save(self, path: str | os.PathLike[str], exposure: float = 0.0) -> None:
        """Write the denoised image to a file, in the format of its extension.

        Parameters
        ----------
        path : str or os.PathLike
            ``.exr``: the layer ``denoised_biased.R/G/B`` with the trust map's channels;
            ``.png`` or ``.pfm``: the colour. Name the file so that it says biased: nothing
            here adds the label to a name you choose.
        exposure : float, default 0.0
            PNG only: colour is multiplied by ``2**exposure``.

        Returns
        -------
        None

        Examples
        --------
        >>> import montelux as ml
        >>> d = ml.render(ml.Scene.cornell_box(res=16), spp=4, denoise=True).denoised
        >>> d.save("box.denoised_biased.exr")
        >>> d.save("box.denoised_biased.png")
        """
        from . import _core

        p = os.fspath(path)
        if p.lower().endswith(".exr"):
            names = list(self.channels)
            planes = np.stack([self.channels[n] for n in names], axis=-1).astype(np.float32)
            _core.write_image(p, planes, channels=names)
        else:
            _core.write_image(p, self.image, exposure=exposure)
        return None

    def _repr_png_(self) -> bytes:
        import tempfile

        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "denoised.png")
            self.save(p)
            with open(p, "rb") as f:
                return f.read()


def _filter(
    oidn: Any, device: Any, images: dict[str, np.ndarray], what: str, quality: int, **flags: bool
) -> np.ndarray:
    """One run of OIDN's RT filter on `device`: `images` by slot (colour, albedo, normal), the
    output returned; `flags` are its boolean parameters (hdr, cleanAux)."""
    out = np.empty_like(next(iter(images.values())))
    flt = oidn.Filter(device, oidn.OIDN_FILTER_TYPE_RT)
    try:
        for slot, image in images.items():
            flt.set_image(slot, image, oidn.OIDN_FORMAT_FLOAT3)
        flt.set_image(oidn.OIDN_IMAGE_OUTPUT, out, oidn.OIDN_FORMAT_FLOAT3)
        for name, value in flags.items():
            flt.set_bool(name, value)
        flt.set_quality(quality)
        flt.commit()
        flt.execute()
        _check(oidn, device, what)
    finally:
        flt.release()
    return out


def _check(oidn: Any, device: Any, what: str) -> None:
    from pyoidn.capi import oidn_Capi, oidn_ffi

    message = oidn_ffi.new("const char**")
    code = int(oidn_Capi.oidnGetDeviceError(device._device, message))
    if code != 0:
        text = oidn_ffi.string(message[0]).decode("utf-8", "replace") if message[0] else ""
        raise RuntimeError(f"Open Image Denoise failed {what} (error {code}): {text}")


def trust(denoised: np.ndarray, noisy: np.ndarray, stderr: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The trust map of a denoised image against the unbiased one (module header):
    (error, z, untrusted), each (H, W)."""
    d = denoised.astype(np.float64) @ _LUMINANCE
    x = noisy.astype(np.float64) @ _LUMINANCE
    s = np.nan_to_num(stderr.astype(np.float64), nan=0.0) @ _LUMINANCE
    mean = float(np.abs(x).mean()) if x.size else 0.0
    s = np.maximum(s, 1e-3 * np.maximum(np.abs(x), 0.01 * mean) + 1e-30)
    diff = d - x
    z = diff / s
    error = np.sqrt(np.maximum(diff**2 - s**2, 0.0))
    untrusted = np.abs(z) > Z_UNTRUSTED
    return error.astype(np.float32), z.astype(np.float32), untrusted


def denoise_channels(channels: dict[str, np.ndarray], *, prefilter: bool = True, quality: str = "high") -> Denoised:
    """Denoise an image given by its channels (``R G B``, ``stderr.R/G/B``, ``albedo.R/G/B``,
    ``normal.X/Y/Z``, each (H, W)), as ``Render.channels`` or ``read_image`` give them."""
    oidn = _oidn()
    qualities = {"high": oidn.OIDN_QUALITY_HIGH, "balanced": oidn.OIDN_QUALITY_BALANCED, "fast": oidn.OIDN_QUALITY_FAST}
    if quality not in qualities:
        raise ValueError(f"`quality` must be one of {sorted(qualities)}, got {quality!r}")

    def stack(names: list[str], what: str) -> np.ndarray:
        missing = [n for n in names if n not in channels]
        if missing:
            raise ValueError(f"the image has no {what} ({', '.join(missing)})")
        return np.ascontiguousarray(np.stack([np.asarray(channels[n], dtype=np.float32) for n in names], axis=-1))

    color = stack(["R", "G", "B"], "colour")
    if not np.isfinite(color).all():
        raise ValueError("the image has non-finite pixels: Open Image Denoise needs finite colour")
    stderr = stack(["stderr.R", "stderr.G", "stderr.B"], "standard errors (render with error_bars=True)")
    has_albedo = all(f"albedo.{c}" in channels for c in "RGB")
    has_normal = all(f"normal.{c}" in channels for c in "XYZ")
    if not (has_albedo and has_normal):
        raise ValueError(
            "the image has no albedo and normal feature buffers: render it with denoise=True "
            "(montelux render --denoise), or give denoise() the scene to render them"
        )
    albedo = np.clip(stack(["albedo.R", "albedo.G", "albedo.B"], "albedo"), 0.0, 1.0)
    normal = np.clip(stack(["normal.X", "normal.Y", "normal.Z"], "normal"), -1.0, 1.0)
    # the directly seen emission (the render's own samples of it) is kept out of the
    # network's hands and added back: emitters and their edges stay as rendered
    emission = fine = None
    if all(f"emission.{c}" in channels for c in "RGB"):
        emission = stack(["emission.R", "emission.G", "emission.B"], "emission")
        fine = emission
        if all(f"emission_fine.{c}" in channels for c in "RGB"):
            fine = stack(["emission_fine.R", "emission_fine.G", "emission_fine.B"], "fine emission")
        if not (np.isfinite(emission).all() and np.isfinite(fine).all()):
            emission = fine = None
    reflected = color if emission is None else np.ascontiguousarray(np.maximum(color - emission, 0.0))
    start = time.perf_counter()
    device = oidn.Device()
    try:
        device.commit()
        _check(oidn, device, "starting its CPU device")
        if prefilter:
            # OIDN's advice for noisy guides: denoise each alone first, then call them clean
            albedo = _filter(
                oidn, device, {oidn.OIDN_IMAGE_ALBEDO: albedo}, "prefiltering the albedo", oidn.OIDN_QUALITY_HIGH
            )
            normal = _filter(
                oidn, device, {oidn.OIDN_IMAGE_NORMAL: normal}, "prefiltering the normal", oidn.OIDN_QUALITY_HIGH
            )
        images = {oidn.OIDN_IMAGE_COLOR: reflected, oidn.OIDN_IMAGE_ALBEDO: albedo, oidn.OIDN_IMAGE_NORMAL: normal}
        out = _filter(oidn, device, images, "denoising the image", qualities[quality], hdr=True, cleanAux=prefilter)
    finally:
        device.release()
    seconds = time.perf_counter() - start
    out = np.maximum(out, 0.0)
    if fine is not None:
        out = out + fine
    error, z, untrusted = trust(out, color, stderr)
    from pyoidn.version import oidn_version

    how = (
        f"Open Image Denoise {oidn_version}, albedo + normal{' (prefiltered)' if prefilter else ''}"
        f"{', emission kept' if emission is not None else ''}"
    )
    layer = {f"{LAYER}.{c}": out[..., k] for k, c in enumerate("RGB")}
    layer[f"{LAYER}.error"] = error
    layer[f"{LAYER}.z"] = z
    layer[f"{LAYER}.untrusted"] = untrusted.astype(np.float32)
    return Denoised(image=out, error=error, z=z, untrusted=untrusted, seconds=seconds, how=how, channels=layer)


def denoise(
    render: Any,
    scene: Any = None,
    *,
    prefilter: bool = True,
    quality: str = "high",
    features_spp: int | None = None,
) -> Denoised:
    """Denoise a render with Open Image Denoise, guided by its albedo and normal; BIASED.

    Parameters
    ----------
    render : Render, or str / path of an EXR montelux wrote
        A render made with ``denoise=True`` (or ``montelux render --denoise``) carries its
        albedo and normal films. One without them (a merged or resumed render, an older
        file) needs ``scene``.
    scene : Scene, optional
        The render's scene: its feature films (albedo, normal, emission) are rendered now
        when the render has none, with the render's spp and the ``sampled`` film (their
        samples are then not the image's own: the emission is subtracted only in
        expectation).
    prefilter : bool, default True
        Denoise the albedo and normal alone first (OIDN's advice for noisy guides), then
        treat them as clean.
    quality : {"high", "balanced", "fast"}, default "high"
        OIDN's quality setting.
    features_spp : int, optional
        With ``scene``: the image's samples per pixel the feature films are sized by
        (default: the render's mean spp).

    Returns
    -------
    Denoised
        ``.image`` (H, W, 3), BIASED, with the trust map ``.error``, ``.z``, ``.untrusted``
        (module ``montelux.denoising`` says how it is made and read).

    Raises
    ------
    ImportError
        Naming the extra (``pip install montelux[denoise]``) when pyoidn is missing.
    ValueError
        When the render has no feature buffers and no ``scene`` is given, or no error bars.

    Examples
    --------
    >>> import montelux as ml
    >>> r = ml.render(ml.Scene.cornell_box(res=32), spp=4, denoise=True)
    >>> d = ml.denoise(r)
    >>> d.image.shape, d.untrusted.shape
    ((32, 32, 3), (32, 32))
    """
    from . import _core

    available()
    if isinstance(render, (str, os.PathLike)):
        data, names = _core.read_image(os.fspath(render))
        channels = {n: data[..., k] for k, n in enumerate(names)}
    elif isinstance(render, _core.Render):
        channels = dict(render.channels)
    else:
        raise TypeError(f"`render` must be a Render or the path of an EXR montelux wrote, got {type(render).__name__}")
    if not all(f"albedo.{c}" in channels for c in "RGB") and scene is not None:
        spp = features_spp
        if spp is None:
            spp_plane = channels.get("spp")
            spp = int(max(np.ceil(float(np.mean(spp_plane))), 1)) if spp_plane is not None else 16
        h, w = channels["R"].shape
        features = _core._render_features(scene, spp)
        for name, plane in features.items():
            if plane.shape != (h, w):
                raise ValueError(f"the scene renders {plane.shape[1]}×{plane.shape[0]} pixels, the render has {w}×{h}")
            channels[name] = plane
    return denoise_channels(channels, prefilter=prefilter, quality=quality)


def _cli_denoise(names: list[str], width: int, height: int, data: Any) -> tuple[list[tuple[str, Any]], str]:
    """The command line's hook (``montelux render --denoise``): the rendered image's
    channels in, the denoised layer and a summary line out."""
    pixels = np.asarray(data, dtype=np.float32).reshape(height, width, len(names))
    d = denoise_channels({n: pixels[..., k] for k, n in enumerate(names)})
    summary = f"{d.how}, {d.seconds:.2f} s; trust map: {100 * d.untrusted_fraction:.1f}% of pixels untrusted"
    return [(n, np.ascontiguousarray(v, dtype=np.float32).ravel()) for n, v in d.channels.items()], summary
