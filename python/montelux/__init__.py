"""montelux: Monte Carlo integration and light transport, with error bars on every
estimate.

    >>> import montelux as ml
    >>> est = ml.integrate(lambda x: 5 * x[:, 0] ** 4, domain=[(0, 1)], n=100_000, seed=1)
    >>> print(est)
    0.99691 ± 0.0042 (95% CI [0.98866, 1.0052], n=100000)

Integrands are vectorised: called with an array of shape (n, d), they return shape (n,)
or (n, k). Everything is computed by the Rust engine; this package re-exports it and adds
the convergence study and its plot.

    >>> import numpy as np
    >>> scene = ml.Scene.cornell_box(res=64)  # or ml.load_scene("scenes/veach-mis.xml", spp=64)
    >>> hits = scene.intersect(np.array([[0, 0, 3.9]]), np.array([[0, 0, -1]]))  # dict of arrays
    >>> r = ml.render(scene, spp=16)          # r.image, r.stderr (H, W, 3), r.spp (H, W)
    >>> r.save("box.exr")                     # R G B + stderr.R/G/B + spp channels
    >>> scene.irradiance([0, -0.99, 0], [0, 1, 0], n=4096)   # mean, stderr, ci() per channel
    EstimateRGB(mean=[0.6..., 0.5..., 0.2...], stderr=[...], n=4096)
    >>> fig = ml.convergence(scene, spp=(1, 4, 16)).plot()   # RMSE vs spp and time, slopes
    >>> table = ml.compare(scene, spp=16).table              # direct-lighting strategies

Every public function and class documents itself: ``help(ml.integrate)``. The examples
above run as doctests (tests/test_docstrings.py), as do those of every docstring.
"""

from ._core import (
    Alias,
    Analytic,
    Discrete,
    Estimate,
    EstimateRGB,
    Integral,
    Piecewise1D,
    Piecewise2D,
    QuadratureResult,
    RejectionResult,
    Render,
    RenderProgress,
    Scene,
    integrate,
    load_scene,
    merge,
    points,
    quadrature,
    read_image,
    rejection_sample,
    warp,
    write_image,
)
from .integral_convergence import ConvergenceStudy, convergence_study
from .render_api import render

# integrals: convergence_study (integral_convergence.py); scenes: convergence (render_study.py)
from .render_study import RenderConvergence, StrategyComparison, compare, convergence

__all__ = [
    "Alias",
    "Analytic",
    "ConvergenceStudy",
    "Discrete",
    "Estimate",
    "EstimateRGB",
    "Integral",
    "Piecewise1D",
    "Piecewise2D",
    "QuadratureResult",
    "RejectionResult",
    "Render",
    "RenderConvergence",
    "RenderProgress",
    "Scene",
    "StrategyComparison",
    "compare",
    "convergence",
    "convergence_study",
    "integrate",
    "load_scene",
    "merge",
    "points",
    "quadrature",
    "read_image",
    "rejection_sample",
    "render",
    "warp",
    "write_image",
]

__version__ = "0.1.0"
