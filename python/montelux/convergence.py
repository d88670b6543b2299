"""Convergence study: the true error of ``integrate`` against N (and time), over
independent seeds, with the fitted log–log slope (−½ for Monte Carlo, steeper for QMC on
smooth integrands).

RMSE(N) = sqrt(mean over seeds of (estimate − truth)²); the slope is the least-squares
fit of log RMSE on log N.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._core import integrate


@dataclass
class ConvergenceStudy:
    method: str
    ns: np.ndarray
    rmse: np.ndarray
    mean_stderr: np.ndarray
    seconds: np.ndarray
    slope: float
    estimates: np.ndarray = field(repr=False)

    def plot(self, ax=None, label=None):
        """Error vs N on log–log axes (needs matplotlib)."""
        import matplotlib.pyplot as plt

        ax = ax or plt.gca()
        ax.loglog(self.ns, self.rmse, "o-", label=label or f"{self.method} (slope {self.slope:.2f})")
        ax.loglog(self.ns, self.mean_stderr, "--", alpha=0.6, label="reported std error")
        ax.set_xlabel("N (integrand evaluations)")
        ax.set_ylabel("RMSE")
        ax.legend()
        return ax


def convergence_study(f, domain, truth, ns, method="independent", seeds=16, **kwargs) -> ConvergenceStudy:
    """Integrate ``f`` at each N in ``ns`` for ``seeds`` independent seeds; report the RMSE
    against ``truth``, the mean reported standard error, the time and the log–log slope."""
    ns = np.asarray(ns, dtype=np.int64)
    if ns.ndim != 1 or len(ns) < 2 or np.any(ns < 1):
        raise ValueError("`ns` must be a list of at least two positive sample counts")
    if int(seeds) < 2:
        raise ValueError("`seeds` must be at least 2")
    est = np.empty((len(ns), int(seeds)))
    err = np.empty_like(est)
    secs = np.empty_like(est)
    for i, n in enumerate(ns):
        for s in range(int(seeds)):
            r = integrate(f, domain, n=int(n), method=method, seed=s, **kwargs)
            est[i, s], err[i, s], secs[i, s] = r.mean, r.stderr, r.seconds
    rmse = np.sqrt(np.mean((est - truth) ** 2, axis=1))
    slope = float(np.polyfit(np.log(ns), np.log(rmse), 1)[0])
    return ConvergenceStudy(method, ns, rmse, err.mean(axis=1), secs.mean(axis=1), slope, est)
