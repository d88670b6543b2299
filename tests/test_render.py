"""Rendering from Python: ml.render and its Render, progress callbacks, stop rules, files,
the radiance / irradiance probes, and the errors bad input raises."""

import os
import signal
import sys
import threading

import numpy as np
import pytest

import montelux as ml

STRATEGIES = ["hemisphere-uniform", "hemisphere-cosine", "bsdf", "light", "mis"]
FLOOR_CENTRE, UP = [0.0, -1.0, 0.0], [0.0, 1.0, 0.0]


@pytest.fixture(scope="module")
def box():
    return ml.Scene.cornell_box(res=32)


@pytest.fixture(scope="module")
def small(box):
    return ml.render(box, spp=8, seed=3)


def test_arrays_shapes_dtypes_and_error_bars(small):
    r = small
    assert isinstance(r, ml.Render)
    assert r.image.shape == (32, 32, 3) and r.image.dtype == np.float32
    assert r.stderr.shape == (32, 32, 3) and r.stderr.dtype == np.float32
    assert r.spp.shape == (32, 32) and r.spp.dtype == np.uint32
    assert (r.width, r.height) == (32, 32)
    assert np.all(r.spp == 8)
    assert r.samples == 32 * 32 * 8 == r.spp.sum()
    assert r.stop_reason == "spp_reached" and r.converged is None
    assert r.passes >= 1 and r.time > 0 and r.samples_per_second > 0
    assert np.all(np.isfinite(r.image)) and np.all(r.image >= 0) and np.all(r.stderr >= 0)
    lit = r.image > 0
    assert lit.mean() > 0.5
    assert np.all(r.stderr[lit] > 0)
    assert 0 < r.mean_relative_stderr < 1
    assert r.method == "path (max_depth 8)"
    text = repr(r)
    assert "32×32" in text and "8 spp" in text and "samples per pixel reached" in text


def test_defaults_come_from_the_scene():
    r = ml.render(ml.Scene.cornell_box(res=8, spp=3))
    assert np.all(r.spp == 3) and r.image.shape == (8, 8, 3)
    assert ml.render(ml.Scene.cornell_box(res=8, max_depth=2), spp=1).method == "path (max_depth 2)"
    assert ml.render(spp=1).image.shape == (256, 256, 3)  # no scene: the built-in box


def test_seed_determinism_and_threads(box, small):
    again = ml.render(box, spp=8, seed=3, threads=1)
    two = ml.render(box, spp=8, seed=3, threads=2)
    for r in (again, two):
        np.testing.assert_array_equal(r.image, small.image)
        np.testing.assert_array_equal(r.stderr, small.stderr)
        np.testing.assert_array_equal(r.spp, small.spp)
    other = ml.render(box, spp=8, seed=4)
    assert not np.array_equal(other.image, small.image)


def test_reconstructions_agree_and_splatting_is_less_noisy(box):
    # the same filtered image in expectation; splatting shares samples between neighbours
    splat = ml.render(box, spp=64, seed=5)
    sampled = ml.render(box, spp=64, seed=6, reconstruction="sampled")
    assert np.all(splat.spp == 64) and np.all(sampled.spp == 64)
    both = np.sqrt(splat.stderr**2 + sampled.stderr**2)
    ok = both > 0
    z = (splat.image - sampled.image)[ok] / both[ok]
    assert np.mean(np.abs(z) < 1.96) > 0.9, "the two agree within their error bars"
    lit = (splat.stderr > 0) & (sampled.stderr > 0)
    assert np.median(sampled.stderr[lit] / splat.stderr[lit]) > 1.3


def test_sampler_choice(box, small):
    sobol = ml.render(box, spp=8, seed=3, sampler="sobol")
    np.testing.assert_array_equal(ml.render(box, spp=8, seed=3, sampler="sobol", threads=1).image, sobol.image)
    assert not np.array_equal(sobol.image, small.image)
    # the built-in box's sampler is independent: the default
    np.testing.assert_array_equal(ml.render(box, spp=8, seed=3, sampler="independent").image, small.image)
    assert abs(sobol.image.mean() / small.image.mean() - 1) < 0.1


def test_kernel_choice(box, small):
    # auto (the default) takes the lane kernel where the render is in its class
    assert small.kernel == "lanes"
    scalar = ml.render(box, spp=8, seed=3, kernel="scalar")
    assert scalar.kernel == "scalar"
    # the same estimator from the same random numbers: the same image to rounding
    np.testing.assert_allclose(scalar.image, small.image, rtol=1e-4, atol=1e-6)
    np.testing.assert_array_equal(ml.render(box, spp=8, seed=3, kernel="lanes", threads=1).image, small.image)
    # direct by mis (one sample of each kind) runs on lanes as the path of max_depth 2
    direct = ml.render(box, spp=8, seed=3, integrator="direct")
    assert direct.kernel == "lanes"
    np.testing.assert_allclose(
        ml.render(box, spp=8, seed=3, integrator="direct", kernel="scalar").image, direct.image, rtol=1e-4, atol=1e-6
    )
    # direct by light samples only runs on lanes; by a direction strategy auto leaves it to
    # the scalar kernel, and lanes, asked for, traces its camera rays on lanes and shades
    # lane by lane: the same images to rounding
    assert ml.render(box, spp=2, strategy="bsdf").kernel == "scalar"
    for strategy in ["light", "bsdf"]:
        lanes = ml.render(box, spp=4, seed=3, strategy=strategy, kernel="lanes")
        assert lanes.kernel == "lanes"
        scalar = ml.render(box, spp=4, seed=3, strategy=strategy, kernel="scalar")
        np.testing.assert_allclose(scalar.image, lanes.image, rtol=1e-4, atol=1e-6)
    assert ml.render(box, spp=2, strategy="light").kernel == "lanes"
    with pytest.raises(ValueError, match="lane kernel.*integrator volpath"):
        ml.render(box, spp=2, integrator="volpath", kernel="lanes")
    with pytest.raises(ValueError, match="`kernel` must be"):
        ml.render(box, spp=2, kernel="simd")


def test_integrators_and_strategies(box):
    d = ml.render(box, spp=4, integrator="direct")
    assert d.method == "direct (mis)"
    light = ml.render(box, spp=4, strategy="light")
    assert light.method == "direct (light)"
    p = ml.render(box, spp=4, max_depth=3, rr_depth=2)
    assert p.method == "path (max_depth 3)"
    # global illumination only adds light: the path-traced box is brighter than its direct part
    assert p.image.mean() > d.image.mean()


def test_callback_once_per_pass_and_false_stops(box):
    seen = []
    r = ml.render(box, spp=64, callback=seen.append)
    assert len(seen) == r.passes and r.stop_reason == "spp_reached"
    assert [getattr(p, "pass") for p in seen] == list(range(1, r.passes + 1))
    last = seen[-1]
    assert last.spp == 64 and last.spp_goal == 64 and last.samples == r.samples
    assert set(last.as_dict()) == {
        "pass",
        "spp",
        "spp_goal",
        "samples",
        "elapsed",
        "samples_per_second",
        "converged",
        "eta",
    }
    assert getattr(last, "pass") == r.passes and "RenderProgress(" in repr(last)

    calls = []

    def stop_after_two(p):
        calls.append(p)
        return len(calls) < 2

    r = ml.render(box, spp=100_000, callback=stop_after_two)
    assert len(calls) == 2 == r.passes and r.stop_reason == "cancelled"
    n = calls[-1].spp
    assert n < 100_000 and np.all(r.spp == n)
    assert r.samples == r.spp.sum() == calls[-1].samples


def test_callback_exception_stops_and_propagates(box):
    calls = []

    def boom(p):
        calls.append(p)
        raise RuntimeError("boom from the callback")

    with pytest.raises(RuntimeError, match="boom from the callback"):
        ml.render(box, spp=100_000, callback=boom)
    assert len(calls) == 1


def test_keyboard_interrupt_from_callback_keeps_the_partial_render(box):
    def interrupt(p):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt) as info:
        ml.render(box, spp=100_000, callback=interrupt)
    partial = info.value.render
    assert isinstance(partial, ml.Render) and partial.passes == 1 and partial.stop_reason == "cancelled"
    assert np.all(partial.spp == 2)  # the first pass takes 2 samples per pixel


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_stops_the_render_cleanly(box):
    # SIGINT arrives while the engine renders with the GIL released; it is noticed after
    # the current pass and raised as KeyboardInterrupt, the partial render attached.
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    with pytest.raises(KeyboardInterrupt) as info:
        timer.start()
        ml.render(box, spp=1_000_000, time_limit=10)
    timer.join()
    partial = info.value.render
    assert partial.stop_reason == "cancelled" and partial.time < 5


def test_time_limit_stops(box):
    r = ml.render(box, spp=1_000_000, time_limit=0.3)
    assert r.stop_reason == "time_limit"
    assert 0.3 <= r.time < 1.5
    assert r.spp.min() == r.spp.max() < 1_000_000


def test_target_error(box):
    r = ml.render(box, target_error=0.5, max_spp=256)
    assert r.stop_reason in ("target_error_reached", "max_spp_reached")
    assert r.converged is not None and 0 <= r.converged <= 1
    assert r.spp.max() <= 256
    a = ml.render(box, spp=64, target_error=0.3, adaptive=True)
    assert a.spp.max() <= 64 and a.spp.min() < a.spp.max()


def test_save_round_trips(small, tmp_path):
    exr = tmp_path / "box.exr"
    small.save(exr)
    pixels, channels = ml.read_image(exr)
    assert set(channels) == {"R", "G", "B", "stderr.R", "stderr.G", "stderr.B", "spp"}
    col = {c: i for i, c in enumerate(channels)}
    np.testing.assert_array_equal(pixels[..., [col["R"], col["G"], col["B"]]], small.image)
    np.testing.assert_array_equal(pixels[..., [col["stderr.R"], col["stderr.G"], col["stderr.B"]]], small.stderr)
    np.testing.assert_array_equal(pixels[..., col["spp"]], small.spp.astype(np.float32))

    png = tmp_path / "box.png"
    small.save(str(png))
    pixels, channels = ml.read_image(png)
    assert channels == ["R", "G", "B"] and pixels.shape == (32, 32, 3)
    np.testing.assert_allclose(pixels, np.clip(small.image, 0, 1), atol=0.01)

    # what Jupyter shows is the same PNG picture
    data = small._repr_png_()
    assert isinstance(data, bytes) and data.startswith(b"\x89PNG\r\n\x1a\n")
    shown = tmp_path / "shown.png"
    shown.write_bytes(data)
    np.testing.assert_array_equal(ml.read_image(shown)[0], pixels)


def test_save_errors_name_the_path(small, tmp_path):
    with pytest.raises(ValueError, match="box.txt"):
        small.save(tmp_path / "box.txt")
    with pytest.raises(OSError) as info:
        small.save(tmp_path / "missing" / "box.exr")
    assert "box.exr" in str(info.value)


def test_irradiance_on_the_floor(box):
    e = box.irradiance(FLOOR_CENTRE, UP, n=4096)
    assert isinstance(e, ml.EstimateRGB)
    assert e.mean.shape == e.std_error.shape == (3,) and e.n == e.count == 4096
    assert np.all(e.mean > 0) and np.all(e.relative_error < 0.02)
    lo, hi = e.ci(0.95)
    assert lo.shape == hi.shape == (3,) and np.all(lo < e.mean) and np.all(e.mean < hi)
    red = e[0]
    assert isinstance(red, ml.Estimate) and red.mean == pytest.approx(e.mean[0]) and red.n == 4096
    assert len(e) == 3 and "EstimateRGB(" in repr(e)
    # deterministic in the seed
    np.testing.assert_array_equal(box.irradiance(FLOOR_CENTRE, UP, n=4096).mean, e.mean)


def test_irradiance_strategies_agree(box):
    ests = [box.irradiance(FLOOR_CENTRE, UP, n=100_000, strategy=s, seed=1) for s in STRATEGIES]
    for a in ests:
        for b in ests:
            z = np.abs(a.mean - b.mean) / np.sqrt(a.std_error**2 + b.std_error**2 + 1e-300)
            assert np.all(z < 4), (a, b)


def test_radiance_probe(box):
    # the camera's view straight into the box: the back wall, lit
    e = box.radiance([0, 0, 3.9], [0, 0, -1], n=512)
    assert e.n == 512 and np.all(e.mean > 0) and np.all(e.std_error > 0)
    direct = box.radiance([0, 0, 3.9], [0, 0, -1], n=512, integrator="direct")
    assert np.all(direct.mean < e.mean)
    light = box.radiance([0, 0, 3.9], [0, 0, -1], n=512, strategy="light")
    z = np.abs(light.mean - direct.mean) / np.sqrt(light.std_error**2 + direct.std_error**2)
    assert np.all(z < 4)
    # looking out of the open box: nothing
    out = box.radiance([0, 0, 0], [0, 0, 1], n=16)
    np.testing.assert_array_equal(out.mean, 0)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(spp=0), "spp"),
        (dict(spp=-3), "spp"),
        (dict(strategy="nope"), "strategy"),
        (dict(integrator="nope"), "integrator"),
        (dict(integrator="path", strategy="light"), "strategy"),
        (dict(integrator="direct", max_depth=3), "max_depth"),
        (dict(max_depth=-2), "max_depth"),
        (dict(rr_depth=0), "rr_depth"),
        (dict(time_limit=-1.0), "time_limit"),
        (dict(time_limit=0.0), "time_limit"),
        (dict(seed=-1), "seed"),
        (dict(threads=0), "threads"),
        (dict(sampler="halton"), "sampler"),
        (dict(target_error=0.0), "target_error"),
        (dict(target_error=0.1, target_fraction=1.5), "target_fraction"),
        (dict(target_error=0.1, max_spp=0), "max_spp"),
        (dict(max_spp=16), "max_spp"),
        (dict(adaptive=True), "adaptive"),
        (dict(reconstruction="blur"), "reconstruction"),
    ],
)
def test_render_errors_name_the_parameter(box, kwargs, name):
    with pytest.raises(ValueError, match=name):
        ml.render(box, **kwargs)


def test_render_type_errors(box):
    with pytest.raises(TypeError, match="callback"):
        ml.render(box, spp=1, callback=3)
    with pytest.raises(TypeError, match="scene"):
        ml.render("box.xml", spp=1)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda s: s.irradiance([0, 0], UP), "point"),
        (lambda s: s.irradiance([[0, 0, 0]], UP), "point"),
        (lambda s: s.irradiance([0, np.nan, 0], UP), "point"),
        (lambda s: s.irradiance(FLOOR_CENTRE, [0, 0, 0]), "normal"),
        (lambda s: s.irradiance(FLOOR_CENTRE, UP, n=0), "n"),
        (lambda s: s.irradiance(FLOOR_CENTRE, UP, strategy="nope"), "strategy"),
        (lambda s: s.irradiance(FLOOR_CENTRE, UP, seed=-1), "seed"),
        (lambda s: s.radiance(FLOOR_CENTRE, [0, 0, 0]), "direction"),
        (lambda s: s.radiance([1, 2, 3, 4], UP), "point"),
        (lambda s: s.radiance(FLOOR_CENTRE, UP, integrator="bdpt"), "integrator"),
        (lambda s: s.radiance(FLOOR_CENTRE, UP, max_depth=-5), "max_depth"),
        (lambda s: s.irradiance(FLOOR_CENTRE, UP).ci(1.5), "level"),
    ],
)
def test_probe_errors_name_the_parameter(box, call, name):
    with pytest.raises(ValueError, match=name):
        call(box)


SCENE = """<scene version="3.0.0">
  <integrator type="{integrator}"/>
  <sensor type="perspective">
    <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film>
  </sensor>
  <shape type="sphere"><bsdf type="{bsdf}"/></shape>
  <emitter type="constant"/>
</scene>
"""


def test_unsupported_plugins_raise_value_error(tmp_path):
    path = tmp_path / "metal.xml"
    # a textured roughplastic alpha: read, not evaluated yet
    textured = '<bsdf type="roughplastic"><texture type="checkerboard" name="alpha"/></bsdf>'
    path.write_text(
        SCENE.format(integrator="path", bsdf="roughplastic").replace('<bsdf type="roughplastic"/>', textured)
    )
    s = ml.load_scene(path)
    for call in (
        lambda: ml.render(s, spp=1),
        lambda: s.irradiance([0, 0, 2], [0, 0, 1]),
        lambda: s.radiance([0, 0, 5], [0, 0, -1]),
    ):
        with pytest.raises(ValueError, match=r"metal.xml.*roughplastic.*not supported yet"):
            call()
    # ray queries do not need the renderer
    assert s.intersect([[0, 0, 5]], [[0, 0, -1]])["t"][0] == pytest.approx(4.0)

    path = tmp_path / "ptracer.xml"
    path.write_text(SCENE.format(integrator="ptracer", bsdf="diffuse"))
    s = ml.load_scene(path)
    # the particle tracer renders every emitter, the constant sky too (seen directly, as
    # Mitsuba's ptracer sees it: the corners show the background)
    r = ml.render(s, spp=4, seed=1)
    assert r.image.shape == (8, 8, 3) and r.image[0, 0].min() > 0
    r = ml.render(s, spp=2, integrator="path")
    assert r.image.shape == (8, 8, 3) and r.image.max() > 0
    lit = SCENE.format(integrator="ptracer", bsdf="diffuse").replace(
        '<emitter type="constant"/>', '<emitter type="point"><point name="position" x="0" y="0" z="3"/></emitter>'
    )
    path.write_text(lit)
    s = ml.load_scene(path)
    for r in (ml.render(s, spp=4, seed=3), ml.render(s, spp=4, seed=3, integrator="ptracer", threads=1)):
        assert r.image.shape == (8, 8, 3) and r.image.max() > 0
    with pytest.raises(ValueError, match=r"ptracer.*target_error"):
        ml.render(s, target_error=0.1, integrator="ptracer")
