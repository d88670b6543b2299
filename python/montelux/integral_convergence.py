"""Convergence study: the true error of ``integrate`` against N (and time) over independent
seeds, with the fitted log–log slope (−½ for Monte Carlo, steeper for randomised QMC on
smooth integrands). The study runs in the engine; this module adds the plot.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _core


@dataclass
class ConvergenceStudy:
    method: str
    ns: np.ndarray
    rmse: np.ndarray
    reported_error: np.ndarray
    seconds: np.ndarray
    slope: float
    estimates: np.ndarray = field(repr=False)

    def plot(self, ax=None, against="n", label=None):
        """RMSE against N (``against="n"``) or time (``"time"``) on log–log axes, with the
        reported standard error dashed (needs matplotlib)."""
        import matplotlib.pyplot as plt

        ax = ax or plt.gca()
        x = self.ns if against == "n" else self.seconds
        ax.loglog(x, self.rmse, "o-", label=label or f"{self.method} (slope {self.slope:.2f})")
        ax.loglog(x, self.reported_error, "--", alpha=0.6, label=f"{self.method}: reported std error")
        ax.set_xlabel("N (integrand evaluations)" if against == "n" else "time per run (s)")
        ax.set_ylabel("RMSE")
        ax.legend()
        return ax


def convergence_study(f, domain, truth, ns, method="independent", seeds=16, replicates=8) -> ConvergenceStudy:
    """Integrate ``f`` at each N in ``ns`` with seeds 0 … seeds−1; report the RMSE against
    ``truth``, the RMS reported standard error, the mean time per run and the log–log slope."""
    d = _core.convergence_study(f, domain, float(truth), [int(n) for n in ns], method, int(seeds), int(replicates))
    return ConvergenceStudy(method=method, **d)
