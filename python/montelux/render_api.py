"""``montelux.render``: the engine's render (``_core.render``), on this machine or, given a
Dask ``client``, with its passes on a cluster (render_distributed.py); with ``denoise``, the
albedo and normal films a denoiser needs (denoising.py) rendered after the image."""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

from . import _core


def render(
    scene: _core.Scene | None = None,
    spp: int | None = None,
    *,
    integrator: str | None = None,
    strategy: str | None = None,
    max_depth: int | None = None,
    rr_depth: int | None = None,
    seed: int | None = None,
    sampler: str | None = None,
    threads: int | None = None,
    target_error: float | None = None,
    target_fraction: float | None = None,
    max_spp: int | None = None,
    adaptive: bool = False,
    reconstruction: str | None = None,
    time_limit: float | None = None,
    error_bars: bool = True,
    callback: Callable[[_core.RenderProgress], object] | None = None,
    resume: str | os.PathLike[str] | None = None,
    client: Any = None,
    denoise: bool = False,
    kernel: str = "auto",
) -> _core.Render:
    options: dict[str, Any] = dict(
        integrator=integrator,
        strategy=strategy,
        max_depth=max_depth,
        rr_depth=rr_depth,
        seed=seed,
        sampler=sampler,
        target_error=target_error,
        target_fraction=target_fraction,
        max_spp=max_spp,
        adaptive=adaptive,
        reconstruction=reconstruction,
        time_limit=time_limit,
        error_bars=error_bars,
        callback=callback,
        resume=resume,
        kernel=kernel,
    )
    if denoise:
        from .denoising import available

        if not error_bars:
            raise ValueError(
                "`denoise=True` needs the error bars (its trust map compares the denoised image with them): drop `error_bars=False`"
            )
        available()  # before the render: a missing extra is said at once
        options["features"] = True
    if reconstruction is None:
        # the denoiser takes the splatting film's shared (correlated) noise for texture and
        # keeps it; it needs each pixel's noise its own
        options["reconstruction"] = "sampled" if denoise else "splat"
    if client is None:
        return _core.render(scene, spp, threads=threads, **options)
    from .render_distributed import render_on

    return render_on(client, scene, spp, threads=threads, **options)


render.__doc__ = _core.render.__doc__
