"""The lecture's worked examples, from Python."""

import numpy as np
import pytest

import montelux as ml


def f5x4(x):
    return 5 * x[:, 0] ** 4


def test_running_secondary_estimates_of_the_lecture():
    samples = np.array([[0.86], [0.41], [0.02], [0.38]])
    running = [ml.integrate(f5x4, domain=[(0, 1)], points=samples[:k]).mean for k in range(1, 5)]
    assert [round(v, 2) for v in running] == [2.74, 1.44, 0.96, 0.75]


def test_average_die():
    e = ml.Estimate([2, 3, 3, 4, 4, 5])
    assert e.mean == 3.5
    assert e.m2 / e.n == pytest.approx(11 / 12, abs=1e-15)  # population variance
    # Rolling it by the lecture's inverse CDF: E = 3.5, Var = 11/12.
    faces = np.array([2, 3, 3, 4, 4, 5], dtype=float)
    u = ml.points(200_000, 1, method="independent", seed=4)[:, 0]
    rolls = faces[ml.Discrete(np.ones(6)).sample(u)]
    est = ml.Estimate(rolls)
    assert abs(est.mean - 3.5) < 4 * est.stderr
    # Var of the sample variance ≈ (μ4 − σ⁴)/N; μ4 of the die = 1.6458…
    mu4 = np.mean((faces - 3.5) ** 4)
    var_se = np.sqrt((mu4 - (11 / 12) ** 2) / est.n)
    assert abs(est.variance - 11 / 12) < 4 * var_se


def test_printed_estimate_reads_like_the_issue():
    est = ml.integrate(f5x4, domain=[(0, 1)], n=100_000, seed=1)
    s = str(est)
    assert " ± " in s and "95% CI [" in s and s.endswith("n=100000)")
    lo, hi = est.ci(0.99)
    assert lo < est.mean < hi
    assert est.n == 100_000
    assert abs(est.mean - 1) < 4 * est.stderr
    # the reported error is σ/√N with σ² = 16/9
    assert est.stderr == pytest.approx(4 / 3 / np.sqrt(100_000), rel=0.05)
    assert est.variance == pytest.approx(16 / 9, rel=0.05)
