"""The render kernels side by side (issue 17): montelux's lane kernel (`kernel="lanes"`,
what `auto` runs on the Cornell box), its scalar kernel, and Mitsuba 3's `llvm_ad_rgb`,
all in one run on this machine; prints a Markdown table.

    python benches/kernels.py --mitsuba PY          # PY: a python with mitsuba 3.9.1
    python benches/kernels.py --mitsuba PY --threads 1 --res 256 --spp 16 --reps 5
    python benches/kernels.py --mitsuba PY --scene S.xml   # another scene with `res` and
                                                           # `max_depth` parameters
    python benches/kernels.py --mitsuba PY --integrator direct   # direct lighting (mis,
                                          # one emitter and one bsdf sample) instead of path

Each repetition is one process per renderer, the renderers alternated (the machine's
speed drifts); a process loads the scene, renders once untimed (Mitsuba JIT-compiles or
loads its kernel, montelux builds its BVH) and then `--renders` times, timed one by one;
a repetition's figure is its fastest render. Reported: the median over repetitions of
Msamples/s (wall) and the ratios to Mitsuba's, pair by pair. montelux runs from this
interpreter (the project's build, `maturin develop --release`); Mitsuba's LLVM variant
needs libLLVM (DRJIT_LIBLLVM_PATH, see benches/render.sh).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
CORNELL = os.path.join(HERE, "..", "crates", "montelux", "scenes", "cornell-box.xml")

MONTELUX = """
import json, sys, time
import montelux as ml
kernel, threads, res, spp, renders = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
scene = ml.load_scene(sys.argv[6], res=res, max_depth="8")
integrator = None if sys.argv[7] == "path" else sys.argv[7]
ran = ml.render(scene, spp=spp, seed=0, threads=threads, kernel=kernel, integrator=integrator).kernel
times = []
for r in range(renders):
    t0 = time.perf_counter()
    ml.render(scene, spp=spp, seed=r + 1, threads=threads, kernel=kernel, integrator=integrator)
    times.append(time.perf_counter() - t0)
print(json.dumps({"times": times, "ran": ran}))
"""

MITSUBA = """
import json, sys, time
import drjit as dr, mitsuba as mi
mi.set_variant("llvm_ad_rgb")
threads, res, spp, renders = int(sys.argv[1]), sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
dr.set_thread_count(threads)
scene = mi.load_file(sys.argv[5], res=res, max_depth="8")
integrator = scene.integrator() if sys.argv[6] == "path" else mi.load_dict({"type": sys.argv[6]})
dr.eval(mi.render(scene, spp=spp, seed=0, integrator=integrator))
times = []
for r in range(renders):
    t0 = time.perf_counter()
    img = mi.render(scene, spp=spp, seed=r + 1, integrator=integrator)
    dr.eval(img)
    dr.sync_thread()
    times.append(time.perf_counter() - t0)
print(json.dumps({"times": times, "ran": mi.__version__}))
"""


def run(cmd: list[str]) -> dict:
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mitsuba", help="a python with mitsuba 3 (left out: montelux only)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--res", type=int, default=256)
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--renders", type=int, default=3)
    ap.add_argument("--scene", default=CORNELL, help="a scene file with `res` and `max_depth` defaults")
    ap.add_argument(
        "--integrator",
        default="path",
        choices=["path", "direct"],
        help="the scene's path integrator, or direct (mis, one sample of each kind)",
    )
    a = ap.parse_args()
    samples = a.res * a.res * a.spp
    common = [str(a.threads), str(a.res), str(a.spp), str(a.renders)]
    renderers = {
        "montelux lanes": lambda: run([sys.executable, "-c", MONTELUX, "lanes", *common, a.scene, a.integrator]),
        "montelux scalar": lambda: run([sys.executable, "-c", MONTELUX, "scalar", *common, a.scene, a.integrator]),
    }
    if a.mitsuba:
        renderers["Mitsuba llvm_ad_rgb"] = lambda: run([a.mitsuba, "-c", MITSUBA, *common, a.scene, a.integrator])
    rates: dict[str, list[float]] = {k: [] for k in renderers}
    for rep in range(a.reps):
        for name, go in renderers.items():
            rate = samples / min(go()["times"]) / 1e6
            rates[name].append(rate)
            print(f"rep {rep}: {name} {rate:.3f} Msamples/s", file=sys.stderr, flush=True)
    print(
        f"{'Cornell box' if a.scene == CORNELL else os.path.relpath(a.scene)} {a.res}², "
        f"{'path max_depth 8' if a.integrator == 'path' else 'direct (mis, 1 + 1 samples)'}, {a.spp} spp, "
        f"{a.threads} threads, {a.reps} alternated repetitions\n"
    )
    peer = "Mitsuba llvm_ad_rgb" if a.mitsuba else "montelux scalar"
    print(f"| renderer | Msamples/s (median; min–max) | ÷ {peer} (median of pairs) |")
    print("|---|---:|---:|")
    for name, r in rates.items():
        ratio = statistics.median(x / y for x, y in zip(r, rates[peer]))
        print(f"| {name} | {statistics.median(r):.3f} ({min(r):.3f}–{max(r):.3f}) | {ratio:.2f} |")


if __name__ == "__main__":
    main()
