"""Studies of a scene's render: ``convergence`` (RMSE against a reference as spp and time
grow, with the fitted log–log slopes; −½ for Monte Carlo) and ``compare`` (direct-lighting
strategies at equal spp and equal time). The studies run in the engine with the GIL
released; this module wraps their results and adds the matplotlib plot.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

import montelux._core as _core

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure


@dataclass
class RenderConvergence:
    """The result of ``convergence``: the RMSE of a render at each spp level.

    ``str(result)`` is a table of the levels with the engine's summary.

    Attributes
    ----------
    spp : numpy.ndarray
        The spp levels, int64 of shape (L,).
    seconds : numpy.ndarray
        Render time of each level in seconds, shape (L,).
    rmse : numpy.ndarray
        RMSE of each level against the reference, over pixels and R, G, B, shape (L,).
    slope_spp : float
        Least-squares slope of log RMSE on log spp (−½ for Monte Carlo).
    slope_time : float
        Least-squares slope of log RMSE on log seconds (flatter where fixed costs
        dominate small renders).
    method : str
        The estimator, e.g. ``"path (max_depth 8)"``.
    width, height : int
        The image size in pixels.
    seed : int
        The seed the levels' seeds were derived from.
    reference_info : dict
        Where the reference came from: ``source`` (``"rendered"`` or ``"given"``) and a
        ``description``; for a rendered one also ``spp``, ``factor``, ``seed``,
        ``seconds`` and ``rms_stderr`` (its own RMS error, a floor under the RMSE); for a
        given one ``kind`` (``"path"``, ``"array"`` or ``"Render"``) and ``path``.
    csv : str
        The table as CSV (columns spp, seconds, rmse).
    summary : str
        The engine's summary of the study.
    reference_image : numpy.ndarray or None
        The reference, float32 of shape (H, W, 3).

    See Also
    --------
    convergence : Makes it.

    Examples
    --------
    >>> import montelux as ml
    >>> c = ml.convergence(ml.Scene.cornell_box(res=16), spp=(1, 2, 4))
    >>> c.spp, c.reference_info["source"], c.reference_image.shape
    (array([1, 2, 4]), 'rendered', (16, 16, 3))
    """

    spp: NDArray[np.int64]
    seconds: NDArray[np.float64]
    rmse: NDArray[np.float64]
    slope_spp: float
    slope_time: float
    method: str
    width: int
    height: int
    seed: int
    reference_info: dict[str, Any]
    csv: str = field(repr=False)
    summary: str = field(repr=False)
    reference_image: NDArray[np.float32] | None = field(default=None, repr=False)

    def to_csv(self, path: str | os.PathLike[str] | None = None) -> str | None:
        """The results as CSV (columns spp, seconds, rmse), returned or written to a file.

        Parameters
        ----------
        path : str or os.PathLike, optional
            Where to write the CSV (UTF-8). Default: return it instead.

        Returns
        -------
        str or None
            The CSV text when ``path`` is None, else None.

        Raises
        ------
        OSError
            If ``path`` cannot be written.

        Examples
        --------
        >>> import montelux as ml
        >>> c = ml.convergence(ml.Scene.cornell_box(res=16), spp=(1, 2))
        >>> c.to_csv().splitlines()[0]
        'spp,seconds,rmse'
        >>> c.to_csv("convergence.csv")
        """
        if path is None:
            return self.csv
        with open(os.fspath(path), "w", encoding="utf-8", newline="") as f:
            f.write(self.csv)
        return None

    def plot(self, axes: Sequence[Axes] | None = None) -> Figure | SubFigure:
        """Plot the RMSE against spp and against render time, log–log (needs matplotlib).

        Each panel shows the measured points, a dashed slope −½ guide through their
        centroid and the fitted slope in the legend.

        Parameters
        ----------
        axes : sequence of two matplotlib.axes.Axes, optional
            Where to draw the two panels. Default: a new 11 × 4.2 inch Figure (not shown
            through pyplot).

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn into.

        Examples
        --------
        >>> import montelux as ml
        >>> c = ml.convergence(ml.Scene.cornell_box(res=16), spp=(1, 2, 4))
        >>> fig = c.plot()
        >>> fig.savefig("convergence.png")
        """
        fig: Figure | SubFigure
        if axes is None:
            from matplotlib.figure import Figure

            fig = Figure(figsize=(11, 4.2), layout="constrained")
            axes = fig.subplots(1, 2)
        else:
            fig = axes[0].figure
        panels = [
            (axes[0], self.spp.astype(float), self.slope_spp, "samples per pixel", "RMSE vs spp"),
            (axes[1], self.seconds, self.slope_time, "render time (s)", "RMSE vs time"),
        ]
        for ax, x, slope, xlabel, title in panels:
            ok = (x > 0) & (self.rmse > 0) & np.isfinite(x) & np.isfinite(self.rmse)
            if ok.sum() >= 2:
                lx, ly = np.log(x[ok]), np.log(self.rmse[ok])
                gx = np.array([x[ok].min(), x[ok].max()])
                ax.loglog(gx, np.exp(ly.mean() - 0.5 * (np.log(gx) - lx.mean())), "--", color="grey", label="slope −½")
            label = f"measured, slope {slope:.2f}" if np.isfinite(slope) else "measured"
            ax.loglog(x, self.rmse, "o-", color="C0", label=label)
            ax.set_xlabel(xlabel)
            ax.set_ylabel("RMSE")
            ax.set_title(f"{title}: {self.method}")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend()
        return fig

    def __str__(self) -> str:
        rows = "\n".join(
            f"{n:>8} {t:>10.4f} {e:>12.4g}" for n, t, e in zip(self.spp, self.seconds, self.rmse, strict=True)
        )
        return f"{'spp':>8} {'seconds':>10} {'RMSE':>12}\n{rows}\n{self.summary}"


def convergence(
    scene: _core.Scene | None = None,
    spp: int | Sequence[int] = (1, 2, 4, 8, 16, 32, 64, 128, 256),
    reference: str | os.PathLike[str] | ArrayLike | _core.Render | None = None,
    integrator: str | None = None,
    strategy: str | None = None,
    max_depth: int | None = None,
    seed: int = 0,
    threads: int | None = None,
    *,
    hide_emitters: bool | None = None,
) -> RenderConvergence:
    """Measure the RMSE of a render against a reference as spp and time grow.

    RMSE = √(mean over pixels and R, G, B of (render − reference)²). Each level renders
    with its own seed derived from ``seed``, so the levels are independent. The study runs
    in the engine without the GIL (no progress callback; Ctrl-C is noticed when it
    returns).

    Parameters
    ----------
    scene : Scene, optional
        The scene. Default: the built-in Cornell box.
    spp : int or sequence of int, default (1, 2, 4, ..., 256)
        The spp levels (each ≥ 1).
    reference : str, os.PathLike, numpy.ndarray or Render, optional
        What to measure against: a path to an image file (``.exr``, ``.pfm``, ...; channels
        R G B at the render's size), an (H, W, 3) array, or a ``Render``. Default: the
        engine renders one first by the same method at 16 × the largest spp with its own
        seed (its own noise is a floor under the RMSE, ``reference_info["rms_stderr"]``).
    integrator : {"path", "direct", "volpath", "volpathmis", "ptracer"}, optional
        The estimator, as for ``render``.
    strategy : str, optional
        The direct-lighting strategy, as for ``render`` (implies ``"direct"``).
    max_depth : int, optional
        For ``"path"``, as for ``render``.
    seed : int, default 0
        The seed the levels' seeds (and the reference's) are derived from.
    threads : int, optional
        Worker threads, in [1, 1024]. Default: all cores.
    hide_emitters : bool, optional
        Black out emitters seen directly, whose pixel-filter noise dominates the RMSE of
        small images. Default: the scene's setting.

    Returns
    -------
    RenderConvergence
        ``.spp``, ``.seconds``, ``.rmse``, ``.slope_spp``, ``.slope_time``,
        ``.reference_info``, ``.csv`` / ``.to_csv(path)``, ``.plot()``.

    Raises
    ------
    ValueError
        For bad input, naming the parameter (e.g. an empty ``spp``, a reference of the
        wrong size), or a scene the renderer cannot evaluate.
    TypeError
        If ``scene`` is not a ``Scene``.

    See Also
    --------
    render : One render.
    convergence_study : The same study for an integral.

    Examples
    --------
    >>> import montelux as ml
    >>> scene = ml.Scene.cornell_box(res=16)
    >>> c = ml.convergence(scene, spp=(1, 2, 4, 8))
    >>> bool(c.rmse[-1] < c.rmse[0]), bool(-1.0 < c.slope_spp < 0)
    (True, True)
    >>> ref = ml.render(scene, spp=16, seed=99)
    >>> c = ml.convergence(scene, spp=(1, 4), reference=ref)
    >>> c.reference_info["source"], c.reference_info["kind"]
    ('given', 'Render')
    """
    d = _core._render_convergence(scene, spp, reference, integrator, strategy, max_depth, hide_emitters, seed, threads)
    return RenderConvergence(**d)


@dataclass
class StrategyComparison:
    """The result of ``compare``: the engine's numbers per strategy and the renders.

    ``str(result)`` and its Jupyter display are the Markdown table.

    Attributes
    ----------
    table : str
        The engine's table (Markdown): per strategy, variance, time and efficiency at equal
        spp and at equal time.
    rows : list of dict
        One dict per strategy, in order: ``strategy``, ``spp``, ``seconds``, ``samples``,
        ``samples_per_second``, ``variance_of_mean`` and ``variance_per_sample`` (means
        over pixels and channels), ``efficiency`` (1 / (per-sample variance × seconds per
        sample)), ``relative_efficiency`` (to the first strategy), and the equal-time
        ``equal_time_budget``, ``equal_time_seconds``, ``equal_time_spp``,
        ``equal_time_variance_of_mean`` and ``equal_time_relative_efficiency``.
    images : dict
        Strategy name → its equal-spp render, float32 of shape (H, W, 3).
    stderr : dict
        Strategy name → the standard error of each pixel of that render, (H, W, 3).
    width, height : int
        The image size in pixels.
    spp : int
        Samples per pixel of the equal-spp renders.
    seed : int
        The seed of the equal-spp renders (common to all strategies).
    show_emitters : bool
        Whether emitters seen directly were kept.
    time_budget : float
        Seconds given to each strategy at equal time.
    csv : str
        The numbers as CSV, one row per strategy.

    See Also
    --------
    compare : Makes it.

    Examples
    --------
    >>> import montelux as ml
    >>> c = ml.compare(ml.Scene.cornell_box(res=16), strategies=("light", "mis"), spp=4)
    >>> [r["strategy"] for r in c.rows], c.images["mis"].shape
    (['light', 'mis'], (16, 16, 3))
    """

    table: str
    rows: list[dict[str, Any]]
    images: dict[str, NDArray[np.float32]]
    stderr: dict[str, NDArray[np.float32]]
    width: int
    height: int
    spp: int
    seed: int
    show_emitters: bool
    time_budget: float
    csv: str = field(repr=False)
    _side_by_side: NDArray[np.float32] = field(repr=False)

    def side_by_side(self) -> NDArray[np.float32]:
        """The engine's side-by-side image of the strategies.

        The equal-spp renders on top, their standard-error maps (one shared scale) below,
        each strategy's name above its column (small renders enlarged).

        Returns
        -------
        numpy.ndarray
            float32 linear RGB of shape (H', W', 3) (a copy).

        Examples
        --------
        >>> import montelux as ml
        >>> c = ml.compare(ml.Scene.cornell_box(res=16), strategies=("light", "mis"), spp=4)
        >>> ml.write_image("strategies.png", c.side_by_side())
        """
        out: NDArray[np.float32] = self._side_by_side.copy()
        return out

    def to_csv(self, path: str | os.PathLike[str] | None = None) -> str | None:
        """The numbers as CSV (one row per strategy), returned or written to a file.

        Parameters
        ----------
        path : str or os.PathLike, optional
            Where to write the CSV (UTF-8). Default: return it instead.

        Returns
        -------
        str or None
            The CSV text when ``path`` is None, else None.

        Raises
        ------
        OSError
            If ``path`` cannot be written.

        Examples
        --------
        >>> import montelux as ml
        >>> c = ml.compare(ml.Scene.cornell_box(res=16), strategies=("light", "mis"), spp=4)
        >>> len(c.to_csv().splitlines())
        3
        """
        if path is None:
            return self.csv
        with open(os.fspath(path), "w", encoding="utf-8", newline="") as f:
            f.write(self.csv)
        return None

    def _repr_markdown_(self) -> str:
        return self.table

    def __str__(self) -> str:
        return self.table


def compare(
    scene: _core.Scene | None = None,
    strategies: str | Sequence[str] = ("hemisphere-uniform", "hemisphere-cosine", "light", "mis"),
    spp: int = 16,
    seed: int = 0,
    threads: int | None = None,
    show_emitters: bool = False,
) -> StrategyComparison:
    """Compare direct-lighting strategies on a scene at equal spp and at equal time.

    Each strategy renders the scene by direct lighting at ``spp`` samples per pixel with
    the same seed (common random numbers, so their differences are less noisy), then again
    with another seed under a time limit equal to the median of the equal-spp times.
    Efficiency is 1 / (variance per sample × time per sample). The study runs in the engine
    without the GIL.

    Parameters
    ----------
    scene : Scene, optional
        The scene. Default: the built-in Cornell box.
    strategies : str or sequence of str, default ("hemisphere-uniform", "hemisphere-cosine", "light", "mis")
        From ``"hemisphere-uniform"``, ``"hemisphere-cosine"``, ``"bsdf"``, ``"light"``,
        ``"mis"``, none twice; the first is the baseline of the relative efficiencies.
    spp : int, default 16
        Samples per pixel of the equal-spp renders (≥ 2: a variance needs two).
    seed : int, default 0
        Seed of the equal-spp renders (the equal-time ones derive theirs from it).
    threads : int, optional
        Worker threads, in [1, 1024]. Default: all cores.
    show_emitters : bool, default False
        Keep emitters seen directly. By default they are hidden: their noise is the same
        for every strategy and swamps the rest.

    Returns
    -------
    StrategyComparison
        ``.table`` (Markdown), ``.rows`` (the numbers per strategy), ``.images`` /
        ``.stderr`` (strategy name → equal-spp render and its standard error),
        ``.side_by_side()``, ``.csv``.

    Raises
    ------
    ValueError
        For bad input, naming the parameter (an unknown or repeated strategy, ``spp`` < 2),
        or a scene the renderer cannot evaluate.
    TypeError
        If ``scene`` is not a ``Scene``.

    See Also
    --------
    render : Render with one strategy (``strategy=``).
    convergence : RMSE against spp and time.

    Examples
    --------
    >>> import montelux as ml
    >>> c = ml.compare(ml.Scene.cornell_box(res=16), strategies=("hemisphere-uniform", "light"), spp=4)
    >>> print(c.table)  # doctest: +SKIP
    >>> bool(c.rows[1]["relative_efficiency"] > 1)   # light sampling beats the hemisphere
    True
    """
    d = _core._render_compare(scene, strategies, spp, seed, threads, bool(show_emitters))
    names = [r["strategy"] for r in d["rows"]]
    return StrategyComparison(
        table=d["table"],
        rows=d["rows"],
        images=dict(zip(names, d["images"], strict=True)),
        stderr=dict(zip(names, d["stderr"], strict=True)),
        width=d["width"],
        height=d["height"],
        spp=d["spp"],
        seed=d["seed"],
        show_emitters=d["show_emitters"],
        time_budget=d["time_budget"],
        csv=d["csv"],
        _side_by_side=d["side_by_side"],
    )
