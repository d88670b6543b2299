"""Participating media from Python: volpath and volpathmis renders with error bars and the
usual options, probes inside media against closed forms, summaries and errors."""

import math

import numpy as np
import pytest

import montelux as ml

FOG_BOX = """<scene version="3.0.0">
    <default name="spp" value="16"/>
    <integrator type="volpath"><integer name="max_depth" value="6"/></integrator>
    <medium type="homogeneous" id="fog">
        <rgb name="sigma_t" value="0.3, 0.4, 0.5"/><float name="albedo" value="0.8"/>
        <phase type="isotropic"/>
    </medium>
    <sensor type="perspective">
        <transform name="to_world"><lookat origin="0, 0, 3" target="0, 0, 0" up="0, 1, 0"/></transform>
        <ref id="fog"/>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="24"/><integer name="height" value="16"/></film>
    </sensor>
    <shape type="sphere"><float name="radius" value="0.6"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.5, 0.3"/></bsdf></shape>
    <emitter type="point"><point name="position" x="1" y="1.5" z="1"/><rgb name="intensity" value="4"/></emitter>
</scene>"""


@pytest.fixture()
def fog_box(tmp_path):
    path = tmp_path / "fog.xml"
    path.write_text(FOG_BOX)
    return path


def test_a_fog_scene_renders_with_its_error_bars(fog_box):
    scene = ml.load_scene(fog_box)
    assert scene.summary()["media_by_kind"] == {"homogeneous": 1}
    assert "media      1 (1 homogeneous" in repr(scene)
    r = ml.render(scene, spp=32, seed=1)
    assert r.image.shape == (16, 24, 3)
    assert np.all(np.isfinite(r.image)) and r.image.mean() > 0
    assert np.all(r.stderr >= 0) and r.stderr.mean() > 0
    # the same render is the same on one and two threads
    again = ml.render(scene, spp=32, seed=1, threads=1)
    assert np.array_equal(r.image, again.image)
    # the path tracer ignores media (as Mitsuba's does): the background, black in vacuum,
    # glows with the light the fog scatters
    vacuum = ml.render(scene, spp=32, seed=1, integrator="path")
    assert np.all(vacuum.image[0, 0] == 0) and np.all(r.image[0, 0] > 0)


def test_volpath_and_volpathmis_agree_within_their_errors(fog_box):
    scene = ml.load_scene(fog_box)
    a = ml.render(scene, spp=256, seed=2, integrator="volpath")
    b = ml.render(scene, spp=256, seed=3, integrator="volpathmis")
    # image means: the pixels' errors are nearly independent (box filter by default)
    ma, mb = a.image.mean(axis=(0, 1)), b.image.mean(axis=(0, 1))
    sa = np.sqrt((a.stderr**2).sum(axis=(0, 1))) / a.stderr[..., 0].size
    sb = np.sqrt((b.stderr**2).sum(axis=(0, 1))) / b.stderr[..., 0].size
    assert np.all(np.abs(ma - mb) < 4 * np.hypot(sa, sb) + 1e-6), (ma, mb, sa, sb)


def test_target_error_adaptive_sampled_sobol_and_progress_work_in_media(fog_box):
    scene = ml.load_scene(fog_box)
    r = ml.render(scene, target_error=0.2, max_spp=512, seed=4)
    assert r.spp.min() >= 1 and r.spp.max() <= 512
    s = ml.render(scene, spp=16, seed=4, sampler="sobol")
    assert np.all(np.isfinite(s.image))
    a = ml.render(scene, target_error=0.3, max_spp=256, adaptive=True, seed=4, reconstruction="sampled")
    assert a.spp.min() < a.spp.max() <= 256
    seen = []
    ml.render(scene, spp=8, seed=4, callback=lambda p: seen.append(p.spp))
    assert seen and seen[-1] == 8


def test_probes_see_through_an_absorber(tmp_path):
    path = tmp_path / "slab.xml"
    path.write_text(
        """<scene version="3.0.0">
        <medium type="homogeneous" id="m"><float name="sigma_t" value="0.7"/><float name="albedo" value="0"/></medium>
        <shape type="cube"><bsdf type="null"/><ref name="interior" id="m"/></shape>
        <emitter type="constant"><rgb name="radiance" value="2"/></emitter>
        <emitter type="point"><point name="position" x="0" y="0" z="0"/><rgb name="intensity" value="1"/></emitter>
    </scene>"""
    )
    scene = ml.load_scene(path)
    # through the cube (2 units) to the sky: 2 e^{-1.4}; the point light is not seen by rays
    L = scene.radiance([0.2, 0.3, 4], [0, 0, -1], n=4000, integrator="volpath")
    assert np.all(np.abs(L.mean - 2 * math.exp(-1.4)) < 4 * L.stderr + 1e-5)
    # inside the cube, 0.5 from the point light: its irradiance through 0.5 of absorber plus
    # the sky through the cube's far half (here: measured only through its error bars)
    E = scene.irradiance([0, 0, -0.5], [0, 0, 1], n=4000, strategy="light")
    assert np.all(E.mean > math.exp(-0.35) / 0.25 - 4 * E.stderr)


def test_bad_media_are_named(tmp_path):
    path = tmp_path / "bad.xml"
    path.write_text(
        """<scene version="3.0.0">
        <shape type="sphere"><medium type="homogeneous" name="inside"/></shape>
    </scene>"""
    )
    with pytest.raises(ValueError, match=r"bad\.xml.*interior"):
        ml.load_scene(path)
    path.write_text(
        """<scene version="3.0.0">
        <medium type="heterogeneous"><volume name="sigma_t" type="gridvolume">
            <string name="filename" value="missing.vol"/></volume></medium>
    </scene>"""
    )
    with pytest.raises(ValueError, match=r"missing\.vol"):
        ml.load_scene(path)
