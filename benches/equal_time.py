"""Equal-time error on the Cornell box (issue 17's RMSE target): montelux's kernels and
Mitsuba 3's `llvm_ad_rgb`, each with the independent sampler and its low-discrepancy one
(montelux: Owen-scrambled Sobol; Mitsuba: ldsampler), on the shared Cornell box
(../shared/scenes/cornell-box, 256², path max_depth 8, or `--integrator direct`), against
its Mitsuba reference (8192 spp, whose own noise is subtracted).

    python benches/equal_time.py --mitsuba PY [--spp 64] [--reps 3] [--threads 2]

Each renderer renders in its own process: the scene loaded, one untimed render (BVH, JIT),
then one timed render at `--spp`, repeated `--reps` times, renderers alternated. The error
of a render: the per-pixel RMSE over pixels and CIE XYZ channels (render.py's
`Reference.rmse`); the equal-time figure: RMSE·√t (MSE ∝ 1/t, so RMSE at time T is
RMSE·√(t/T)), its median over repetitions; lower is better. Reported against Mitsuba's
best variant and sampler, as the issue asks (target ≤ 0.8×).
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
import render as rb  # noqa: E402  (benches/render.py: Reference, read_rgb, SHARED)

WORKER_ML = """
import json, sys, time
import numpy as np, montelux as ml
xml, spp, threads, kernel, sampler, integrator, out = sys.argv[1:8]
spp, threads = int(spp), int(threads)
scene = ml.load_scene(xml, res="256")
kw = dict(threads=threads, kernel=kernel, sampler=sampler, integrator=None if integrator == "path" else integrator)
ran = ml.render(scene, spp=4, seed=0, **kw).kernel
t0 = time.perf_counter()
r = ml.render(scene, spp=spp, seed=1, **kw)
t = time.perf_counter() - t0
np.save(out, np.asarray(r.image, np.float64)[..., :3])
print(json.dumps({"t": t, "ran": ran}))
"""

WORKER_MI = """
import json, sys, time
import numpy as np, drjit as dr, mitsuba as mi
mi.set_variant("llvm_ad_rgb")
xml, spp, threads, kernel, sampler, integrator, out = sys.argv[1:8]
spp, threads = int(spp), int(threads)
dr.set_thread_count(threads)
scene = mi.load_file(xml, res="256")
integ = scene.integrator() if integrator == "path" else mi.load_dict({"type": integrator})
dr.eval(mi.render(scene, spp=4, seed=0, integrator=integ))
t0 = time.perf_counter()
img = mi.render(scene, spp=spp, seed=1, integrator=integ)
dr.eval(img)
dr.sync_thread()
t = time.perf_counter() - t0
np.save(out, np.asarray(img, np.float64)[..., :3])
print(json.dumps({"t": t, "ran": mi.__version__}))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mitsuba", required=True, help="a python with mitsuba 3")
    ap.add_argument("--spp", type=int, default=64, help="a power of 4, so that ldsampler renders it exactly")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--integrator", default="path", choices=["path", "direct"])
    a = ap.parse_args()
    box = os.path.join(rb.SHARED, "cornell-box")
    ref_name = "ref_path_d8" if a.integrator == "path" else "ref_direct"
    refs = {r["file"]: r for r in json.load(open(os.path.join(box, "refs.json")))}
    ref = rb.Reference.from_exr(
        os.path.join(box, ref_name + ".exr"),
        os.path.join(box, ref_name + "_var.exr"),
        refs[ref_name + ".exr"]["spp"],
        ref_name,
    )
    work = tempfile.mkdtemp(prefix="montelux-equal-time-")
    xml = {"independent": os.path.join(box, "scene.xml")}
    text = open(xml["independent"]).read()
    assert '<sampler type="independent">' in text and "filename" not in text  # (a copy elsewhere loads)
    ld_path = os.path.join(work, "scene-ldsampler.xml")
    with open(ld_path, "w") as f:
        f.write(text.replace('<sampler type="independent">', '<sampler type="ldsampler">'))
    renderers = {
        "montelux lanes, independent": (sys.executable, WORKER_ML, xml["independent"], "lanes", "independent"),
        "montelux lanes, Sobol": (sys.executable, WORKER_ML, xml["independent"], "lanes", "sobol"),
        "montelux scalar, Sobol": (sys.executable, WORKER_ML, xml["independent"], "scalar", "sobol"),
        "Mitsuba llvm_ad_rgb, independent": (a.mitsuba, WORKER_MI, xml["independent"], "-", "-"),
        "Mitsuba llvm_ad_rgb, ldsampler": (a.mitsuba, WORKER_MI, ld_path, "-", "-"),
    }
    results: dict[str, list[tuple[float, float]]] = {k: [] for k in renderers}
    for rep in range(a.reps):
        for name, (py, code, scene, kernel, sampler) in renderers.items():
            out = os.path.join(work, "img.npy")
            cmd = [py, "-c", code, scene, str(a.spp), str(a.threads), kernel, sampler, a.integrator, out]
            res = json.loads(
                subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1]
            )
            import numpy as np

            e, _ = ref.rmse(np.load(out))
            results[name].append((res["t"], e))
            print(
                f"rep {rep}: {name}: {res['t']:.3f} s, RMSE {e:.5f}, RMSE·√t {e * math.sqrt(res['t']):.5f}",
                file=sys.stderr,
                flush=True,
            )
    score = {k: statistics.median(e * math.sqrt(t) for t, e in v) for k, v in results.items()}
    best = min((k for k in score if k.startswith("Mitsuba")), key=score.get)
    what = "path max_depth 8" if a.integrator == "path" else "direct (mis, 1 + 1 samples)"
    print(
        f"Cornell box 256², {what}, {a.spp} spp, {a.threads} threads, {a.reps} alternated repetitions; reference {ref_name}\n"
    )
    print(f"| renderer | time s (median) | RMSE (median) | RMSE·√t (median) | ÷ {best} |")
    print("|---|---:|---:|---:|---:|")
    for k, v in results.items():
        t = statistics.median(x for x, _ in v)
        e = statistics.median(y for _, y in v)
        print(f"| {k} | {t:.3f} | {e:.5f} | {score[k]:.5f} | {score[k] / score[best]:.2f} |")


if __name__ == "__main__":
    main()
