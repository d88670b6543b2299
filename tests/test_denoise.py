"""Denoising (``ml.render(denoise=True)``, ``Render.denoised``, ``ml.denoise``, ``montelux
render --denoise``): the unbiased image is untouched, the denoised one is labelled biased
everywhere, a converged image is changed by less than its error bars, the trust map flags
what departs from the error bars, the feature films are what they must be, and without the
extra the error names it."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import montelux as ml
from montelux import denoising

pyoidn = pytest.importorskip("pyoidn", reason="the denoise extra (pip install montelux[denoise])")


def test_the_unbiased_image_is_untouched_and_the_denoised_one_labelled(tmp_path):
    scene = ml.Scene.cornell_box(res=48)
    plain = ml.render(scene, spp=8, seed=4, reconstruction="sampled")
    r = ml.render(scene, spp=8, seed=4, denoise=True)
    # the feature films come after the image: its pixels, errors and counts are the same bits
    assert r.image.tobytes() == plain.image.tobytes()
    assert np.array_equal(r.stderr, plain.stderr, equal_nan=True) and np.array_equal(r.spp, plain.spp)
    for name in ["albedo.R", "normal.Z", "emission.G", "emission_fine.B", "stderr.albedo.R"]:
        assert name in r.channels, name
    d = r.denoised
    assert d is r.denoised, "made once"
    assert isinstance(d, ml.Denoised) and "BIASED" in repr(d)
    assert d.image.shape == (48, 48, 3) and d.untrusted.shape == (48, 48) and d.untrusted.dtype == bool
    assert np.isfinite(d.image).all() and (d.image >= 0).all()
    # the EXR keeps the unbiased image and adds the labelled layer
    r.save(tmp_path / "r.exr")
    data, names = ml.read_image(tmp_path / "r.exr")
    ch = {n: data[..., k] for k, n in enumerate(names)}
    assert np.array_equal(ch["R"], r.image[..., 0])
    for n in [
        "denoised_biased.R",
        "denoised_biased.G",
        "denoised_biased.B",
        "denoised_biased.error",
        "denoised_biased.untrusted",
    ]:
        assert n in ch, n
    assert np.allclose(ch["denoised_biased.G"], d.image[..., 1])
    # a render saved with its features denoises again from the file
    again = ml.denoise(tmp_path / "r.exr")
    assert np.allclose(again.image, d.image, atol=1e-5)


def test_a_converged_image_is_changed_by_less_than_its_error_bars():
    scene = ml.Scene.cornell_box(res=32)
    r = ml.render(scene, spp=1024, seed=2, denoise=True)
    d = r.denoised
    s = np.nan_to_num(r.stderr) @ denoising._LUMINANCE
    change = np.abs((d.image - r.image) @ denoising._LUMINANCE)
    bright = r.image.max(axis=-1) > 0.02
    # every pixel but a handful within 2 error bars; none beyond 5
    within = change[bright] <= 2 * s[bright] + 1e-4
    assert within.mean() > 0.95, within.mean()
    assert (change[bright] <= 5 * s[bright] + 1e-3).all()
    assert d.untrusted_fraction < 0.1, d.untrusted_fraction


def test_the_denoiser_removes_most_of_the_noise_where_it_can():
    scene = ml.Scene.cornell_box(res=64)
    r = ml.render(scene, spp=16, seed=3, denoise=True)
    truth = ml.render(scene, spp=2048, seed=11, reconstruction="sampled").image
    rmse = lambda img: float(np.sqrt(np.mean((img - truth) ** 2)))  # noqa: E731
    assert rmse(r.denoised.image) < 0.5 * rmse(r.image), (rmse(r.denoised.image), rmse(r.image))


def test_the_trust_map_flags_what_departs_from_the_error_bars():
    rng = np.random.default_rng(1)
    truth = np.full((32, 32, 3), 0.5, np.float32)
    stderr = np.full_like(truth, 0.05)
    noisy = truth + stderr * rng.standard_normal(truth.shape).astype(np.float32)
    denoised = truth.copy()
    denoised[8:16, 8:16] += 0.4  # a denoiser wrong by 8 error bars in one block
    error, z, untrusted = denoising.trust(denoised, noisy, stderr)
    assert untrusted[8:16, 8:16].all()
    outside = np.ones((32, 32), bool)
    outside[8:16, 8:16] = False
    # where the denoiser is right, only the noise's tail is flagged (|z| > 2: ~5 %)
    assert untrusted[outside].mean() < 0.12
    assert abs(float(np.median(error[8:16, 8:16])) - 0.4) < 0.1
    # noise-free pixels are not flagged for rounding
    _, _, flat = denoising.trust(truth + 1e-7, truth, np.zeros_like(truth))
    assert not flat.any()


def test_merged_and_distributed_renders_denoise_after_the_merge(tmp_path):
    scene = ml.Scene.cornell_box(res=32)
    for seed in (1, 2):
        ml.render(scene, spp=8, seed=seed, reconstruction="sampled").save(tmp_path / f"s{seed}.exr")
    merged = ml.merge(tmp_path / "s1.exr", tmp_path / "s2.exr")
    with pytest.raises(ValueError, match="scene"):
        ml.denoise(merged)
    d = ml.denoise(merged, scene=scene)
    assert d.image.shape == (32, 32, 3) and "BIASED" in repr(d)
    # a resumed render renders its features anew at its final count
    ml.render(scene, spp=8, seed=3, denoise=True).save(tmp_path / "half.exr")
    resumed = ml.render(scene, spp=16, resume=tmp_path / "half.exr", denoise=True)
    whole = ml.render(scene, spp=16, seed=3, denoise=True)
    assert np.allclose(resumed.image, whole.image, rtol=1e-5, atol=1e-7)
    assert np.array_equal(resumed.channels["albedo.R"], whole.channels["albedo.R"])


def test_bad_requests_are_refused_before_rendering():
    scene = ml.Scene.cornell_box(res=8)
    with pytest.raises(ValueError, match="error bars"):
        ml.render(scene, spp=2, denoise=True, error_bars=False)
    with pytest.raises(ValueError, match="albedo and normal"):
        _ = ml.render(scene, spp=2).denoised
    with pytest.raises(ValueError, match="quality"):
        ml.denoise(ml.render(scene, spp=2, denoise=True), quality="best")
    with pytest.raises(TypeError, match="Render"):
        ml.denoise(42)
    with pytest.raises(OSError, match="nowhere.exr"):
        ml.denoise("nowhere.exr")


def test_without_the_extra_the_error_names_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "pyoidn", None)  # as if not installed
    with pytest.raises(ImportError, match=r"montelux\[denoise\]"):
        ml.render(ml.Scene.cornell_box(res=8), spp=1, denoise=True)
    r = ml.render(ml.Scene.cornell_box(res=8), spp=2)
    with pytest.raises(ImportError, match=r"montelux\[denoise\]"):
        ml.denoise(r)


def test_the_command_line_writes_the_denoised_image_beside_the_unbiased_one(tmp_path):
    cli = [sys.executable, "-m", "montelux._cli", "render", "-q", "-D", "res=32", "--spp", "8", "--seed", "2"]
    done = subprocess.run([*cli, "--denoise", "-o", str(tmp_path / "box.exr")], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "BIASED" in done.stdout and "box.denoised_biased.png" in done.stdout
    assert sorted(os.listdir(tmp_path)) == ["box.denoised_biased.png", "box.exr", "box.png"]
    _, names = ml.read_image(tmp_path / "box.exr")
    assert "denoised_biased.R" in names and "stderr.R" in names and "denoised_biased.untrusted" in names
    # the unbiased image is the one a render without --denoise makes (same film, same seed)
    subprocess.run([*cli, "--reconstruction", "sampled", "-o", str(tmp_path / "plain.exr")], check=True)
    a, _ = ml.read_image(tmp_path / "box.exr", channels=["R", "G", "B"])
    b, _ = ml.read_image(tmp_path / "plain.exr", channels=["R", "G", "B"])
    assert a.tobytes() == b.tobytes()
    # refused before anything is written
    bad = subprocess.run(
        [*cli, "--denoise", "--no-error-bars", "-o", str(tmp_path / "bad.exr")], capture_output=True, text=True
    )
    assert bad.returncode != 0 and "--no-error-bars" in bad.stderr
    assert not (tmp_path / "bad.exr").exists()


def test_the_command_line_without_the_extra_names_it(tmp_path):
    # the Python command with pyoidn hidden: an error naming the extra, nothing written
    code = "import sys; sys.modules['pyoidn'] = None; from montelux._cli import main; main()"
    args = ["render", "-q", "-D", "res=8", "--spp", "1", "--denoise", "-o", str(tmp_path / "x.exr")]
    done = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True)
    assert done.returncode != 0 and "montelux[denoise]" in done.stderr, done.stderr
    assert os.listdir(tmp_path) == []
