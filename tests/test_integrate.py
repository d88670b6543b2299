"""integrate: unbiasedness, the σ/√N law, convergence slopes, importance sampling,
target errors, vector integrands."""

import numpy as np
import pytest

import montelux as ml

TWO_PI = 2 * np.pi


def smooth6(x):
    return np.prod(1 + 0.5 * np.cos(TWO_PI * x), axis=1)


def disk(x):
    return (x[:, 0] ** 2 + x[:, 1] ** 2 < 1).astype(float)


def hemisphere_cos(u):
    w = ml.warp.uniform_hemisphere(u)
    return w[:, 2] / ml.warp.uniform_hemisphere_pdf(w)


DIE_FACES = np.array([2, 3, 3, 4, 4, 5], dtype=float)

CASES = [
    # (name, f, domain, truth)
    ("5x^4 1D", lambda x: 5 * x[:, 0] ** 4, [(0, 1)], 1.0),
    ("xy 2D", lambda x: x[:, 0] * x[:, 1], [(0, 1), (0, 2)], 1.0),
    ("smooth 6D", smooth6, [(0, 1)] * 6, 1.0),
    ("disk indicator", disk, [(-1, 1), (-1, 1)], np.pi),
    ("hemisphere cos", hemisphere_cos, [(0, 1), (0, 1)], np.pi),
    ("average die", lambda x: DIE_FACES[np.minimum((6 * x[:, 0]).astype(int), 5)], [(0, 1)], 3.5),
]


@pytest.mark.parametrize("method", ["independent", "stratified", "lhs", "halton", "sobol", "sobol-lms"])
@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_unbiased_over_seeds(case, method):
    _, f, domain, truth = case
    seeds = 100
    est = np.array([ml.integrate(f, domain, n=512, method=method, seed=s).mean for s in range(seeds)])
    se = est.std(ddof=1) / np.sqrt(seeds)
    assert abs(est.mean() - truth) < 4 * se + 1e-15


@pytest.mark.parametrize("method", ["independent", "sobol", "sobol-lms", "stratified"])
def test_reported_error_matches_the_spread(method):
    f = lambda x: 5 * x[:, 0] ** 4 * (1 + x[:, 1])
    runs = [ml.integrate(f, [(0, 1), (0, 1)], n=1024, method=method, seed=s, replicates=16) for s in range(1000)]
    spread = np.std([r.mean for r in runs], ddof=1)
    reported = np.sqrt(np.mean([r.stderr**2 for r in runs]))
    assert reported / spread == pytest.approx(1.0, abs=0.10)


def test_monte_carlo_slope_is_minus_one_half():
    study = ml.convergence_study(
        lambda x: np.exp(x[:, 0]) * x[:, 1],
        [(0, 1), (0, 1)],
        truth=(np.e - 1) / 2,
        ns=[2**k for k in range(8, 17, 2)],
        method="independent",
        seeds=200,
    )
    assert study.slope == pytest.approx(-0.5, abs=0.05)
    # and the reported error tracks the true RMSE at every N
    assert np.all(np.abs(study.reported_error / study.rmse - 1) < 0.25)


def test_sobol_slope_is_steeper_than_minus_0_8():
    f = lambda x: np.exp(x[:, 0]) * np.cos(x[:, 1])
    truth = (np.e - 1) * np.sin(1.0)
    study = ml.convergence_study(
        f, [(0, 1), (0, 1)], truth=truth, ns=[2**k for k in range(8, 17, 2)], method="sobol", seeds=32
    )
    assert study.slope < -0.8


def test_importance_sampling_with_p_proportional_to_f_has_zero_variance():
    f = lambda x: 5 * x[:, 0] ** 4
    r = ml.integrate(f, [(0, 1)], n=10_000, density=ml.Analytic.power(4), seed=3)
    assert r.mean == pytest.approx(1.0, abs=1e-12)
    assert r.variance < 1e-20


def test_importance_sampling_good_and_bad_densities():
    f = lambda x: 5 * x[:, 0] ** 4
    uniform = ml.integrate(f, [(0, 1)], n=100_000, seed=5)
    # a tabulated density close in shape lowers the variance
    grid = (np.arange(64) + 0.5) / 64
    close = ml.integrate(f, [(0, 1)], n=100_000, seed=5, density=ml.Piecewise1D(5 * grid**4))
    # a density that puts its mass where f is small raises it
    bad = ml.integrate(f, [(0, 1)], n=100_000, seed=5, density=ml.Analytic.linear(1.0, 0.02))
    for r in (uniform, close, bad):
        assert abs(r.mean - 1) < 4 * r.stderr
    assert close.variance < 0.05 * uniform.variance
    assert bad.variance > 2 * uniform.variance


def test_python_density_object():
    class Linear:  # p(x) = 2x on [0, 1]
        def sample(self, u):
            return np.sqrt(u)

        def pdf(self, x):
            return 2 * x

    r = ml.integrate(lambda x: 3 * x[:, 0] ** 2, [(0, 1)], n=50_000, density=Linear(), seed=2)
    assert abs(r.mean - 1) < 4 * r.stderr
    # f/p = 1.5x: variance 1.5² (1/2 − 4/9) = 0.125
    assert r.variance == pytest.approx(0.125, rel=0.05)


def test_piecewise2d_density():
    img = np.array([[1.0, 2.0, 0.5], [3.0, 1.0, 2.0]])
    f = lambda x: np.exp(-x[:, 0]) * (1 + x[:, 1])
    truth = (1 - np.exp(-1)) * 1.5
    r = ml.integrate(f, [(0, 1), (0, 1)], n=100_000, density=ml.Piecewise2D(img), seed=8)
    assert abs(r.mean - truth) < 4 * r.stderr


@pytest.mark.parametrize("method", ["independent", "sobol", "halton", "lhs"])
def test_target_relative_error(method):
    r = ml.integrate(smooth6, [(0, 1)] * 6, method=method, n=4096, target_rel_error=1e-3, seed=11)
    assert r.converged is True
    assert r.relative_error <= 1e-3
    assert abs(r.mean - 1) < 4 * r.stderr
    assert r.evaluations >= r.n


def test_sobol_target_as_in_the_issue():
    r = ml.integrate(smooth6, domain=[(0, 1)] * 6, method="sobol", target_rel_error=1e-4)
    assert r.converged and r.relative_error <= 1e-4
    assert abs(r.mean - 1) < 4 * r.stderr


def test_target_absolute_error_not_met_reports_it():
    r = ml.integrate(disk, [(-1, 1), (-1, 1)], n=1000, target_abs_error=1e-9, max_n=20_000, seed=1)
    assert r.converged is False
    assert r.evaluations <= 20_000


def test_vector_valued_integrand():
    f = lambda x: np.stack([x[:, 0], x[:, 0] ** 2, np.ones(len(x))], axis=1)
    r = ml.integrate(f, [(0, 2)], n=100_000, seed=1)
    assert r.mean.shape == (3,)
    truth = np.array([2.0, 8 / 3, 2.0])
    assert np.all(np.abs(r.mean - truth) <= 4 * r.stderr + 1e-12)
    lo, hi = r.ci(0.95)
    assert np.all(lo <= r.mean) and np.all(r.mean <= hi)


def test_deterministic_for_a_seed_and_batch_size():
    f = lambda x: np.sin(x[:, 0]) + x[:, 1]
    a = ml.integrate(f, [(0, 1)] * 2, n=100_000, seed=9, method="sobol")
    b = ml.integrate(f, [(0, 1)] * 2, n=100_000, seed=9, method="sobol", batch=777)
    assert a.mean == pytest.approx(b.mean, rel=1e-14)
    c = ml.integrate(f, [(0, 1)] * 2, n=100_000, seed=10, method="sobol")
    assert c.mean != a.mean


def test_estimates_merge_across_runs():
    f = lambda x: x[:, 0] ** 2
    a = ml.integrate(f, [(0, 1)], n=30_000, seed=1).estimates()[0]
    b = ml.integrate(f, [(0, 1)], n=50_000, seed=2).estimates()[0]
    m = a + b
    assert m.n == 80_000
    assert m.mean == pytest.approx((30_000 * a.mean + 50_000 * b.mean) / 80_000, rel=1e-14)


def test_batches_keep_memory_bounded():
    calls = []

    def f(x):
        calls.append(len(x))
        return x[:, 0]

    ml.integrate(f, [(0, 1)], n=300_000, batch=50_000)
    assert max(calls) <= 50_000
    assert sum(calls) == 300_000 + 1  # plus the one-point probe of the output width


def test_quadrature_rules():
    # 8-point Gauss–Legendre errs by ~f⁽¹⁶⁾(8!)⁴/(17(16!)³) ≈ 5e-11 per axis on cos 2πx
    q = ml.quadrature(smooth6, [(0, 1)] * 6, n=8, rule="gauss-legendre")
    assert q.value == pytest.approx(1.0, abs=1e-9)
    assert q.evaluations == 8**6
    q = ml.quadrature(smooth6, [(0, 1)] * 6, n=12, rule="gauss-legendre")
    assert q.value == pytest.approx(1.0, abs=1e-13)
    q = ml.quadrature(lambda x: x[:, 0] ** 3 * x[:, 1], [(0, 1), (0, 2)], n=5, rule="simpson")
    assert float(q) == pytest.approx(0.5, abs=1e-14)
    q = ml.quadrature(lambda x: np.exp(x[:, 0]), [(0, 1)], n=1000, rule="midpoint")
    assert q.value == pytest.approx(np.e - 1, rel=1e-6)
    q = ml.quadrature(lambda x: np.exp(x[:, 0]), [(0, 1)], n=1001, rule="trapezoid")
    assert q.value == pytest.approx(np.e - 1, rel=1e-6)


def test_points_api():
    p = ml.points(1024, 3, method="sobol", seed=1)
    assert p.shape == (1024, 3)
    assert np.all((p >= 0) & (p < 1))
    # a (0, m, 1)-net in each coordinate: one point per 1/1024 interval
    for j in range(3):
        assert np.all(np.bincount((p[:, j] * 1024).astype(int), minlength=1024) == 1)
    # full double precision, not 32-bit values
    assert np.any((p * 2.0**40) % 1 != 0)


def test_points_fill_every_element_of_their_fresh_array():
    # The array comes uninitialised (np.empty): stale heap contents must never show through.
    # Dirty the heap with NaN blocks of the same sizes, then check every method writes all.
    for method in ["independent", "stratified", "lhs", "halton", "sobol", "sobol-lms"]:
        for n, d in [(1, 1), (7, 3), (1000, 6), (4096, 17), (1 << 16, 6)]:
            del_me = [np.full((n, d), np.nan) for _ in range(4)]
            del del_me
            p = ml.points(n, d, method=method, seed=2, replicate=1, start=3)
            assert np.all((p >= 0) & (p < 1)), (method, n, d)
            assert np.array_equal(p, ml.points(n, d, method=method, seed=2, replicate=1, start=3))


def test_sobol_lms_reaches_full_precision_on_the_peaked_integrand():
    # 53-bit points: no 2^-30 grid bias; under the linear matrix scramble the error of this
    # smooth 1D integrand falls far below scipy's 4.2e-9 floor at 2^22 points.
    eps = 1e-3
    truth = (np.arctan(0.7 / np.sqrt(eps)) + np.arctan(0.3 / np.sqrt(eps))) / np.sqrt(eps)
    r = ml.integrate(lambda x: 1 / ((x[:, 0] - 0.3) ** 2 + eps), [(0, 1)], n=2**22, method="sobol-lms", seed=0)
    assert abs(r.mean - truth) < max(4 * r.stderr, 1e-13)
    assert abs(r.mean - truth) < 1e-9


def test_integrand_arrays_it_keeps_are_never_rewritten():
    # ml.integrate reuses its points array between batches only when f kept no reference
    # to it (nor to a view of it): what f keeps must stay exactly as it was passed.
    kept, views, copies = [], [], []

    def keep(x):
        kept.append(x)
        copies.append(x.copy())
        return x[:, 0]

    def keep_view(x):
        views.append(x[:, 1])
        copies.append(x[:, 1].copy())
        return x[:, 0] + x[:, 1]

    ml.integrate(keep, [(0, 1)] * 2, n=5000, method="sobol", seed=1, batch=512)
    assert len(kept) > 3 and all(np.array_equal(a, b) for a, b in zip(kept, copies, strict=True))
    copies.clear()
    ml.integrate(keep_view, [(0, 1)] * 2, n=5000, method="sobol", seed=1, batch=512)
    assert len(views) > 3 and all(np.array_equal(a, b) for a, b in zip(views, copies, strict=True))
    # Reuse does not change the estimate.
    f = lambda x: np.prod(1 + 0.5 * np.cos(2 * np.pi * x), axis=1)  # noqa: E731
    a = ml.integrate(f, [(0, 1)] * 3, n=1 << 14, method="sobol", seed=4, batch=1000).mean
    b = ml.integrate(lambda x: f(x.copy()), [(0, 1)] * 3, n=1 << 14, method="sobol", seed=4, batch=1000).mean
    assert a == b


def test_values_are_read_where_f_leaves_them_whatever_it_returns():
    # The engine writes the points into the array f gets and sums f's values in place:
    # f may return that array itself, a view of it, integers, a non-contiguous or a
    # float32 array, or scribble on its input; the estimate is the same as from a copy.
    dom = [(0, 1)] * 2
    ref = ml.integrate(lambda x: x[:, 0].copy(), dom, n=20_000, method="sobol", seed=2, batch=3000)
    for f in [
        lambda x: x[:, :1],  # a (n, 1) view of the points
        lambda x: x[:, 0],  # a strided view
        lambda x: np.ascontiguousarray(x[:, 0]).astype(np.float32).astype(np.float64),
        lambda x: np.asfortranarray(np.stack([x[:, 0]] * 1, axis=1)),
    ]:
        r = ml.integrate(f, dom, n=20_000, method="sobol", seed=2, batch=3000)
        assert r.mean == pytest.approx(ref.mean, rel=1e-7) and r.n == ref.n

    def scribble(x):
        v = x[:, 0].copy()
        x[:] = -1.0  # f may write to its input
        return v

    r = ml.integrate(scribble, dom, n=20_000, method="sobol", seed=2, batch=3000)
    assert r.mean == ref.mean and r.stderr == ref.stderr
    ints = ml.integrate(lambda x: (x[:, 0] < 0.25).astype(int), dom, n=4096, method="sobol", seed=0)
    assert ints.mean == pytest.approx(0.25, abs=1e-3)
    # A NaN on a box other than the unit square names the point (in the box) it came from.
    with pytest.raises(ValueError, match=r"non-finite value \(NaN\) at point \[2\.9\d*, 5\.\d+\]"):
        ml.integrate(lambda x: np.where(x[:, 0] > 2.9, np.nan, 1.0), [(2, 3), (5, 6)], n=10_000, method="sobol")
