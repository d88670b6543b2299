"""Convergence study: the true error of ``integrate`` against N (and time) over independent
seeds, with the fitted log–log slope (−½ for Monte Carlo, steeper for randomised QMC on
smooth integrands). The study runs in the engine; this module adds the plot.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

import montelux._core as _core

if TYPE_CHECKING:
    from matplotlib.axes import Axes


@dataclass
class ConvergenceStudy:
    """The result of ``convergence_study``: the true error of ``integrate`` against N.

    Attributes
    ----------
    method : str
        The point set studied, as passed.
    ns : numpy.ndarray
        The sample counts N, shape (L,).
    rmse : numpy.ndarray
        Root-mean-square error against the truth over the seeds at each N, shape (L,).
    reported_error : numpy.ndarray
        Root-mean-square of the standard errors ``integrate`` reported at each N, shape
        (L,): it should track ``rmse``.
    seconds : numpy.ndarray
        Mean wall-clock seconds of one run at each N, shape (L,).
    slope : float
        Least-squares slope of log RMSE on log N (−½ for Monte Carlo).
    estimates : numpy.ndarray
        Every estimate, shape (L, seeds): row l holds the runs at ``ns[l]``.

    See Also
    --------
    convergence_study : Makes it.

    Examples
    --------
    >>> import montelux as ml
    >>> s = ml.convergence_study(lambda x: 5 * x[:, 0] ** 4, [(0, 1)], 1.0, ns=[100, 1000], seeds=4)
    >>> s.ns, s.estimates.shape
    (array([ 100, 1000], dtype=uint64), (2, 4))
    """

    method: str
    ns: NDArray[np.uint64]
    rmse: NDArray[np.float64]
    reported_error: NDArray[np.float64]
    seconds: NDArray[np.float64]
    slope: float
    estimates: NDArray[np.float64] = field(repr=False)

    def plot(self, ax: Axes | None = None, against: str = "n", label: str | None = None) -> Axes:
        """Plot the RMSE against N or time on log–log axes (needs matplotlib).

        The RMS reported standard error is drawn dashed beside it.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw. Default: ``matplotlib.pyplot.gca()``.
        against : {"n", "time"}, default "n"
            The x axis: ``"n"`` the sample count N; anything else the mean time per run.
        label : str, optional
            Legend label of the RMSE line. Default: the method and the fitted slope.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn into.

        Examples
        --------
        >>> import montelux as ml
        >>> s = ml.convergence_study(lambda x: x[:, 0] ** 2, [(0, 1)], 1 / 3, ns=[64, 256, 1024], seeds=4)
        >>> ax = s.plot(against="time")
        """
        import matplotlib.pyplot as plt

        ax = ax or plt.gca()
        x = self.ns if against == "n" else self.seconds
        ax.loglog(x, self.rmse, "o-", label=label or f"{self.method} (slope {self.slope:.2f})")
        ax.loglog(x, self.reported_error, "--", alpha=0.6, label=f"{self.method}: reported std error")
        ax.set_xlabel("N (integrand evaluations)" if against == "n" else "time per run (s)")
        ax.set_ylabel("RMSE")
        ax.legend()
        return ax


def convergence_study(
    f: Callable[[NDArray[np.float64]], ArrayLike],
    domain: Sequence[tuple[float, float]],
    truth: float,
    ns: Sequence[int],
    method: str = "independent",
    seeds: int = 16,
    replicates: int = 8,
) -> ConvergenceStudy:
    """Measure the RMSE of ``integrate`` against a known value as N grows.

    At each N in ``ns``, ``f`` is integrated with seeds 0 … seeds − 1; the study reports
    the RMSE of the estimates against ``truth``, the RMS of the reported standard errors,
    the mean time per run, and the least-squares slope of log RMSE on log N (−½ for Monte
    Carlo whatever the dimension, steeper for randomised QMC on smooth integrands). The
    study runs in the engine; only ``f`` runs in Python.

    Parameters
    ----------
    f : callable
        The vectorised integrand, as for ``integrate``; for a vector-valued one, only the
        first component is studied.
    domain : sequence of (float, float)
        The box as d pairs (a, b), finite with a < b.
    truth : float
        The exact value of the integral; finite.
    ns : sequence of int
        The sample counts N (at least two, each ≥ 1).
    method : str, default "independent"
        The point set, as for ``integrate``.
    seeds : int, default 16
        Independent runs per N (≥ 2).
    replicates : int, default 8
        Replicates of a randomised QMC method, as for ``integrate``.

    Returns
    -------
    ConvergenceStudy
        ``.ns``, ``.rmse``, ``.reported_error``, ``.seconds``, ``.slope``,
        ``.estimates``, and ``.plot()``.

    Raises
    ------
    ValueError
        For bad input, naming the parameter: fewer than two ``ns`` or one < 1,
        ``seeds`` < 2, a non-finite ``truth``, or anything ``integrate`` refuses.

    See Also
    --------
    integrate : One estimate.
    convergence : The same study for a render.

    Examples
    --------
    >>> import montelux as ml
    >>> f = lambda x: 5 * x[:, 0] ** 4
    >>> s = ml.convergence_study(f, [(0, 1)], 1.0, ns=[256, 1024, 4096], seeds=8)
    >>> bool(-0.8 < s.slope < -0.2)
    True
    >>> q = ml.convergence_study(f, [(0, 1)], 1.0, ns=[256, 1024, 4096], method="sobol", seeds=8)
    >>> bool(q.slope < s.slope)
    True
    """
    d = _core.convergence_study(f, domain, float(truth), [int(n) for n in ns], method, int(seeds), int(replicates))
    return ConvergenceStudy(method=method, **d)
