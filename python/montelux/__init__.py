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

import inspect
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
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
    load_scene,
    merge,
    points,
    quadrature,
    read_image,
    rejection_sample,
    warp,
    write_image,
)
from .denoising import Denoised, denoise
from .integral_convergence import ConvergenceStudy, convergence_study
from .render_api import render

# integrals: convergence_study (integral_convergence.py); scenes: convergence (render_study.py)
from .render_study import RenderConvergence, StrategyComparison, compare, convergence

__all__ = [
    "Alias",
    "Analytic",
    "ConvergenceStudy",
    "Denoised",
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
    "denoise",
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


def integrate(
    f: Callable[[NDArray[np.float64]], ArrayLike],
    domain: Sequence[tuple[float, float]],
    n: int = 100_000,
    method: str = "independent",
    seed: int = 0,
    replicates: int = 8,
    target_abs_error: float | None = None,
    target_rel_error: float | None = None,
    max_n: int | None = None,
    density: object | None = None,
    points: ArrayLike | None = None,
    batch: int = 65_536,
    client: object | None = None,
) -> Integral:
    """Estimate the integral of ``f`` over a box by Monte Carlo or randomised QMC.

    The estimate is (1/N) Σ f(xᵢ)/p(xᵢ): p = 1/|B| for points spread over the box B by
    ``method``, or the pdf of ``density`` (importance sampling). Independent sampling
    reports s/√N over the N values f(xᵢ)/p(xᵢ). The randomised QMC methods (every method
    but ``"independent"``) take their error bar from ``replicates`` independent
    randomisations: the estimate is the mean of the replicate means, with standard error
    s_R/√R and a Student-t interval on R − 1 degrees of freedom. With a target error, the
    number of points grows until the reported standard error meets it or ``max_n`` is
    reached. The points are generated in Rust; only ``f`` runs in Python.

    Parameters
    ----------
    f : callable
        The vectorised integrand: called with a float64 array of shape (m, d), m ≤
        ``batch`` points of the domain (d = ``len(domain)``), it returns shape (m,), or
        (m, k) to estimate k integrals at once. Called once first at a single point (the
        domain's centre, or the first of ``points``) to learn k.
    domain : sequence of (float, float)
        The box [a₁, b₁] × … × [a_d, b_d] as d pairs (a, b), finite with a < b, e.g.
        ``[(0, 1)] * 3``.
    n : int, default 100000
        Number of integrand evaluations (with a target error: in the first round). For
        randomised QMC, ``n // replicates`` points per replicate (``"stratified"`` uses the
        largest grid of at most that many cells).
    method : str, default "independent"
        The points: ``"independent"`` (i.i.d. uniform; also ``"mc"``, ``"random"``),
        ``"stratified"`` (jittered; also ``"jittered"``), ``"lhs"`` (Latin hypercube; also
        ``"latin-hypercube"``), ``"halton"`` (randomly permuted digits), ``"sobol"``
        (Owen-scrambled) or ``"sobol-lms"`` (linear matrix scramble and digital shift: best
        on smooth low-dimensional integrands). With ``density`` they are the uniforms
        passed to ``density.sample``.
    seed : int, default 0
        Seed of the random numbers (an integer in [0, 2**64)); the same seed and options
        give the same estimate.
    replicates : int, default 8
        Independent randomisations for the randomised QMC methods (at least 2, and at most
        ``n``); not used by ``"independent"``.
    target_abs_error : float, optional
        Stop once the standard error (the largest over components) is at most this.
    target_rel_error : float, optional
        Stop once the standard error relative to |mean| (the largest over components) is
        at most this. With either target, independent sampling goes on drawing (at least
        doubling the count each round, more where the variance says so) and randomised QMC
        doubles the points per replicate; ``Integral.converged`` says whether it was met.
    max_n : int, optional
        Most evaluations of a target-error run (default ``max(2**30, n)``); must be ≥ ``n``.
    density : object, optional
        The importance-sampling density: a ``Piecewise1D``, ``Piecewise2D`` or ``Analytic``
        (evaluated natively), or any object with vectorised ``sample(u)`` (uniforms of
        shape (m, d), (m,) when d = 1, to points of the same shape) and ``pdf(x)`` (points to
        densities of shape (m,)). Its pdf is with respect to volume, must be positive and
        finite wherever it samples, and its dimension must be d.
    points : array_like, optional
        Given points of the domain, shape (m, d) (or (m,) when d = 1): the estimate is then
        (1/m) Σ f(xᵢ)/p(xᵢ) at exactly these points, with p as above (the lecture's worked
        example), and ``method``, ``seed``, ``replicates``, the targets and ``max_n`` are
        not used.
    batch : int, default 65536
        Most points per call of ``f`` (bounds the memory used).
    client : distributed.Client, optional
        Run the batches on this Dask cluster (``pip install montelux[distributed]``): they
        go to the workers as tasks (``montelux-integrate-batch-<i>`` on the dashboard), each
        a run of consecutive batches, and their estimates are merged here in index order,
        so the result is the same to the bit as without ``client`` for the same arguments;
        a target error is decided here after each merged round. ``f`` and ``density``
        travel to the workers by pickle; ``points`` cannot be given.

    Returns
    -------
    Integral
        The estimate (``.mean``), its error (``.stderr``, ``.ci()``), the counts (``.n``,
        ``.evaluations``, ``.units``) and whether a target was met (``.converged``).

    Raises
    ------
    ValueError
        For bad input, naming the parameter: an empty or reversed domain, ``n`` or
        ``batch`` < 1, an unknown ``method``, too few ``replicates``, ``max_n`` < ``n``,
        ``f`` not callable or returning the wrong shape or a NaN or infinite value, a
        density of the wrong dimension or with a pdf ≤ 0 where it samples, ``points`` of the
        wrong shape or not finite; ``points`` with ``client``.
    TypeError
        If ``client`` is not a ``distributed.Client``.
    ImportError
        If ``client`` is given and Dask is not installed (the message names
        ``pip install montelux[distributed]``).
    Exception
        An exception raised by ``f`` (or by a Python ``density``) reaches the caller
        unchanged (from a worker too, as Dask re-raises it).

    See Also
    --------
    quadrature : Deterministic tensor-product rules.
    points : The point sets themselves.
    convergence_study : RMSE against N over independent seeds.

    Examples
    --------
    >>> import numpy as np
    >>> import montelux as ml
    >>> est = ml.integrate(lambda x: 5 * x[:, 0] ** 4, domain=[(0, 1)], n=100_000, seed=1)
    >>> print(est)
    0.99691 ± 0.0042 (95% CI [0.98866, 1.0052], n=100000)

    Randomised QMC with a relative-error target, in six dimensions:

    >>> f = lambda x: np.prod(1 + 0.5 * np.cos(2 * np.pi * x), axis=1)
    >>> r = ml.integrate(f, domain=[(0, 1)] * 6, method="sobol", n=4096, target_rel_error=1e-3)
    >>> r.converged, r.units
    (True, 8)

    Importance sampling with a density proportional to f is exact:

    >>> r = ml.integrate(lambda x: 5 * x[:, 0] ** 4, domain=[(0, 1)], n=1000,
    ...                  density=ml.Analytic.power(4))
    >>> round(r.mean, 12), round(r.stderr, 12)
    (1.0, 0.0)

    The estimate at given points:

    >>> x = np.array([[0.86], [0.41], [0.02], [0.38]])
    >>> round(ml.integrate(lambda x: 5 * x[:, 0] ** 4, domain=[(0, 1)], points=x).mean, 2)
    0.75

    On a Dask cluster, the same estimate to the bit (here two local worker threads):

    >>> from distributed import Client, LocalCluster
    >>> with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster:
    ...     with Client(cluster) as client:
    ...         far = ml.integrate(lambda x: 5 * x[:, 0] ** 4, domain=[(0, 1)], n=100_000, seed=1, client=client)
    >>> print(far)
    0.99691 ± 0.0042 (95% CI [0.98866, 1.0052], n=100000)
    >>> far.estimates()[0].m2 == est.estimates()[0].m2
    True
    """
    if client is None:
        return _core.integrate(
            f, domain, n, method, seed, replicates, target_abs_error, target_rel_error, max_n, density, points, batch
        )
    from .integrate_distributed import integrate_distributed

    return integrate_distributed(
        f,
        domain,
        client=client,
        n=n,
        method=method,
        seed=seed,
        replicates=replicates,
        target_abs_error=target_abs_error,
        target_rel_error=target_rel_error,
        max_n=max_n,
        density=density,
        points=points,
        batch=batch,
    )


def _plain(sig: inspect.Signature) -> inspect.Signature:
    """``sig`` without its annotations."""
    plain = [p.replace(annotation=inspect.Parameter.empty) for p in sig.parameters.values()]
    return sig.replace(parameters=plain, return_annotation=inspect.Signature.empty)


# help(ml.integrate) shows its signature as it shows the engine's functions', without the
# types (they are in the annotations above and in the stubs, for mypy)
integrate.__signature__ = _plain(inspect.signature(integrate))  # type: ignore[attr-defined]
