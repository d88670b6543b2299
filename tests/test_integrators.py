"""The depth, aov and moment integrators from Python: ``Render.channels`` and the EXR hold
the channels Mitsuba 3 names (closed forms are tested in crates/montelux/tests/integrators.rs)."""

import numpy as np
import pytest

import montelux as ml

SCENE = """<scene version="3.0.0">
  {integrator}
  <sensor type="perspective">
    <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="6"/></film>
  </sensor>
  <shape type="sphere"><bsdf type="diffuse"/></shape>
  <emitter type="constant"/>
</scene>
"""


def load(tmp_path, integrator):
    path = tmp_path / "scene.xml"
    path.write_text(SCENE.format(integrator=integrator))
    return ml.load_scene(path)


def test_depth_is_the_distance_to_the_sphere(tmp_path):
    r = ml.render(load(tmp_path, '<integrator type="depth"/>'), spp=16, seed=1)
    centre = r.image[2:4, 3:5]
    # the unit sphere seen from 5 away: t ≈ 4 at the centre (less the near clip), about 0 at
    # the corners (misses, but the gaussian filter reaches a pixel further)
    assert np.all((centre > 3.9) & (centre < 4.1)), centre
    assert r.image[0, 0, 0] < 0.01
    assert np.array_equal(r.image[..., 0], r.image[..., 2])


def test_aov_channels_are_named_as_mitsuba_names_them(tmp_path):
    integrator = '<integrator type="aov"><string name="aovs" value="dd.y:depth,nn:sh_normal"/><integrator type="path" name="img"/></integrator>'
    r = ml.render(load(tmp_path, integrator), spp=8, seed=2)
    ch = r.channels
    names = ["R", "G", "B", "img.R", "img.G", "img.B", "dd.y.T", "nn.X", "nn.Y", "nn.Z"]
    assert set(ch) == set(names + [f"stderr.{n}" for n in names] + ["spp"])
    assert all(ch[n].shape == (6, 8) and ch[n].dtype == np.float32 for n in ch)
    assert np.array_equal(ch["R"], r.image[..., 0]) and np.array_equal(ch["img.G"], r.image[..., 1])
    # the sphere's normal faces the camera (+z) at the centre
    assert ch["nn.Z"][3, 4] > 0.9
    path = tmp_path / "aov.exr"
    r.save(path)
    data, read = ml.read_image(path)
    assert sorted(read) == sorted(ch)
    k = read.index("dd.y.T")
    assert np.array_equal(data[..., k], ch["dd.y.T"])


def test_moment_writes_first_and_second_moments(tmp_path):
    r = ml.render(
        load(tmp_path, '<integrator type="moment"><integrator type="path" name="p"/></integrator>'), spp=16, seed=3
    )
    ch = r.channels
    for axis in "XYZ":
        m1, m2 = ch[f"p.{axis}"], ch[f"m2_p.{axis}"]
        assert np.all(m2 >= m1 * m1 - 1e-5)
    # the first moment's Y is the image's luminance
    y = 0.212671 * r.image[..., 0] + 0.715160 * r.image[..., 1] + 0.072169 * r.image[..., 2]
    np.testing.assert_allclose(ch["p.Y"], y, rtol=1e-5, atol=1e-7)


def test_bad_aov_names_are_errors_with_their_line(tmp_path):
    with pytest.raises(ValueError, match=r"scene.xml:2: .*unknown AOV type \"normal\""):
        load(tmp_path, '<integrator type="aov"><string name="aovs" value="a:normal"/></integrator>')
    s = load(tmp_path, '<integrator type="aov"><string name="aovs" value="a:duv_dx"/></integrator>')
    with pytest.raises(ValueError, match=r"duv_dx.*ray differentials"):
        ml.render(s, spp=1)
    with pytest.raises(ValueError, match=r"adaptive|target_error"):
        ml.render(load(tmp_path, '<integrator type="moment"><integrator type="path"/></integrator>'), target_error=0.1)
