"""Renders on a Dask cluster (``ml.render(client=...)``): the same image as one process, bit
for bit, whatever the stop rule; a worker killed mid-render changes nothing; the workers
load the scene from what the client sent, not from its files."""

from __future__ import annotations

import os
import shutil
import signal

import numpy as np
import pytest
from distributed import Client, LocalCluster

import montelux as ml
from montelux import render_distributed

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def client():
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def same(a: ml.Render, b: ml.Render) -> None:
    assert a.image.tobytes() == b.image.tobytes(), "the images differ"
    assert np.array_equal(a.stderr, b.stderr, equal_nan=True), "the standard errors differ"
    assert np.array_equal(a.spp, b.spp), "the sample counts differ"
    assert (a.samples, a.stop_reason) == (b.samples, b.stop_reason)


@pytest.mark.parametrize(
    "options",
    [
        dict(spp=24, seed=3),
        dict(spp=16, seed=5, sampler="sobol", reconstruction="sampled"),
        dict(target_error=0.25, max_spp=64, seed=1),
        dict(target_error=0.25, max_spp=64, seed=1, adaptive=True),
        dict(spp=12, seed=2, strategy="light"),
    ],
    ids=["spp", "sobol-sampled", "target-error", "adaptive", "direct"],
)
def test_cluster_renders_are_bit_identical_to_one_process(client, options):
    scene = ml.Scene.cornell_box(res=48)
    same(ml.render(scene, **options), ml.render(scene, client=client, **options))


def test_a_render_for_the_denoiser_has_the_same_feature_films_on_the_cluster(client):
    pytest.importorskip("pyoidn", reason="the denoise extra")
    scene = ml.Scene.cornell_box(res=40)
    here, there = (
        ml.render(scene, spp=8, seed=6, denoise=True),
        ml.render(scene, spp=8, seed=6, denoise=True, client=client),
    )
    same(here, there)
    a, b = here.channels, there.channels
    assert sorted(a) == sorted(b)
    for name in a:
        assert np.array_equal(a[name], b[name], equal_nan=True), name


def test_a_scene_of_files_renders_on_the_cluster_as_here(client):
    scene = ml.load_scene(os.path.join(ROOT, "scenes", "veach-mis.xml"), spp=4)
    same(ml.render(scene, seed=9), ml.render(scene, seed=9, client=client))


def test_workers_load_the_scene_from_what_the_client_sent(client, tmp_path):
    # a scene of its own files (an include and an OBJ mesh), packed, then its folder removed
    folder = tmp_path / "scene"
    (folder / "meshes").mkdir(parents=True)
    (folder / "meshes" / "quad.obj").write_text("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3\nf 1 3 4\n")
    (folder / "light.xml").write_text(
        '<scene version="3.0.0"><emitter type="constant"><rgb name="radiance" value="1"/></emitter></scene>'
    )
    (folder / "main.xml").write_text(
        '<scene version="3.0.0"><include filename="light.xml"/>'
        '<sensor type="perspective"><transform name="to_world"><lookat origin="0,0,4" target="0,0,0" up="0,1,0"/></transform>'
        '<film type="hdrfilm"><integer name="width" value="24"/><integer name="height" value="16"/></film></sensor>'
        '<shape type="obj"><string name="filename" value="meshes/quad.obj"/></shape></scene>'
    )
    scene = ml.load_scene(str(folder / "main.xml"))
    pack = render_distributed.pack_scene(scene)
    assert sorted(pack["files"]) == ["light.xml", "main.xml", os.path.join("meshes", "quad.obj")]
    here = ml.render(scene, spp=8, seed=4)
    # the folder is removed once the render has uploaded the scene (after its first pass)
    there = ml.render(scene, spp=8, seed=4, client=client, callback=lambda p: shutil.rmtree(folder, ignore_errors=True))
    assert not folder.exists()
    same(here, there)
    # a worker loads the pack with the folder gone
    triangles = client.submit(
        lambda p: render_distributed.scene_of(dict(p, key="fresh")).triangles, pack, pure=False
    ).result()
    assert triangles == 2


def test_a_killed_worker_loses_only_its_pass(client):
    scene = ml.Scene.cornell_box(res=64)
    options = dict(spp=256, seed=11)
    here = ml.render(scene, **options)
    pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one(progress: ml.RenderProgress) -> None:
        if getattr(progress, "pass") == 1 and not killed:
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])

    there = ml.render(scene, client=client, callback=kill_one, **options)
    assert killed, "the render ended before a worker could be killed"
    assert there.passes >= 2
    same(here, there)
    client.wait_for_workers(2, timeout=60)


def test_a_cancelled_cluster_render_keeps_its_merged_passes(client):
    scene = ml.Scene.cornell_box(res=32)
    r = ml.render(scene, spp=4096, seed=1, client=client, callback=lambda p: getattr(p, "pass") < 2)
    assert r.stop_reason == "cancelled" and r.passes == 2
    assert int(r.spp.min()) == int(r.spp.max()) > 0


def test_cluster_options_are_checked(client):
    with pytest.raises(TypeError, match="distributed.Client"):
        ml.render(ml.Scene.cornell_box(res=8), spp=1, client="tcp://nowhere:8786")
    with pytest.raises(ValueError, match="threads"):
        ml.render(ml.Scene.cornell_box(res=8), spp=1, threads=2, client=client)


def test_without_dask_client_names_the_extra(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # as if not installed
    with pytest.raises(ImportError, match=r"montelux\[distributed\]"):
        ml.render(ml.Scene.cornell_box(res=8), spp=1, client=object())


def test_the_command_line_renders_on_a_scheduler(client, tmp_path):
    import subprocess
    import sys

    address = client.scheduler.address
    cli = [sys.executable, "-m", "montelux._cli", "render", "-q", "-D", "res=32", "--spp", "8", "--seed", "2"]
    here = subprocess.run([*cli, "-o", str(tmp_path / "here.exr")], capture_output=True, text=True)
    there = subprocess.run(
        [*cli, "--scheduler", address, "-o", str(tmp_path / "there.exr")], capture_output=True, text=True
    )
    assert here.returncode == 0 and there.returncode == 0, there.stderr
    (a, names), (b, _) = ml.read_image(tmp_path / "here.exr"), ml.read_image(tmp_path / "there.exr")
    assert "stderr.R" in names and a.tobytes() == b.tobytes(), "the cluster's image differs"
    # an unreachable scheduler: a clear error, no file
    bad = subprocess.run(
        [*cli, "--scheduler", "tcp://127.0.0.1:9", "-o", str(tmp_path / "bad.exr")], capture_output=True, text=True
    )
    assert bad.returncode == 2 and "tcp://127.0.0.1:9" in bad.stderr and not (tmp_path / "bad.exr").exists()
    usage = subprocess.run([sys.executable, "-m", "montelux._cli", "worker", "--help"], capture_output=True, text=True)
    assert usage.returncode == 0 and "montelux worker tcp://" in usage.stdout


def test_integrators_of_several_films_render_on_the_cluster(client, tmp_path):
    # aov: the further films (outputs.rs) are passes of their own, each in bands
    path = tmp_path / "aov.xml"
    path.write_text(
        '<scene version="3.0.0"><integrator type="aov"><string name="aovs" value="dd.y:depth,nn:sh_normal"/>'
        '<integrator type="path" name="img"/></integrator>'
        '<sensor type="perspective"><transform name="to_world"><lookat origin="0,0,5" target="0,0,0" up="0,1,0"/>'
        '</transform><film type="hdrfilm"><integer name="width" value="40"/><integer name="height" value="24"/></film>'
        '</sensor><shape type="sphere"><bsdf type="diffuse"/></shape><emitter type="constant"/></scene>'
    )
    scene = ml.load_scene(path)
    here, there = ml.render(scene, spp=8, seed=3), ml.render(scene, spp=8, seed=3, client=client)
    same(here, there)
    assert here.channels.keys() == there.channels.keys()
    for name, value in here.channels.items():
        assert value.tobytes() == there.channels[name].tobytes(), name


def test_a_cluster_render_resumes_and_stops_by_time(client, tmp_path):
    scene = ml.Scene.cornell_box(res=128)
    ml.render(scene, spp=16, seed=6, integrator="direct").save(tmp_path / "half.exr")
    here = ml.render(scene, spp=32, integrator="direct", resume=tmp_path / "half.exr")
    there = ml.render(scene, spp=32, integrator="direct", resume=tmp_path / "half.exr", client=client)
    same(here, there)
    timed = ml.render(ml.Scene.cornell_box(res=32), time_limit=1.0, seed=1, client=client)
    assert timed.stop_reason == "time_limit" and timed.time < 3.0
    assert int(timed.spp.min()) == int(timed.spp.max()) >= 2
