"""Samples/s on the mitsuba-tests scenes (issue 17's geometric-mean target): montelux with
`kernel` auto (what a user gets: lanes where the render is in their class and pays) and
scalar, against Mitsuba 3's `llvm_ad_rgb`, each scene as its file sets it (integrator,
depth, sensor, film), about 250,000 camera samples a scene (render.py's sizing).

    python benches/tests_rates.py --mitsuba PY [--reps 2] [--threads 2]

One process per renderer and repetition renders every scene (renderers alternated between
repetitions): per scene one untimed render at spp/8 (BVH, JIT), then one timed render.
Reported: per scene the median Msamples/s, the kernel auto chose, the ratios to Mitsuba;
the geometric means of the ratios over the scenes.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import render as rb  # noqa: E402  (benches/render.py: mitsuba_test_scenes, test_spp, CONFIG)

WORKER_ML = """
import json, sys, time
import montelux as ml
kernel, threads, jobs = sys.argv[1], int(sys.argv[2]), json.load(open(sys.argv[3]))
out = []
for name, xml, spp in jobs:
    scene = ml.load_scene(xml)
    ml.render(scene, spp=max(1, spp // 8), seed=1, threads=threads, kernel=kernel)
    t0 = time.perf_counter()
    r = ml.render(scene, spp=spp, seed=2, threads=threads, kernel=kernel)
    out.append({"name": name, "t": time.perf_counter() - t0, "samples": r.width * r.height * spp, "ran": r.kernel})
print(json.dumps(out))
"""

WORKER_MI = """
import json, sys, time
import drjit as dr, mitsuba as mi
mi.set_variant("llvm_ad_rgb")
_, threads, jobs = sys.argv[1], int(sys.argv[2]), json.load(open(sys.argv[3]))
dr.set_thread_count(threads)
out = []
for name, xml, spp in jobs:
    scene = mi.load_file(xml)
    dr.eval(mi.render(scene, spp=max(1, spp // 8), seed=1))
    t0 = time.perf_counter()
    img = mi.render(scene, spp=spp, seed=2)
    dr.eval(img)
    dr.sync_thread()
    w, h = scene.sensors()[0].film().crop_size()
    out.append({"name": name, "t": time.perf_counter() - t0, "samples": int(w) * int(h) * spp, "ran": "llvm_ad_rgb"})
print(json.dumps(out))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mitsuba", required=True, help="a python with mitsuba 3")
    ap.add_argument("--reps", type=int, default=2)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    tests, skipped = rb.mitsuba_test_scenes()
    cfg = rb.CONFIG["full"]
    jobs = [(name, xml, rb.test_spp(cfg, px)) for name, xml, _ref, _var, px in tests]
    work = tempfile.mkdtemp(prefix="montelux-tests-rates-")
    job_file = os.path.join(work, "jobs.json")
    with open(job_file, "w") as f:
        json.dump(jobs, f)
    renderers = {
        "montelux auto": (sys.executable, WORKER_ML, "auto"),
        "montelux scalar": (sys.executable, WORKER_ML, "scalar"),
        "Mitsuba llvm_ad_rgb": (a.mitsuba, WORKER_MI, "-"),
    }
    rates: dict[str, dict[str, list[float]]] = {k: {} for k in renderers}
    ran: dict[str, str] = {}
    for rep in range(a.reps):
        order = list(renderers.items()) if rep % 2 == 0 else list(renderers.items())[::-1]
        for key, (py, code, kernel) in order:
            cmd = [py, "-c", code, kernel, str(a.threads), job_file]
            res = json.loads(
                subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1]
            )
            for r in res:
                rates[key].setdefault(r["name"], []).append(r["samples"] / r["t"] / 1e6)
                if key == "montelux auto":
                    ran[r["name"]] = r["ran"]
            print(f"rep {rep}: {key} done", file=sys.stderr, flush=True)
    peer = "Mitsuba llvm_ad_rgb"
    print(
        f"mitsuba-tests scenes ({len(jobs)} that montelux renders), {a.threads} threads, {a.reps} repetitions; Msamples/s medians\n"
    )
    print(
        "| scene | spp | auto ran | montelux auto | montelux scalar | Mitsuba llvm_ad_rgb | auto ÷ llvm | scalar ÷ llvm |"
    )
    print("|---|---:|---|---:|---:|---:|---:|---:|")
    logs = {"auto": [], "scalar": []}
    for name, _xml, spp in jobs:
        m = {k: statistics.median(rates[k][name]) for k in renderers}
        ra, rs = m["montelux auto"] / m[peer], m["montelux scalar"] / m[peer]
        logs["auto"].append(math.log(ra))
        logs["scalar"].append(math.log(rs))
        print(
            f"| {name} | {spp} | {ran[name]} | {m['montelux auto']:.3f} | {m['montelux scalar']:.3f} | {m[peer]:.3f} | {ra:.2f} | {rs:.2f} |"
        )
    g = {k: math.exp(sum(v) / len(v)) for k, v in logs.items()}
    print(f"\nGeometric means ÷ {peer}: montelux auto {g['auto']:.2f}×, scalar {g['scalar']:.2f}×")
    if skipped:
        print(f"\nNot rendered by montelux ({len(skipped)}): " + ", ".join(s for s, _ in skipped))


if __name__ == "__main__":
    main()
