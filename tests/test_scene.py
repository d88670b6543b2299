"""Scenes from Python: loading, summaries, vectorised ray queries, errors."""

import glob
import os

import numpy as np
import pytest

import montelux as ml


def test_cornell_box_summary():
    s = ml.Scene.cornell_box()
    d = s.summary()
    assert d["shapes"] == 8 and d["triangles"] == 36
    assert d["emitters_by_kind"] == {"area": 1}
    assert (d["width"], d["height"], d["spp"]) == (256, 256, 64)
    assert d["fov"] == pytest.approx(39.3077, abs=1e-4)
    assert d["integrator"] == "path" and d["max_depth"] == 8
    assert "triangles  36" in repr(s)
    assert ml.Scene.cornell_box(spp=16, res=128).summary()["spp"] == 16
    assert ml.Scene.cornell_box(res=128).summary()["width"] == 128
    assert (d["groups"], d["grouped_shapes_by_kind"]) == (0, {})


def test_summary_names_the_shapes_inside_groups():
    path = os.path.join(os.path.dirname(__file__), "..", "scenes", "validation", "instances.xml")
    d = ml.load_scene(path).summary()
    assert d["shapes_by_kind"] == {"instance": 4, "mesh": 2}
    assert (d["groups"], d["grouped_shapes_by_kind"]) == (1, {"disk": 1, "mesh": 1, "sphere": 1})


def test_rays_inside_the_box_hit_walls_at_known_distances():
    s = ml.Scene.cornell_box()
    # Above both boxes (y = 0.8), axis-aligned rays meet the side wall x = −1, the ceiling
    # y = 1 (beside the light, which hangs at y = 0.99 around x = 0) and the back wall z = −1.
    o = np.array([[0.0, 0.8, 0.0], [0.6, 0.8, 0.0], [0.5, 0.8, 0.9]])
    d = np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])
    h = s.intersect(o, d)
    assert h["t"] == pytest.approx([1.0, 0.2, 1.9], abs=1e-5)
    assert np.allclose(np.abs(h["normal"][0]), [1, 0, 0], atol=1e-5)
    assert np.all(h["shape"] >= 0) and np.all(h["prim"] >= 0)
    # rays leaving through the open front miss
    miss = s.intersect([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]])
    assert np.isinf(miss["t"][0]) and miss["shape"][0] == -1 and np.all(np.isnan(miss["normal"][0]))


def test_occlusion_matches_intersection():
    s = ml.Scene.cornell_box()
    rng = np.random.default_rng(4)
    o = rng.uniform(-0.9, 0.9, size=(20_000, 3))
    d = rng.normal(size=(20_000, 3))
    h = s.intersect(o, d)
    t_max = rng.uniform(0.01, 3.0, size=len(o))
    occ = s.occluded(o, d, t_max)
    np.testing.assert_array_equal(occ, h["t"] < t_max)


def test_ray_errors():
    s = ml.Scene.cornell_box()
    with pytest.raises(ValueError, match="origins"):
        s.intersect(np.zeros((3, 2)), np.ones((3, 3)))
    with pytest.raises(ValueError, match="rows"):
        s.intersect(np.zeros((3, 3)), np.ones((2, 3)))
    with pytest.raises(ValueError, match="zero direction"):
        s.intersect(np.zeros((1, 3)), np.zeros((1, 3)))
    with pytest.raises(ValueError, match="non-finite"):
        s.intersect(np.full((1, 3), np.nan), np.ones((1, 3)))
    with pytest.raises(ValueError, match="t_max"):
        s.occluded(np.zeros((1, 3)), np.ones((1, 3)), -1.0)


def test_intersect_fields_and_float32_rows():
    s = ml.Scene.cornell_box()
    rng = np.random.default_rng(5)
    o = rng.uniform(-0.9, 0.9, size=(10_000, 3)).astype(np.float32)
    d = rng.normal(size=(10_000, 3)).astype(np.float32)
    d[:100] = [0, 0, 1]  # some leave through the open front
    o[:100] = [0, 0, 0.95]
    full = s.intersect(o.astype(np.float64), d.astype(np.float64), fields=ml.Scene.INTERSECT_FIELDS)
    assert (
        set(full) == set(ml.Scene.INTERSECT_FIELDS) and full["t"].dtype == np.float64 and full["prim"].dtype == np.int64
    )
    # float32 rows: the same (single-precision) rays, so the same answers, in float32 / int32
    lean = s.intersect(o, d, fields=["t", "normal", "bary", "shape", "prim"])
    assert list(lean) == ["t", "normal", "bary", "shape", "prim"]
    assert lean["t"].dtype == np.float32 and lean["normal"].shape == (10_000, 3) and lean["shape"].dtype == np.int32
    hit = np.isfinite(full["t"])
    assert 0 < hit.sum() < len(o) - 50
    np.testing.assert_array_equal(lean["t"], full["t"].astype(np.float32))
    np.testing.assert_array_equal(lean["normal"], full["normal"].astype(np.float32))
    np.testing.assert_array_equal(lean["prim"], full["prim"])
    b = full["bary"][hit]
    assert np.all(b >= 0) and np.all(b.sum(axis=1) <= 1 + 1e-6) and np.all(np.isnan(full["bary"][~hit]))
    # the default fields are unchanged
    assert set(s.intersect(o[:3], d[:3])) == {"t", "position", "normal", "shading_normal", "uv", "shape", "prim"}
    np.testing.assert_array_equal(s.occluded(o, d, 0.5), s.occluded(o.astype(np.float64), d.astype(np.float64), 0.5))
    with pytest.raises(ValueError, match='unknown field "depth"'):
        s.intersect(o, d, fields=["t", "depth"])
    bad = d.copy()
    bad[7] = 0
    with pytest.raises(ValueError, match="ray 7 has a zero direction"):
        s.intersect(o, bad, fields=["t"])
    with pytest.raises(ValueError, match="ray 7"):
        s.occluded(o, bad)


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        ml.load_scene(tmp_path / "nope.xml")
    bad = tmp_path / "bad.xml"
    bad.write_text('<scene version="3.0.0">\n  <bsdf type="nonsense"/>\n</scene>\n')
    with pytest.raises(ValueError, match=r"bad.xml:2.*nonsense"):
        ml.load_scene(bad)
    bad.write_text('<scene version="3.0.0">\n  <shape type="obj">\n')
    with pytest.raises(ValueError, match="bad.xml"):
        ml.load_scene(bad)


def test_shared_scenes_load(shared):
    files = sorted(glob.glob(os.path.join(shared, "mitsuba-tests", "tests", "scenes", "*", "*.xml")))
    assert len(files) >= 15
    for f in files:
        s = ml.load_scene(f, spp=4)
        d = s.summary()
        assert d["shapes"] >= 1 and d["spp"] == 4, f
        assert d["emitters"] >= 1, f


def test_no_leaks_through_the_cornell_box_seams():
    # Pixel-centre camera rays run exactly along the corner seams where separately
    # transformed walls meet; with exact quarter-turn rotations no ray entering the box
    # slips out between them.
    s = ml.Scene.cornell_box()
    n, t = 256, np.tan(np.radians(39.3077) / 2)
    i, j = np.meshgrid(np.arange(n) + 0.5, np.arange(n) + 0.5)
    d = np.stack([-(2 * i / n - 1).ravel() * t, (1 - 2 * j / n).ravel() * t, -np.ones(n * n)], axis=1)
    o = np.tile([0.0, 0.0, 3.9], (n * n, 1))
    p = o + 2.9 * d  # where each ray crosses the box's open front z = 1
    entering = (np.abs(p[:, 0]) < 0.999) & (np.abs(p[:, 1]) < 0.999)
    hits = s.intersect(o, d)
    assert entering.sum() > 50_000
    assert not np.any(np.isinf(hits["t"][entering]))
