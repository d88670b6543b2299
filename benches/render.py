"""Render benchmark: montelux against Mitsuba 3 (scalar_rgb and llvm_ad_rgb), side by side.

Run by benches/render.sh (which makes benches/.venv-render with mitsuba, numpy, matplotlib
and maturin, checks for Debian's libllvm19, and installs a release build of montelux into the
venv); writes benches/RESULTS-render.md, benches/render_error_vs_time.png,
benches/results-render.json and the `render` section of benches/RESULTS.md (results_index.py).

    python benches/render.py                  # the full run (~15-20 minutes on 2 cores)
    python benches/render.py --quick          # smoke run, tiny sizes, to /tmp/montelux-render-quick
    python benches/render.py --no-llvm        # Mitsuba scalar_rgb only (no libLLVM)
    python benches/render.py --out DIR        # write the results into DIR

What is measured, at the same resolution, spp, max depth and thread count for every renderer
(2 threads: montelux `threads=` and RAYON_NUM_THREADS, Mitsuba `dr.set_thread_count`):

- Scenes: the Cornell box (crates/montelux/scenes/cornell-box.xml = ../shared/scenes/cornell-box/scene.xml)
  at 256² and 512², path tracer, max_depth 8; the scenes of ../shared/scenes/mitsuba-tests
  that montelux renders (found by trying each; their files wrap the integrator in Mitsuba's
  `moment`, so Mitsuba is given the inner integrator, read from the XML, as montelux renders
  it); and a displaced, finely tessellated sphere (>= 1M triangles, binary PLY with vertex
  normals) standing in the Cornell box instead of the two boxes, lit by the box's area light.
- One worker process per (renderer, scene) and repetition, renderers alternated (the order
  rotates every repetition) so that load from other jobs on this shared machine hits all
  alike. A worker imports its renderer, loads the scene, renders it once (the cold render:
  Mitsuba's LLVM variant traces and JIT-compiles or loads its kernels here, montelux builds
  its BVH here) and again with another seed (the warm render, timed). The mitsuba-tests
  scenes run all in one worker per renderer and repetition (warm render after a warm-up).
- Figures: warm render wall time (excludes process start, import, scene load, BVH build and
  JIT compile), Msamples/s (pixels x spp / warm time), cores obtained during the warm render
  (process CPU time / wall time), cold time (process spawn -> end of the first render:
  includes interpreter start, import, scene load and BVH build, JIT), whole-process wall
  time, and peak memory (VmHWM of the worker process, read by the worker as it exits; for the
  montelux CLI rows, ru_maxrss through a small fork/exec launcher).
  Dr.Jit's on-disk kernel cache is kept in benches/.cache/drjit-home (HOME of the workers),
  so after the first run "cold" means a warm disk cache, as users see on every run but
  their first; one extra LLVM process with an empty cache measures that first time.
- Error: RMSE over all pixels and the three CIE XYZ channels against a high-spp reference,
  with the reference's own noise subtracted from the mean squared error (Cornell 256²:
  Mitsuba's 8192-spp ref_path_d8.exr and its per-sample variance; mitsuba-tests: their
  refs with the variance images, reference spp taken as 32000, Mitsuba's generator default;
  Cornell 512² and the big mesh: rendered once here by the renderer that was fastest on the
  scene, as 8 independent chunks whose spread gives the noise, cached in benches/.cache/).
  Equal-time error: (1) on the Cornell box 256², every renderer renders spp = 1, 2, 4, ...
  until its time budget is spent (the curve in the PNG), and the RMSEs are interpolated
  (log-log) at the same wall time; (2) for every scene, from the warm render, the RMSE each
  renderer would reach in montelux's time assuming MSE ~ 1/time (RMSE x sqrt(t / t_ml)).
"""

import argparse
import datetime
import json
import math
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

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
SHARED = os.environ.get("MONTELUX_SHARED_SCENES", os.path.join(ROOT, "..", "shared", "scenes"))
CORNELL_XML = os.path.join(ROOT, "crates", "montelux", "scenes", "cornell-box.xml")
CORNELL_REF = os.path.join(SHARED, "cornell-box", "ref_path_d8.exr")
CORNELL_VAR = os.path.join(SHARED, "cornell-box", "ref_path_d8_var.exr")
CORNELL_REF_SPP = 8192
TESTS_REF_SPP = 32000

# linear sRGB -> CIE XYZ (the matrix of ../shared/scenes/README.md)
RGB2XYZ = np.array([[0.412453, 0.357580, 0.180423], [0.212671, 0.715160, 0.072169], [0.019334, 0.119193, 0.950227]])

RENDERERS = ("montelux", "mitsuba-scalar", "mitsuba-llvm")
VARIANT = {"mitsuba-scalar": "scalar_rgb", "mitsuba-llvm": "llvm_ad_rgb"}
LABEL = {
    "montelux": "montelux",
    "mitsuba-scalar": "Mitsuba scalar_rgb",
    "mitsuba-llvm": "Mitsuba llvm_ad_rgb",
    "montelux-cli": "montelux CLI",
}
# error-vs-time sweep keys with the low-discrepancy sampler
LD = "+ld"
LABEL.update(
    {
        "montelux" + LD: "montelux, Sobol-Owen",
        "mitsuba-scalar" + LD: "Mitsuba scalar_rgb, ldsampler",
        "mitsuba-llvm" + LD: "Mitsuba llvm_ad_rgb, ldsampler",
    }
)

CONFIG = {
    "full": dict(
        reps=3,
        test_reps=2,
        sweep_reps=2,
        threads=2,
        cornell=[(256, 16), (512, 8)],
        big=dict(res=256, spp=16, grid=720),
        test_samples=250_000,
        test_limit=None,
        sweep_levels=[1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024],
        sweep_budget=22.0,
        film_spp=4,
        film_renders=8,
        ref_spp={"cornell-512": 256, "bigmesh": 512},
        ref_chunks=8,
    ),
    "quick": dict(
        reps=1,
        test_reps=1,
        sweep_reps=1,
        threads=2,
        cornell=[(256, 2), (128, 2)],
        big=dict(res=64, spp=4, grid=100),
        test_samples=20_000,
        test_limit=3,
        sweep_levels=[1, 2, 4, 8],
        sweep_budget=2.0,
        film_spp=2,
        film_renders=3,
        ref_spp={"cornell-128": 32, "bigmesh": 32},
        ref_chunks=4,
    ),
}


# ---------------------------------------------------------------------------------------
# Scenes


def displaced_sphere(n_theta, n_phi):
    """The displaced UV sphere of benches/raytracing.py (radius ~1 at the origin), with
    area-weighted vertex normals: 2·n_phi·(n_theta-1) triangles."""
    sys.path.insert(0, HERE)
    from raytracing import displaced_sphere as sphere  # noqa: E402

    V, I = sphere(n_theta, n_phi)
    V64 = V.astype(np.float64)
    fn = np.cross(V64[I[:, 1]] - V64[I[:, 0]], V64[I[:, 2]] - V64[I[:, 0]])  # 2·area·normal
    N = np.zeros_like(V64)
    for k in range(3):
        np.add.at(N, I[:, k], fn)
    N /= np.maximum(np.linalg.norm(N, axis=1, keepdims=True), 1e-30)
    return V, N.astype(np.float32), I


def write_ply(path, V, N, I):
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment montelux benches/render.py\n"
        f"element vertex {len(V)}\nproperty float x\nproperty float y\nproperty float z\n"
        "property float nx\nproperty float ny\nproperty float nz\n"
        f"element face {len(I)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    vert = np.concatenate([V, N], axis=1).astype("<f4")
    face = np.empty(len(I), dtype=[("n", "u1"), ("v", "<i4", 3)])
    face["n"] = 3
    face["v"] = I
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(vert.tobytes())
        f.write(face.tobytes())
    os.replace(tmp, path)


def make_bigmesh(cache, grid):
    """The Cornell box with its two boxes replaced by a displaced sphere of 2·grid·(grid-1)
    triangles (radius ~0.55, standing on the floor), white diffuse, lit by the area light."""
    d = os.path.join(cache, f"bigmesh-{grid}")
    os.makedirs(d, exist_ok=True)
    ply = os.path.join(d, "sphere.ply")
    xml = os.path.join(d, "scene.xml")
    ntri = 2 * grid * (grid - 1)
    if not os.path.exists(ply):
        print(f"   writing {ply} ({ntri:,} triangles)", flush=True)
        V, N, I = displaced_sphere(grid, grid)
        write_ply(ply, V, N, I)
    text = open(CORNELL_XML).read()
    cut = re.sub(r'\s*<shape type="cube" id="(small|large)-box">.*?</shape>', "", text, flags=re.S)
    assert cut != text and "cube" not in cut.split("<!-- ==================== Shapes")[1], "Cornell XML changed?"
    sphere = """
    <shape type="ply" id="displaced-sphere">
        <string name="filename" value="sphere.ply"/>
        <transform name="to_world">
            <scale value="0.55"/>
            <translate value="0, -0.42, 0"/>
        </transform>
        <ref id="white"/>
    </shape>
</scene>"""
    cut = cut.rstrip()
    assert cut.endswith("</scene>")
    cut = cut[: -len("</scene>")].rstrip() + "\n" + sphere + "\n"
    with open(xml + ".tmp", "w") as f:
        f.write(cut)
    os.replace(xml + ".tmp", xml)
    return xml, ntri, os.path.getsize(ply)


def mitsuba_inner_integrator(xml_path):
    """The integrator nested in a `moment` integrator of a Mitsuba XML file (following
    <include>s, resolving $name from <default>s), as a dict for mi.load_dict; None when the
    scene's integrator is not a `moment` (then the scene's own is rendered)."""
    defaults, integrators = {}, []

    def walk(path):
        root = ET.parse(path).getroot()
        for c in root:
            if c.tag == "default":
                defaults.setdefault(c.get("name"), c.get("value"))
            elif c.tag == "include":
                walk(os.path.join(os.path.dirname(path), c.get("filename")))
            elif c.tag == "integrator":
                integrators.append(c)

    walk(xml_path)
    if not integrators or integrators[0].get("type") != "moment":
        return None

    def sub(v):
        return re.sub(r"\$(\w+)", lambda m: defaults.get(m.group(1), m.group(0)), v)

    inner = next(c for c in integrators[0] if c.tag == "integrator")
    d = {"type": sub(inner.get("type"))}
    for p in inner:
        v = sub(p.get("value", ""))
        if p.tag == "integer":
            d[p.get("name")] = int(v)
        elif p.tag == "float":
            d[p.get("name")] = float(v)
        elif p.tag == "boolean":
            d[p.get("name")] = v.lower() == "true"
        elif p.tag == "string":
            d[p.get("name")] = v
    return d


def mitsuba_test_scenes(limit=None):
    """(name, xml, ref, var, pixels) of every mitsuba-tests scene that montelux loads and renders."""
    import glob

    import montelux as ml

    root = os.path.join(SHARED, "mitsuba-tests", "tests", "scenes")
    out, skipped = [], []
    for f in sorted(glob.glob(os.path.join(root, "*", "*.xml"))):
        stem = os.path.basename(f)[:-4]
        name = stem.rsplit("_", 1)[0]
        label = f"{os.path.basename(os.path.dirname(f))}/{stem}"
        ref = os.path.join(os.path.dirname(f), "refs", f"{name}_ref_rgb.exr")
        var = os.path.join(os.path.dirname(f), "refs", f"{name}_ref_rgb_var.exr")
        try:
            s = ml.load_scene(f)
            r = ml.render(s, spp=1, threads=1)
        except Exception as e:  # noqa: BLE001 - "not supported" is the expected one
            skipped.append((label, str(e).split(": ", 1)[-1][:120]))
            continue
        if os.path.exists(ref) and os.path.exists(var):
            out.append((label, f, ref, var, r.width * r.height))
    if limit:
        out = out[:limit]
    return out, skipped


# ---------------------------------------------------------------------------------------
# Worker (one process: one renderer, one or more scenes)


def worker(job_path):
    t_start = time.monotonic()
    with open(job_path) as f:
        job = json.load(f)
    threads = job["threads"]
    rend = job["renderer"]
    out = {"renderer": rend, "threads": threads, "tasks": []}
    if rend == "montelux":
        import montelux as ml

        out["version"] = ml.__version__
    else:
        import drjit as dr
        import mitsuba as mi

        mi.set_variant(VARIANT[rend])
        dr.set_thread_count(threads)
        out["version"] = f"mitsuba {mi.__version__}, drjit {dr.__version__}"
        out["drjit_threads"] = dr.thread_count()
    out["t_imported"] = time.monotonic() - t_start
    for task in job["tasks"]:
        rec = {"name": task["name"], "renders": []}
        t0 = time.monotonic()
        if rend == "montelux":
            scene = ml.load_scene(task["xml"], **task.get("params", {}))
            inner = None
        else:
            scene = mi.load_file(task["xml"], **{k: str(v) for k, v in task.get("params", {}).items()})
            inner = mitsuba_inner_integrator(task["xml"])
            rec["integrator"] = inner
            inner = mi.load_dict(inner) if inner else None
        rec["load_s"] = time.monotonic() - t0
        spent = 0.0
        for i, r in enumerate(task["renders"]):
            if task.get("budget") and i > 1 and spent + 2.1 * rec["renders"][-1]["wall"] > task["budget"]:
                break  # sweep: the next level (2× the spp) would not fit the budget
            c0, w0 = time.process_time(), time.perf_counter()
            if rend == "montelux":
                res = ml.render(scene, spp=r["spp"], seed=r["seed"], threads=threads)
                img = res.image
                reported = res.time
            else:
                kw = {"integrator": inner} if inner is not None else {}
                img = np.array(mi.render(scene, spp=r["spp"], seed=r["seed"], **kw))[..., :3]
                reported = None
            w1, c1 = time.perf_counter(), time.process_time()
            if i > 0 or not task.get("budget"):
                spent += w1 - w0
            rec["renders"].append(
                {
                    "spp": r["spp"],
                    "seed": r["seed"],
                    "wall": w1 - w0,
                    "cpu": c1 - c0,
                    "reported": reported,
                    "t_end": time.monotonic(),
                    "warmup": r.get("warmup", False),
                    "mean": float(np.mean(img)),
                }
            )
            if r.get("save"):
                np.save(r["save"], np.ascontiguousarray(img, np.float32))
        out["tasks"].append(rec)
    out["vmhwm_mb"] = vmhwm_mb()
    with open(job["out"], "w") as f:
        json.dump(out, f)


def vmhwm_mb():
    """Peak resident set size of this process (VmHWM), MiB. (ru_maxrss of a child spawned
    from a big parent would report the parent's size if larger: the parent's memory is
    counted at exec; VmHWM belongs to the new process image alone.)"""
    try:
        with open("/proc/self/status") as f:
            for ln in f:
                if ln.startswith("VmHWM:"):
                    return int(ln.split()[1]) / 1024
    except OSError:
        pass
    return None


# A small launcher for processes that cannot report their own peak memory (the CLI): it
# forks and execs the command and writes the child's ru_maxrss, which then starts from the
# launcher's few MiB instead of this (big) parent's size.
LAUNCHER = (
    "import json, os, sys\n"
    "pid = os.fork()\n"
    "if pid == 0:\n"
    "    os.execvp(sys.argv[2], sys.argv[2:])\n"
    "_, st, ru = os.wait4(pid, 0)\n"
    "open(sys.argv[1], 'w').write(json.dumps({'maxrss_kb': ru.ru_maxrss, 'cpu': ru.ru_utime + ru.ru_stime}))\n"
    "sys.exit(os.waitstatus_to_exitcode(st))\n"
)


# ---------------------------------------------------------------------------------------
# Parent side: processes, load


def proc_stat():
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return v[3] + v[4], sum(v)


TICK = os.sysconf("SC_CLK_TCK")


class Runner:
    def __init__(self, work, cache, threads):
        self.work, self.cache, self.threads = work, cache, threads
        self.n = 0
        self.log = []

    def run(self, renderer, tasks, threads=None, home=None, tag=""):
        threads = threads or self.threads
        self.n += 1
        job = os.path.join(self.work, f"job{self.n}.json")
        outp = os.path.join(self.work, f"out{self.n}.json")
        with open(job, "w") as f:
            json.dump({"renderer": renderer, "threads": threads, "tasks": tasks, "out": outp}, f)
        env = dict(os.environ, RAYON_NUM_THREADS=str(threads), HOME=home or os.path.join(self.cache, "drjit-home"))
        os.makedirs(env["HOME"], exist_ok=True)
        idle0, tot0 = proc_stat()
        t0 = time.monotonic()
        p = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--worker", job], env=env)
        _, status, ru = os.wait4(p.pid, 0)
        t1 = time.monotonic()
        idle1, tot1 = proc_stat()
        if status != 0:
            raise RuntimeError(f"{renderer} worker failed (status {status}) on {[t['name'] for t in tasks]}")
        with open(outp) as f:
            res = json.load(f)
        busy = ((tot1 - tot0) - (idle1 - idle0)) / TICK
        cpu = ru.ru_utime + ru.ru_stime
        res.update(
            proc_wall=t1 - t0,
            maxrss_mb=res.get("vmhwm_mb") or ru.ru_maxrss / 1024,
            proc_cpu=cpu,
            others_cores=max(0.0, busy - cpu) / (t1 - t0),
            tag=tag,
        )
        for t in res["tasks"]:
            if t["renders"]:
                t["cold_s"] = t["renders"][0]["t_end"] - t0 if len(res["tasks"]) == 1 else None
        self.log.append(res)
        w = [r for t in res["tasks"] for r in t["renders"]] or [{"wall": 0.0, "cpu": 0.0}]
        print(
            f"   {renderer:15} {threads}T {','.join(t['name'] for t in tasks)[:40]:40} "
            f"process {t1 - t0:6.1f} s, last render {w[-1]['wall']:6.2f} s "
            f"({w[-1]['cpu'] / max(w[-1]['wall'], 1e-9):.2f} cores), peak RSS {res['maxrss_mb']:.0f} MiB, "
            f"others {res['others_cores']:.2f} cores",
            flush=True,
        )
        return res

    def run_cli(self, cli, xml, params, spp, threads=None):
        threads = threads or self.threads
        out = os.path.join(self.work, "cli.exr")
        rss_file = os.path.join(self.work, "cli-rss.json")
        cmd = [
            sys.executable,
            "-c",
            LAUNCHER,
            rss_file,
            cli,
            "render",
            xml,
            "--spp",
            str(spp),
            "--threads",
            str(threads),
            "-q",
            "-o",
            out,
        ]
        for k, v in params.items():
            cmd += ["-D", f"{k}={v}"]
        idle0, tot0 = proc_stat()
        t0 = time.monotonic()
        p = subprocess.Popen(
            cmd,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            env=dict(os.environ, RAYON_NUM_THREADS=str(threads)),
        )
        text = p.stdout.read()
        _, status, ru = os.wait4(p.pid, 0)
        t1 = time.monotonic()
        idle1, tot1 = proc_stat()
        if status != 0:
            raise RuntimeError(f"montelux CLI failed: {text}")
        m = re.search(r", ([\d.]+) s, ([\d.]+) Msamples/s", text)
        with open(rss_file) as f:
            child = json.load(f)
        ru_maxrss, cpu = child["maxrss_kb"], child["cpu"]
        busy = ((tot1 - tot0) - (idle1 - idle0)) / TICK
        res = dict(
            proc_wall=t1 - t0,
            maxrss_mb=ru_maxrss / 1024,
            proc_cpu=cpu,
            reported_s=float(m.group(1)) if m else None,
            reported_msps=float(m.group(2)) if m else None,
            others_cores=max(0.0, busy - cpu) / (t1 - t0),
            output=text.strip(),
        )
        print(
            f"   montelux CLI    {threads}T {os.path.basename(os.path.dirname(xml))[:40]:40} process {t1 - t0:6.1f} s, "
            f"peak RSS {res['maxrss_mb']:.0f} MiB ({text.strip()[:60]}…)",
            flush=True,
        )
        return res


def rotated(items, k):
    k %= len(items)
    return list(items[k:]) + list(items[:k])


def wait_for_idle(max_wait, threshold=0.8):
    start = time.monotonic()
    while True:
        i0, t0 = proc_stat()
        time.sleep(1.0)
        i1, t1 = proc_stat()
        f = (i1 - i0) / max(1, t1 - t0)
        waited = time.monotonic() - start
        if f >= threshold or waited >= max_wait:
            return f, waited


# ---------------------------------------------------------------------------------------
# Images and errors


def read_rgb(path):
    import montelux as ml

    px, _ = ml.read_image(path, channels=["R", "G", "B"])
    return np.asarray(px, np.float64)


def xyz(img):
    return np.asarray(img, np.float64) @ RGB2XYZ.T


BLOCK = 32


def blocks(img):
    """Means of BLOCK×BLOCK pixel blocks of an (H, W, C) image (the remainder rows/columns dropped)."""
    h, w = (img.shape[0] // BLOCK) * BLOCK, (img.shape[1] // BLOCK) * BLOCK
    return img[:h, :w].reshape(h // BLOCK, BLOCK, w // BLOCK, BLOCK, -1).mean(axis=(1, 3))


class Reference:
    """A reference image (XYZ) and the squared noise it adds to an RMSE against it: a per-pixel
    map of its variance of the mean (averaged over X, Y, Z), for all pixels, for the pixels away
    from directly visible emitters, and for 32×32 block means."""

    def __init__(self, img_xyz, noise_map, source, noise_block=None):
        self.img, self.source = img_xyz, source
        self.noise_map = np.asarray(noise_map, np.float64)
        self.noise = float(self.noise_map.mean())
        self.block = blocks(img_xyz)
        # block means of independent pixels: noise / BLOCK² (the fallback; exact when given)
        self.noise_block = float(noise_block) if noise_block is not None else self.noise / BLOCK**2
        # pixels away from directly visible emitters: reference Y <= 1, and 3 px from any brighter one
        bright = np.pad(img_xyz[..., 1] > 1.0, 3)
        near = np.zeros_like(bright)
        h, w = img_xyz.shape[:2]
        for dy in range(-3, 4):
            for dx in range(-3, 4):
                near[3 : 3 + h, 3 : 3 + w] |= bright[3 + dy : 3 + dy + h, 3 + dx : 3 + dx + w]
        self.keep = ~near[3 : 3 + h, 3 : 3 + w]
        self.noise_away = float(self.noise_map[self.keep].mean()) if self.keep.any() else 0.0

    @classmethod
    def from_exr(cls, ref, var, spp, source):
        r = xyz(read_rgb(ref))
        v = np.clip(xyz(read_rgb(var)), 0, None)  # the var images hold XYZ variances stored as RGB
        return cls(r, v.mean(axis=-1) / spp, source)

    def rmse(self, img_rgb):
        d = xyz(img_rgb) - self.img
        mse = float(np.mean(d * d))
        return math.sqrt(max(mse - self.noise, 0.0)), math.sqrt(mse)

    def rmse_away(self, img_rgb):
        """Per-pixel RMSE over the pixels away from directly visible emitters (self.keep), the
        reference's noise over those pixels subtracted."""
        d = (xyz(img_rgb) - self.img)[self.keep]
        return math.sqrt(max(float(np.mean(d * d)) - self.noise_away, 0.0)) if d.size else None

    def rmse_block(self, img_rgb):
        """RMSE of the 32×32 block means: the error at a coarser scale, where Mitsuba's splatting
        filter (which shares each sample among neighbouring pixels) no longer lowers it."""
        d = blocks(xyz(img_rgb)) - self.block
        return math.sqrt(max(float(np.mean(d * d)) - self.noise_block, 0.0))

    def dy(self, img_rgb):
        """Relative difference of the mean luminance, and a rough standard error of it."""
        y = xyz(img_rgb)[..., 1]
        ry = self.img[..., 1]
        d = y - ry
        return float(d.mean() / ry.mean()), float(d.std() / math.sqrt(d.size) / ry.mean())


def make_reference(runner, key, renderer, xml, params, spp, chunks, cache):
    """A reference rendered here: `chunks` independent renders of spp/chunks each, averaged;
    their spread estimates the noise of the mean. Cached in `cache` by scene and settings."""
    d = os.path.join(cache, "refs")
    os.makedirs(d, exist_ok=True)
    tag = f"v2-{key}-{renderer}-{spp}spp-{'-'.join(f'{k}{v}' for k, v in sorted(params.items()))}"
    path = os.path.join(d, tag + ".npz")
    if os.path.exists(path):
        z = np.load(path)
        meta = json.loads(str(z["meta"]))
        return Reference(z["img"], z["noise_map"], meta["source"] + " (cached)", float(z["noise_block"]))
    per = max(1, spp // chunks)
    renders = [
        {"spp": per, "seed": 1000 + k, "save": os.path.join(runner.work, f"{tag}-{k}.npy")} for k in range(chunks)
    ]
    print(f"== reference for {key}: {renderer}, {chunks} × {per} spp", flush=True)
    res = runner.run(renderer, [{"name": key, "xml": xml, "params": params, "renders": renders}], tag="reference")
    imgs = np.stack([xyz(np.load(r["save"])) for r in renders])
    img = imgs.mean(axis=0)
    noise_map = imgs.var(axis=0, ddof=1).mean(axis=-1) / chunks
    noise_block = float(np.mean(np.stack([blocks(x) for x in imgs]).var(axis=0, ddof=1)) / chunks)
    secs = sum(r["wall"] for r in res["tasks"][0]["renders"])
    source = f"{LABEL[renderer]}, {per * chunks} spp ({chunks} chunks), {secs:.0f} s"
    np.savez(
        path,
        img=img,
        noise_map=noise_map,
        noise_block=noise_block,
        meta=json.dumps({"source": source, "xml": xml, "params": params}),
    )
    return Reference(img, noise_map, source, noise_block)


# ---------------------------------------------------------------------------------------
# Statistics


def med(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def interp_loglog(points, T):
    """RMSE at time T on the log-log polyline through (time, rmse) points; outside their
    range, extrapolated from the nearest end with slope -1/2. Returns (rmse, extrapolated)."""
    pts = sorted(points)
    if T <= pts[0][0]:
        return pts[0][1] * math.sqrt(pts[0][0] / T), T < pts[0][0] * 0.999
    if T >= pts[-1][0]:
        return pts[-1][1] * math.sqrt(pts[-1][0] / T), T > pts[-1][0] * 1.001
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if t0 <= T <= t1:
            a = (math.log(T) - math.log(t0)) / max(math.log(t1) - math.log(t0), 1e-12)
            return math.exp(math.log(e0) + a * (math.log(e1) - math.log(e0))), False
    raise AssertionError


def fmt(x, digits=3, unit=""):
    if x is None:
        return "—"
    if isinstance(x, float) and (math.isnan(x) or math.isinf(x)):
        return "—"
    if abs(x) >= 100:
        return f"{x:,.0f}{unit}"
    return f"{x:.{digits}g}{unit}"


# ---------------------------------------------------------------------------------------
# The benchmark


def main_scene_tasks(cfg, big_xml):
    scenes = []
    for res, spp in cfg["cornell"]:
        scenes.append(
            dict(
                key=f"cornell-{res}",
                title=f"Cornell box {res}², path, max_depth 8",
                xml=CORNELL_XML,
                params={"res": res, "max_depth": 8, "spp": spp},
                spp=spp,
                pixels=res * res,
            )
        )
    b = cfg["big"]
    scenes.append(
        dict(
            key="bigmesh",
            title=f"displaced sphere in the Cornell box {b['res']}², path, max_depth 8",
            xml=big_xml,
            params={"res": b["res"], "max_depth": 8, "spp": b["spp"]},
            spp=b["spp"],
            pixels=b["res"] ** 2,
        )
    )
    return scenes


def run_benchmark(args, cfg, out_dir, cache):
    start = time.monotonic()
    work = os.path.join(out_dir if args.keep_work else "/tmp", f"montelux-render-work-{os.getpid()}")
    os.makedirs(work, exist_ok=True)
    runner = Runner(work, cache, cfg["threads"])
    renderers = [r for r in RENDERERS if args.llvm or r != "mitsuba-llvm"]
    info = machine_info(args)
    info["load_before"] = os.getloadavg()
    cli = os.path.join(
        os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target")),
        os.environ.get("BENCH_PROFILE", "dist"),
        "montelux",
    )
    cli = cli if os.path.exists(cli) else None
    data = {
        "config": cfg,
        "info": info,
        "renderers": renderers,
        "main": {},
        "tests": {},
        "sweep": {},
        "cli": {},
        "baseline": {},
        "scaling": {},
        "scaling2": {},
        "refs": {},
    }
    print("== preparing scenes", flush=True)
    big_xml, ntri, ply_size = make_bigmesh(cache, cfg["big"]["grid"])
    data["bigmesh"] = {"xml": big_xml, "triangles": ntri, "ply_mib": ply_size / 2**20, "grid": cfg["big"]["grid"]}
    tests, skipped = mitsuba_test_scenes(cfg["test_limit"])
    data["tests_skipped"] = skipped
    print(
        f"   mitsuba-tests: {len(tests)} scenes montelux renders; not supported: {', '.join(s for s, _ in skipped)}",
        flush=True,
    )
    scenes = main_scene_tasks(cfg, big_xml)
    idle, waited = wait_for_idle(args.max_wait)
    info["idle_at_start"], info["waited_s"] = idle, waited

    # 0. baseline memory: the worker with its renderer imported and nothing loaded
    print("== baseline processes (import only)", flush=True)
    for rend in renderers:
        data["baseline"][rend] = runner.run(rend, [], tag="baseline")

    # 1. main scenes, alternating renderers, several repetitions
    for rep in range(cfg["reps"]):
        print(f"== main scenes, repetition {rep + 1}/{cfg['reps']}", flush=True)
        for sc in scenes:
            order = rotated(renderers + (["montelux-cli"] if cli else []), rep)
            for rend in order:
                if rend == "montelux-cli":
                    p = {k: v for k, v in sc["params"].items() if k != "spp"}
                    data["cli"].setdefault(sc["key"], []).append(runner.run_cli(cli, sc["xml"], p, sc["spp"]))
                    continue
                renders = [
                    {"spp": sc["spp"], "seed": 1 + 10 * rep, "warmup": True},
                    {
                        "spp": sc["spp"],
                        "seed": 2 + 10 * rep,
                        "save": os.path.join(work, f"{sc['key']}-{rend}-{rep}.npy"),
                    },
                ]
                res = runner.run(
                    rend, [{"name": sc["key"], "xml": sc["xml"], "params": sc["params"], "renders": renders}]
                )
                res["image"] = renders[1]["save"]
                data["main"].setdefault(sc["key"], {}).setdefault(rend, []).append(res)

    # 1a. scaling: 2 threads and 1 thread back to back (montelux, and Mitsuba LLVM for comparison),
    # each group after waiting for the CPUs to be idle, since other jobs' load decides this one
    sc = scenes[0]
    data["scaling_idle"] = []
    for rep in range(cfg["reps"]):
        idle, waited = wait_for_idle(args.scaling_wait, 0.9)
        data["scaling_idle"].append((idle, waited))
        print(
            f"== scaling, repetition {rep + 1}/{cfg['reps']} (CPUs {idle * 100:.0f}% idle after {waited:.0f} s)",
            flush=True,
        )
        for rend in rotated([r for r in ("montelux", "mitsuba-llvm") if r in renderers], rep):
            for threads in (2, 1):
                renders = [{"spp": sc["spp"], "seed": 1, "warmup": True}, {"spp": sc["spp"], "seed": 2}]
                res = runner.run(
                    rend,
                    [{"name": sc["key"], "xml": sc["xml"], "params": sc["params"], "renders": renders}],
                    threads=threads,
                    tag=f"scaling {threads}T",
                )
                data["scaling" if threads == 1 else "scaling2"].setdefault(rend, []).append(res)

    # 1b. Mitsuba LLVM with an empty kernel cache (its first run ever on a machine)
    if "mitsuba-llvm" in renderers:
        sc = scenes[0]
        home = os.path.join(work, "empty-home")
        shutil.rmtree(home, ignore_errors=True)
        print("== Mitsuba LLVM with an empty Dr.Jit kernel cache", flush=True)
        renders = [{"spp": sc["spp"], "seed": 1, "warmup": True}, {"spp": sc["spp"], "seed": 2}]
        data["llvm_empty_cache"] = runner.run(
            "mitsuba-llvm",
            [{"name": sc["key"], "xml": sc["xml"], "params": sc["params"], "renders": renders}],
            home=home,
            tag="empty kernel cache",
        )

    # 2. mitsuba-tests scenes: one worker per renderer and repetition
    for rep in range(cfg["test_reps"]):
        print(f"== mitsuba-tests scenes, repetition {rep + 1}/{cfg['test_reps']}", flush=True)
        for rend in rotated(renderers, rep):
            tasks = []
            for name, xml, _ref, _var, px in tests:
                spp = test_spp(cfg, px)
                save = os.path.join(work, f"test-{name.replace('/', '-')}-{rend}-{rep}.npy")
                tasks.append(
                    {
                        "name": name,
                        "xml": xml,
                        "params": {},
                        "renders": [
                            {"spp": max(1, spp // 8), "seed": 1, "warmup": True},
                            {"spp": spp, "seed": 2, "save": save},
                        ],
                    }
                )
            res = runner.run(rend, tasks, tag="mitsuba-tests")
            data["tests"].setdefault(rend, []).append(res)

    # 3. error vs time on the Cornell box 256²: spp doubling until the time budget is spent, with
    # the scene's sampler (independent) and with each renderer's low-discrepancy one (the scene
    # file's sampler set to ldsampler: Mitsuba's ldsampler, montelux's Owen-scrambled Sobol)
    sc = scenes[0]
    ld_xml = cornell_variant(cache, "ldsampler", '<sampler type="independent">', '<sampler type="ldsampler">')
    for rep in range(cfg["sweep_reps"]):
        print(f"== error vs time sweep ({sc['key']}), repetition {rep + 1}/{cfg['sweep_reps']}", flush=True)
        order = renderers if rep % 2 == 0 else renderers[::-1]
        for rend in order:
            for suffix, xml in (("", sc["xml"]), (LD, ld_xml)):
                key = rend + suffix
                renders = [{"spp": 4, "seed": 99, "warmup": True}]
                for spp in cfg["sweep_levels"]:
                    renders.append(
                        {"spp": spp, "seed": 100 + spp, "save": os.path.join(work, f"sweep-{key}-{rep}-{spp}.npy")}
                    )
                res = runner.run(
                    rend,
                    [
                        {
                            "name": sc["key"],
                            "xml": xml,
                            "params": sc["params"],
                            "renders": renders,
                            "budget": cfg["sweep_budget"],
                        }
                    ],
                    tag="sweep",
                )
                res["saves"] = {str(r["spp"]): r["save"] for r in renders[1:]}
                data["sweep"].setdefault(key, []).append(res)

    # 3b. the film: per-pixel variance per spp with the scene's Gaussian filter and with a box
    # filter, montelux and the faster Mitsuba variant, from the spread of independent renders
    sc = scenes[0]
    box_xml = cornell_variant(cache, "boxfilter", '<rfilter type="gaussian"/>', '<rfilter type="box"/>')
    mi_best = "mitsuba-llvm" if "mitsuba-llvm" in renderers else "mitsuba-scalar"
    print("== film check: per-pixel variance, Gaussian vs box filter", flush=True)
    fspp, fk = cfg["film_spp"], cfg["film_renders"]
    data["film"] = {"spp": fspp, "renders": fk, "mitsuba": mi_best, "var": {}}
    for filt, xml in (("gaussian", sc["xml"]), ("box", box_xml)):
        for rend in ("montelux", mi_best):
            renders = [
                {"spp": fspp, "seed": 500 + k, "save": os.path.join(work, f"film-{filt}-{rend}-{k}.npy")}
                for k in range(fk)
            ]
            runner.run(
                rend,
                [{"name": f"{sc['key']}-{filt}", "xml": xml, "params": sc["params"], "renders": renders}],
                tag="film check",
            )
            data["film"]["var"].setdefault(filt, {})[rend] = [np.load(r["save"]) for r in renders]

    # 4. references and errors
    print("== references and errors", flush=True)
    refs = {}
    for sc in scenes:
        if sc["key"] == "cornell-256":
            refs[sc["key"]] = Reference.from_exr(
                CORNELL_REF,
                CORNELL_VAR,
                CORNELL_REF_SPP,
                f"Mitsuba 3.9.1 llvm_ad_rgb, {CORNELL_REF_SPP} spp (../shared/scenes/cornell-box/ref_path_d8.exr)",
            )
            continue
        fastest = min(renderers, key=lambda r: med([warm(x)["wall"] for x in data["main"][sc["key"]][r]]))
        key = sc["key"] + (f"-{ntri}" if sc["key"] == "bigmesh" else "")
        params = {k: v for k, v in sc["params"].items() if k != "spp"}
        refs[sc["key"]] = make_reference(
            runner, key, fastest, sc["xml"], params, cfg["ref_spp"][sc["key"]], cfg["ref_chunks"], cache
        )
    for name, _xml, ref, var, _px in tests:
        refs[name] = Reference.from_exr(ref, var, TESTS_REF_SPP, "mitsuba-tests reference")
    data["refs"] = {
        k: {
            "source": r.source,
            "noise_rmse": math.sqrt(r.noise),
            "noise_rmse_away": math.sqrt(r.noise_away),
            "away_fraction": float(r.keep.mean()),
        }
        for k, r in refs.items()
    }

    for sc in scenes:
        for _rend, runs in data["main"][sc["key"]].items():
            for res in runs:
                img = np.load(res["image"])
                res["rmse"], res["rmse_raw"] = refs[sc["key"]].rmse(img)
                res["rmse_block"] = refs[sc["key"]].rmse_block(img)
                res["rmse_away"] = refs[sc["key"]].rmse_away(img)
                res["dy"] = refs[sc["key"]].dy(img)
    # per-pixel variance of Y across the repetitions' warm renders (independent seeds), × spp
    data["pixvar"] = {}
    for sc in scenes:
        for rend, runs in data["main"][sc["key"]].items():
            if len(runs) >= 2:
                Y = np.stack([xyz(np.load(r["image"]))[..., 1] for r in runs])
                data["pixvar"].setdefault(sc["key"], {})[rend] = float(Y.var(axis=0, ddof=1).mean()) * sc["spp"]
    if data.get("film"):
        keep = refs[scenes[0]["key"]].keep
        for _filt, by in data["film"]["var"].items():
            for rend, imgs in by.items():
                X = np.stack([xyz(x) for x in imgs])
                v = X.var(axis=0, ddof=1) * data["film"]["spp"]  # per-pixel variance × spp, XYZ
                by[rend] = {
                    "all": float(v.mean()),
                    "away": float(v[keep].mean()),
                    "light_share": float(1 - v[keep].sum() / max(v.sum(), 1e-30)),
                }
    if "cornell-256" in refs:
        v = xyz(read_rgb(CORNELL_VAR))[..., 1]
        data["pixvar_moment_cornell256"] = float(np.clip(v, 0, None).mean())
    for rend, runs in data["tests"].items():
        for res in runs:
            for t in res["tasks"]:
                img = np.load(
                    os.path.join(
                        work, f"test-{t['name'].replace('/', '-')}-{rend}-{data['tests'][rend].index(res)}.npy"
                    )
                )
                t["rmse"], t["rmse_raw"] = refs[t["name"]].rmse(img)
                t["dy"] = refs[t["name"]].dy(img)
    for _rend, runs in data["sweep"].items():
        for res in runs:
            res["points"] = []
            for r in res["tasks"][0]["renders"]:
                if r["warmup"]:
                    continue
                img = np.load(res["saves"][str(r["spp"])])
                e, eraw = refs[scenes[0]["key"]].rmse(img)
                res["points"].append(
                    {
                        "spp": r["spp"],
                        "wall": r["wall"],
                        "rmse": e,
                        "rmse_raw": eraw,
                        "rmse_block": refs[scenes[0]["key"]].rmse_block(img),
                        "rmse_away": refs[scenes[0]["key"]].rmse_away(img),
                    }
                )
    info["load_after"] = os.getloadavg()
    info["elapsed_s"] = time.monotonic() - start
    data["cli_path"] = cli
    data["tests_list"] = [t[0] for t in tests]
    data["samples_px"] = {t[0]: t[4] for t in tests}
    data["process_log"] = [
        {k: v for k, v in r.items() if k in ("renderer", "threads", "tag", "proc_wall", "maxrss_mb", "others_cores")}
        for r in runner.log
    ]
    if not args.keep_work:
        shutil.rmtree(work, ignore_errors=True)
    return data


def cornell_variant(cache, name, old, new):
    """The Cornell box XML with one element replaced, written to cache/cornell-box-<name>.xml."""
    path = os.path.join(cache, f"cornell-box-{name}.xml")
    text = open(CORNELL_XML).read()
    assert old in text, f"{CORNELL_XML} has no {old}"
    with open(path, "w") as f:
        f.write(text.replace(old, new))
    return path


def test_spp(cfg, px):
    """spp for a mitsuba-tests scene of px pixels: about cfg['test_samples'] camera samples, a power of two."""
    return max(1, 2 ** round(math.log2(max(1.0, cfg["test_samples"] / px))))


def warm(res):
    """Figures of the warm (last) render of a single-task worker (`_samples`: set by annotate)."""
    r = res["tasks"][0]["renders"][-1]
    return {
        "wall": r["wall"],
        "cores": r["cpu"] / max(r["wall"], 1e-9),
        "msps": res["_samples"] / r["wall"] / 1e6 if "_samples" in res else None,
    }


# ---------------------------------------------------------------------------------------
# Report


def machine_info(args):
    info = {
        "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
        "nproc": os.cpu_count(),
    }
    try:
        ls = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        for key in (
            "Model name",
            "CPU(s)",
            "Thread(s) per core",
            "Core(s) per socket",
            "L2 cache",
            "L3 cache",
            "Flags",
        ):
            m = re.search(rf"^{re.escape(key)}:\s*(.+)$", ls, re.M)
            if m:
                info[key] = m.group(1).strip()
        flags = info.pop("Flags", "")
        info["simd"] = " ".join(f for f in ("sse4_2", "avx", "avx2", "avx512f", "fma") if f in flags.split())
    except OSError:
        pass
    for key, cmd in (
        ("rustc", ["rustc", "--version"]),
        ("git", ["git", "-C", ROOT, "rev-parse", "--short", "HEAD"]),
        ("git_branch", ["git", "-C", ROOT, "rev-parse", "--abbrev-ref", "HEAD"]),
    ):
        try:
            info[key] = subprocess.run(cmd, capture_output=True, text=True).stdout.strip()
        except OSError:
            pass
    try:
        dirty = subprocess.run(
            ["git", "-C", ROOT, "status", "--porcelain", "--", "crates"], capture_output=True, text=True
        ).stdout.strip()
        info["crates_dirty"] = [ln[3:] for ln in dirty.splitlines()]
    except OSError:
        pass
    info["libllvm"] = os.environ.get("MONTELUX_BENCH_LIBLLVM", "")
    return info


def annotate(data):
    """Adds samples counts and warm-render figures to every worker result."""
    cfg = data["config"]
    scenes = {f"cornell-{res}": res * res for res, _ in cfg["cornell"]}
    scenes["bigmesh"] = cfg["big"]["res"] ** 2
    c0 = f"cornell-{int(cfg['cornell'][0][0])}"
    for key, by in list(data["main"].items()) + [(c0, data["scaling"]), (c0, data.get("scaling2", {}))]:
        for _rend, runs in by.items():
            for res in runs:
                r = res["tasks"][0]["renders"][-1]
                res["_samples"] = scenes[key] * r["spp"]
    if data.get("llvm_empty_cache"):
        r = data["llvm_empty_cache"]["tasks"][0]["renders"][-1]
        data["llvm_empty_cache"]["_samples"] = scenes[c0] * r["spp"]


def summary(runs):
    w = [warm(r) for r in runs]
    return {
        "wall": med([x["wall"] for x in w]),
        "msps": med([x["msps"] for x in w]),
        "cores": med([x["cores"] for x in w]),
        "cold": med([r["tasks"][0].get("cold_s") for r in runs]),
        "first": med([r["tasks"][0]["renders"][0]["wall"] for r in runs]),
        "load": med([r["tasks"][0]["load_s"] for r in runs]),
        "import": med([r["t_imported"] for r in runs]),
        "proc": med([r["proc_wall"] for r in runs]),
        "rss": med([r["maxrss_mb"] for r in runs]),
        "rmse": med([r.get("rmse") for r in runs]),
        "rmse_raw": med([r.get("rmse_raw") for r in runs]),
        "dy": med([r["dy"][0] for r in runs if r.get("dy")]),
        "dy_se": med([r["dy"][1] for r in runs if r.get("dy")]),
        "others": med([r["others_cores"] for r in runs]),
        "n": len(runs),
        "msps_all": [warm(r)["msps"] for r in runs],
    }


def verdict(ok):
    return "MET" if ok else "NOT MET"


def report(data, quick, plot_name):
    annotate(data)
    cfg, info = data["config"], data["info"]
    rends = data["renderers"]
    L = []
    L.append("# Render benchmark: montelux vs Mitsuba 3")
    L.append("")
    L.append(
        "Written by `bash benches/render.sh` (`benches/render.py`)"
        + (" — QUICK RUN, not for quoting" if quick else "")
        + ". Issue 6."
    )
    L.append("")
    la = lambda v: " ".join(f"{x:.2f}" for x in v)  # noqa: E731
    others = [p["others_cores"] for p in data["process_log"]]
    L.append(f"- Date: {info['date']}; total run {info['elapsed_s'] / 60:.1f} min.")
    L.append(
        f"- Machine: {info.get('Model name', '?')}, {info.get('CPU(s)', '?')} CPUs "
        f"({info.get('Core(s) per socket', '?')} cores × {info.get('Thread(s) per core', '?')} thread), "
        f"L2 {info.get('L2 cache', '?')}, L3 {info.get('L3 cache', '?')}, SIMD: {info.get('simd', '?')}; "
        f"{info['platform']}."
    )
    L.append(
        f"- Load from other jobs (this machine is shared): load average {la(info['load_before'])} before, "
        f"{la(info['load_after'])} after; at the start the CPUs were {info['idle_at_start'] * 100:.0f}% idle "
        f"(waited {info['waited_s']:.0f} s). During each worker process, other jobs used on average "
        f"{statistics.median(others):.2f} cores (median over {len(others)} processes; max {max(others):.2f}) — "
        "taken from /proc/stat minus the worker's own CPU time. The *cores* columns give the CPU time ÷ wall "
        "time each renderer actually got during its timed render (2 would be perfect)."
    )
    v = {r: data["main"][next(iter(data["main"]))][r][0]["version"] for r in rends}
    L.append(
        f"- Versions: montelux {v['montelux']} (git {info.get('git', '?')} on {info.get('git_branch', '?')}"
        + (f", uncommitted changes in {', '.join(info['crates_dirty'])}" if info.get("crates_dirty") else "")
        + f"; {info.get('rustc', 'rustc ?')}; release wheel built by maturin, measured through `ml.render`); "
        f"{v['mitsuba-scalar']} (PyPI wheels)"
        + (f"; LLVM: {info['libllvm']}" if info.get("libllvm") else "")
        + f"; Python {info['python']}, numpy {info['numpy']}."
    )
    if "mitsuba-llvm" not in rends:
        L.append("- **Mitsuba llvm_ad_rgb was not run** (no libLLVM 19 found; see benches/render.sh): scalar only.")
    b = data["bigmesh"]
    L.append(
        f"- Threads: {cfg['threads']} for every renderer (montelux `threads={cfg['threads']}` and "
        f"RAYON_NUM_THREADS; Mitsuba `dr.set_thread_count({cfg['threads']})`), same resolution, spp, max depth "
        "and sampler (independent) for all. Repetitions: "
        f"{cfg['reps']} per main scene (one process each, renderers alternated), {cfg['test_reps']} for the "
        f"mitsuba-tests scenes, {cfg['sweep_reps']} for the error-vs-time sweep; the tables give medians."
    )
    L.append(
        f"- Big mesh: the displaced sphere of benches/raytracing.py at {b['grid']}×{b['grid']}: "
        f"{b['triangles']:,} triangles, binary PLY with vertex normals ({b['ply_mib']:.0f} MiB), in the Cornell "
        "box instead of its two boxes, lit by the box's area light."
    )
    L.append("")

    # ---- headline figures
    main = {k: {r: summary(runs) for r, runs in by.items()} for k, by in data["main"].items()}
    c256 = main[next(iter(main))]
    ckey = next(iter(main))
    ml_ = c256["montelux"]
    sweep = sweep_summary(data)
    L.append("## Verdicts")
    L.append("")
    r_llvm = ml_["msps"] / c256["mitsuba-llvm"]["msps"] if "mitsuba-llvm" in c256 else None
    r_scal = ml_["msps"] / c256["mitsuba-scalar"]["msps"]
    other_c = [k for k in main if k.startswith("cornell") and k != ckey]
    extra = "".join(
        f"; at {k.split('-')[1]}²: {main[k]['montelux']['msps'] / main[k]['mitsuba-llvm']['msps']:.2f}× llvm, "
        f"{main[k]['montelux']['msps'] / main[k]['mitsuba-scalar']['msps']:.2f}× scalar"
        if "mitsuba-llvm" in main[k]
        else ""
        for k in other_c
    )
    if r_llvm is not None:
        L.append(
            f"- **Samples/s on the Cornell box ≥ 2× Mitsuba llvm_ad_rgb ({cfg['threads']} threads): "
            f"{verdict(r_llvm >= 2)}** — {r_llvm:.2f}× ({ml_['msps']:.3f} vs {c256['mitsuba-llvm']['msps']:.3f} "
            f"Msamples/s at {ckey.split('-')[1]}²{extra}; cores obtained in the timed renders: montelux "
            f"{ml_['cores']:.2f}, llvm_ad_rgb {c256['mitsuba-llvm']['cores']:.2f})."
        )
    L.append(
        f"- **Samples/s on the Cornell box ≥ 5× Mitsuba scalar_rgb ({cfg['threads']} threads): "
        f"{verdict(r_scal >= 5)}** — {r_scal:.2f}× ({ml_['msps']:.3f} vs {c256['mitsuba-scalar']['msps']:.3f} "
        "Msamples/s)."
    )
    if sweep:
        best = min((r for r in rends if r != "montelux"), key=lambda r: sweep["at"][r][0])
        ratio = sweep["at"]["montelux"][0] / sweep["at"][best][0]
        bestb = min((r for r in rends if r != "montelux"), key=lambda r: sweep["at_block"][r][0])
        ratio_b = sweep["at_block"]["montelux"][0] / sweep["at_block"][bestb][0]
        besta = min((r for r in rends if r != "montelux"), key=lambda r: sweep["at_away"][r][0])
        ratio_a = sweep["at_away"]["montelux"][0] / sweep["at_away"][besta][0]
        mi_keys = [k for k in sweep["at"] if not k.startswith("montelux")]
        ml_keys = [k for k in sweep["at"] if k.startswith("montelux")]
        best_mi = min(mi_keys, key=lambda r: sweep["at"][r][0])
        best_ml = min(ml_keys, key=lambda r: sweep["at"][r][0])
        ratio_best = sweep["at"][best_ml][0] / sweep["at"][best_mi][0]
        L.append(
            f"- **Equal-time RMSE ≤ 0.7× Mitsuba's best variant: {verdict(ratio_best <= 0.7)}** — on the Cornell "
            f"box {ckey.split('-')[1]}² after {sweep['T']:.2f} s of rendering, each renderer with its best sampler: "
            f"{LABEL[best_ml]}'s per-pixel RMSE is {ratio_best:.2f}× that of {LABEL[best_mi]} "
            f"({sweep['at'][best_ml][0]:.4g} vs {sweep['at'][best_mi][0]:.4g}). With the scene's own sampler "
            f"(independent) for both: {ratio:.2f}× {LABEL[best]}'s ({sweep['at']['montelux'][0]:.4g} vs "
            f"{sweep['at'][best][0]:.4g}); away from the light {ratio_a:.2f}× {LABEL[besta]}'s; for 32×32 block "
            f"means {ratio_b:.2f}× {LABEL[bestb]}'s. Both films splat (see the film check), so at equal spp and "
            "sampler the errors are alike and the gap is samples/s. Scene by scene, from the warm renders: the "
            "*eq-time RMSE* columns below (independent sampler)."
        )
    sc = data["scaling"].get("montelux")
    if sc:
        s1 = summary(sc)
        s2 = summary(data["scaling2"]["montelux"]) if data.get("scaling2", {}).get("montelux") else ml_
        sl = s2["msps"] / s1["msps"]
        cores2 = s2["cores"]

        def per_cpu(runs):  # samples per CPU-second of the timed render (rayon's spinning counted)
            return med([r["_samples"] / max(r["tasks"][0]["renders"][-1]["cpu"], 1e-9) for r in runs])

        eff = per_cpu(data["scaling2"]["montelux"]) / per_cpu(sc) if data.get("scaling2", {}).get("montelux") else None
        idle = data.get("scaling_idle") or []
        L.append(
            f"- **Scaling, samples/s on 2 threads ≥ 1.8× 1 thread: {verdict(sl >= 1.8)}** — {sl:.2f}× on the "
            f"Cornell box {ckey.split('-')[1]}² ({s2['msps']:.3f} vs {s1['msps']:.3f} Msamples/s, the two run back "
            f"to back); the 2-thread renders got {cores2:.2f} cores (1-thread: {s1['cores']:.2f})"
            + (
                "; before each pair the CPUs were " + ", ".join(f"{i * 100:.0f}%" for i, _ in idle) + " idle"
                if idle
                else ""
            )
            + (
                f". Mitsuba llvm_ad_rgb the same way: "
                f"{summary(data['scaling2']['mitsuba-llvm'])['msps'] / summary(data['scaling']['mitsuba-llvm'])['msps']:.2f}× "
                f"({summary(data['scaling2']['mitsuba-llvm'])['cores']:.2f} cores)"
                if data.get("scaling2", {}).get("mitsuba-llvm")
                else ""
            )
            + (
                f". Samples per CPU-second, 2 threads ÷ 1 thread: {eff:.2f} (1.0: the work parallelises without "
                f"overhead, so {cfg['threads']} free cores would give ≈ {cfg['threads'] * eff:.2f}×)"
                if eff
                else ""
            )
            + "."
        )
        if cores2 < 0.8 * cfg["threads"]:
            L.append(
                f"  **Caveat:** other jobs kept this shared machine busy: the {cfg['threads']}-thread renders got only "
                f"{cores2:.2f} cores, so this ratio measures the machine's load as much as montelux's scaling; "
                "rerun on an idle machine."
            )
    bm = main["bigmesh"]
    mem = {r: bm["montelux"]["rss"] / bm[r]["rss"] for r in rends if r != "montelux"}
    L.append(
        f"- **Peak memory on the {b['triangles'] / 1e6:.2f}M-triangle scene ≤ 1.2× Mitsuba's: "
        f"{verdict(all(x <= 1.2 for x in mem.values()))}** — montelux {bm['montelux']['rss']:.0f} MiB; "
        + "; ".join(f"{LABEL[r]} {bm[r]['rss']:.0f} MiB (ratio {x:.2f})" for r, x in mem.items())
        + ". Over the import-only process (the scene's own share): montelux "
        f"{bm['montelux']['rss'] - data['baseline']['montelux']['maxrss_mb']:.0f} MiB, "
        + ", ".join(f"{LABEL[r]} {bm[r]['rss'] - data['baseline'][r]['maxrss_mb']:.0f} MiB" for r in mem)
        + f" (montelux {(bm['montelux']['rss'] - data['baseline']['montelux']['maxrss_mb']) * 2**20 / b['triangles']:.0f}"
        " bytes per triangle)"
        + ". Whole worker processes (Python, numpy and the renderer's module included; import alone: "
        + ", ".join(f"{LABEL[r]} {data['baseline'][r]['maxrss_mb']:.0f} MiB" for r in rends)
        + ")"
        + (
            f"; the montelux CLI (no Python) peaks at {med([c['maxrss_mb'] for c in data['cli']['bigmesh']]):.0f} MiB"
            if data["cli"].get("bigmesh")
            else ""
        )
        + "."
    )
    L.append("")

    # ---- main table
    L.append("## Main scenes (medians; warm = second render in the process)")
    L.append("")
    L.append(
        "| scene | spp | renderer | warm s | Msamples/s | ml ÷ this | cores | first render s | load s | cold s "
        "| process s | peak RSS MiB | RMSE | eq-time RMSE | ΔY vs ref |"
    )
    L.append("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for key, by in main.items():
        spp = data["config"]["big"]["spp"] if key == "bigmesh" else dict(cfg["cornell"])[int(key.split("-")[1])]
        m = by["montelux"]
        for r in rends:
            s = by[r]
            eq = s["rmse"] * math.sqrt(s["wall"] / m["wall"]) if s["rmse"] is not None else None
            L.append(
                f"| {key} | {spp} | {LABEL[r]} | {s['wall']:.2f} | {s['msps']:.3f} | "
                f"{'' if r == 'montelux' else '%.2f×' % (m['msps'] / s['msps'])} | {s['cores']:.2f} | {s['first']:.2f} | "
                f"{s['load']:.2f} | {s['cold']:.2f} | {s['proc']:.2f} | {s['rss']:.0f} | {fmt(s['rmse'], 4)} | "
                f"{fmt(eq, 4)} | {s['dy'] * 100:+.2f}% ± {s['dy_se'] * 100:.2f}% |"
            )
        if data["cli"].get(key):
            c = data["cli"][key]
            L.append(
                f"| {key} | {spp} | montelux CLI | {fmt(med([x['reported_s'] for x in c]), 3)} | "
                f"{fmt(med([x['reported_msps'] for x in c]), 3)} | | | | | | {med([x['proc_wall'] for x in c]):.2f} | "
                f"{med([x['maxrss_mb'] for x in c]):.0f} | | | |"
            )
    L.append("")
    L.append(
        "*warm s*: wall time of the second `ml.render` / `mi.render` (+ conversion to a numpy array) in the "
        "worker; *first render s*: the first one (montelux builds its BVH inside it; Mitsuba LLVM traces and "
        "compiles or loads its kernels); *load s*: scene file loading (Mitsuba builds its Embree BVH here); "
        "*cold s*: from spawning the worker process to the end of its first render — what a user waits for, "
        "import and interpreter start included; *process s*: the whole worker process (two renders); "
        "the *montelux CLI* row: `montelux render` with the same settings, one render and the EXR/PNG writes, "
        "the time and rate it prints itself and its process wall time. *RMSE*: over pixels and XYZ channels of "
        "the warm render, the reference's noise subtracted; *eq-time RMSE*: that RMSE scaled to montelux's warm "
        "time (× √(t / t_montelux), MSE ∝ 1/time); *ΔY*: mean luminance against the reference's (± a rough "
        "standard error, pixels taken as independent)."
    )
    L.append("")
    if data.get("llvm_empty_cache"):
        e = data["llvm_empty_cache"]
        t = e["tasks"][0]
        L.append(
            f"Mitsuba llvm_ad_rgb with an **empty Dr.Jit kernel cache** ({ckey}, its first run on a machine): "
            f"first render {t['renders'][0]['wall']:.2f} s (warm cache: {c256['mitsuba-llvm']['first']:.2f} s), "
            f"cold {t['cold_s']:.2f} s (warm cache: {c256['mitsuba-llvm']['cold']:.2f} s)."
        )
        L.append("")
    if data.get("pixvar"):
        L.append(
            "Per-pixel variance of luminance Y × spp (from the spread of the repetitions' warm renders, "
            "independent seeds): "
            + "; ".join(
                f"{k}: " + ", ".join(f"{LABEL[r]} {x:.3g}" for r, x in by.items()) for k, by in data["pixvar"].items()
            )
            + (
                f". For comparison, the per-sample variance of Y in Mitsuba's own moment image of the Cornell box "
                f"256² (ref_path_d8_var.exr, the variance of one sample's radiance before it is splatted): "
                f"{data['pixvar_moment_cornell256']:.3g}"
                if data.get("pixvar_moment_cornell256")
                else ""
            )
            + ". montelux's per-pixel variance per sample is the variance of its samples (each pixel averages its "
            "own); Mitsuba's is several times lower because its Gaussian filter shares samples between pixels."
        )
        L.append("")
    L.append(
        "Msamples/s of each repetition (spread): "
        + "; ".join(
            f"{k} {LABEL[r]}: " + ", ".join(f"{x:.3f}" for x in by[r]["msps_all"])
            for k, by in main.items()
            for r in rends
        )
    )
    L.append("")
    if data["scaling"]:
        L.append(
            "Scaling runs ("
            + ckey
            + ", 2 threads / 1 thread, Msamples/s with the cores obtained): "
            + "; ".join(
                f"{LABEL[r]} "
                + ", ".join(
                    f"{warm(a)['msps']:.3f} ({warm(a)['cores']:.2f}) / {warm(b)['msps']:.3f} ({warm(b)['cores']:.2f})"
                    for a, b in zip(data["scaling2"].get(r, []), runs)
                )
                for r, runs in data["scaling"].items()
            )
            + "."
        )
        L.append("")

    # ---- sweep
    if sweep:
        L.append(f"## Error vs time, {ckey} (`{plot_name}`)")
        L.append("")
        L.append(
            f"Each renderer renders spp = 1, 2, 4, … in one process (after a warm-up render) until its "
            f"budget of {cfg['sweep_budget']:.0f} s is spent; RMSE against {data['refs'][ckey]['source']}, "
            f"whose own noise (RMSE {data['refs'][ckey]['noise_rmse']:.2g}) is subtracted. Medians of "
            f"{cfg['sweep_reps']} repetitions. Equal time T = {sweep['T']:.2f} s (the longest time all renderers "
            "reached; log-log interpolation). *ldsampler* / *Sobol-Owen* rows: the scene's sampler set to "
            "`ldsampler` (Mitsuba's low-discrepancy sampler, which rounds spp up to a power of 4, at least 4: its points are "
            "listed at the spp it rendered; montelux maps it to its Owen-scrambled Sobol sampler)."
        )
        L.append("")
        L.append(
            "| renderer | RMSE at T | ÷ montelux's | RMSE·√t (lower is better) | RMSE away from the light at T "
            "| ÷ montelux's | 32×32-block RMSE at T | ÷ montelux's | points (spp: s, RMSE, away, block) |"
        )
        L.append("|---|---:|---:|---:|---:|---:|---:|---:|---|")
        m = sweep["at"]["montelux"][0]
        mb = sweep["at_block"]["montelux"][0]
        ma = sweep["at_away"]["montelux"][0]
        xt = lambda ex: " (extrapolated)" if ex else ""  # noqa: E731
        for r in [k for k in rends + [x + LD for x in rends] if k in sweep["at"]]:
            e, ex = sweep["at"][r]
            eb, exb = sweep["at_block"][r]
            ea, exa = sweep["at_away"][r]
            L.append(
                f"| {LABEL[r]} | {e:.4g}{xt(ex)} | {e / m:.2f} | {sweep['eff'][r]:.4g} | {ea:.4g}{xt(exa)} | "
                f"{ea / ma:.2f} | {eb:.4g}{xt(exb)} | {eb / mb:.2f} | "
                + ", ".join(
                    f"{p['spp']}: {p['wall']:.2f}, {p['rmse']:.3g}, {fmt(p['rmse_away'], 3)}, {p['rmse_block']:.2g}"
                    for p in sweep["pts"][r]
                )
                + " |"
            )
        L.append("")
        L.append(
            "The film: like Mitsuba's, montelux's default film *splats* every sample into all pixels within "
            "the filter's radius (Gaussian, σ = 0.5 px, radius 2 px), weighted by the filter, each pixel the "
            "ratio Σ w·L / Σ w (crates/montelux/src/render/film.rs; per-pixel error bars by the delta method). "
            "Neighbours share samples: lower variance per pixel at a given spp, correlated noise between "
            'neighbours. montelux\'s `reconstruction="sampled"` importance-samples the filter instead (every '
            "pixel a plain mean of its own samples, independent of its neighbours) at about 5× the per-pixel "
            "variance on this scene. The *away from the light* columns leave out the pixels with reference "
            "Y > 1 and 3 px around them; the 32×32-block RMSE compares the error at a coarse scale."
        )
        L.append("")

    if data.get("film") and isinstance(next(iter(data["film"]["var"]["box"].values())), dict):
        f = data["film"]
        mb = f["mitsuba"]
        L.append(
            f"### Film check: per-pixel variance × spp ({ckey}, XYZ, {f['renders']} independent renders of "
            f"{f['spp']} spp each)"
        )
        L.append("")
        L.append(
            f"| filter | montelux, all pixels | {LABEL[mb]}, all pixels | ratio | montelux, away from the light | "
            f"{LABEL[mb]}, away | ratio | share of montelux's variance near the light |"
        )
        L.append("|---|---:|---:|---:|---:|---:|---:|---:|")
        for filt in ("gaussian", "box"):
            a_, b_ = f["var"][filt]["montelux"], f["var"][filt][mb]
            L.append(
                f"| {filt}{' (the scene' + chr(39) + 's)' if filt == 'gaussian' else ''} | {a_['all']:.4g} | "
                f"{b_['all']:.4g} | {a_['all'] / b_['all']:.2f} | {a_['away']:.4g} | {b_['away']:.4g} | "
                f"{a_['away'] / b_['away']:.2f} | {a_['light_share'] * 100:.0f}% |"
            )
        L.append("")
        rb = f["var"]["box"]["montelux"]["all"] / f["var"]["box"][mb]["all"]
        rg = f["var"]["gaussian"]["montelux"]["all"] / f["var"]["gaussian"][mb]["all"]
        if 0.8 <= rb <= 1.25 and 0.8 <= rg <= 1.25:
            L.append(
                f"With either filter the two renderers' per-pixel variances agree (Gaussian {rg:.2f}, box "
                f"{rb:.2f}): same film, alike per-sample noise of the two path tracers."
            )
        elif 0.8 <= rb <= 1.25:
            L.append(
                f"With a box filter (no sharing, no wide footprint) the two renderers' per-pixel variances agree "
                f"(ratio {rb:.2f}): the per-sample noise of the two path tracers is alike, and the gap on the "
                "Cornell box comes from the film's handling of the Gaussian filter, not from the integrator."
            )
        else:
            L.append(
                f"Even with a box filter the per-pixel variances differ (ratio {rb:.2f}): the integrators' "
                "per-sample noise differs too, not only the film."
            )
        L.append("")

    # ---- mitsuba-tests
    if data["tests"]:
        L.append("## mitsuba-tests scenes (warm render after a warm-up at spp/8; medians)")
        L.append("")
        L.append(
            "Reference: each scene's `refs/*_ref_rgb.exr` (Mitsuba), its noise from the variance image at "
            f"{TESTS_REF_SPP} spp. Msamples/s count camera samples (pixels × spp); these scenes are small "
            "(32²–128²), so per-render overheads weigh more than on the Cornell box."
        )
        L.append("")
        hdr = (
            "| scene | px | spp | "
            + " | ".join(f"{LABEL[r]} Ms/s" for r in rends)
            + " | ml ÷ "
            + " | ml ÷ ".join(LABEL[r].split()[-1] for r in rends if r != "montelux")
            + " | "
            + " | ".join(f"RMSE {LABEL[r].split()[-1]}" for r in rends)
            + " | eq-time RMSE ml ÷ best Mitsuba | ΔY ml / Mitsuba |"
        )
        L.append(hdr)
        L.append("|" + "---|" * 3 + "---:|" * (len(rends) * 3 - 1 + 1) + "---|")
        ratios = {r: [] for r in rends}
        eq_ratios = []
        flagged = []
        for i, name in enumerate(data["tests_list"]):
            fig = {}
            for r in rends:
                runs = data["tests"][r]
                tasks = [x["tasks"][i] for x in runs]
                wall = med([t["renders"][-1]["wall"] for t in tasks])
                fig[r] = dict(
                    wall=wall,
                    spp=tasks[0]["renders"][-1]["spp"],
                    rmse=med([t["rmse"] for t in tasks]),
                    dy=med([t["dy"][0] for t in tasks]),
                    dy_se=med([t["dy"][1] for t in tasks]),
                )
                # the repetitions' ΔY pooled: |mean| beyond 4 of its standard errors and above 1% is flagged
                dys = [t["dy"][0] for t in tasks]
                se = math.sqrt(sum(t["dy"][1] ** 2 for t in tasks)) / len(tasks)
                fig[r]["flag"] = abs(statistics.mean(dys)) > max(0.01, 4 * se)
            spp = fig["montelux"]["spp"]
            px = data["samples_px"][name]
            ms = {r: px * spp / fig[r]["wall"] / 1e6 for r in rends}
            for r in rends:
                ratios[r].append(ms["montelux"] / ms[r])
            eq = {r: fig[r]["rmse"] * math.sqrt(fig[r]["wall"] / fig["montelux"]["wall"]) for r in rends}
            best = min(eq[r] for r in rends if r != "montelux")
            eqr = eq["montelux"] / best if best > 0 else float("nan")
            eq_ratios.append(eqr)
            L.append(
                f"| {name} | {px} | {spp} | "
                + " | ".join(f"{ms[r]:.3f}" for r in rends)
                + " | "
                + " | ".join(f"{ms['montelux'] / ms[r]:.2f}×" for r in rends if r != "montelux")
                + " | "
                + " | ".join(fmt(fig[r]["rmse"], 3) for r in rends)
                + f" | {eqr:.2f} | "
                + " / ".join(f"{fig[r]['dy'] * 100:+.2f}%{' ⚠' if fig[r]['flag'] else ''}" for r in rends)
                + " |"
            )
            flagged += [(name, LABEL[r], fig[r]["dy"], fig[r]["dy_se"]) for r in rends if fig[r]["flag"]]
        gm = lambda xs: math.exp(statistics.mean(math.log(x) for x in xs if x > 0))  # noqa: E731
        L.append("")
        L.append(
            "Geometric means over these scenes: samples/s montelux ÷ "
            + ", ".join(f"{LABEL[r]} {gm(ratios[r]):.2f}×" for r in rends if r != "montelux")
            + f"; equal-time RMSE montelux ÷ best Mitsuba {gm([x for x in eq_ratios if x == x]):.2f}."
        )
        L.append("")
        L.append(
            "⚠: the image's mean luminance differs from the reference's by more than 1% and more than 4 standard "
            "errors (pooled over the repetitions; pixels taken as independent, so the error is rough): "
            + (
                "; ".join(f"{n} {lab} {d * 100:+.2f}% (± {e * 100:.2f}% each)" for n, lab, d, e in flagged)
                if flagged
                else "none"
            )
            + "."
        )
        L.append("")
        if data.get("tests_skipped"):
            L.append(
                "Not rendered (montelux does not support them yet): "
                + "; ".join(
                    f"`{s}` ({why.replace(os.path.join(ROOT, '..') + os.sep, '../')})"
                    for s, why in data["tests_skipped"]
                )
                + "."
            )
            L.append("")

    # ---- references
    L.append("## References")
    L.append("")
    for k in [k for k in main]:
        rf = data["refs"][k]
        L.append(
            f"- {k}: {rf['source']}; its noise, RMSE {rf['noise_rmse']:.2g} ({rf.get('noise_rmse_away', 0):.2g} away "
            f"from the light, {rf.get('away_fraction', 1) * 100:.1f}% of the pixels), is subtracted from the mean "
            "squared error."
        )
    L.append("")
    L.append("## How to rerun")
    L.append("")
    L.append(
        "`bash benches/render.sh` (full, writes benches/RESULTS-render.md, benches/render_error_vs_time.png, "
        "benches/results-render.json); `bash benches/render.sh --quick` for a smoke test into "
        "/tmp/montelux-render-quick. References and the big mesh are cached in benches/.cache/ (delete it to "
        "rebuild them)."
    )
    L.append("")
    return "\n".join(L)


def sweep_summary(data):
    if not data["sweep"]:
        return None
    pts, eff = {}, {}

    def rendered_spp(r, spp):
        # Mitsuba's ldsampler renders the next power of 4, at least 4 (its log warns "rounding to")
        if r.endswith(LD) and not r.startswith("montelux"):
            return max(4, 4 ** math.ceil(math.log(spp, 4) - 1e-9))
        return spp

    for r, runs in data["sweep"].items():
        by = {}
        tops = []
        for res in runs:
            for p in res["points"]:
                spp = rendered_spp(r, p["spp"])
                by.setdefault(spp, []).append(dict(p, spp=spp))
            tops.append(max(rendered_spp(r, p["spp"]) for p in res["points"]))
        pts[r] = [
            {
                "spp": s,
                "wall": med([p["wall"] for p in ps]),
                "rmse": med([p["rmse"] for p in ps]),
                "rmse_block": med([p["rmse_block"] for p in ps]),
                "rmse_away": med([p["rmse_away"] for p in ps]),
            }
            for s, ps in sorted(by.items())
            if s <= min(tops)
        ]
        pts[r] = [p for p in pts[r] if p["rmse"] > 0]
        good = [p for p in pts[r] if p["spp"] >= 4] or pts[r]
        eff[r] = med([p["rmse"] * math.sqrt(p["wall"]) for p in good])
    T = min(max(p["wall"] for p in ps) for ps in pts.values())
    at = {r: interp_loglog([(p["wall"], p["rmse"]) for p in ps], T) for r, ps in pts.items()}
    at_block = {
        r: interp_loglog([(p["wall"], p["rmse_block"]) for p in ps if p["rmse_block"] > 0], T) for r, ps in pts.items()
    }
    at_away = {
        r: interp_loglog([(p["wall"], p["rmse_away"]) for p in ps if p["rmse_away"]], T) for r, ps in pts.items()
    }
    return {"pts": pts, "eff": eff, "T": T, "at": at, "at_block": at_block, "at_away": at_away}


def plot(data, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = sweep_summary(data)
    if not s:
        return
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.6))
    colors = {"montelux": "C3", "mitsuba-scalar": "C0", "mitsuba-llvm": "C2"}
    for r, ps in s["pts"].items():
        base = r[: -len(LD)] if r.endswith(LD) else r
        ls = ":" if r.endswith(LD) else "-"
        t = [p["wall"] for p in ps]
        ax[0].loglog(t, [p["rmse"] for p in ps], "o" + ls, color=colors[base], label=LABEL[r])
        away = [(p["wall"], p["rmse_away"]) for p in ps if p["rmse_away"]]
        ax[1].loglog([a for a, _ in away], [b for _, b in away], "s" + ls, color=colors[base], label=LABEL[r])
        ax[2].loglog([p["spp"] for p in ps], [p["rmse"] for p in ps], "o" + ls, color=colors[base], label=LABEL[r])
        for p in ps:
            ax[0].annotate(
                str(p["spp"]),
                (p["wall"], p["rmse"]),
                textcoords="offset points",
                xytext=(3, 3),
                fontsize=6,
                color=colors[base],
            )
    for a in ax[:2]:
        a.axvline(s["T"], color="grey", ls=":", lw=1)
        a.set_xlabel(f"render wall time, s ({data['config']['threads']} threads, warm)")
    ax[0].set_ylabel("RMSE vs reference (XYZ, reference noise removed)")
    ax[0].set_title("Cornell box 256², path d8: per-pixel RMSE vs time", fontsize=10)
    ax[1].set_title("per-pixel RMSE away from the light (ref Y ≤ 1, ±3 px) vs time", fontsize=10)
    ax[2].set_xlabel("samples per pixel")
    ax[2].set_title("per-pixel RMSE vs spp", fontsize=10)
    from matplotlib.ticker import NullFormatter

    for a in ax:
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
        a.xaxis.set_minor_formatter(NullFormatter())
        a.yaxis.set_minor_formatter(NullFormatter())
    fig.text(
        0.01,
        0.01,
        f"montelux git {data['info'].get('git', '?')}, {data['info']['date']}; labels: spp",
        fontsize=7,
        color="grey",
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--quick", action="store_true", help="smoke test: tiny sizes, results to /tmp/montelux-render-quick"
    )
    ap.add_argument(
        "--out", help="folder for the results (default benches/, or /tmp/montelux-render-quick with --quick)"
    )
    ap.add_argument("--no-llvm", dest="llvm", action="store_false", help="Mitsuba scalar_rgb only")
    ap.add_argument(
        "--max-wait",
        type=float,
        help="seconds to wait at the start for other jobs to leave the CPUs idle (default 30; --quick: 0)",
    )
    ap.add_argument(
        "--scaling-wait",
        type=float,
        help="seconds to wait for idle CPUs before each 2-thread/1-thread scaling pair (default 60; --quick: 0)",
    )
    ap.add_argument("--keep-work", action="store_true", help="keep the worker images (in the output folder)")
    ap.add_argument("--report-only", help="rewrite the report from a results JSON")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(args.worker)
        return
    cfg = CONFIG["quick" if args.quick else "full"]
    if args.max_wait is None:
        args.max_wait = 0.0 if args.quick else 30.0
    if args.scaling_wait is None:
        args.scaling_wait = 0.0 if args.quick else 60.0
    out = args.out or ("/tmp/montelux-render-quick" if args.quick else HERE)
    os.makedirs(out, exist_ok=True)
    cache = os.path.join(out, "cache") if args.quick else os.path.join(HERE, ".cache")
    os.makedirs(cache, exist_ok=True)
    if args.report_only:
        with open(args.report_only) as f:
            data = json.load(f)
    else:
        data = run_benchmark(args, cfg, out, cache)
        with open(os.path.join(out, "results-render.json"), "w") as f:
            json.dump(data, f, indent=1, default=str)
    plot_name = "render_error_vs_time.png"
    plot(data, os.path.join(out, plot_name))
    text = report(data, args.quick, plot_name)
    path = os.path.join(out, "RESULTS-render.md")
    with open(path, "w") as f:
        f.write(text)
    results_index.write_section(
        out,
        "render",
        results_index.summary(
            text, ("Verdicts", "Main scenes"), "Rendering: montelux vs Mitsuba 3", "RESULTS-render.md"
        ),
    )
    print(f"== wrote {path}, {os.path.join(out, plot_name)} and a section of {os.path.join(out, 'RESULTS.md')}")
    print(text.split("## Main scenes")[0].split("## Verdicts")[1])


if __name__ == "__main__":
    main()
