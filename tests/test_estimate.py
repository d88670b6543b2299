"""The Estimate type from Python."""

import pickle

import numpy as np
import pytest

import montelux as ml


def test_accumulates_like_numpy(rng):
    x = rng.normal(3, 2, size=10_001)
    e = ml.Estimate()
    e.add(x[:5000])
    for v in x[5000:5010]:
        e.add(float(v))
    e.add(x[5010:])
    assert e.n == len(x)
    assert e.mean == pytest.approx(x.mean(), rel=1e-13)
    assert e.variance == pytest.approx(x.var(ddof=1), rel=1e-12)
    assert e.std_dev == pytest.approx(x.std(ddof=1), rel=1e-12)
    assert e.stderr == pytest.approx(x.std(ddof=1) / np.sqrt(len(x)), rel=1e-12)
    assert e.relative_error == pytest.approx(e.stderr / abs(e.mean))


def test_merge_is_exact(rng):
    x = rng.exponential(size=7000)
    a, b = ml.Estimate(x[:1234]), ml.Estimate(x[1234:])
    a.merge(b)
    whole = ml.Estimate(x)
    assert a.n == whole.n
    assert a.mean == pytest.approx(whole.mean, rel=1e-14)
    assert a.variance == pytest.approx(whole.variance, rel=1e-12)


def test_confidence_intervals():
    from scipy import stats

    e = ml.Estimate([1.0, 2.0, 3.0, 4.0, 5.0])
    lo, hi = e.ci(0.95)
    t = stats.t.ppf(0.975, 4)
    assert hi - 3 == pytest.approx(t * np.sqrt(0.5), rel=1e-9)
    lo, hi = e.ci(0.95, kind="normal")
    assert hi - 3 == pytest.approx(stats.norm.ppf(0.975) * np.sqrt(0.5), rel=1e-9)


def test_ci_coverage():
    # 95% Student-t intervals of N = 10 normal samples cover the mean ~95% of the time.
    rng = np.random.default_rng(7)
    trials = 4000
    hits = sum(1 for _ in range(trials) if (lambda c: c[0] <= 0 <= c[1])(ml.Estimate(rng.normal(size=10)).ci(0.95)))
    p = hits / trials
    assert abs(p - 0.95) < 4 * np.sqrt(0.95 * 0.05 / trials)


def test_pickle_and_from_parts():
    e = ml.Estimate([1.0, 2.0, 4.0])
    f = pickle.loads(pickle.dumps(e))
    assert (f.n, f.mean, f.variance) == (e.n, e.mean, e.variance)
    g = ml.Estimate.from_parts(e.n, e.mean, e.m2)
    assert g.variance == e.variance


def test_bad_values_raise():
    e = ml.Estimate()
    with pytest.raises(ValueError, match="values"):
        e.add([1.0, float("nan")])
    with pytest.raises(ValueError, match="level"):
        ml.Estimate([1.0, 2.0]).ci(1.5)
    with pytest.raises(ValueError, match="kind"):
        ml.Estimate([1.0, 2.0]).ci(0.9, kind="bogus")
