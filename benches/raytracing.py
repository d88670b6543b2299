"""Ray-tracing benchmark: montelux's BVH against Embree 4 (through `embreex`), side by side.

Run by benches/raytracing.sh (which makes benches/.venv-rt with numpy, embreex and maturin
and installs a release build of montelux into it); writes benches/RESULTS-raytracing.md and
its headline tables into the `raytracing` section of benches/RESULTS.md (results_index.py).

    python benches/raytracing.py                 # the full run (~2.5 minutes on 2 cores)
    python benches/raytracing.py --quick         # smoke run, small sizes, not for quoting
    python benches/raytracing.py --out DIR       # write RESULTS-raytracing.md into DIR

What is measured, for two scenes (the Cornell box, 36 triangles; a displaced UV sphere of
~2M triangles written to a binary PLY and loaded through a Mitsuba XML file):

- BVH build: montelux's first `scene.bvh_stats()` (the BVH is built lazily on the first
  query; the wall time of that call includes copying the shapes into the accelerator) and
  the build seconds montelux reports itself; Embree's `rtcCommitScene` (embreex commits on
  the first `run`, timed with a one-ray `run`). Mesh upload (PLY parsing for montelux,
  embreex's Python-level copy into Embree's buffers) is not timed for either.
- Traversal: the same rays, generated once with numpy, through `scene.intersect` /
  `scene.occluded` (montelux) and `EmbreeScene.run` (embreex), both given float32 arrays
  and returning the same hit record: embreex's `output=1` (t, u, v, Ng, geomID, primID)
  and montelux's `fields=("t", "bary", "normal", "shape", "prim")`, float32 with int32 ids;
  `query="OCCLUDED"` with per-ray t_max for shadow rays. A further column gives montelux
  with float64 arrays and its full default record (also position, shading normal, uv). Only the call is
  timed; median of the repetitions, the two engines interleaved repetition by repetition
  so that load from other processes on this shared machine hits both alike.
  Ray kinds: camera (pinhole grid), shadow (primary hit -> random point on the light, with
  t_max just short of it), diffuse (primary hit -> cosine-weighted direction about the
  normal facing the viewer: incoherent), and for the sphere also diffuse-inward (about the
  inward normal: every ray crosses the sphere, long incoherent rays) and, for both, "null"
  rays that miss the scene's bounding box (the per-ray cost of the Python call itself).
- Threads: one process per thread count. 1 thread: RAYON_NUM_THREADS=1 and the process
  pinned to one CPU (taskset), which is also what limits Embree's TBB build to one thread
  (this embreex wheel's Embree reads no config file; its device config is not exposed).
  All threads: RAYON_NUM_THREADS=nproc; embreex's `run` is a serial loop that releases the
  GIL, so for Embree the rays are split into chunks of 32768 and run on a thread pool of
  nproc Python threads (results concatenated, inside the timing).
- Shared machines: before each worker the script waits (up to --max-wait s) for the CPUs to
  be >= 85% idle, and the report gives, for every timed call, the cores it actually got
  (process CPU time / wall time), with a warning when the all-threads run got too few.
- Cross-check: hit distances of both engines agree (|dt| <= 1e-4*max(1,t), or both miss)
  and occlusion answers agree, for >= 99.9% of rays of every kind.

Both engines are measured through their Python array interfaces, so numpy conversion and
output allocation are inside every number for both. The `null` row measures that
overhead; `cargo bench -p montelux --bench bvh` (quoted when its log is given) is Rust-only.
"""

import argparse
import datetime
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

import results_index  # benches/ (this script's folder)

for _v in (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "NUMEXPR_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

# The hit record embreex's run(output=1) returns (tfar, u, v, Ng, geomID, primID), by
# montelux's field names.
EMBREE_FIELDS = ("t", "bary", "normal", "shape", "prim")
EPS = 1e-4  # ray-origin offset along the normal (both scenes are ~2 units across)
CHUNK = 32768  # rays per embreex call when Embree runs on several Python threads
AGREE_TOL = 1e-4  # relative hit-distance tolerance of the cross-check

# ---------------------------------------------------------------------------------------
# Scenes


def rot(axis, deg):
    """Rotation matrix about a unit axis (right-handed), as Mitsuba's <rotate>."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    t = np.radians(deg)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K


RECT_V = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
RECT_I = np.array([[0, 1, 2], [0, 2, 3]])


def cube_mesh():
    V, I = [], []
    for axis in range(3):
        for sign in (-1, 1):
            u, v = [(axis + 1) % 3, (axis + 2) % 3]
            base = len(V)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = [0, 0, 0]
                p[axis], p[u], p[v] = sign, a, b
                V.append(p)
            I += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    return np.array(V, float), np.array(I)


# The Cornell box of ../shared/scenes/cornell-box/scene.xml (= ml.Scene.cornell_box()):
# (shape, scale, rotation axis, angle, translation); to_world = T·R·S.
CORNELL = [
    ("rect", (0.23, 0.19, 0.19), (1, 0, 0), 90, (0, 0.99, 0.01)),  # light
    ("rect", (1, 1, 1), (1, 0, 0), -90, (0, -1, 0)),  # floor
    ("rect", (1, 1, 1), (1, 0, 0), 90, (0, 1, 0)),  # ceiling
    ("rect", (1, 1, 1), (1, 0, 0), 0, (0, 0, -1)),  # back
    ("rect", (1, 1, 1), (0, 1, 0), -90, (1, 0, 0)),  # green wall
    ("rect", (1, 1, 1), (0, 1, 0), 90, (-1, 0, 0)),  # red wall
    ("cube", (0.3, 0.3, 0.3), (0, 1, 0), -17, (0.335, -0.7, 0.38)),  # small box
    ("cube", (0.3, 0.61, 0.3), (0, 1, 0), 18.25, (-0.33, -0.4, -0.28)),  # large box
]
CORNELL_CAMERA = dict(origin=(0, 0, 3.9), target=(0, 0, 0), up=(0, 1, 0), fov=39.3077)
# The light as a parallelogram: corner + s·e1 + t·e2, s, t in [0, 1].
CORNELL_LIGHT = (np.array([-0.23, 0.99, -0.18]), np.array([0.46, 0, 0]), np.array([0, 0, 0.38]))


def cornell_triangles():
    cube = cube_mesh()
    Vs, Is, base = [], [], 0
    for kind, s, axis, angle, t in CORNELL:
        V, I = (RECT_V, RECT_I) if kind == "rect" else cube
        W = (V * np.array(s)) @ rot(axis, angle).T + np.array(t)
        Vs.append(W)
        Is.append(I + base)
        base += len(V)
    return np.concatenate(Vs).astype(np.float32), np.concatenate(Is).astype(np.int32)


SPHERE_CAMERA = dict(origin=(0.4, 0.6, 2.4), target=(0, 0, 0), up=(0, 1, 0), fov=50.0)
SPHERE_LIGHT = (np.array([3.0, 4.0, 5.0]), 0.5)  # a spherical light: centre, radius


def displaced_sphere(n_theta, n_phi):
    """A UV sphere with n_theta-1 rings of n_phi vertices plus two poles, radially displaced
    by a few sines and a little per-vertex noise: 2·n_phi·(n_theta-1) triangles."""
    th = np.pi * np.arange(1, n_theta) / n_theta
    ph = 2 * np.pi * np.arange(n_phi) / n_phi
    T, P = np.meshgrid(th, ph, indexing="ij")
    rng = np.random.default_rng(7)
    r = (
        1
        + 0.05 * np.sin(13 * T) * np.cos(17 * P)
        + 0.02 * np.sin(61 * T + 5 * P)
        + 0.01 * np.sin(150 * T) * np.sin(140 * P)
        + 0.002 * rng.standard_normal(T.shape)
    )
    V = np.stack([r * np.sin(T) * np.cos(P), r * np.cos(T), r * np.sin(T) * np.sin(P)], -1).reshape(-1, 3)
    V = np.concatenate([V, [[0, 1, 0], [0, -1, 0]]])
    north, south = len(V) - 2, len(V) - 1
    i = np.arange(n_theta - 2)[:, None]
    j = np.arange(n_phi)[None, :]
    a, b = i * n_phi + j, (i + 1) * n_phi + j
    c, d = (i + 1) * n_phi + (j + 1) % n_phi, i * n_phi + (j + 1) % n_phi
    quads = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    jj = np.arange(n_phi)
    last = (n_theta - 2) * n_phi
    caps = np.concatenate(
        [
            np.stack([np.full(n_phi, north), jj, (jj + 1) % n_phi], -1),
            np.stack([np.full(n_phi, south), last + (jj + 1) % n_phi, last + jj], -1),
        ]
    )
    I = np.concatenate([quads, caps])
    return V.astype(np.float32), I.astype(np.int32)


def write_ply(path, V, I):
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment montelux benches/raytracing.py\n"
        f"element vertex {len(V)}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {len(I)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    face = np.empty(len(I), dtype=[("n", "u1"), ("v", "<i4", 3)])
    face["n"] = 3
    face["v"] = I
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(np.ascontiguousarray(V, "<f4").tobytes())
        f.write(face.tobytes())


def write_sphere_xml(path, ply_name, res):
    c = SPHERE_CAMERA
    fmt = lambda v: ", ".join(str(x) for x in v)  # noqa: E731
    with open(path, "w") as f:
        f.write(f"""<scene version="3.0.0">
    <sensor type="perspective">
        <float name="fov" value="{c["fov"]}"/>
        <transform name="to_world">
            <lookat origin="{fmt(c["origin"])}" target="{fmt(c["target"])}" up="{fmt(c["up"])}"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="{res}"/>
            <integer name="height" value="{res}"/>
        </film>
    </sensor>
    <shape type="ply">
        <string name="filename" value="{ply_name}"/>
    </shape>
</scene>
""")


# ---------------------------------------------------------------------------------------
# Rays (float32 values; montelux gets them as float64, which is exact)


def normalize(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def camera_rays(cam, res, rng=None):
    """A pinhole grid, one ray per pixel: through a uniformly jittered point of the pixel
    (as a path tracer samples it), or through its centre when rng is None."""
    o = np.array(cam["origin"], float)
    fwd = normalize(np.array(cam["target"], float) - o)
    right = normalize(np.cross(fwd, cam["up"]))
    up = np.cross(right, fwd)
    h = np.tan(np.radians(cam["fov"]) / 2)
    X, Y = np.meshgrid(np.arange(res) + 0.5, np.arange(res) + 0.5)
    if rng is not None:
        X = X + rng.random(X.shape) - 0.5
        Y = Y + rng.random(Y.shape) - 0.5
    X, Y = X / res * 2 - 1, 1 - Y / res * 2
    d = fwd + h * X.reshape(-1, 1) * right + h * Y.reshape(-1, 1) * up
    return np.broadcast_to(o, d.shape).copy(), normalize(d)


def frame(n):
    """Two tangents completing n (unit, (m, 3)) to an orthonormal frame (Duff et al. 2017)."""
    s = np.where(n[:, 2] >= 0, 1.0, -1.0)
    a = -1 / (s + n[:, 2])
    b = n[:, 0] * n[:, 1] * a
    t1 = np.stack([1 + s * n[:, 0] ** 2 * a, s * b, -s * n[:, 0]], -1)
    t2 = np.stack([b, s + n[:, 1] ** 2 * a, -n[:, 1]], -1)
    return t1, t2


def cosine_dirs(n, rng):
    u1, u2 = rng.random(len(n)), rng.random(len(n))
    r, phi = np.sqrt(u1), 2 * np.pi * u2
    t1, t2 = frame(n)
    w = (r * np.cos(phi))[:, None] * t1 + (r * np.sin(phi))[:, None] * t2 + np.sqrt(1 - u1)[:, None] * n
    return normalize(w)


def f32(*arrays):
    return [np.ascontiguousarray(a, np.float32) for a in arrays]


def make_rays(scene, cam, res, light_points, inward, seed):
    """Camera rays; from their hits (montelux's, cross-checked against Embree later) shadow
    rays to light_points(m, rng) and cosine-distributed bounce rays; null rays."""
    rng = np.random.default_rng(seed)
    o, d = f32(*camera_rays(cam, res, rng))
    rays = {"camera": (o, d, None)}
    h = scene.intersect(o.astype(np.float64), d.astype(np.float64))
    hit = np.isfinite(h["t"])
    p = h["position"][hit]
    n = normalize(h["normal"][hit])
    n = np.where((np.sum(n * d[hit], axis=1) > 0)[:, None], -n, n)  # facing the viewer
    L = light_points(len(p), rng)
    to_l = L - p
    side = np.where((np.sum(to_l * n, axis=1) >= 0)[:, None], n, -n)
    so = p + EPS * side
    to_l = L - so
    dist = np.linalg.norm(to_l, axis=1)
    so, sd, st = f32(so, to_l / dist[:, None], dist * (1 - 1e-3))
    rays["shadow"] = (so, sd, st)
    rays["diffuse"] = tuple(f32(p + EPS * n, cosine_dirs(n, rng))) + (None,)
    if inward:
        rays["diffuse-inward"] = tuple(f32(p - EPS * n, cosine_dirs(-n, rng))) + (None,)
    m = len(o)
    no = np.array([50.0, 60.0, 70.0]) + rng.random((m, 3))
    nd = normalize(np.array([1.0, 1.0, 1.0]) + 0.3 * rng.random((m, 3)))
    rays["null"] = tuple(f32(no, nd)) + (None,)
    rays["null-shadow"] = tuple(f32(no, nd, np.full(m, 1e3)))
    return rays, float(hit.mean())


def cornell_light_points(m, rng):
    c, e1, e2 = CORNELL_LIGHT
    return c + rng.random((m, 1)) * e1 + rng.random((m, 1)) * e2


def sphere_light_points(m, rng):
    c, r = SPHERE_LIGHT
    return c + r * normalize(rng.standard_normal((m, 3)))


# ---------------------------------------------------------------------------------------
# The worker: one process per thread count


def embree_scene(V, I, robust=True):
    from embreex import rtcore_scene as rtcs
    from embreex.mesh_construction import TriangleMesh

    es = rtcs.EmbreeScene(robust=robust)
    TriangleMesh(es, V, I)
    one = np.array([[0.0, 0.0, 1e6]], np.float32)
    c0, t0 = time.process_time(), time.perf_counter()
    es.run(one, one)  # commits (builds the BVH) on the first call
    return es, time.perf_counter() - t0, time.process_time() - c0


def ml_build(load):
    sc = load()
    c0, t0 = time.process_time(), time.perf_counter()
    stats = sc.bvh_stats()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    m = re.search(r"built in ([0-9.eE+-]+) s", stats)
    return sc, wall, cpu, (float(m.group(1)) if m else None), stats


class Embree:
    """embreex calls, on a pool of Python threads when threads > 1."""

    def __init__(self, es, threads):
        self.es = es
        self.pool = ThreadPoolExecutor(threads) if threads > 1 else None

    def _map(self, f, n):
        if self.pool is None:
            return [f(slice(0, n))]
        return list(self.pool.map(f, [slice(i, min(i + CHUNK, n)) for i in range(0, n, CHUNK)]))

    def intersect(self, o, d):
        parts = self._map(lambda s: self.es.run(o[s], d[s], output=1), len(o))
        if len(parts) == 1:
            return parts[0]
        return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}

    def occluded(self, o, d, t):
        parts = self._map(lambda s: self.es.run(o[s], d[s], dists=t[s], query="OCCLUDED"), len(o))
        return (np.concatenate(parts) if len(parts) > 1 else parts[0]) == 0


def agreement(kind, ml_out, em_out):
    if isinstance(ml_out, np.ndarray):
        return float(np.mean(ml_out == em_out)), int(ml_out.sum()), int(em_out.sum())
    ok, tm, te = agree_t(ml_out, em_out)
    return float(ok.mean()), int(np.isfinite(tm).sum()), int(np.isfinite(te).sum())


def agree_t(ml_out, em_out):
    tm = ml_out["t"]
    te = np.where(em_out["primID"] >= 0, em_out["tfar"].astype(np.float64), np.inf)
    with np.errstate(invalid="ignore"):
        close = np.abs(tm - te) <= AGREE_TOL * np.maximum(1.0, np.abs(te))
    ok = (np.isinf(tm) & np.isinf(te)) | (np.isfinite(tm) & np.isfinite(te) & close)
    return ok, tm, te


def seam_check(work, res):
    """Untimed: camera rays through exact pixel centres of the Cornell box, which (by the
    grid's symmetry) include rays through the exact corners where two walls meet. Compared
    for montelux's built-in box, for the same triangles as Embree's loaded from a PLY, and
    Embree."""
    import montelux as ml

    V, I = np.load(os.path.join(work, "cornell_V.npy")), np.load(os.path.join(work, "cornell_I.npy"))
    write_ply(os.path.join(work, "cornell.ply"), V, I)
    with open(os.path.join(work, "cornell.xml"), "w") as f:
        f.write(
            '<scene version="3.0.0"><shape type="ply"><string name="filename" value="cornell.ply"/></shape></scene>\n'
        )
    o, d = f32(*camera_rays(CORNELL_CAMERA, res))
    em = embree_scene(V, I)[0].run(o, d, output=1)
    out = {"n": int(len(o))}
    for name, sc in (("builtin", ml.Scene.cornell_box()), ("ply", ml.load_scene(os.path.join(work, "cornell.xml")))):
        ok, tm, te = agree_t(sc.intersect(o.astype(np.float64), d.astype(np.float64)), em)
        out[name] = {
            "agree": float(ok.mean()),
            "ml_miss_em_hit": int((np.isinf(tm) & np.isfinite(te)).sum()),
            "other": int((~ok).sum() - (np.isinf(tm) & np.isfinite(te)).sum()),
        }
        if name == "builtin" and (~ok).any():
            i = int(np.nonzero(~ok)[0][0])
            out[name]["example"] = {
                "pixel": [i % res, i // res],
                "origin": o[i].tolist(),
                "dir": d[i].tolist(),
                "t_montelux": float(tm[i]),
                "t_embree": float(te[i]),
                "embree_hit_point": (o[i] + te[i] * d[i]).tolist() if np.isfinite(te[i]) else None,
            }
    return out


def worker(work, threads, reps, build_reps):
    import embreex

    import montelux as ml

    out = {
        "threads": threads,
        "affinity": sorted(os.sched_getaffinity(0)),
        "rayon_num_threads": os.environ.get("RAYON_NUM_THREADS"),
        "montelux": getattr(ml, "__version__", "?"),
        "embreex": getattr(embreex, "__version__", "?"),
        "scenes": {},
    }
    try:
        from embreex import rtcore

        out["embree"] = repr(rtcore.EmbreeDevice())
    except Exception as e:  # pragma: no cover
        out["embree"] = f"? ({e})"
    # Start rayon's pool (and Embree's TBB threads) before anything is timed.
    warm = ml.Scene.cornell_box()
    warm.bvh_stats()
    Vc, Ic = np.load(os.path.join(work, "cornell_V.npy")), np.load(os.path.join(work, "cornell_I.npy"))
    embree_scene(Vc, Ic)
    if threads == 1 and os.environ.get("MONTELUX_RT_UNPIN"):
        # Started pinned to one CPU so that TBB (Embree's build) and rayon size their pools
        # to one thread; both keep that size. Now let every thread of the process run on
        # any CPU again, so that on a shared machine the one busy thread is not stuck
        # behind another job on the pinned CPU.
        cpus = set(range(os.cpu_count() or 1))
        for tid in os.listdir("/proc/self/task"):
            try:
                os.sched_setaffinity(int(tid), cpus)
            except OSError:
                pass
        out["affinity_after_warmup"] = sorted(os.sched_getaffinity(0))
        out["threads_in_process"] = len(os.listdir("/proc/self/task"))
    scenes = [
        ("cornell", lambda: ml.Scene.cornell_box(), Vc, Ic),
        (
            "sphere",
            lambda: ml.load_scene(os.path.join(work, "sphere.xml")),
            np.load(os.path.join(work, "sphere_V.npy")),
            np.load(os.path.join(work, "sphere_I.npy")),
        ),
    ]
    for name, load, V, I in scenes:
        res = {"triangles": int(len(I)), "build": {}, "rays": {}}
        # Build, interleaved; keep the last of each for traversal.
        mb, eb = [], []
        for _ in range(build_reps):
            sc = es = None
            t0 = time.perf_counter()
            sc, wall, cpu, own, stats = ml_build(load)
            mb.append({"wall": wall, "cpu": cpu, "reported": own, "load_s": time.perf_counter() - t0 - wall})
            es, ewall, ecpu = embree_scene(V, I)
            eb.append({"wall": ewall, "cpu": ecpu})
        res["build"]["montelux"] = mb
        res["build"]["embree"] = eb
        res["bvh_stats"] = stats
        es_fast, fw, fc = embree_scene(V, I, robust=False)
        res["build"]["embree_nonrobust"] = [{"wall": fw, "cpu": fc}]
        E, Ef = Embree(es, threads), Embree(es_fast, threads)
        rays = dict(np.load(os.path.join(work, f"{name}_rays.npz")))
        kinds = [
            k for k in ("camera", "shadow", "diffuse", "diffuse-inward", "null", "null-shadow") if f"{k}_o" in rays
        ]
        for kind in kinds:
            o, d = rays[f"{kind}_o"], rays[f"{kind}_d"]
            t = rays.get(f"{kind}_t")
            o64, d64 = o.astype(np.float64), d.astype(np.float64)
            t64 = t.astype(np.float64) if t is not None else None
            if t is not None:
                calls = {
                    "montelux": lambda: sc.occluded(o, d, t),
                    "embree": lambda: E.occluded(o, d, t),
                    "embree_nonrobust": lambda: Ef.occluded(o, d, t),
                    "montelux_full": lambda: sc.occluded(o64, d64, t64),
                }
            else:
                calls = {
                    "montelux": lambda: sc.intersect(o, d, fields=EMBREE_FIELDS),
                    "embree": lambda: E.intersect(o, d),
                    "embree_nonrobust": lambda: Ef.intersect(o, d),
                    "montelux_full": lambda: sc.intersect(o64, d64),
                }
            results = {k: f() for k, f in calls.items()}  # warm-up, and the answers
            times = {k: [] for k in calls}
            cpus = {k: [] for k in calls}
            for _ in range(reps):
                for k, f in calls.items():
                    c0, t0 = time.process_time(), time.perf_counter()
                    f()
                    times[k].append(time.perf_counter() - t0)
                    cpus[k].append(time.process_time() - c0)
            entry = {"n": int(len(o)), "times": times, "cpu": cpus}
            if not kind.startswith("null"):
                entry["agree"], entry["ml_hits"], entry["em_hits"] = agreement(
                    kind, results["montelux"], results["embree"]
                )
            res["rays"][kind] = entry
            print(
                f"  [{threads} thr] {name:7s} {kind:14s} n={len(o):7d} "
                + "  ".join(
                    f"{k} {len(o) / statistics.median(v) / 1e6:6.2f} Mr/s (cpu/wall {sum(cpus[k]) / sum(v):.2f})"
                    for k, v in times.items()
                )
                + (f"  agree {entry['agree'] * 100:.3f}%" if "agree" in entry else ""),
                flush=True,
            )
        out["scenes"][name] = res
        sc = es = es_fast = E = Ef = None  # free this scene's BVHs before the next
    if threads == 1:
        out["seam_check"] = seam_check(work, 256)
    return out


# ---------------------------------------------------------------------------------------
# The orchestrator


def prepare(work, quick):
    import montelux as ml

    n_sph = (200, 200) if quick else (1000, 1000)
    res = {"cornell": 256 if quick else 1024, "sphere": 320 if quick else 1280}
    V, I = cornell_triangles()
    np.save(os.path.join(work, "cornell_V.npy"), V)
    np.save(os.path.join(work, "cornell_I.npy"), I)
    t0 = time.perf_counter()
    V, I = displaced_sphere(*n_sph)
    write_ply(os.path.join(work, "sphere.ply"), V, I)
    write_sphere_xml(os.path.join(work, "sphere.xml"), "sphere.ply", res["sphere"])
    np.save(os.path.join(work, "sphere_V.npy"), V)
    np.save(os.path.join(work, "sphere_I.npy"), I)
    info = {
        "sphere_grid": n_sph,
        "sphere_triangles": int(len(I)),
        "sphere_vertices": int(len(V)),
        "ply_mb": os.path.getsize(os.path.join(work, "sphere.ply")) / 2**20,
        "res": res,
        "generate_s": time.perf_counter() - t0,
    }
    for name, scene, cam, lp, inward in [
        ("cornell", ml.Scene.cornell_box(), CORNELL_CAMERA, cornell_light_points, False),
        ("sphere", ml.load_scene(os.path.join(work, "sphere.xml")), SPHERE_CAMERA, sphere_light_points, True),
    ]:
        info[f"{name}_summary"] = repr(scene)
        rays, frac = make_rays(scene, cam, res[name], lp, inward, seed=12345)
        info[f"{name}_hit_fraction"] = frac
        arrays = {}
        for k, (o, d, t) in rays.items():
            arrays[f"{k}_o"], arrays[f"{k}_d"] = o, d
            if t is not None:
                arrays[f"{k}_t"] = t
        np.savez(os.path.join(work, f"{name}_rays.npz"), **arrays)
        del scene
    return info


def idle_fraction(seconds=2.0):
    """Share of all CPUs' time that was idle over the next `seconds` (from /proc/stat)."""

    def read():
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
        return v[3] + v[4], sum(v)

    try:
        i0, t0 = read()
        time.sleep(seconds)
        i1, t1 = read()
        return (i1 - i0) / max(1, t1 - t0)
    except OSError:
        return None


def wait_for_idle(max_wait):
    """On a shared machine, wait (at most max_wait seconds) until the CPUs are >= 85% idle."""
    start = time.perf_counter()
    while True:
        f = idle_fraction()
        waited = time.perf_counter() - start
        if f is None or f >= 0.85 or waited >= max_wait:
            return f, waited
        print(f"   machine busy ({(1 - f) * 100:.0f}% of the CPUs in use by other jobs); waiting…", flush=True)


def run_worker(work, threads, reps, build_reps, max_wait):
    idle, waited = wait_for_idle(max_wait)
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads), MONTELUX_RT_UNPIN="1")
    cmd = [
        sys.executable,
        os.path.abspath(__file__),
        "--worker",
        str(threads),
        "--work",
        work,
        "--reps",
        str(reps),
        "--build-reps",
        str(build_reps),
    ]
    if threads == 1 and shutil.which("taskset"):
        cmd = ["taskset", "-c", str(min(os.sched_getaffinity(0))), *cmd]
    print(f"== worker, {threads} thread(s): {' '.join(cmd[:3]) if cmd[0] == 'taskset' else ''}", flush=True)
    subprocess.run(cmd, env=env, check=True)
    with open(os.path.join(work, f"worker{threads}.json")) as f:
        out = json.load(f)
    out["idle_before"], out["waited_s"] = idle, waited
    return out


def cargo_bench_log():
    path = os.environ.get("MONTELUX_RT_CARGO_LOG")
    rc = os.environ.get("MONTELUX_RT_CARGO_RC")
    if not path or not os.path.exists(path):
        return None, "not run (benches/raytracing.sh runs it; BENCH_CARGO=0 skips it)"
    text = open(path, errors="replace").read()
    keep = [
        ln.rstrip()
        for ln in text.splitlines()
        if re.search(r"triangles$|BVH:|build:|Mr/s|^\s+rays\s|^error|panicked", ln)
    ]
    if rc not in ("0", None) or not keep:
        why = "timed out" if rc in ("124", "137") else f"exit status {rc}"
        return keep or None, f"no usable output ({why}); last lines: " + " | ".join(text.strip().splitlines()[-3:])
    return keep, None


# ---------------------------------------------------------------------------------------
# Report


def med(xs):
    return statistics.median(xs)


def mrays(entry, k):
    return entry["n"] / med(entry["times"][k]) / 1e6


def machine_info():
    info = {
        "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
        "nproc": os.cpu_count(),
    }
    try:
        ls = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        for key in ("Model name", "CPU(s)", "Thread(s) per core", "Core(s) per socket", "L2 cache", "L3 cache"):
            m = re.search(rf"^{re.escape(key)}:\s*(.+)$", ls, re.M)
            if m:
                info[key] = m.group(1).strip()
    except OSError:
        pass
    try:
        info["rustc"] = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    except OSError:
        pass
    try:
        info["git"] = subprocess.run(
            ["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True, text=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", ROOT, "status", "--porcelain", "--", "crates/montelux/src/geometry"],
            capture_output=True,
            text=True,
        ).stdout.strip()
        info["geometry_dirty"] = [ln[3:] for ln in dirty.splitlines()]
    except OSError:
        pass
    return info


KIND_LABEL = {
    "camera": "camera (closest hit)",
    "shadow": "shadow (occlusion, t_max)",
    "diffuse": "diffuse bounce (closest hit)",
    "diffuse-inward": "diffuse, inward (long, closest hit)",
    "null": "null: misses the scene box (intersect)",
    "null-shadow": "null: misses the scene box (occluded)",
}


def report(info, prep, workers, cargo, elapsed, quick):
    L = []
    w1 = workers[0]
    wn = workers[-1]
    nall = wn["threads"]
    L.append("# Ray-tracing benchmark: montelux BVH vs Embree 4")
    L.append("")
    L.append(
        "Written by `bash benches/raytracing.sh` (`benches/raytracing.py`)"
        + (" — QUICK RUN, not for quoting" if quick else "")
        + "."
    )
    L.append("")
    L.append(f"- Date: {info['date']}; total run {elapsed / 60:.1f} min.")
    L.append(
        f"- Machine: {info.get('Model name', '?')}, {info.get('CPU(s)', '?')} CPUs "
        f"({info.get('Core(s) per socket', '?')} cores × {info.get('Thread(s) per core', '?')} thread), "
        f"L2 {info.get('L2 cache', '?')}, L3 {info.get('L3 cache', '?')}; {info['platform']}. "
        f"Shared with other jobs: load average {info['load_before']} before, {info['load_after']} after; "
        + ", ".join(
            f"before the {wk['threads']}-thread worker the CPUs were {wk['idle_before'] * 100:.0f}% idle "
            f"(waited {wk['waited_s']:.0f} s)"
            for wk in workers
            if wk.get("idle_before") is not None
        )
        + "."
    )
    L.append(
        f"- Versions: montelux {w1['montelux']} (git {info.get('git', '?')}"
        + (
            f", uncommitted changes in geometry/: {', '.join(info['geometry_dirty'])}"
            if info.get("geometry_dirty")
            else ""
        )
        + f"; {info.get('rustc', 'rustc ?')}, release wheel built by maturin); "
        f"embreex {w1['embreex']} ({w1['embree']}); Python {info['python']}, numpy {info['numpy']}."
    )
    L.append(
        f"- Scenes: Cornell box ({w1['scenes']['cornell']['triangles']} triangles, `ml.Scene.cornell_box()`; the same "
        f"triangles rebuilt in numpy for Embree); displaced UV sphere {prep['sphere_grid'][0]}×{prep['sphere_grid'][1]}: "
        f"{prep['sphere_triangles']:,} triangles, {prep['sphere_vertices']:,} vertices, binary PLY "
        f"({prep['ply_mb']:.0f} MiB) loaded by `ml.load_scene` from a Mitsuba XML file; the same arrays to Embree."
    )
    L.append(
        f"- Rays: camera {prep['res']['cornell']}² (Cornell, {prep['cornell_hit_fraction'] * 100:.1f}% hit) and "
        f"{prep['res']['sphere']}² (sphere, {prep['sphere_hit_fraction'] * 100:.1f}% hit); one shadow and one "
        "diffuse ray per camera hit. Median of "
        f"{len(next(iter(w1['scenes']['sphere']['rays'].values()))['times']['montelux'])} timed calls "
        "after one warm-up call, the engines interleaved."
    )
    L.append("")
    L.append(
        "**Both engines are measured through Python array interfaces**: input conversion, output allocation "
        "and (for Embree on several threads) chunking and concatenation are inside every number. "
        "Both get float32 arrays and return the same hit record, float32 t, u, v (barycentrics), Ng and "
        'int32 ids (montelux: `fields=("t", "bary", "normal", "shape", "prim")`); the '
        "*montelux full record* column is montelux given float64 arrays and returning its default record "
        "(also position, shading normal, uv) in float64/int64. The *null* row "
        "(rays that miss the scene's bounding box) shows that per-ray cost of each wrapper."
    )
    L.append("")
    L.append(
        "Embree: `EmbreeScene(robust=True)` (embreex's default, `RTC_SCENE_FLAG_ROBUST`, the watertight mode "
        "comparable to montelux's watertight triangle test) is the column the ratios use; the non-robust "
        "(default Embree) speed is given alongside. Single-thread Embree is single-ray `rtcIntersect1` / "
        "`rtcOccluded1` in embreex's loop; all-threads Embree is that loop on "
        f"{nall} Python threads (it releases the GIL), chunks of {CHUNK} rays."
    )
    L.append("")

    # Verdicts
    verdict_rows = []
    for scene in ("cornell", "sphere"):
        for kind in ("diffuse", "diffuse-inward"):
            e = w1["scenes"][scene]["rays"].get(kind)
            if e:
                verdict_rows.append(
                    (
                        scene,
                        kind,
                        mrays(e, "montelux") / mrays(e, "embree"),
                        mrays(e, "montelux") / mrays(e, "embree_nonrobust"),
                    )
                )
    bN = wn["scenes"]["sphere"]["build"]["montelux"]
    build_rate_wall = prep["sphere_triangles"] / med([b["wall"] for b in bN]) / 1e6
    build_rate_own = (
        prep["sphere_triangles"] / med([b["reported"] for b in bN]) / 1e6 if all(b["reported"] for b in bN) else None
    )
    L.append("## Verdicts")
    L.append("")
    ok_inc = all(r[2] >= 0.8 for r in verdict_rows)
    L.append(
        f"- **Incoherent rays, single thread, ≥ 80% of Embree's rays/s: {'MET' if ok_inc else 'NOT MET'}.** "
        + "; ".join(
            f"{s} {k}: {r * 100:.0f}% of Embree robust ({rf * 100:.0f}% of non-robust)" for s, k, r, rf in verdict_rows
        )
        + "."
    )
    L.append(
        f"- **Build ≥ 5M triangles/s on {nall} cores: {'MET' if build_rate_wall >= 5 else 'NOT MET'}.** "
        f"Sphere ({prep['sphere_triangles'] / 1e6:.2f}M triangles), {nall} threads: {build_rate_wall:.2f} M tris/s "
        f"(first-query wall time, median of {len(bN)})"
        + (f"; {build_rate_own:.2f} M tris/s by montelux's own reported build seconds" if build_rate_own else "")
        + f". Embree robust commit: {prep['sphere_triangles'] / med([b['wall'] for b in wn['scenes']['sphere']['build']['embree']]) / 1e6:.2f} M tris/s."
    )
    b1 = w1["scenes"]["sphere"]["build"]["montelux"]
    rate1 = prep["sphere_triangles"] / med([b["wall"] for b in b1]) / 1e6
    cpu_n = med([b["cpu"] / b["wall"] for b in bN])
    got = med(
        [
            sum(wn["scenes"][sc_]["rays"][k]["cpu"]["montelux"])
            / sum(wn["scenes"][sc_]["rays"][k]["times"]["montelux"])
            for sc_ in ("cornell", "sphere")
            for k in ("camera", "diffuse", "diffuse-inward")
            if k in wn["scenes"][sc_]["rays"]
        ]
    )
    if nall > 1 and min(got, cpu_n) < 0.75 * nall:
        L.insert(
            len(L) - 2,
            f"> **Warning:** the {nall}-thread run got only {got:.2f} cores for traversal and {cpu_n:.2f} for "
            "the build (CPU ÷ wall): other jobs were using this shared machine, so its all-threads numbers "
            "understate both engines. Rerun when the machine is idle.",
        )
        L.insert(len(L) - 2, "")
    L.append(
        f"  The same build on 1 thread: {rate1:.2f} M tris/s; the {nall}-thread build got {cpu_n:.2f} cores "
        f"(CPU ÷ wall); {nall}× the 1-thread rate would be {nall * rate1:.2f} M tris/s."
    )
    agrees = [
        (wk["threads"], s, k, e["agree"])
        for wk in workers
        for s, sd in wk["scenes"].items()
        for k, e in sd["rays"].items()
        if "agree" in e
    ]
    worst = min(agrees, key=lambda a: a[3])
    L.append(
        f"- **Cross-check (hit distances / occlusion agree for ≥ 99.9% of rays): "
        f"{'MET' if worst[3] >= 0.999 else 'NOT MET'}** — worst: {worst[1]} {worst[2]} ({worst[0]} thr) "
        f"{worst[3] * 100:.3f}%."
    )
    L.append("")

    # Traversal table
    L.append("## Traversal (Mrays/s; ratio = montelux / Embree robust)")
    L.append("")
    hdr = "| scene | rays | n | "
    sep = "|---|---|---:|"
    for wk in workers:
        t = wk["threads"]
        hdr += f"montelux {t}T | Embree {t}T | ratio {t}T | Embree non-robust {t}T | montelux full record {t}T | "
        sep += "---:|---:|---:|---:|---:|"
    hdr += "agree |"
    sep += "---:|"
    L.append(hdr)
    L.append(sep)
    for scene in ("cornell", "sphere"):
        for kind, e1 in w1["scenes"][scene]["rays"].items():
            row = f"| {scene} | {KIND_LABEL.get(kind, kind)} | {e1['n']:,} | "
            for wk in workers:
                e = wk["scenes"][scene]["rays"][kind]
                m, em, ef = mrays(e, "montelux"), mrays(e, "embree"), mrays(e, "embree_nonrobust")
                mf = mrays(e, "montelux_full") if "montelux_full" in e["times"] else float("nan")
                row += f"{m:.2f} | {em:.2f} | {m / em:.2f} | {ef:.2f} | {mf:.2f} | "
            ag = [wk["scenes"][scene]["rays"][kind].get("agree") for wk in workers]
            row += f"{min(ag) * 100:.3f}% |" if ag[0] is not None else "— |"
            L.append(row)
    L.append("")
    L.append(
        "Thread scaling (all threads ÷ 1 thread): "
        + "; ".join(
            f"{s} {k}: montelux {mrays(wn['scenes'][s]['rays'][k], 'montelux') / mrays(w1['scenes'][s]['rays'][k], 'montelux'):.2f}×, "
            f"Embree {mrays(wn['scenes'][s]['rays'][k], 'embree') / mrays(w1['scenes'][s]['rays'][k], 'embree'):.2f}×"
            for s in ("cornell", "sphere")
            for k in ("camera", "diffuse")
        )
        + "."
    )
    L.append("")

    def cores(wk, s, k, eng):
        e = wk["scenes"][s]["rays"][k]
        return sum(e["cpu"][eng]) / sum(e["times"][eng])

    for wk in workers:
        L.append(
            f"Cores actually obtained in the {wk['threads']}-thread run (process CPU time ÷ wall time of the "
            f"timed calls; {wk['threads']} would be perfect, less means other jobs on this shared machine took "
            "the rest): "
            + "; ".join(
                f"{s} {k}: montelux {cores(wk, s, k, 'montelux'):.2f}, Embree {cores(wk, s, k, 'embree'):.2f}"
                for s in ("cornell", "sphere")
                for k in ("camera", "diffuse")
            )
            + "."
        )
        L.append("")
    L.append("")
    # Wrapper-subtracted estimate
    L.append(
        "Per-ray time with the wrapper's cost (the null row) subtracted, single thread, ns/ray "
        "(an estimate of traversal alone; noisy):"
    )
    L.append("")
    L.append("| scene | rays | montelux | Embree | ratio of speeds |")
    L.append("|---|---|---:|---:|---:|")
    for scene in ("cornell", "sphere"):
        rs = w1["scenes"][scene]["rays"]
        ns = {
            k: (med(rs[k]["times"]["montelux"]) / rs[k]["n"] * 1e9, med(rs[k]["times"]["embree"]) / rs[k]["n"] * 1e9)
            for k in ("null", "null-shadow")
        }
        for kind, e in rs.items():
            if kind.startswith("null"):
                continue
            nm, ne = ns["null-shadow" if kind == "shadow" else "null"]
            pm = med(e["times"]["montelux"]) / e["n"] * 1e9 - nm
            pe = med(e["times"]["embree"]) / e["n"] * 1e9 - ne
            L.append(f"| {scene} | {kind} | {pm:.0f} | {pe:.0f} | {pe / pm:.2f} |")
        for k, (nm, ne) in ns.items():
            L.append(f"| {scene} | ({k} itself: the wrapper) | {nm:.0f} | {ne:.0f} | |")
    L.append("")

    # Build table
    L.append("## BVH build")
    L.append("")
    L.append(
        "montelux: wall time of the first `scene.bvh_stats()` (builds the BVH; includes copying the shapes "
        "into the accelerator) and the build seconds montelux reports; Embree: `rtcCommitScene` (first "
        "`run`). CPU = process CPU seconds over the same interval (all threads); wall < CPU means more than "
        "one core was used. Medians."
    )
    L.append("")
    L.append(
        "| scene | triangles | threads | montelux wall ms | montelux M tris/s | montelux reported ms | montelux CPU ms | Embree ms | Embree M tris/s | Embree CPU ms | Embree non-robust ms |"
    )
    L.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for scene in ("cornell", "sphere"):
        for wk in workers:
            b = wk["scenes"][scene]["build"]
            ntri = wk["scenes"][scene]["triangles"]
            mw = med([x["wall"] for x in b["montelux"]])
            mr = [x["reported"] for x in b["montelux"] if x["reported"] is not None]
            ew = med([x["wall"] for x in b["embree"]])
            ms = lambda x: f"{x * 1e3:.3f}" if x < 0.1 else f"{x * 1e3:.0f}"  # noqa: E731
            L.append(
                f"| {scene} | {ntri:,} | {wk['threads']} | {ms(mw)} | {ntri / mw / 1e6:.2f} | "
                f"{(ms(med(mr)) if med(mr) > 0 else '< 1 (printed in whole ms)') if mr else '?'} | {ms(med([x['cpu'] for x in b['montelux']]))} | "
                f"{ms(ew)} | {ntri / ew / 1e6:.2f} | {ms(med([x['cpu'] for x in b['embree']]))} | "
                f"{ms(b['embree_nonrobust'][0]['wall'])} |"
            )
    L.append("")
    L.append(
        f"montelux's own statistics ({nall} threads): Cornell `{wn['scenes']['cornell']['bvh_stats']}`; "
        f"sphere `{wn['scenes']['sphere']['bvh_stats']}`."
    )
    L.append("")
    L.append(
        f"Loading the sphere scene (`ml.load_scene`, PLY parse, not in the build time): "
        f"{med([x['load_s'] for x in wn['scenes']['sphere']['build']['montelux']]):.2f} s."
    )
    L.append("")

    # Notes computed from the numbers above
    L.append("## Notes (computed from this run)")
    L.append("")
    wr = {
        s: {
            k: [
                med(w1["scenes"][s]["rays"][k]["times"][e]) / w1["scenes"][s]["rays"][k]["n"] * 1e9
                for e in ("montelux", "embree")
            ]
            for k in ("null", "null-shadow")
        }
        for s in ("cornell", "sphere")
    }
    cam = w1["scenes"]["cornell"]["rays"]["camera"]
    cam_ns = med(cam["times"]["montelux"]) / cam["n"] * 1e9

    def span(k, i):
        a, b = sorted((wr["cornell"][k][i], wr["sphere"][k][i]))
        return f"{a:.0f}–{b:.0f}" if round(a) != round(b) else f"{a:.0f}"

    L.append(
        f"- Python wrapper, single thread: montelux `intersect` costs {span('null', 0)} ns per ray that hits nothing "
        f"(embreex `run(output=1)`: {span('null', 1)} ns), `occluded` {span('null-shadow', 0)} ns (embreex "
        f"{span('null-shadow', 1)} ns); that is {wr['cornell']['null'][0] / cam_ns * 100:.0f}% of montelux's time per "
        f"Cornell camera ray. In the {nall}-thread run the null rows got only {cores(wn, 'cornell', 'null', 'montelux'):.2f} / "
        f"{cores(wn, 'sphere', 'null', 'montelux'):.2f} cores for montelux (Embree's chunked calls "
        f"{cores(wn, 'cornell', 'null', 'embree'):.2f} / {cores(wn, 'sphere', 'null', 'embree'):.2f}): "
        "what is left of montelux's wrapper runs on one thread around the parallel traversal."
    )
    sub = []
    for scene in ("cornell", "sphere"):
        rs = w1["scenes"][scene]["rays"]
        for kind in ("camera", "diffuse", "diffuse-inward"):
            if kind in rs:
                nm, ne = wr[scene]["null"]
                pm = med(rs[kind]["times"]["montelux"]) / rs[kind]["n"] * 1e9 - nm
                pe = med(rs[kind]["times"]["embree"]) / rs[kind]["n"] * 1e9 - ne
                sub.append(pe / pm)
    L.append(
        f"- With the wrapper's cost taken out, montelux's closest-hit traversal runs at {min(sub) * 100:.0f}–{max(sub) * 100:.0f}% of "
        "Embree's speed (robust), so the gap to the 80% target is in the traversal itself, not in the Python layer; "
        "the Rust-only `cargo bench` numbers below (no Python at all) tell the same."
    )
    bs = wn["scenes"]["sphere"]["build"]["montelux"]
    if all(b["reported"] for b in bs):
        L.append(
            f"- Build: the first query's wall time exceeds montelux's own build seconds by "
            f"{med([b['wall'] - b['reported'] for b in bs]) * 1e3:.0f} ms on the sphere (copying the shapes into the "
            "accelerator, and the statistics pass)."
        )
    L.append("")

    # Seam check
    sc_ = w1.get("seam_check")
    if sc_:
        b, pl = sc_["builtin"], sc_["ply"]
        L.append("## Cross-check at exact pixel centres (untimed)")
        L.append("")
        L.append(
            f"The timed camera rays are jittered within their pixels. Through exact pixel centres of a "
            f"{int(round(sc_['n'] ** 0.5))}² grid the Cornell camera's diagonal rays pass exactly through the box's "
            f"corner seams (where two wall rectangles meet). There `ml.Scene.cornell_box()` agrees with Embree "
            f"for {b['agree'] * 100:.3f}% of rays ({b['ml_miss_em_hit']} rays that montelux misses and Embree hits, "
            f"{b['other']} other differences); the same 36 triangles as Embree's, loaded into montelux from a PLY, "
            f"agree for {pl['agree'] * 100:.3f}% ({pl['ml_miss_em_hit']} misses)."
        )
        if "example" in b:
            ex = b["example"]
            L.append(
                f"Example: pixel {ex['pixel']}, direction {[round(x, 6) for x in ex['dir']]}: montelux t = {ex['t_montelux']}, "
                f"Embree t = {ex['t_embree']:.6f} at {[round(x, 7) for x in ex['embree_hit_point']] if ex['embree_hit_point'] else None}."
            )
        L.append("")

    # Cargo bench
    L.append("## Rust only: `cargo bench -p montelux --bench bvh`")
    L.append("")
    lines, why = cargo
    if lines:
        L.append(
            "No Python in these numbers (crates/montelux/benches/bvh.rs: its own displaced sphere of 1,048,576 "
            "triangles and a Cornell box; 512² camera rays; best of 3; all threads = rayon's pool). Output:"
        )
        L.append("")
        L.append("```")
        L.extend(lines)
        L.append("```")
    if why:
        L.append(f"No numbers: {why}.")
    L.append("")
    L.append("## Raw")
    L.append("")
    L.append("All medians above come from these per-call wall times (seconds):")
    L.append("")
    L.append("<details><summary>per-call times</summary>")
    L.append("")
    L.append("```")
    for wk in workers:
        for s, sd in wk["scenes"].items():
            for k, e in sd["rays"].items():
                L.append(
                    f"{wk['threads']}T {s} {k} n={e['n']}: "
                    + "; ".join(f"{eng} " + " ".join(f"{t:.4f}" for t in ts) for eng, ts in e["times"].items())
                )
    L.append("```")
    L.append("")
    L.append("</details>")
    L.append("")
    return "\n".join(L)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=HERE)
    ap.add_argument("--worker", type=int)
    ap.add_argument("--work")
    ap.add_argument("--reps", type=int, default=9)
    ap.add_argument("--build-reps", type=int, default=3)
    ap.add_argument(
        "--max-wait",
        type=float,
        default=60.0,
        help="seconds to wait, before each worker, for other jobs to leave the CPUs idle (default 60)",
    )
    args = ap.parse_args()
    if args.worker:
        out = worker(args.work, args.worker, args.reps, args.build_reps)
        with open(os.path.join(args.work, f"worker{args.worker}.json"), "w") as f:
            json.dump(out, f)
        return
    start = time.perf_counter()
    info = machine_info()
    info["load_before"] = " ".join(f"{x:.2f}" for x in os.getloadavg())
    work = tempfile.mkdtemp(prefix="montelux-rt-")
    try:
        print(f"== preparing scenes and rays in {work}", flush=True)
        prep = prepare(work, args.quick)
        print(
            f"   sphere: {prep['sphere_triangles']:,} triangles; hit fractions cornell "
            f"{prep['cornell_hit_fraction']:.3f} sphere {prep['sphere_hit_fraction']:.3f}",
            flush=True,
        )
        reps = 3 if args.quick else args.reps
        threads = sorted({1, os.cpu_count() or 1})
        workers = [
            run_worker(work, t, reps, 2 if args.quick else args.build_reps, 0 if args.quick else args.max_wait)
            for t in threads
        ]
        if len(workers) == 1:
            workers = workers * 2
        info["load_after"] = " ".join(f"{x:.2f}" for x in os.getloadavg())
        text = report(info, prep, workers, cargo_bench_log(), time.perf_counter() - start, args.quick)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "RESULTS-raytracing.md")
    with open(path, "w") as f:
        f.write(text)
    results_index.write_section(
        args.out,
        "raytracing",
        results_index.summary(
            text,
            ("Verdicts", "Traversal", "BVH build"),
            "Ray tracing: montelux BVH vs Embree 4",
            "RESULTS-raytracing.md",
        ),
    )
    print(f"== wrote {path} and its section of {os.path.join(args.out, 'RESULTS.md')}")
    print(text.split("## Traversal")[0].split("## Verdicts")[1])


if __name__ == "__main__":
    main()
