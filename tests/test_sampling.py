"""The Python face of warps, distributions and rejection sampling (the chi-square battery
itself runs in the engine's Rust tests)."""

import numpy as np
import pytest
from scipy import stats

import montelux as ml

U = ml.points(4096, 2, method="independent", seed=3)


@pytest.mark.parametrize(
    "name, args",
    [
        ("uniform_hemisphere", ()),
        ("cosine_hemisphere", ()),
        ("uniform_sphere", ()),
        ("uniform_cone", (0.5,)),
        ("power_cosine", (10.0,)),
    ],
)
def test_direction_warps_roundtrip(name, args):
    sample = getattr(ml.warp, name)
    pdf = getattr(ml.warp, name + "_pdf")
    invert = getattr(ml.warp, name + "_invert")
    w = sample(U, *args)
    assert w.shape == (len(U), 3)
    assert np.allclose(np.linalg.norm(w, axis=1), 1, atol=1e-12)
    assert np.all(pdf(w, *args) > 0)
    assert np.allclose(invert(w, *args), U, atol=1e-9)


def test_cosine_pdf_is_cos_over_pi():
    w = ml.warp.cosine_hemisphere(U)
    assert np.allclose(ml.warp.cosine_hemisphere_pdf(w), w[:, 2] / np.pi)


def test_disk_and_triangle():
    p = ml.warp.uniform_disk(U)
    assert np.all(np.sum(p**2, axis=1) <= 1 + 1e-12)
    assert np.allclose(ml.warp.uniform_disk_invert(p), U, atol=1e-9)
    b = ml.warp.uniform_triangle(U)
    assert np.all(b >= 0) and np.all(b.sum(axis=1) <= 1 + 1e-12)
    assert np.allclose(ml.warp.uniform_triangle_pdf(b), 2.0)
    assert np.allclose(ml.warp.uniform_triangle_invert(b), U, atol=1e-9)


def test_cosine_hemisphere_chi_square_from_python():
    u = ml.points(200_000, 2, method="independent", seed=5)
    cos_theta = ml.warp.cosine_hemisphere(u)[:, 2]
    # cos θ of a cosine-weighted direction: P(cos θ ≤ c) = c²
    observed, _ = np.histogram(cos_theta, bins=20, range=(0, 1))
    edges = np.linspace(0, 1, 21)
    expected = len(u) * np.diff(edges**2)
    assert stats.chisquare(observed, expected).pvalue > 0.01


def test_discrete_and_alias_follow_weights():
    w = np.array([1.0, 0.0, 3.0, 6.0])
    u = ml.points(100_000, 1, method="independent", seed=2)[:, 0]
    for d in (ml.Discrete(w), ml.Alias(w)):
        counts = np.bincount(d.sample(u), minlength=4)
        assert counts[1] == 0
        assert np.allclose(d.pmf(), w / w.sum())
        mask = w > 0
        assert stats.chisquare(counts[mask], len(u) * w[mask] / w.sum()).pvalue > 0.01
    d = ml.Discrete(w)
    assert np.allclose(d.cdf(), np.cumsum(w) / w.sum())
    assert d.sample(0.0) == 0 and d.sample(1.0) == 3
    lo, hi = d.invert(2)
    assert (lo, hi) == pytest.approx((0.1, 0.4))


def test_piecewise1d_sample_pdf_invert():
    d = ml.Piecewise1D([1.0, 0.0, 3.0], min=-1.0, max=2.0)
    assert d.integral == pytest.approx(4.0)
    u = ml.points(10_000, 1, method="independent", seed=1)[:, 0]
    x = d.sample(u)
    assert np.all((x < 0) | (x >= 1))
    assert np.allclose(d.invert(x), u, atol=1e-12)
    assert d.pdf(0.5) == 0.0 and d.pdf(1.5) == pytest.approx(0.75)


def test_analytic_power_matches_lecture_density():
    d = ml.Analytic.power(4)
    x = np.linspace(0.01, 1, 50)
    assert np.allclose(d.pdf(x), 5 * x**4)
    assert np.allclose(d.invert(d.sample(x)), x)


def test_rejection_acceptance_rate():
    r = ml.rejection_sample(
        lambda x: (x[:, 0] ** 2 + x[:, 1] ** 2 < 1).astype(float), 1.0, [(-1, 1), (-1, 1)], 50_000, seed=3
    )
    assert r.samples.shape == (50_000, 2)
    assert abs(r.acceptance_rate - np.pi / 4) < 4 * r.acceptance_stderr
    assert abs(r.integral - np.pi) < 4 * 4 * r.acceptance_stderr
    samples, rate = r
    assert rate == r.acceptance_rate
