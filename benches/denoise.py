"""Denoising benchmark: noisy vs denoised error, the denoiser's time, and how well the trust
map finds the pixels where the denoised image is wrong; writes benches/RESULTS-denoise.md.

    python benches/denoise.py                 # the full run (~10 minutes on 2 cores)
    python benches/denoise.py --quick         # smoke run: two scenes, 4 and 16 spp
    python benches/denoise.py --mitsuba PY    # add the equal-time curve against Mitsuba 3's
                                              # llvm_ad_rgb (PY: a python with mitsuba)
    python benches/denoise.py --mitsuba PY --curve-only   # the curve again, the table kept

What is measured, per scene and spp (4, 16, 64, 256), montelux's render with ``denoise=True``
(a `sampled` film, albedo and normal films after it, 2 threads):
- RMSE against the reference over all pixels and the three CIE XYZ channels, the
  reference's own noise subtracted (Cornell box: Mitsuba's 8192-spp reference and its
  variance; the mitsuba-tests scenes: a 4096-spp montelux render, cached in benches/.cache,
  its standard errors as its noise; montelux agrees with Mitsuba on them by the z-tests),
  of the noisy image, of the denoised one, and their ratio; the same away from directly
  visible emitters (reference Y ≤ 1 and 3 px from a brighter pixel).
- The seconds the denoiser takes (prefilters included) and the render's.
- Trust map: the pixels whose denoised luminance is off the reference by more than 3× their
  standard error ("bad"), the fraction of them flagged untrusted (recall, target ≥ 90 %),
  and the fraction of all pixels flagged.
- With --mitsuba: the Cornell box at spp 1, 2, 4, … (Mitsuba llvm_ad_rgb, its default
  independent sampler, undenoised; montelux render + denoise), wall time against RMSE.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.environ.get("MONTELUX_SHARED_SCENES", os.path.join(ROOT, "..", "shared", "scenes"))
CACHE = os.path.join(ROOT, "benches", ".cache", "denoise")
RGB2XYZ = np.array([[0.412453, 0.357580, 0.180423], [0.212671, 0.715160, 0.072169], [0.019334, 0.119193, 0.950227]])
LUM = RGB2XYZ[1]
THREADS = 2


def xyz(img):
    return np.asarray(img, np.float64) @ RGB2XYZ.T


def away_mask(ref_xyz):
    bright = np.pad(ref_xyz[..., 1] > 1.0, 3)
    h, w = ref_xyz.shape[:2]
    near = np.zeros_like(bright)
    for dy in range(-3, 4):
        for dx in range(-3, 4):
            near[3 : 3 + h, 3 : 3 + w] |= bright[3 + dy : 3 + dy + h, 3 + dx : 3 + dx + w]
    return ~near[3 : 3 + h, 3 : 3 + w]


class Reference:
    def __init__(self, rgb, noise_xyz):
        """rgb: (H, W, 3); noise_xyz: (H, W, 3) the variance of the reference's mean, in XYZ."""
        self.rgb = np.asarray(rgb, np.float64)
        self.xyz = xyz(self.rgb)
        self.noise_xyz = np.clip(np.asarray(noise_xyz, np.float64), 0, None)
        self.keep = away_mask(self.xyz)

    def rmse(self, img, mask=None):
        d2 = (xyz(img) - self.xyz) ** 2 - self.noise_xyz
        if mask is not None:
            d2 = d2[mask]
        return math.sqrt(max(float(d2.mean()), 0.0)) if d2.size else float("nan")


def cornell_reference():
    """Mitsuba's 8192-spp reference; its _var image holds per-sample XYZ variances."""
    import montelux as ml

    d = os.path.join(SHARED, "cornell-box")
    ref, _ = ml.read_image(os.path.join(d, "ref_path_d8.exr"), channels=["R", "G", "B"])
    var, _ = ml.read_image(os.path.join(d, "ref_path_d8_var.exr"), channels=["R", "G", "B"])
    return ml.load_scene(os.path.join(d, "scene.xml")), Reference(ref, np.asarray(var, np.float64) / 8192)


def test_scenes(limit=None):
    """(label, scene) of the mitsuba-tests path-traced scenes montelux renders."""
    import glob

    import montelux as ml

    out = []
    root = os.path.join(SHARED, "mitsuba-tests", "tests", "scenes")
    for f in sorted(glob.glob(os.path.join(root, "*", "*_path.xml"))):
        try:
            s = ml.load_scene(f)
            ml.render(s, spp=1, threads=1)
        except Exception:  # noqa: BLE001 - scenes montelux refuses are left out
            continue
        out.append((f"{os.path.basename(os.path.dirname(f))}/{os.path.basename(f)[:-4]}", s))
    return out[:limit] if limit else out


def own_reference(label, scene, spp):
    import montelux as ml

    os.makedirs(CACHE, exist_ok=True)
    path = os.path.join(CACHE, label.replace("/", "__") + f"-{spp}.npz")
    if os.path.exists(path):
        z = np.load(path)
        return Reference(z["rgb"], z["var"])
    r = ml.render(scene, spp=spp, seed=987654321, threads=THREADS, reconstruction="sampled")
    # R, G, B of a path are nearly fully correlated: the XYZ errors as their weighted sums
    var = (np.nan_to_num(np.asarray(r.stderr, np.float64)) @ RGB2XYZ.T) ** 2
    np.savez_compressed(path, rgb=r.image, var=var)
    return Reference(r.image, var)


def luminance_stderr(stderr):
    return np.nan_to_num(np.asarray(stderr, np.float64)) @ LUM


def measure(label, scene, ref, spp, seed=1):
    import montelux as ml

    r = ml.render(scene, spp=spp, seed=seed, threads=THREADS, denoise=True)
    d = r.denoised
    splat = ml.render(scene, spp=spp, seed=seed, threads=THREADS)
    noisy = np.asarray(r.image)
    # trust: "bad" pixels, denoised luminance off by > 3 standard errors (the map's own s)
    s = np.maximum(
        luminance_stderr(r.stderr), 1e-3 * np.maximum(np.abs(noisy @ LUM), 0.01 * float(np.abs(noisy @ LUM).mean()))
    )
    err = np.abs(np.asarray(d.image, np.float64) @ LUM - ref.xyz[..., 1])
    bad = err > 3 * s
    recall = float(d.untrusted[bad].mean()) if bad.any() else float("nan")
    row = dict(
        scene=label,
        spp=spp,
        pixels=int(noisy.shape[0] * noisy.shape[1]),
        render_s=r.time,
        denoise_s=d.seconds,
        rmse_splat=ref.rmse(splat.image),
        rmse_noisy=ref.rmse(noisy),
        rmse_denoised=ref.rmse(d.image),
        rmse_noisy_away=ref.rmse(noisy, ref.keep),
        rmse_denoised_away=ref.rmse(d.image, ref.keep),
        bad_fraction=float(bad.mean()),
        recall=recall,
        flagged=d.untrusted_fraction,
        precision=float(bad[d.untrusted].mean()) if d.untrusted.any() else float("nan"),
    )
    row["ratio"] = row["rmse_denoised"] / row["rmse_noisy"] if row["rmse_noisy"] > 0 else float("nan")
    row["ratio_away"] = (
        row["rmse_denoised_away"] / row["rmse_noisy_away"] if row["rmse_noisy_away"] > 0 else float("nan")
    )
    return row


MITSUBA_WORKER = r"""
import json, sys, time
import mitsuba as mi, drjit as dr, numpy as np
mi.set_variant("llvm_ad_rgb")
dr.set_thread_count(int(sys.argv[2]))
scene = mi.load_file(sys.argv[1])
mi.render(scene, spp=1, seed=99)  # warm: the kernel compiled
out = []
for spp in [int(s) for s in sys.argv[3].split(",")]:
    t = time.perf_counter(); img = mi.render(scene, spp=spp, seed=spp); dr.eval(img); img = np.array(img)
    out.append(dict(spp=spp, seconds=time.perf_counter() - t, image=img[..., :3].tolist()))
print(json.dumps(out))
"""


def mitsuba_curve(python, xml, spps, ref):
    env = dict(os.environ)
    for cand in [
        "/usr/lib/x86_64-linux-gnu/libLLVM-19.so.1",
        "/usr/lib/llvm-19/lib/libLLVM-19.so",
        "/usr/lib/x86_64-linux-gnu/libLLVM-19.so",
    ]:
        if os.path.exists(cand):
            env.setdefault("DRJIT_LIBLLVM_PATH", cand)
    got = subprocess.run(
        [python, "-c", MITSUBA_WORKER, xml, str(THREADS), ",".join(map(str, spps))],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    rows = json.loads(got.stdout.strip().splitlines()[-1])
    return [
        dict(
            spp=r["spp"],
            seconds=r["seconds"],
            rmse=ref.rmse(np.array(r["image"])),
            rmse_away=ref.rmse(np.array(r["image"]), ref.keep),
        )
        for r in rows
    ]


def montelux_curve(scene, spps, ref):
    """montelux render + features + denoise at each spp (timed whole), and the plain render
    (the default splatting film, no features) beside it."""
    import montelux as ml

    rows = []
    for spp in spps:
        t = time.perf_counter()
        r = ml.render(scene, spp=spp, seed=spp, threads=THREADS, denoise=True)
        d = r.denoised
        seconds = time.perf_counter() - t
        plain = ml.render(scene, spp=spp, seed=spp, threads=THREADS)
        rows.append(
            dict(
                spp=spp,
                seconds=seconds,
                rmse=ref.rmse(d.image),
                rmse_away=ref.rmse(d.image, ref.keep),
                rmse_noisy=ref.rmse(r.image),
                plain_seconds=plain.time,
                rmse_plain=ref.rmse(plain.image),
                rmse_plain_away=ref.rmse(plain.image, ref.keep),
            )
        )
    return rows


def at_time(points, seconds, key="rmse"):
    """`key` of a (seconds, rmse) curve at `seconds`, log-log interpolated (None outside it)."""
    pts = sorted((p["seconds"], p[key]) for p in points if p[key] > 0)
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if t0 <= seconds <= t1:
            f = (math.log(seconds) - math.log(t0)) / (math.log(t1) - math.log(t0))
            return math.exp(math.log(e0) + f * (math.log(e1) - math.log(e0)))
    return None


def fmt(v, digits=3):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    return f"{v:.{digits}g}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--mitsuba", metavar="PYTHON", help="a python with mitsuba (the equal-time curve)")
    ap.add_argument("--out", default=os.path.join(ROOT, "benches"))
    ap.add_argument("--curve-only", action="store_true", help="keep the table rows of the last run, redo the curve")
    a = ap.parse_args()
    import pyoidn.version

    import montelux as ml

    spps = [4, 16] if a.quick else [4, 16, 64, 256]
    scene, cref = cornell_reference()
    scenes = [("cornell-box", scene, cref)]
    for label, s in test_scenes(limit=1 if a.quick else None):
        scenes.append((label, s, own_reference(label, s, 1024 if a.quick else 4096)))
    rows = []
    if a.curve_only:
        with open(os.path.join(a.out, "results-denoise.json")) as f:
            rows = json.load(f)["rows"]
        scenes = []
    for label, s, ref in scenes:
        for spp in spps:
            row = measure(label, s, ref, spp)
            rows.append(row)
            print(json.dumps(row), flush=True)
    curve = None
    if a.mitsuba:
        cspps = [1, 2, 4, 8, 16, 32, 64, 128, 256, 1024]
        xml = os.path.join(SHARED, "cornell-box", "scene.xml")
        curve = dict(mitsuba=mitsuba_curve(a.mitsuba, xml, cspps, cref), montelux=montelux_curve(scene, cspps, cref))
        print(json.dumps(curve), flush=True)
    write_results(a.out, rows, curve, pyoidn.version.oidn_version, ml.__version__)


def write_results(out, rows, curve, oidn_version, version):
    lines = [
        "# Denoising: noisy vs denoised, and the trust map",
        "",
        f"`python benches/denoise.py` ({time.strftime('%Y-%m-%d')}, montelux {version}, Open Image Denoise {oidn_version} "
        f"through pyoidn, {THREADS} threads, this 2-core machine). Renders with `denoise=True`: a `sampled` film, "
        "albedo and normal films at the image's spp (at most 64) after it, the guides prefiltered. RMSE: all pixels, "
        "CIE XYZ, the reference's noise subtracted; *away*: away from directly visible emitters. "
        "*bad*: pixels whose denoised luminance is off the reference by > 3 standard errors; "
        "*recall*: the fraction of them the trust map flags (target ≥ 90 %); *flagged*: of all pixels. "
        "*splat*: the same spp with the default splatting film, undenoised (what a render without `denoise` gives).",
        "",
        "| scene | spp | RMSE splat | RMSE noisy | RMSE denoised | ratio | ratio away | render s | denoise s | bad | recall | flagged |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['scene']} | {r['spp']} | {fmt(r['rmse_splat'])} | {fmt(r['rmse_noisy'])} | {fmt(r['rmse_denoised'])} | "
            f"{fmt(r['ratio'], 2)} | {fmt(r['ratio_away'], 2)} | {fmt(r['render_s'])} | {fmt(r['denoise_s'])} | "
            f"{100 * r['bad_fraction']:.2f}% | {fmt(100 * r['recall'], 3)}% | {100 * r['flagged']:.1f}% |"
        )
    # summaries
    by_spp = {}
    for r in rows:
        by_spp.setdefault(r["spp"], []).append(r)
    lines += [
        "",
        "Geometric mean of the ratio denoised / noisy RMSE over the scenes, and the recall pooled over them:",
        "",
    ]
    lines += ["| spp | ratio (all pixels) | ratio (away) | recall (pooled) |", "|---|---|---|---|"]
    for spp, rs in sorted(by_spp.items()):
        ratios = [r["ratio"] for r in rs if r["ratio"] > 0 and not math.isnan(r["ratio"])]
        aways = [r["ratio_away"] for r in rs if r["ratio_away"] > 0 and not math.isnan(r["ratio_away"])]
        nbad = sum(r["bad_fraction"] * r["pixels"] for r in rs)
        nflag = sum(r["bad_fraction"] * r["pixels"] * (0 if math.isnan(r["recall"]) else r["recall"]) for r in rs)
        g = lambda v: math.exp(sum(map(math.log, v)) / len(v)) if v else float("nan")  # noqa: E731
        lines.append(
            f"| {spp} | {fmt(g(ratios), 2)} | {fmt(g(aways), 2)} | {fmt(100 * nflag / nbad if nbad else float('nan'), 3)}% |"
        )
    if curve:
        lines += [
            "",
            "Equal time on the Cornell box 256², against Mitsuba 3 llvm_ad_rgb undenoised (its kernel compiled before "
            "the timed renders; its default film). montelux: render + feature films + denoise, timed whole. RMSE over "
            "all pixels, and *away* from the directly visible light (whose antialiased edge dominates the all-pixel "
            "RMSE of every render here):",
            "",
            "| spp | Mitsuba s | Mitsuba RMSE | Mitsuba away | montelux+denoise s | RMSE | away | montelux plain s | RMSE | away |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for m, o in zip(curve["mitsuba"], curve["montelux"]):
            lines.append(
                f"| {m['spp']} | {fmt(m['seconds'])} | {fmt(m['rmse'])} | {fmt(m['rmse_away'])} | {fmt(o['seconds'])} | "
                f"{fmt(o['rmse'])} | {fmt(o['rmse_away'])} | {fmt(o['plain_seconds'])} | {fmt(o['rmse_plain'])} | "
                f"{fmt(o['rmse_plain_away'])} |"
            )
        lines += [
            "",
            "At equal time (Mitsuba's RMSE interpolated, log-log, at montelux + denoise's wall time; "
            "ratio < 1: montelux + denoise is closer to the reference):",
            "",
            "| montelux spp | seconds | ratio, all pixels | ratio, away |",
            "|---|---|---|---|",
        ]
        for o in curve["montelux"]:
            m, ma = at_time(curve["mitsuba"], o["seconds"]), at_time(curve["mitsuba"], o["seconds"], "rmse_away")
            lines.append(
                f"| {o['spp']} | {fmt(o['seconds'])} | {fmt(o['rmse'] / m if m else None, 2)} | "
                f"{fmt(o['rmse_away'] / ma if ma else None, 2)} |"
            )
    with open(os.path.join(out, "RESULTS-denoise.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(out, "results-denoise.json"), "w") as f:
        json.dump(dict(rows=rows, curve=curve), f, indent=1)


if __name__ == "__main__":
    sys.exit(main())
