"""Participating-media benchmark: montelux's volpath against Mitsuba 3's llvm_ad_rgb volpath on
the same scenes, side by side, and the share of montelux's time spent tracking through media;
writes benches/RESULTS-media.md and benches/results-media.json.

    python benches/media.py --mitsuba PY      # PY: a python with mitsuba (and numpy)
    python benches/media.py --mitsuba PY --quick   # smoke run: small images, one repetition

Scenes (written into benches/.cache/media/ by this script, deterministically):
- `smoke`: a heterogeneous medium (a 64³ gridvolume of procedural smoke: gaussian puffs times
  fractal value noise, density scale 6, albedo 0.9, Henyey-Greenstein g = 0.4) in a null-BSDF
  cube held just above a diffuse floor (a boundary coplanar with the floor would make which
  side a ray is on a matter of rounding), lit by a rectangle area light and a dim constant sky; 128²,
  volpath max_depth 8.
- `fog`: a homogeneous, chromatic medium (σ_t = 0.25·(1, 1.4, 2)) filling a closed box with the
  camera and an area light inside it, a diffuse and a glass sphere (a dielectric boundary
  around a scattering medium of its own, σ_t 3, albedo 0.95); 128², volpath max_depth 8.

Per scene and renderer: one worker process per repetition, renderers alternated; the worker
loads the scene, renders once (cold: Mitsuba JIT-compiles or loads its kernel; montelux builds
its BVH) and again with another seed (warm, timed); 2 threads each. Reported: warm Msamples/s
(medians of the repetitions) and montelux / Mitsuba. Tracking share: `perf record` of a
`montelux render` of each scene (1 thread), the fraction of samples in the free-flight
functions (render/free_flight.rs: distance sampling and transmittance, with the majorant
grid's walk and the volume lookups they call), which are kept out of line for this count.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CACHE = os.path.join(ROOT, "benches", ".cache", "media")
THREADS = 2
TRACKING = ("free_flight", "majorant", "MajorantGrid", "GridVolume", "volumes::", "Volume::eval")


def write_vol(path, data, bbox=(0, 0, 0, 1, 1, 1)):
    """A Mitsuba .vol grid: data[z, y, x] (one channel), float32, little endian."""
    data = np.ascontiguousarray(data, dtype="<f4")
    zres, yres, xres = data.shape
    with open(path, "wb") as f:
        f.write(b"VOL" + bytes([3]))
        f.write(np.array([1, xres, yres, zres, 1], dtype="<i4").tobytes())
        f.write(np.array(bbox, dtype="<f4").tobytes())
        f.write(data.tobytes())


def smoke_density(n=64, seed=7):
    rng = np.random.default_rng(seed)
    c = (np.arange(n) + 0.5) / n
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    d = np.zeros((n, n, n))
    for _ in range(9):
        p = rng.uniform(0.25, 0.75, 3)
        p[1] = rng.uniform(0.15, 0.8)
        r = rng.uniform(0.08, 0.18)
        d += np.exp(-((x - p[0]) ** 2 + (y - p[1]) ** 2 + (z - p[2]) ** 2) / (2 * r * r))
    noise = np.zeros_like(d)
    for octave in range(4):
        k = 4 * 2**octave
        g = rng.uniform(0, 1, (k + 1, k + 1, k + 1))
        idx = np.minimum((c * k).astype(int), k - 1)
        noise += g[np.ix_(idx, idx, idx)] / 2**octave
    d *= noise / noise.max()
    return np.clip(d / d.max(), 0, 1)


SMOKE = """<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="res" value="128"/>
    <integrator type="volpath"><integer name="max_depth" value="8"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world"><lookat origin="0, 1.1, 3.6" target="0, 0.45, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/>
            <rfilter type="gaussian"/></film>
    </sensor>
    <medium type="heterogeneous" id="smoke">
        <volume name="sigma_t" type="gridvolume">
            <string name="filename" value="smoke.vol"/>
            <transform name="to_world"><translate value="-0.5, 0.05, -0.5"/></transform>
        </volume>
        <float name="scale" value="6"/>
        <float name="albedo" value="0.9"/>
        <phase type="hg"><float name="g" value="0.4"/></phase>
    </medium>
    <shape type="cube">
        <transform name="to_world"><scale value="0.5"/><translate value="0, 0.55, 0"/></transform>
        <bsdf type="null"/>
        <ref name="interior" id="smoke"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="4"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.5, 0.5"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.5"/><rotate x="1" angle="90"/><translate value="0.6, 2.2, 0.4"/></transform>
        <emitter type="area"><rgb name="radiance" value="20, 18, 15"/></emitter>
    </shape>
    <emitter type="constant"><rgb name="radiance" value="0.15, 0.18, 0.22"/></emitter>
</scene>
"""

FOG = """<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="res" value="128"/>
    <integrator type="volpath"><integer name="max_depth" value="8"/></integrator>
    <medium type="homogeneous" id="fog">
        <rgb name="sigma_t" value="0.5, 0.7, 1.0"/><float name="scale" value="0.5"/>
        <float name="albedo" value="0.8"/>
    </medium>
    <medium type="homogeneous" id="jade">
        <float name="sigma_t" value="3"/><rgb name="albedo" value="0.95, 0.97, 0.9"/>
    </medium>
    <sensor type="perspective">
        <float name="fov" value="55"/>
        <transform name="to_world"><lookat origin="0, 0, 1.9" target="0, -0.1, 0" up="0, 1, 0"/></transform>
        <ref id="fog"/>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/>
            <rfilter type="gaussian"/></film>
    </sensor>
    <bsdf type="diffuse" id="white"><rgb name="reflectance" value="0.75, 0.73, 0.7"/></bsdf>
    <shape type="cube"><transform name="to_world"><scale value="1, 1, 1.5"/><translate value="0, 0, 0.5"/></transform>
        <boolean name="flip_normals" value="true"/><ref id="white"/></shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.4"/><rotate x="1" angle="90"/><translate value="0, 0.99, -0.1"/></transform>
        <emitter type="area"><rgb name="radiance" value="9, 8, 6.5"/></emitter>
    </shape>
    <shape type="sphere"><point name="center" x="-0.5" y="-0.6" z="-0.3"/><float name="radius" value="0.4"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.35, 0.7"/></bsdf></shape>
    <shape type="sphere"><point name="center" x="0.45" y="-0.6" z="-0.2"/><float name="radius" value="0.4"/>
        <bsdf type="dielectric"><float name="int_ior" value="1.5"/></bsdf>
        <ref name="interior" id="jade"/><ref name="exterior" id="fog"/></shape>
</scene>
"""

WORKER = r"""
import json, os, sys, time
renderer, xml, spp, res, threads = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
if renderer == "mitsuba":
    import mitsuba as mi, drjit as dr
    mi.set_variant("llvm_ad_rgb")
    dr.set_thread_count(threads)
    scene = mi.load_file(xml, spp=spp, res=res)
    t = time.perf_counter(); img = mi.render(scene, seed=0); dr.eval(img); dr.sync_thread(); cold = time.perf_counter() - t
    t = time.perf_counter(); img = mi.render(scene, seed=1); dr.eval(img); dr.sync_thread(); warm = time.perf_counter() - t
else:
    import montelux as ml
    scene = ml.load_scene(xml, spp=spp, res=res)
    t = time.perf_counter(); ml.render(scene, seed=0, threads=threads); cold = time.perf_counter() - t
    t = time.perf_counter(); ml.render(scene, seed=1, threads=threads); warm = time.perf_counter() - t
print(json.dumps({"cold": cold, "warm": warm}))
"""


def scenes():
    os.makedirs(CACHE, exist_ok=True)
    vol = os.path.join(CACHE, "smoke.vol")
    if not os.path.exists(vol):
        write_vol(vol, smoke_density())
    out = {}
    for name, text in (("smoke", SMOKE), ("fog", FOG)):
        path = os.path.join(CACHE, name + ".xml")
        with open(path, "w") as f:
            f.write(text)
        out[name] = path
    return out


def run_worker(python, renderer, xml, spp, res):
    env = dict(
        os.environ, DRJIT_LIBLLVM_PATH=os.environ.get("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM-19.so")
    )
    got = subprocess.run(
        [python, "-c", WORKER, renderer, xml, str(spp), str(res), str(THREADS)], capture_output=True, text=True, env=env
    )
    if got.returncode != 0:
        raise SystemExit(f"{renderer} worker failed on {xml}:\n{got.stderr[-2000:]}")
    return json.loads(got.stdout.strip().splitlines()[-1])


def tracking_share(binary, xml, spp, res):
    """Fraction of perf samples (1 thread) in the free-flight code; None without perf."""
    if shutil.which("perf") is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "perf.data")
        exr = os.path.join(tmp, "out.exr")
        cmd = [binary, "render", xml, "-D", f"spp={spp}", "-D", f"res={res}", "--threads", "1", "-o", exr]
        rec = subprocess.run(["perf", "record", "-F", "999", "-o", data, "--"] + cmd, capture_output=True, text=True)
        if rec.returncode != 0:
            return None
        rep = subprocess.run(
            ["perf", "report", "-i", data, "--no-children", "--sort", "symbol", "--stdio"],
            capture_output=True,
            text=True,
        )
    total = tracked = 0.0
    for line in rep.stdout.splitlines():
        parts = line.split()
        if not parts or not parts[0].endswith("%"):
            continue
        share = float(parts[0][:-1])
        total += share
        if any(k in line for k in TRACKING):
            tracked += share
    return tracked / total if total > 0 else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mitsuba", required=True, help="a python interpreter with mitsuba installed")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--reps", type=int, default=3)
    a = ap.parse_args()
    spp, res, reps = (16, 48, 1) if a.quick else (64, 128, a.reps)
    paths = scenes()
    binary = os.path.join(ROOT, "target", "release", "montelux")
    rows = []
    for name, xml in paths.items():
        times = {"montelux": [], "mitsuba": []}
        colds = {"montelux": [], "mitsuba": []}
        for rep in range(reps):
            order = ["montelux", "mitsuba"] if rep % 2 == 0 else ["mitsuba", "montelux"]
            for renderer in order:
                python = sys.executable if renderer == "montelux" else a.mitsuba
                r = run_worker(python, renderer, xml, spp, res)
                times[renderer].append(r["warm"])
                colds[renderer].append(r["cold"])
        samples = res * res * spp
        row = {"scene": name, "res": res, "spp": spp, "reps": reps}
        for k in times:
            row[k + "_msps"] = samples / statistics.median(times[k]) / 1e6
            row[k + "_cold_s"] = statistics.median(colds[k])
        row["ratio"] = row["montelux_msps"] / row["mitsuba_msps"]
        row["tracking_share"] = tracking_share(binary, xml, max(4, spp // 4), res) if os.path.exists(binary) else None
        rows.append(row)
        print(json.dumps(row), flush=True)
    out = os.path.join(ROOT, "benches") if not a.quick else tempfile.mkdtemp(prefix="montelux-media-")
    with open(os.path.join(out, "results-media.json"), "w") as f:
        json.dump(
            {"rows": rows, "machine": platform.processor() or platform.machine(), "threads": THREADS}, f, indent=1
        )
    lines = [
        "# Participating media: montelux volpath vs Mitsuba 3 llvm_ad_rgb volpath",
        "",
        f"`python benches/media.py --mitsuba PY` ({THREADS} threads, warm renders, medians of {reps}; this shared 2-core machine).",
        "Scenes and method: the script's header. Tracking share: perf samples in render/free_flight.rs",
        "(distance sampling, transmittance, the majorant walk and volume lookups), 1 thread.",
        "",
        "| scene | size, spp | montelux Msamples/s | Mitsuba llvm Msamples/s | montelux / Mitsuba | cold s (ml / mi) | tracking share |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        share = "—" if r["tracking_share"] is None else f"{100 * r['tracking_share']:.0f} %"
        lines.append(
            f"| {r['scene']} | {r['res']}², {r['spp']} | {r['montelux_msps']:.3f} | {r['mitsuba_msps']:.3f} | "
            f"{r['ratio']:.2f}× | {r['montelux_cold_s']:.2f} / {r['mitsuba_cold_s']:.2f} | {share} |"
        )
    with open(os.path.join(out, "RESULTS-media.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote", os.path.join(out, "RESULTS-media.md"))


if __name__ == "__main__":
    main()
