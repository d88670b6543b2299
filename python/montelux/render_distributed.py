"""Renders on a Dask cluster: ``ml.render(scene, spp=..., client=client)``.

The render loop stays on the client (its stop rules, progress and Ctrl-C are those of a
render on one machine); each pass is cut into bands of tile rows, and each band is a Dask
task that renders the pass's samples of its pixels from the film state it is given and
returns the new state (the engine's ``bands.rs``). The client folds the results in the fixed
order one process would, so the image, its standard errors and its sample counts equal
those of ``ml.render(scene, spp=..., seed=...)`` on one machine, bit for bit. A task is a
pure function of its inputs: a worker lost mid-pass costs only its tasks, which Dask runs
again elsewhere with the same result.

The scene goes to the workers once per render: its files (the scene file, includes,
meshes, textures, spectra: what the load read) are packed into one dict and scattered to
every worker; a worker unpacks them into a temporary folder, loads the scene, removes the
folder and keeps the loaded scene (and its BVH) for the next task of the same pack. So the
workers need not share the client's files.
"""

from __future__ import annotations

import hashlib
import itertools
import os
import shutil
import tempfile
import threading
from collections import OrderedDict
from typing import Any

from . import _core, _dask

#: Seconds a pass lasts, about: long enough that Dask's per-task overhead (a few ms) and the
#: film state's trip (64 bytes a pixel each way) stay a few per cent of it.
PASS_SECONDS = 2.0

#: Loaded scenes a worker process keeps, by pack key (the newest ones).
_KEPT_SCENES = 4
_scenes: OrderedDict[str, _core.Scene] = OrderedDict()
_scenes_lock = threading.Lock()
_passes = itertools.count()


def pack_scene(scene: _core.Scene | None) -> dict[str, Any]:
    """The scene as a dict a worker can load without the client's files.

    ``{"key", "builtin", "params", "main", "files"}``: ``files`` maps each file the load read
    to its bytes, by its path relative to the folder holding them all, and ``main`` is the
    scene file among them (None for the built-in Cornell box). ``key`` identifies the pack.
    """
    if scene is None:
        scene = _core.Scene.cornell_box()
    if not isinstance(scene, _core.Scene):
        raise TypeError(
            f"`scene` must be a montelux.Scene (ml.load_scene(path) or ml.Scene.cornell_box()), got {type(scene).__name__}"
        )
    return pack_recipe(scene._recipe())


def pack_recipe(recipe: dict[str, Any]) -> dict[str, Any]:
    """``pack_scene`` of a scene's recipe (``Scene._recipe()``)."""
    params = [tuple(p) for p in recipe["params"]]
    digest = hashlib.sha256(repr((recipe["builtin"], params)).encode())
    files: dict[str, bytes] = {}
    main = None
    if not recipe["builtin"]:
        paths = [os.path.abspath(p) for p in recipe["files"]]
        if not paths:
            raise ValueError("the scene was not loaded from a file, so it cannot be sent to the workers")
        root = os.path.commonpath([os.path.dirname(p) for p in paths])
        for p in paths:
            rel = os.path.relpath(p, root)
            with open(p, "rb") as f:
                files[rel] = f.read()
            digest.update(rel.encode() + b"\0" + hashlib.sha256(files[rel]).digest())
        main = os.path.relpath(os.path.abspath(recipe["source"]), root)
    return {"key": digest.hexdigest(), "builtin": recipe["builtin"], "params": params, "main": main, "files": files}


def scene_of(pack: dict[str, Any]) -> _core.Scene:
    """The scene of a pack, loaded once per process (the newest few are kept)."""
    key = pack["key"]
    with _scenes_lock:
        if key in _scenes:
            _scenes.move_to_end(key)
            return _scenes[key]
    params = dict(pack["params"])
    if pack["builtin"]:
        scene = _core.Scene.cornell_box(**params)
    else:
        folder = tempfile.mkdtemp(prefix="montelux-scene-")
        try:
            for rel, data in pack["files"].items():
                path = os.path.join(folder, rel)
                os.makedirs(os.path.dirname(path), exist_ok=True)
                with open(path, "wb") as f:
                    f.write(data)
            scene = _core.load_scene(os.path.join(folder, pack["main"]), **params)
        finally:
            shutil.rmtree(folder, ignore_errors=True)
    with _scenes_lock:
        _scenes[key] = scene
        while len(_scenes) > _KEPT_SCENES:
            _scenes.popitem(last=False)
    return scene


def render_band(pack: dict[str, Any], request: str, task: bytes) -> bytes:
    """One band of one pass, on a worker (the task Dask runs)."""
    return _core._render_band(scene_of(pack), request, task)


class _DaskRunner:
    """Hands each pass's band tasks to the cluster and returns their results in order."""

    def __init__(self, client: Any, pack: Any, bands: int, pass_seconds: float) -> None:
        self.client = client
        self.pack = pack
        self.bands = bands
        self.pass_seconds = pass_seconds
        self.token = _dask.run_token()

    def __call__(self, request: str, tasks: list[bytes]) -> list[bytes]:
        n = next(_passes)
        # the dashboard groups the tasks as montelux-render-band
        futures = [
            self.client.submit(
                render_band,
                self.pack,
                request,
                task,
                key=_dask.task_key("montelux-render-band", k, f"{self.token}-{n}"),
                pure=False,
            )
            for k, task in enumerate(tasks)
        ]
        try:
            return _dask.gather(self.client, futures)
        except BaseException:
            # Ctrl-C or a failed task: nothing of this pass stays on the cluster
            _dask.cancel(self.client, futures)
            raise


def cli_runner(address: str, recipe: dict[str, Any]) -> _DaskRunner:
    """The pass runner of ``montelux render --scheduler ADDRESS`` (the Rust command line calls
    it through the Python package's ``montelux``): a client of that scheduler, the scene sent."""
    distributed = _dask.require_distributed()
    try:
        client = distributed.Client(address, timeout=10)
    except (OSError, TimeoutError) as e:
        raise OSError(f"cannot reach the Dask scheduler at {address}: {e}") from e
    if not client.nthreads():
        raise ValueError(f"the Dask cluster at {address} has no workers (start some with `montelux worker {address}`)")
    [packed] = client.scatter([pack_recipe(recipe)], broadcast=True, hash=False)
    return _DaskRunner(client, packed, 2 * _dask.worker_threads(client), PASS_SECONDS)


def render_on(
    client: Any,
    scene: _core.Scene | None,
    spp: int | None,
    *,
    bands: int | None = None,
    pass_seconds: float = PASS_SECONDS,
    **options: Any,
) -> _core.Render:
    """``ml.render(scene, spp, **options)`` with its passes on the cluster of ``client``."""
    client = _dask.check_client(client)
    if options.get("threads") is not None:
        raise ValueError(
            "`threads` applies to a render on this machine; with client=, each worker renders on its own threads (dask worker --nthreads)"
        )
    if scene is None:
        scene = _core.Scene.cornell_box()
    pack = pack_scene(scene)
    untyped: Any = client
    if not untyped.nthreads():
        raise ValueError("the Dask cluster has no workers (start some with `montelux worker <scheduler address>`)")
    # a few bands a worker thread, so a slow or lost worker's share is small
    bands = bands if bands is not None else 2 * _dask.worker_threads(client)
    if not (isinstance(bands, int) and bands >= 1):
        raise ValueError(f"`bands` must be an integer ≥ 1, got {bands!r}")
    [packed] = untyped.scatter([pack], broadcast=True, hash=False)
    try:
        runner = _DaskRunner(client, packed, bands, pass_seconds)
        return _core.render(scene, spp, _runner=runner, **options)
    finally:
        # the scene leaves the workers' memory with the render (their loaded copy stays)
        _dask.cancel(client, [packed])
