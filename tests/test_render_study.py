"""Studies of a render from Python: ml.convergence (RMSE against spp and time, slopes, CSV,
plot; the reference rendered by the engine or given as an array, a file or a Render) and
ml.compare (direct-lighting strategies), the GIL released while they run, and the errors
bad input raises."""

import pathlib
import threading
import time

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.figure import Figure

import montelux as ml

LEVELS = (1, 4, 16, 64)
STRATEGIES = ("hemisphere-uniform", "hemisphere-cosine", "light", "mis")


@pytest.fixture(scope="module")
def box():
    return ml.Scene.cornell_box(res=16)


@pytest.fixture(scope="module")
def study(box):
    """The self-referenced study, run on a worker thread while this thread keeps running
    Python: the gaps this thread sees show whether the GIL was released."""
    out, beats = {}, []

    def work():
        # emitters seen directly hidden: their pixel-filter noise on a 16² image makes the
        # RMSE too noisy for a slope test (as in the engine's own test)
        out["study"] = ml.convergence(box, spp=LEVELS, seed=7, threads=2, hide_emitters=True)

    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    while t.is_alive():
        beats.append(time.perf_counter())
        time.sleep(0.001)
    t.join()
    out["seconds"] = time.perf_counter() - start
    out["max_gap"] = max(np.diff([start] + beats + [time.perf_counter()]))
    return out


def test_convergence_with_a_self_rendered_reference(study):
    c = study["study"]
    assert isinstance(c, ml.RenderConvergence)
    assert c.spp.tolist() == list(LEVELS)
    assert c.seconds.shape == c.rmse.shape == (4,)
    assert np.all(np.isfinite(c.rmse)) and np.all(c.rmse > 0) and np.all(c.seconds > 0)
    assert c.rmse[0] > c.rmse[-1]
    assert np.isfinite(c.slope_spp) and abs(c.slope_spp + 0.5) < 0.25, c
    # the time slope is flatter where fixed costs dominate sub-millisecond renders: about
    # −0.48 here when idle, −0.35 with the two cores three times oversubscribed
    assert np.isfinite(c.slope_time) and abs(c.slope_time + 0.5) < 0.25, c
    assert (c.width, c.height) == (16, 16) and c.method.startswith("path")
    info = c.reference_info
    assert info["source"] == "rendered" and info["factor"] == 16 and info["spp"] == 16 * 64
    assert 0 < info["rms_stderr"] < c.rmse[-1]
    assert "rendered here" in info["description"] and "1024 spp" in info["description"]
    assert c.reference_image.shape == (16, 16, 3) and c.reference_image.dtype == np.float32
    assert "slope" in str(c)


def test_gil_is_released_while_studying(study):
    # had the GIL been held, this thread would have stalled for the whole study
    assert study["max_gap"] < 0.5 * study["seconds"], study


def test_csv(study, tmp_path):
    c = study["study"]
    lines = c.csv.strip().splitlines()
    assert lines[0] == "spp,seconds,rmse" and len(lines) == 1 + 4
    assert [int(l.split(",")[0]) for l in lines[1:]] == list(LEVELS)
    assert np.allclose([float(l.split(",")[2]) for l in lines[1:]], c.rmse)
    p = tmp_path / "conv.csv"
    assert c.to_csv(p) is None and p.read_text() == c.csv
    assert c.to_csv() == c.csv


def test_plot_has_two_log_log_panels(study):
    fig = study["study"].plot()
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    for ax in fig.axes:
        assert ax.get_xscale() == ax.get_yscale() == "log"
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert any(l.startswith("measured, slope -") for l in labels) and "slope −½" in labels
        assert any(line.get_linestyle() == "--" for line in ax.get_lines())
    fig.savefig(__import__("io").BytesIO(), format="png")


def test_reference_given_as_array_or_file_gives_the_same_errors(box, study, tmp_path):
    c = study["study"]
    ref = c.reference_image
    # the levels' seeds do not depend on where the reference came from
    a = ml.convergence(box, spp=LEVELS, reference=ref, seed=7, threads=2, hide_emitters=True)
    assert a.reference_info["source"] == "given" and a.reference_info["kind"] == "array"
    assert np.allclose(a.rmse, c.rmse, rtol=1e-6)
    path = tmp_path / "ref.exr"
    ml.write_image(str(path), ref, ["R", "G", "B"])
    for given in (path, str(path)):
        f = ml.convergence(box, spp=LEVELS, reference=given, seed=7, threads=2, hide_emitters=True)
        assert f.reference_info["kind"] == "path" and f.reference_info["path"] == str(path)
        assert str(path) in f.reference_info["description"]
        assert np.allclose(f.rmse, c.rmse, rtol=1e-6)
        assert np.array_equal(f.reference_image, ref)


def test_reference_given_as_a_render(box):
    ref = ml.render(box, spp=1024, seed=11, threads=2)
    c = ml.convergence(box, spp=(2, 8, 32), reference=ref, seed=1, threads=2)
    assert c.reference_info == {
        "source": "given",
        "kind": "Render",
        "path": None,
        "description": "reference: given (an ml.Render)",
    }
    assert c.rmse[0] > c.rmse[1] > c.rmse[2], c
    assert np.array_equal(c.reference_image, ref.image)


def test_compare_every_strategy(box):
    cmp = ml.compare(box, spp=16, seed=3, threads=2)
    assert isinstance(cmp, ml.StrategyComparison)
    assert [r["strategy"] for r in cmp.rows] == list(STRATEGIES)
    for r in cmp.rows:
        for k in (
            "seconds",
            "samples_per_second",
            "variance_of_mean",
            "variance_per_sample",
            "efficiency",
            "relative_efficiency",
            "equal_time_seconds",
            "equal_time_spp",
            "equal_time_variance_of_mean",
            "equal_time_relative_efficiency",
        ):
            assert np.isfinite(r[k]) and r[k] > 0, (r["strategy"], k, r[k])
        assert r["spp"] == 16 and r["samples"] == 16 * 256
    v = {r["strategy"]: r["variance_of_mean"] for r in cmp.rows}
    assert v["light"] < v["hemisphere-uniform"] and v["mis"] < v["hemisphere-uniform"], cmp.table
    assert cmp.rows[0]["relative_efficiency"] == 1.0
    assert list(cmp.images) == list(cmp.stderr) == list(STRATEGIES)
    for name in STRATEGIES:
        assert cmp.images[name].shape == cmp.stderr[name].shape == (16, 16, 3)
        assert cmp.images[name].dtype == np.float32 and np.all(np.isfinite(cmp.images[name]))
        assert np.all(cmp.stderr[name] >= 0)
    # the stderr maps show the variance: mean stderr² ≈ var(mean)
    assert np.isclose(np.mean(cmp.stderr["light"].astype(float) ** 2), v["light"], rtol=0.05)
    side = cmp.side_by_side()
    assert side.dtype == np.float32 and side.ndim == 3 and side.shape[2] == 3
    assert side.shape[1] == 4 * 128 + 5 * 4 and side.shape[0] > 2 * 128
    assert np.all(np.isfinite(side)) and np.all(side >= 0)
    assert cmp._repr_markdown_() == cmp.table
    assert sum(l.startswith("|") for l in cmp.table.splitlines()) == 2 + 4
    assert all(s in cmp.table for s in STRATEGIES)
    assert len(cmp.csv.strip().splitlines()) == 5
    assert not cmp.show_emitters and cmp.time_budget > 0


def test_compare_one_strategy_by_name(box):
    cmp = ml.compare(box, strategies="light", spp=4, threads=1, show_emitters=True)
    assert list(cmp.images) == ["light"] and cmp.show_emitters
    assert cmp.side_by_side().shape[1] == 128 + 2 * 4


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(spp=()), "`spp`"),
        (dict(spp=[]), "`spp`"),
        (dict(spp=[4, 0]), "`spp`"),
        (dict(spp=[-2]), "`spp`"),
        (dict(spp=[1.5, 4]), "`spp`"),
        (dict(spp="1,2"), "`spp`"),
        (dict(strategy="bogus"), "`strategy`"),
        (dict(integrator="whitted"), "`integrator`"),
        (dict(max_depth=-3), "`max_depth`"),
        (dict(reference=np.zeros((8, 8, 3))), r"`reference`.*\(16, 16, 3\)"),
        (dict(reference=np.zeros((16, 16))), "`reference`"),
        (dict(reference=np.zeros((16, 16, 4))), "`reference`"),
        (dict(reference=np.full((16, 16, 3), np.nan)), "`reference`.*not finite"),
        (dict(reference={"a": 1}), "`reference`"),
        (dict(reference="/no/such/ref.exr"), r"`reference`.*/no/such/ref\.exr"),
        (dict(threads=0), "`threads`"),
        (dict(seed=-1), "`seed`"),
    ],
)
def test_convergence_bad_arguments(box, kwargs, match):
    kwargs = {"spp": (1, 2), **kwargs}
    with pytest.raises(ValueError, match=match):
        ml.convergence(box, **kwargs)


def test_convergence_bad_reference_files(box, tmp_path):
    small = tmp_path / "small.exr"
    ml.write_image(str(small), np.zeros((8, 8, 3), np.float32), ["R", "G", "B"])
    with pytest.raises(ValueError, match=r"`reference`.*small\.exr.*8×8"):
        ml.convergence(box, spp=(1, 2), reference=small)
    junk = tmp_path / "junk.exr"
    junk.write_bytes(b"not an exr")
    with pytest.raises(ValueError, match=r"`reference`.*junk\.exr"):
        ml.convergence(box, spp=(1, 2), reference=junk)
    with pytest.raises(ValueError, match=r"`reference`.*ref\.xyz"):
        ml.convergence(box, spp=(1, 2), reference=pathlib.Path(tmp_path / "ref.xyz"))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(strategies=["bogus"]), "`strategies`.*bogus"),
        (dict(strategies=["light", "bogus"]), "`strategies`.*bogus"),
        (dict(strategies=[]), "`strategies`"),
        (dict(strategies=["light", "light"]), "`strategies`.*twice"),
        (dict(strategies=[1, 2]), "`strategies`"),
        (dict(spp=1), "`spp`"),
        (dict(spp=0), "`spp`"),
        (dict(threads=0), "`threads`"),
        (dict(seed=-1), "`seed`"),
    ],
)
def test_compare_bad_arguments(box, kwargs, match):
    with pytest.raises(ValueError, match=match):
        ml.compare(box, **kwargs)


def test_scene_must_be_a_scene():
    with pytest.raises(TypeError, match="`scene`"):
        ml.convergence("box.xml", spp=(1,))
    with pytest.raises(TypeError, match="`scene`"):
        ml.compare(42)


def test_integral_convergence_study_still_works():
    s = ml.convergence_study(lambda x: x[:, 0] ** 2, [(0, 1)], truth=1 / 3, ns=[100, 1000], seeds=4)
    assert isinstance(s, ml.ConvergenceStudy) and s.rmse.shape == (2,)
    from montelux.integral_convergence import ConvergenceStudy

    assert ConvergenceStudy is ml.ConvergenceStudy
