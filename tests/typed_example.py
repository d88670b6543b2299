"""The public API as typed code: `mypy --strict` checks this file against the stubs
(python/montelux/_core.pyi) and the annotated modules, and tests/test_typing.py runs it, so
the types written here are the ones the calls return. Each `x: T = call(...)` is a claim
of the stubs that mypy checks, and an `assert` what the call gives at run time."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import montelux as ml


def integrand(x: NDArray[np.float64]) -> NDArray[np.float64]:
    return 5 * x[:, 0] ** 4


def integration() -> None:
    est: ml.Integral = ml.integrate(integrand, [(0.0, 1.0)], n=4096, seed=1)
    mean = est.mean
    assert isinstance(mean, float)
    lo, hi = est.ci(0.99)
    assert isinstance(lo, float) and isinstance(hi, float)
    parts: list[ml.Estimate] = est.estimates()
    assert all(isinstance(e, ml.Estimate) for e in parts)
    n: int = est.n
    assert n == 4096

    vector = ml.integrate(lambda x: np.stack([x[:, 0], x[:, 1]], axis=1), [(0, 1), (0, 1)], n=1024, method="sobol")
    assert isinstance(vector.mean, np.ndarray) and vector.mean.shape == (2,)

    importance = ml.integrate(integrand, [(0, 1)], n=1024, density=ml.Analytic.power(4))
    assert importance.stderr == 0.0 or isinstance(importance.stderr, float)

    q: ml.QuadratureResult = ml.quadrature(integrand, [(0, 1)], n=8)
    assert abs(float(q) - 1.0) < 1e-9 and q.evaluations == 8

    u: NDArray[np.float64] = ml.points(256, 2, method="sobol", seed=3)
    assert u.shape == (256, 2) and u.dtype == np.float64

    r: ml.RejectionResult = ml.rejection_sample(lambda x: x[:, 0], 1.0, [(0, 1)], n=64, seed=2)
    samples: NDArray[np.float64] = r.samples
    rate: float = r.acceptance_rate
    assert samples.shape == (64, 1) and 0 < rate <= 1

    study: ml.ConvergenceStudy = ml.convergence_study(integrand, [(0, 1)], 1.0, ns=[64, 256], seeds=4)
    slope: float = study.slope
    assert np.isfinite(slope)


def estimates() -> None:
    e = ml.Estimate([1.0, 2.0, 3.0])
    e.add(np.array([4.0, 5.0]))
    both: ml.Estimate = e + ml.Estimate.from_parts(2, 1.0, 0.5)
    lo, hi = both.ci(0.9, kind="normal")
    assert lo < both.mean < hi and len(both) == 7


def distributions() -> None:
    d = ml.Discrete([1.0, 2.0, 3.0])
    i: int = d.sample(0.5)
    many: NDArray[np.int64] = d.sample(np.linspace(0, 1, 5))
    assert isinstance(i, int) and many.dtype == np.int64
    assert ml.Alias([1.0, 1.0]).pmf().shape == (2,)

    p = ml.Piecewise1D([1.0, 3.0])
    x: float = p.sample(0.25)
    xs: NDArray[np.float64] = p.pdf([0.1, 0.9])
    assert isinstance(x, float) and xs.shape == (2,)

    p2 = ml.Piecewise2D(np.ones((2, 3)))
    h, w = p2.shape
    assert (h, w) == (2, 3) and p2.sample([[0.5, 0.5]]).shape == (1, 2)

    a = ml.Analytic.exponential(2.0, max=1.0)
    c: float = a.cdf(0.5)
    assert 0 < c < 1

    dirs: NDArray[np.float64] = ml.warp.cosine_hemisphere(ml.points(16, 2))
    pdf: NDArray[np.float64] = ml.warp.cosine_hemisphere_pdf(dirs)
    cone = ml.warp.uniform_cone(ml.points(16, 2), 0.5)
    assert dirs.shape == (16, 3) and pdf.shape == (16,) and cone.shape == (16, 3)


def images(folder: Path) -> None:
    path = folder / "ramp.exr"
    ml.write_image(path, np.linspace(0, 1, 2 * 3 * 3).reshape(2, 3, 3))
    pixels, names = ml.read_image(str(path), channels=["R", "G", "B"])
    f32: NDArray[np.float32] = pixels
    assert f32.dtype == np.float32 and names == ["R", "G", "B"]


def scenes_and_renders(folder: Path) -> None:
    scene: ml.Scene = ml.Scene.cornell_box(res=16, spp=4)
    hits: dict[str, NDArray[Any]] = scene.intersect([[0.0, 0.8, 0.0]], [[-1.0, 0.0, 0.0]])
    assert set(hits) <= set(ml.Scene.INTERSECT_FIELDS)
    blocked: NDArray[np.bool_] = scene.occluded([[0.0, 0.8, 0.0]], [[-1.0, 0.0, 0.0]], 0.5)
    assert blocked.dtype == np.bool_
    summary: dict[str, Any] = scene.summary()
    assert summary["triangles"] == scene.triangles

    rgb: ml.EstimateRGB = scene.irradiance([0, -0.99, 0], [0, 1, 0], n=64, strategy="light")
    red: ml.Estimate = rgb[0]
    mean: NDArray[np.float64] = rgb.mean
    assert mean.shape == (3,) and red.n == 64
    radiance = scene.radiance([0, 0, 3.9], [0, 0, -1], n=16, integrator="path", max_depth=3)
    assert len(radiance) == 3

    passes: list[ml.RenderProgress] = []
    r: ml.Render = ml.render(scene, spp=4, seed=1, callback=passes.append)
    image: NDArray[np.float32] = r.image
    spp: NDArray[np.uint32] = r.spp
    assert image.shape == (16, 16, 3) and spp.shape == (16, 16) and passes
    assert passes[-1].spp_goal == 4 and isinstance(passes[-1].as_dict()["pass"], int)
    r.save(folder / "box.exr")
    png: bytes = r._repr_png_()
    assert png.startswith(b"\x89PNG")

    sphere = folder / "sphere.xml"
    sphere.write_text('<scene version="3.0.0"><shape type="sphere"/></scene>')
    loaded: ml.Scene = ml.load_scene(sphere)
    assert loaded.source is not None and loaded.triangles == 0

    c: ml.RenderConvergence = ml.convergence(scene, spp=(1, 2), reference=r)
    csv: str | None = c.to_csv()
    assert csv is not None and csv.startswith("spp")
    cmp: ml.StrategyComparison = ml.compare(scene, strategies=("light", "mis"), spp=2)
    side: NDArray[np.float32] = cmp.side_by_side()
    assert side.ndim == 3 and [row["strategy"] for row in cmp.rows] == ["light", "mis"]


def main(folder: Path) -> None:
    integration()
    estimates()
    distributions()
    images(folder)
    scenes_and_renders(folder)


if __name__ == "__main__":
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        main(Path(tmp))
