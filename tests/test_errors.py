"""Bad input raises a clear ValueError naming the parameter; nothing panics."""

import numpy as np
import pytest

import montelux as ml

f = lambda x: x[:, 0]


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(domain=[]), "domain"),
        (dict(domain=[(1, 0)]), "domain"),
        (dict(domain=[(0, 0)]), "domain"),
        (dict(domain=[(0, float("inf"))]), "domain"),
        (dict(domain="nonsense"), "domain"),
        (dict(domain=[(0, 1)], n=0), "n"),
        (dict(domain=[(0, 1)], n=-5), "n"),
        (dict(domain=[(0, 1)], method="bogus"), "method"),
        (dict(domain=[(0, 1)], method="sobol", replicates=1), "replicates"),
        (dict(domain=[(0, 1)], target_rel_error=-1), "target_rel_error"),
        (dict(domain=[(0, 1)], target_abs_error=0.0), "target_abs_error"),
        (dict(domain=[(0, 1)], batch=0), "batch"),
        (dict(domain=[(0, 1)], points=np.zeros((3, 2))), "points"),
        (dict(domain=[(0, 1)], density=object()), "density"),
        (dict(domain=[(0, 1), (0, 1)], density=ml.Piecewise1D([1.0, 2.0])), "density"),
    ],
)
def test_integrate_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ml.integrate(f, **kwargs)


def test_nan_from_integrand_names_the_point():
    with pytest.raises(ValueError, match="non-finite"):
        ml.integrate(lambda x: np.where(x[:, 0] > 0.5, np.nan, 1.0), [(0, 1)], n=1000)


def test_wrong_output_shape():
    with pytest.raises(ValueError, match="shape"):
        ml.integrate(lambda x: np.ones(3), [(0, 1)], n=100)
    with pytest.raises(ValueError, match="numeric"):
        ml.integrate(lambda x: ["a"] * len(x), [(0, 1)], n=100)


def test_exception_in_integrand_propagates_unchanged():
    class Boom(Exception):
        pass

    def g(x):
        if len(x) > 1:
            raise Boom("from the user")
        return x[:, 0]

    with pytest.raises(Boom, match="from the user"):
        ml.integrate(g, [(0, 1)], n=100)


def test_zero_pdf_density():
    class Bad:
        def sample(self, u):
            return u

        def pdf(self, x):
            return np.zeros(len(x))

    with pytest.raises(ValueError, match="density"):
        ml.integrate(f, [(0, 1)], n=10, density=Bad())


@pytest.mark.parametrize("cls", [ml.Discrete, ml.Alias, ml.Piecewise1D])
@pytest.mark.parametrize("weights", [[], [1.0, -1.0], [0.0, 0.0], [1.0, np.nan], [1.0, np.inf]])
def test_bad_weights(cls, weights):
    with pytest.raises(ValueError, match="weights"):
        cls(weights)


def test_bad_piecewise2d():
    with pytest.raises(ValueError):
        ml.Piecewise2D(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="image"):
        ml.Piecewise2D(np.ones(4))
    with pytest.raises(ValueError):
        ml.Piecewise2D(np.array([[1.0, -1.0]]))


def test_bad_uniforms_and_shapes():
    with pytest.raises(ValueError, match="u"):
        ml.Discrete([1.0, 2.0]).sample(np.array([0.5, 1.5]))
    with pytest.raises(ValueError, match="u"):
        ml.warp.cosine_hemisphere(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="cos_theta_max"):
        ml.warp.uniform_cone(np.zeros((4, 2)), 1.5)
    with pytest.raises(ValueError, match="exponent"):
        ml.warp.power_cosine(np.zeros((4, 2)), -2.0)


def test_quadrature_bad_arguments():
    with pytest.raises(ValueError, match="rule"):
        ml.quadrature(f, [(0, 1)], n=4, rule="bogus")
    with pytest.raises(ValueError, match="n"):
        ml.quadrature(f, [(0, 1)], n=0)
    with pytest.raises(ValueError, match="n"):
        ml.quadrature(f, [(0, 1)], n=4, rule="simpson")


def test_rejection_bad_arguments():
    with pytest.raises(ValueError, match="bound"):
        ml.rejection_sample(f, -1.0, [(0, 1)], 10)
    with pytest.raises(ValueError, match="n"):
        ml.rejection_sample(f, 1.0, [(0, 1)], 0)
    with pytest.raises(ValueError, match="bound"):
        ml.rejection_sample(lambda x: 2 * x[:, 0], 1.0, [(0, 1)], 1000)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: ml.integrate(lambda x: x[:, 0], domain=[(0, 1)], n=10, seed=-1), "seed"),
        (lambda: ml.points(8, 2, seed=-3), "seed"),
        (lambda: ml.points(8, 2, start=-1), "start"),
        (lambda: ml.points(8, 2, start=2**64 - 2), "start"),
        (lambda: ml.rejection_sample(lambda x: x[:, 0], 1.0, [(0, 1)], 10, seed=-5), "seed"),
        (lambda: ml.Estimate.from_parts(-1, 0.0, 0.0), "n"),
        (lambda: ml.render(ml.Scene.cornell_box(res=8), spp=1, seed=-1), "seed"),
        (lambda: ml.render(ml.Scene.cornell_box(res=8), spp=1, threads=10_000), "threads"),
    ],
)
def test_negative_or_huge_integers_are_value_errors_naming_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_complex_integrand_values_are_refused():
    with pytest.raises(ValueError, match=r"`f` must return a numeric array.*complex"):
        ml.integrate(lambda x: np.exp(1j * x[:, 0]), domain=[(0, 1)], n=100)


@pytest.mark.parametrize(
    "domain, want",
    [([(-1e308, 1e308)], "width"), ([(0, 1e200)] * 2, "volume .* overflows"), ([(0, 1e-200)] * 2, "underflows")],
)
def test_a_domain_whose_size_overflows_says_so(domain, want):
    with pytest.raises(ValueError, match=rf"domain.*{want}"):
        ml.integrate(lambda x: x[:, 0], domain=domain, n=100)
