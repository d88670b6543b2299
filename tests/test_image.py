"""Images from Python: numpy round trips through EXR / PFM / PNG, the Cornell reference,
and errors that name the file or the parameter."""

import os

import numpy as np
import pytest

import montelux as ml


def srgb(x):
    x = np.asarray(x, dtype=np.float64)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.abs(x) ** (1 / 2.4) - 0.055)


def test_exr_round_trip_is_exact(tmp_path, rng):
    a = (rng.standard_normal((17, 29, 3)) * 10.0 ** rng.integers(-6, 6, (17, 29, 3))).astype(np.float32)
    a[0, 0] = [np.inf, -np.inf, np.nan]
    p = tmp_path / "a.exr"
    ml.write_image(p, a)
    b, channels = ml.read_image(p)
    assert channels == ["R", "G", "B"]
    assert b.dtype == np.float32 and b.shape == (17, 29, 3)
    np.testing.assert_array_equal(b.view(np.uint32), a.view(np.uint32))
    assert os.listdir(tmp_path) == ["a.exr"]


def test_exr_extra_channels_and_selection(tmp_path, rng):
    names = ["R", "G", "B", "variance.R", "variance.G", "variance.B", "N"]
    a = rng.random((8, 6, len(names)))  # float64: converted to float32
    p = str(tmp_path / "v.exr")
    ml.write_image(p, a, channels=names)
    b, channels = ml.read_image(p)
    # canonical order: R G B A first, then other unprefixed names, then prefixed groups
    assert channels == ["R", "G", "B", "N", "variance.R", "variance.G", "variance.B"]
    sel, got = ml.read_image(p, channels=names)
    assert got == names
    np.testing.assert_array_equal(sel, a.astype(np.float32))
    with pytest.raises(ValueError, match="Q"):
        ml.read_image(p, channels=["R", "Q"])


@pytest.mark.parametrize("shape", [(5, 7), (5, 7, 1), (5, 7, 3)])
def test_pfm_round_trip_is_exact(tmp_path, rng, shape):
    a = rng.standard_normal(shape).astype(np.float32)
    p = tmp_path / "a.pfm"
    ml.write_image(p, a)
    b, channels = ml.read_image(p)
    assert channels == (["R", "G", "B"] if len(shape) == 3 and shape[2] == 3 else ["Y"])
    np.testing.assert_array_equal(b.reshape(shape), a)
    # the first row is the top row: PFM stores bottom-up, we must have flipped it
    raw = (tmp_path / "a.pfm").read_bytes()
    body = np.frombuffer(raw[-a.size * 4 :], dtype="<f4").reshape(a.shape)
    np.testing.assert_array_equal(body[::-1], a)


@pytest.mark.parametrize("bit_depth", [8, 16])
def test_png_round_trip_within_quantisation(tmp_path, rng, bit_depth):
    a = rng.random((12, 10, 4)).astype(np.float32)
    p = tmp_path / "a.png"
    ml.write_image(p, a, bit_depth=bit_depth)
    b, channels = ml.read_image(p)
    assert channels == ["R", "G", "B", "A"]
    q = 2.0**bit_depth - 1
    assert np.max(np.abs(srgb(b[..., :3]) - srgb(a[..., :3]))) <= 0.5 / q + 1e-6
    assert np.max(np.abs(b[..., 3] - a[..., 3])) <= 0.5 / q + 1e-6  # alpha linear


def test_png_exposure_and_grey(tmp_path):
    a = np.array([[0.25, 0.125]], dtype=np.float16)  # any float dtype
    p = tmp_path / "g.png"
    ml.write_image(p, a, exposure=2.0)
    b, channels = ml.read_image(p)
    assert channels == ["Y"] and b.shape == (1, 2, 1)
    assert b[0, 0, 0] == 1.0
    assert abs(srgb(b[0, 1, 0]) - srgb(0.5)) <= 0.5 / 255


def test_cornell_reference_exr(shared):
    CORNELL = shared / "cornell-box"
    path = CORNELL / "ref_path_d8.exr"
    a, channels = ml.read_image(path)
    assert channels == ["R", "G", "B"]
    assert a.shape == (256, 256, 3) and a.dtype == np.float32
    mean = a.reshape(-1, 3).astype(np.float64).mean(axis=0)
    assert np.all(np.isfinite(mean)) and np.all(mean > 0)
    import json

    refs = {r["file"]: r for r in json.loads((CORNELL / "refs.json").read_text())}
    np.testing.assert_allclose(mean, refs["ref_path_d8.exr"]["mean_rgb"], rtol=1e-4)
    var, vchannels = ml.read_image(CORNELL / "ref_path_d8_var.exr")
    assert vchannels == ["R", "G", "B"] and var.shape == (256, 256, 3)
    # Finite, with a positive mean; note that the file holds some small negative values
    # (about 11% of samples, down to -0.0027, in dark pixels) as written by the script that
    # produced it: consumers must clamp, reading passes them through unchanged.
    assert np.all(np.isfinite(var)) and np.all(var.reshape(-1, 3).mean(axis=0) > 0)


def test_missing_file_is_file_not_found(tmp_path):
    p = tmp_path / "missing.exr"
    with pytest.raises(FileNotFoundError) as e:
        ml.read_image(p)
    assert e.value.filename == str(p)
    assert "missing.exr" in str(e.value)


def test_unwritable_directory_is_oserror_and_creates_nothing(tmp_path):
    p = tmp_path / "no" / "such" / "dir" / "x.exr"
    with pytest.raises(OSError, match="x.exr"):
        ml.write_image(p, np.zeros((2, 2, 3), np.float32))
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("ext", ["exr", "png", "pfm"])
def test_truncated_files_raise_valueerror_naming_them(tmp_path, ext):
    good = tmp_path / f"good.{ext}"
    ml.write_image(good, np.random.default_rng(1).random((32, 32, 3)))
    data = good.read_bytes()
    bad = tmp_path / f"bad.{ext}"
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=f"bad.{ext}"):
        ml.read_image(bad)


def test_failed_write_leaves_the_target(tmp_path):
    target = tmp_path / "t.pfm"
    target.write_bytes(b"precious")
    with pytest.raises(ValueError, match="t.pfm"):
        ml.write_image(target, np.zeros((2, 2, 5)), channels=list("RGBAZ"))
    with pytest.raises(ValueError, match="NaN"):
        ml.write_image(tmp_path / "n.png", np.full((2, 2), np.nan))
    assert target.read_bytes() == b"precious"
    assert sorted(os.listdir(tmp_path)) == ["t.pfm"]


def test_argument_errors_name_the_parameter(tmp_path):
    p = tmp_path / "x.exr"
    with pytest.raises(ValueError, match="`array`.*shape"):
        ml.write_image(p, np.zeros(5))
    with pytest.raises(ValueError, match="`array`.*floating"):
        ml.write_image(p, np.zeros((2, 2, 3), np.uint8))
    with pytest.raises(ValueError, match="`channels`"):
        ml.write_image(p, np.zeros((2, 2, 5)))
    with pytest.raises(ValueError, match="`channels`"):
        ml.write_image(p, np.zeros((2, 2, 3)), channels=["R", "G"])
    with pytest.raises(ValueError, match="twice"):
        ml.write_image(p, np.zeros((2, 2, 2)), channels=["R", "R"])
    with pytest.raises(ValueError, match="positive"):
        ml.write_image(p, np.zeros((0, 0, 3)))
    with pytest.raises(ValueError, match="bit depth"):
        ml.write_image(tmp_path / "x.png", np.zeros((2, 2, 3)), bit_depth=12)
    with pytest.raises(ValueError, match="x.tiff"):
        ml.write_image(tmp_path / "x.tiff", np.zeros((2, 2, 3)))
    (tmp_path / "y.txt").write_text("hello")
    with pytest.raises(ValueError, match="y.txt"):
        ml.read_image(tmp_path / "y.txt")
    assert os.listdir(tmp_path) == ["y.txt"]


def test_non_contiguous_input(tmp_path, rng):
    a = rng.random((10, 12, 3)).astype(np.float32)
    view = a[::2, ::-3]  # strided, negative step
    p = tmp_path / "s.exr"
    ml.write_image(p, view)
    b, _ = ml.read_image(p)
    np.testing.assert_array_equal(b, view)
