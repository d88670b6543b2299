"""Studies of a scene's render: ``convergence`` (RMSE against a reference as spp and time
grow, with the fitted log–log slopes; −½ for Monte Carlo) and ``compare`` (direct-lighting
strategies at equal spp and equal time). The studies run in the engine with the GIL
released; this module wraps their results and adds the matplotlib plot.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from . import _core


@dataclass
class RenderConvergence:
    """The result of ``convergence``: one row per spp level."""

    spp: np.ndarray
    seconds: np.ndarray
    rmse: np.ndarray
    slope_spp: float
    slope_time: float
    method: str
    width: int
    height: int
    seed: int
    reference_info: dict
    csv: str = field(repr=False)
    summary: str = field(repr=False)
    reference_image: np.ndarray | None = field(default=None, repr=False)

    def to_csv(self, path=None):
        """The CSV text (columns spp, seconds, rmse); written to ``path`` when given."""
        if path is None:
            return self.csv
        with open(os.fspath(path), "w", encoding="utf-8", newline="") as f:
            f.write(self.csv)
        return None

    def plot(self, axes=None):
        """Two log–log panels: RMSE vs spp and RMSE vs render time, each with the measured
        points, a dashed slope −½ guide through their centroid and the fitted slope in the
        legend. Returns the matplotlib Figure (draws into ``axes``, a pair, when given)."""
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

    def __str__(self):
        rows = "\n".join(f"{n:>8} {t:>10.4f} {e:>12.4g}" for n, t, e in zip(self.spp, self.seconds, self.rmse))
        return f"{'spp':>8} {'seconds':>10} {'RMSE':>12}\n{rows}\n{self.summary}"


def convergence(
    scene=None,
    spp=(1, 2, 4, 8, 16, 32, 64, 128, 256),
    reference=None,
    integrator=None,
    strategy=None,
    max_depth=None,
    seed=0,
    threads=None,
    *,
    hide_emitters=None,
) -> RenderConvergence:
    """Render ``scene`` (default: the built-in Cornell box) at each level of ``spp`` and
    measure the RMSE against ``reference`` over pixels and R, G, B, with the least-squares
    log–log slopes against spp and against render time.

    ``reference``: ``None`` (the engine renders one first by the same method at 16 × the
    largest spp with its own seed, and says so in ``reference_info``; its own noise is a
    floor under the RMSE, ``reference_info["rms_stderr"]``), a path to an image file
    (``.exr``, ``.pfm``, …; channels R G B at the render's size), an (H, W, 3) array, or a
    ``Render``. ``integrator``, ``strategy`` and ``max_depth`` choose the estimator as in
    ``render``; ``hide_emitters`` (default: the scene's) blacks out emitters seen directly,
    whose pixel-filter noise dominates the RMSE of small images. Each level renders with
    its own seed derived from ``seed``.

    Returns a ``RenderConvergence`` (``.spp``, ``.seconds``, ``.rmse``, ``.slope_spp``,
    ``.slope_time``, ``.reference_info``, ``.csv`` / ``.to_csv(path)``, ``.plot()``).
    Raises ValueError naming the parameter for bad input.
    """
    d = _core._render_convergence(scene, spp, reference, integrator, strategy, max_depth, hide_emitters, seed, threads)
    return RenderConvergence(**d)


@dataclass
class StrategyComparison:
    """The result of ``compare``: the engine's numbers per strategy and the renders."""

    table: str
    rows: list
    images: dict
    stderr: dict
    width: int
    height: int
    spp: int
    seed: int
    show_emitters: bool
    time_budget: float
    csv: str = field(repr=False)
    _side_by_side: np.ndarray = field(repr=False)

    def side_by_side(self) -> np.ndarray:
        """The engine's side-by-side image, (H', W', 3) float32 linear RGB: the equal-spp
        renders on top, their standard-error maps (one shared scale) below, each
        strategy's name above its column (small renders enlarged)."""
        return self._side_by_side.copy()

    def to_csv(self, path=None):
        """The CSV text (one row per strategy); written to ``path`` when given."""
        if path is None:
            return self.csv
        with open(os.fspath(path), "w", encoding="utf-8", newline="") as f:
            f.write(self.csv)
        return None

    def _repr_markdown_(self):
        return self.table

    def __str__(self):
        return self.table


def compare(
    scene=None,
    strategies=("hemisphere-uniform", "hemisphere-cosine", "light", "mis"),
    spp=16,
    seed=0,
    threads=None,
    show_emitters=False,
) -> StrategyComparison:
    """Render ``scene`` (default: the built-in Cornell box) by direct lighting with each of
    ``strategies`` (from ``"hemisphere-uniform"``, ``"hemisphere-cosine"``, ``"bsdf"``,
    ``"light"``, ``"mis"``; the first is the baseline of the relative efficiencies) at
    ``spp`` (≥ 2) samples per pixel with common random numbers, then again at equal time
    (the median equal-spp time). Emitters seen directly are hidden unless
    ``show_emitters``: their noise is the same for every strategy and swamps the rest.

    Returns a ``StrategyComparison``: ``.table`` (Markdown), ``.rows`` (a dict of numbers
    per strategy), ``.images`` / ``.stderr`` (strategy name → (H, W, 3) float32 equal-spp
    render and its standard error), ``.side_by_side()``, ``.csv``. Raises ValueError naming
    the parameter for bad input.
    """
    d = _core._render_compare(scene, strategies, spp, seed, threads, bool(show_emitters))
    names = [r["strategy"] for r in d["rows"]]
    return StrategyComparison(
        table=d["table"],
        rows=d["rows"],
        images=dict(zip(names, d["images"])),
        stderr=dict(zip(names, d["stderr"])),
        width=d["width"],
        height=d["height"],
        spp=d["spp"],
        seed=d["seed"],
        show_emitters=d["show_emitters"],
        time_budget=d["time_budget"],
        csv=d["csv"],
        _side_by_side=d["side_by_side"],
    )
