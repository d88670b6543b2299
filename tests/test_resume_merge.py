"""Saved renders resumed and merged (``ml.render(resume=...)``, ``ml.merge``): a resume is
the render that had gone on, a merge the render of all the samples; what cannot be combined
is refused with the reason."""

from __future__ import annotations

import numpy as np
import pytest

import montelux as ml


def test_a_resumed_render_is_the_render_that_had_gone_on(tmp_path):
    # 128²: the fold points fall every 16 samples, so a stop at 16 is one of them
    scene = ml.Scene.cornell_box(res=128)
    whole = ml.render(scene, spp=32, seed=5, integrator="direct")
    ml.render(scene, spp=16, seed=5, integrator="direct").save(tmp_path / "half.exr")
    resumed = ml.render(scene, spp=32, integrator="direct", resume=tmp_path / "half.exr")
    assert resumed.image.tobytes() == whole.image.tobytes()
    assert np.array_equal(resumed.stderr, whole.stderr) and np.array_equal(resumed.spp, whole.spp)
    assert resumed.samples == whole.samples // 2, "only the new samples are drawn"


def test_an_adaptive_render_resumes_from_its_own_state(tmp_path):
    scene = ml.Scene.cornell_box(res=32)
    options = dict(target_error=0.05, adaptive=True, seed=2, integrator="direct")
    first = ml.render(scene, max_spp=32, **options)
    first.save(tmp_path / "a.exr")
    more = ml.render(scene, max_spp=256, resume=tmp_path / "a.exr", **options)
    assert (more.spp >= first.spp).all() and more.spp.max() > first.spp.max()


def test_merged_renders_are_the_render_of_all_their_samples(tmp_path):
    scene = ml.Scene.cornell_box(res=32)
    for seed in (1, 2, 3):
        ml.render(scene, spp=8, seed=seed).save(tmp_path / f"s{seed}.exr")
    m = ml.merge(tmp_path / "s1.exr", tmp_path / "s2.exr", tmp_path / "s3.exr", output=tmp_path / "m.exr")
    assert (m.spp == 24).all()
    one = ml.render(scene, spp=24, seed=9)
    ratio = np.nanmean(m.stderr**2) / np.nanmean(one.stderr**2)
    assert 0.85 < ratio < 1.15, ratio
    z = (m.image - one.image) / np.sqrt(m.stderr**2 + one.stderr**2)
    assert abs(np.nanmean(z)) < 0.15 and 0.85 < np.nanstd(z) < 1.15
    # the merged file merges again, with a fourth seed
    ml.render(scene, spp=8, seed=4).save(tmp_path / "s4.exr")
    assert (ml.merge(tmp_path / "m.exr", tmp_path / "s4.exr").spp == 32).all()


def test_what_cannot_be_merged_or_resumed_is_refused(tmp_path):
    scene = ml.Scene.cornell_box(res=16)
    ml.render(scene, spp=4, seed=1).save(tmp_path / "a.exr")
    ml.render(ml.Scene.cornell_box(res=16, max_depth=2), spp=4, seed=2).save(tmp_path / "other.exr")
    ml.render(scene, spp=4, seed=2, sampler="sobol").save(tmp_path / "sobol.exr")
    ml.render(scene, target_error=0.5, adaptive=True, max_spp=8, seed=3).save(tmp_path / "adaptive.exr")
    ml.render(scene, target_error=0.5, adaptive=True, max_spp=8, seed=4).save(tmp_path / "adaptive4.exr")
    ml.write_image(tmp_path / "plain.exr", np.zeros((16, 16, 3), np.float32))
    for files, what in [
        (["a.exr", "a.exr"], "count twice"),
        (["a.exr", "other.exr"], "different scenes"),
        (["a.exr", "sobol.exr"], "different settings"),
        (["adaptive.exr", "adaptive.exr"], "count twice"),
        (["adaptive.exr", "adaptive4.exr"], "adaptive sampling cannot be merged"),
        (["a.exr", "plain.exr"], "plain.exr"),
    ]:
        with pytest.raises(ValueError, match=what):
            ml.merge(*(tmp_path / f for f in files))
    with pytest.raises(ValueError, match="two or more"):
        ml.merge(tmp_path / "a.exr")
    with pytest.raises(ValueError, match="seed 1"):
        ml.render(scene, spp=8, seed=7, resume=tmp_path / "a.exr")
    with pytest.raises(ValueError, match="already has 4"):
        ml.render(scene, spp=4, resume=tmp_path / "a.exr")
    with pytest.raises(ValueError, match="another scene"):
        ml.render(ml.Scene.cornell_box(res=16, max_depth=2), spp=8, resume=tmp_path / "a.exr")
