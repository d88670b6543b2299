"""Side-by-side integration benchmark: montelux vs scipy (qmc_quad, scipy.stats.qmc) vs vegas.

Run by benches/run.sh (which makes benches/.venv and installs montelux into it); writes
benches/RESULTS.md (keeping the other benchmarks' sections at its end, results_index.py) and
benches/error_vs_time.png. Everything runs on one thread.

    python benches/integration.py            # the full run (~5-7 minutes on 2 cores)
    python benches/integration.py --quick    # a smoke run with tiny budgets (not for quoting)

Conventions
- N is the TOTAL number of integrand evaluations everywhere: ml.integrate(n=N) spreads N
  over its 8 Sobol/Halton replicates, so qmc_quad gets n_points=N/8, n_estimates=8; vegas
  gets neval=N per iteration (10 adapting iterations + 10 kept), and its N is the count of
  evaluations it reports (sum_neval of both phases).
- Times are wall-clock (time.perf_counter) around the whole call, point generation and
  scrambling included; medians over repetitions because the machine is shared and noisy.
- Errors are true errors |estimate - truth|, medians over seeds.
"""

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import time

import results_index  # benches/ (this script's folder)

for _v in (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "NUMEXPR_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "RAYON_NUM_THREADS",
):
    os.environ[_v] = "1"

import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.integrate  # noqa: E402
import scipy.stats.qmc as qmc  # noqa: E402
import vegas  # noqa: E402

import montelux as ml  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

# ---------------------------------------------------------------------------------------
# Integrands: vectorised over rows, x of shape (n, d).

EPS = 1e-3
PEAK_TRUTH = (np.arctan(0.7 / np.sqrt(EPS)) + np.arctan(0.3 / np.sqrt(EPS))) / np.sqrt(EPS)


def smooth6(x):
    return np.prod(1.0 + 0.5 * np.cos(2.0 * np.pi * x), axis=1)


def disk2(x):
    return (x[:, 0] ** 2 + x[:, 1] ** 2 < 1.0).astype(np.float64)


def peak1(x):
    return 1.0 / ((x[:, 0] - 0.3) ** 2 + EPS)


INTEGRANDS = [
    # key, label, f, dim, truth
    ("smooth6", "smooth 6D ∏(1+½cos 2πxᵢ)", smooth6, 6, 1.0),
    ("disk2", "disk 2D 1[x²+y²<1]", disk2, 2, np.pi / 4),
    ("peak1", "peaked 1D 1/((x−0.3)²+10⁻³)", peak1, 1, PEAK_TRUTH),
]

# ---------------------------------------------------------------------------------------
# Contestants: run(f, d, N, seed) -> (estimate, reported stderr, evaluations, wall seconds).


def ml_contestant(method):
    def run(f, d, n, seed):
        t0 = time.perf_counter()
        r = ml.integrate(f, [(0.0, 1.0)] * d, n=n, method=method, seed=seed)
        t = time.perf_counter() - t0
        return float(r.mean), float(r.stderr), int(r.n), t

    return run


def qmc_quad_run(f, d, n, seed):
    per = max(n // 8, 1)
    t0 = time.perf_counter()
    # scipy passes x of shape (d, n_points) (and (d,) once, to probe); ours wants (n, d).
    r = scipy.integrate.qmc_quad(
        lambda x: f(np.atleast_2d(x.T)),
        np.zeros(d),
        np.ones(d),
        n_points=per,
        n_estimates=8,
        qrng=qmc.Sobol(d, scramble=True, rng=seed),
    )
    t = time.perf_counter() - t0
    return float(r.integral), float(r.standard_error), per * 8, t


_VEGAS_FNS = {}


def vegas_run(f, d, n, seed):
    vf = _VEGAS_FNS.get(f)
    if vf is None:
        vf = _VEGAS_FNS[f] = vegas.batchintegrand(lambda x: f(np.asarray(x)))
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    integ = vegas.Integrator([[0.0, 1.0]] * d, ran_array_generator=lambda size: rng.random(size))
    warm = integ(vf, nitn=10, neval=n)  # adapt the grid (discarded)
    r = integ(vf, nitn=10, neval=n)  # keep these
    t = time.perf_counter() - t0
    return float(r.mean), float(r.sdev), int(warm.sum_neval + r.sum_neval), t


def _has_method(m):
    try:
        ml.points(8, 1, method=m)
        return True
    except ValueError:
        return False


# Sobol under a linear matrix scramble + digital shift (the scramble family scipy uses, in
# 53 bits); benchmarked when the installed montelux has it.
HAS_LMS = _has_method("sobol-lms")

CONTESTANTS = (
    [
        # key, label, run, first N, is montelux
        ("ml-independent", "montelux independent", ml_contestant("independent"), 1 << 10, True),
        ("ml-sobol", "montelux sobol", ml_contestant("sobol"), 1 << 10, True),
    ]
    + ([("ml-sobol-lms", "montelux sobol-lms", ml_contestant("sobol-lms"), 1 << 10, True)] if HAS_LMS else [])
    + [
        ("ml-halton", "montelux halton", ml_contestant("halton"), 1 << 10, True),
        ("qmc_quad", "scipy qmc_quad (Sobol)", qmc_quad_run, 1 << 10, False),
        ("vegas", "vegas (10+10 itn)", vegas_run, 1 << 7, False),
    ]
)

# ---------------------------------------------------------------------------------------
# Helpers.


def timed(fn, reps):
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts)), float(np.min(ts))


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "—"
    if x == 0:
        return "0"
    ax = abs(x)
    if ax >= 1e4 or ax < 1e-2:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def fmt_n(n):
    n = int(n)
    if n > 0 and n & (n - 1) == 0:
        return f"2^{n.bit_length() - 1}"
    return f"{n:,}"


def table(header, rows):
    cell = lambda c: str(c).replace("|", "\\|")  # a literal | (as in |err|) would split the cell
    out = ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(cell(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def log(*a):
    print(*a, flush=True)


def sh(cmd):
    try:
        return subprocess.run(cmd, shell=True, capture_output=True, text=True, timeout=20).stdout.strip()
    except Exception:  # pragma: no cover - informational only
        return ""


def cpu_counters():
    """(busy jiffies of the whole machine, steal jiffies, this process's jiffies, wall time)."""
    try:
        with open("/proc/stat") as fh:
            v = [int(x) for x in fh.readline().split()[1:]]
        with open("/proc/self/stat") as fh:
            own = fh.read().rsplit(")", 1)[1].split()
        busy = v[0] + v[1] + v[2] + v[5] + v[6] + (v[7] if len(v) > 7 else 0)
        return busy, (v[7] if len(v) > 7 else 0), int(own[11]) + int(own[12]), time.time()
    except (OSError, ValueError, IndexError):
        return None


def others_load(start, end):
    """Cores used by everything but this benchmark between two cpu_counters() (and steal)."""
    if not start or not end:
        return None
    hz = os.sysconf("SC_CLK_TCK")
    wall = end[3] - start[3]
    other = ((end[0] - start[0]) - (end[2] - start[2])) / hz / wall
    return max(other, 0.0), (end[1] - start[1]) / hz / wall


def machine():
    model = ""
    for line in sh("lscpu").splitlines():
        if line.startswith("Model name:"):
            model = line.split(":", 1)[1].strip()
    mem = sh("free -g | awk '/Mem:/ {print $2}'")
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return {
        "cpu": model or platform.processor(),
        "cores": os.cpu_count(),
        "mem_gib": mem,
        "kernel": platform.release(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "vegas": vegas.__version__,
        "montelux": getattr(ml, "__version__", "?"),
        "commit": sh(f"git -C {ROOT} rev-parse --short HEAD"),
        # Uncommitted changes to the engine (the benchmark's own files in benches/ aside).
        "dirty": bool(sh(f"git -C {ROOT} status --porcelain --untracked-files=no -- . ':!benches'")),
        "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "load": load,
    }


# ---------------------------------------------------------------------------------------
# a. Point generation rate.


def bench_points(q):
    n, d = (1 << 20), 6
    reps = 3 if q else 7
    rows = {}
    specs = (
        [
            ("montelux sobol", lambda: ml.points(n, d, method="sobol")),
        ]
        + ([("montelux sobol-lms", lambda: ml.points(n, d, method="sobol-lms"))] if HAS_LMS else [])
        + [
            ("montelux halton", lambda: ml.points(n, d, method="halton")),
            ("montelux independent", lambda: ml.points(n, d, method="independent")),
            ("scipy Sobol(scramble=True).random", lambda: qmc.Sobol(d, scramble=True).random(n)),
            ("scipy Halton(scramble=True).random", lambda: qmc.Halton(d, scramble=True).random(n)),
            ("numpy default_rng().random", lambda: np.random.default_rng().random((n, d))),
        ]
    )
    for name, fn in specs:
        fn()  # warm up (direction tables, page cache)
        med, best = timed(fn, reps)
        rows[name] = (n / med / 1e6, n / best / 1e6)
        log(f"  a. {name:<36} {rows[name][0]:8.2f} M pts/s (best {rows[name][1]:.2f})")
    # Diagnostic: numpy asks the kernel for transparent huge pages on large arrays
    # (madvise), which makes first-touch page faults ~2x cheaper here; montelux's output
    # buffer is a Rust Vec, which does not. Measure what scipy loses without it.
    madv = None
    try:
        from numpy._core import multiarray as _ma
    except ImportError:  # numpy 1.x
        from numpy.core import multiarray as _ma
    try:
        if _ma._get_madvise_hugepage():
            _ma._set_madvise_hugepage(False)
            try:
                fn = lambda: qmc.Sobol(d, scramble=True).random(n)
                fn()
                sc = n / timed(fn, reps)[0] / 1e6
                fo = lambda: np.ones((n, d))
                off = n / timed(fo, reps)[0] / 1e6
            finally:
                _ma._set_madvise_hugepage(True)
            fo()
            on = n / timed(fo, reps)[0] / 1e6
            madv = {"scipy_sobol_off": sc, "ones_on": on, "ones_off": off}
            log(
                f"  a. without numpy's hugepage madvise: scipy Sobol {sc:.2f} M pts/s; "
                f"np.ones rows/s {on:.0f}M (on) vs {off:.0f}M (off)"
            )
    except AttributeError:
        pass

    # The same 2^20 points in 16 calls of 2^16 (3 MiB arrays, each dropped before the next
    # call); scipy the same way: one scrambled engine, 16 consecutive random(2^16) calls.
    def ml_small(m):
        def go():
            for k in range(16):
                ml.points(1 << 16, d, method=m, start=k << 16)

        return go

    def scipy_small(cls):
        def go():
            eng = cls(d, scramble=True)
            for _ in range(16):
                eng.random(1 << 16)

        return go

    small = {}
    for name, fn in (
        [("montelux sobol", ml_small("sobol"))]
        + ([("montelux sobol-lms", ml_small("sobol-lms"))] if HAS_LMS else [])
        + [
            ("montelux halton", ml_small("halton")),
            ("montelux independent", ml_small("independent")),
            ("scipy Sobol", scipy_small(qmc.Sobol)),
            ("scipy Halton", scipy_small(qmc.Halton)),
        ]
    ):
        fn()
        med, best = timed(fn, reps)
        small[name] = (n / med / 1e6, n / best / 1e6)
        log(f"  a. {name + ' in 16 calls of 2^16':<36} {small[name][0]:8.2f} M pts/s")
    return {"n": n, "d": d, "reps": reps, "rows": rows, "small": small, "madvise": madv}


def cargo_bench_section():
    path = os.environ.get("MONTELUX_CARGO_BENCH_LOG")
    status = os.environ.get("MONTELUX_CARGO_BENCH_RC")
    if not path or not os.path.exists(path):
        return None, "not run (set MONTELUX_CARGO_BENCH_LOG; benches/run.sh does)"
    text = open(path, encoding="utf-8", errors="replace").read()
    lines = [l.rstrip() for l in text.splitlines()]
    rates = [l.strip() for l in lines if "M points/s" in l]
    if status == "0" and rates:
        return rates, None
    errs = [l for l in lines if l.startswith("error")]
    return None, (f"exit status {status}; " + ("; ".join(errs[:2]) if errs else (lines[-1] if lines else "no output")))


# ---------------------------------------------------------------------------------------
# b. Overhead of ml.integrate over points + the integrand on them.


def bench_overhead(q):
    n = (1 << 18) if q else (1 << 22)
    batch, replicates = 65536, 8
    reps = 3 if q else 7
    out = []
    for key, label, f, d, _ in INTEGRANDS[:2]:
        dom = [(0.0, 1.0)] * d

        def via_integrate():
            return ml.integrate(f, dom, n=n, method="sobol", seed=0).mean

        def by_hand():
            per, total = n // replicates, 0.0
            for r in range(replicates):
                for s in range(0, per, batch):
                    x = ml.points(min(batch, per - s), d, method="sobol", seed=0, replicate=r, start=s)
                    total += float(np.sum(f(x)))
            return total / (per * replicates)

        def points_only():
            per = n // replicates
            for r in range(replicates):
                for s in range(0, per, batch):
                    ml.points(min(batch, per - s), d, method="sobol", seed=0, replicate=r, start=s)

        x0 = ml.points(batch, d, method="sobol")

        def f_only():
            for _ in range(n // batch):
                np.sum(f(x0))

        a, b = via_integrate(), by_hand()  # warm-up, and the same estimate both ways
        same = abs(a - b) <= 1e-12 * max(1.0, abs(a))
        ti, tb = timed(via_integrate, reps)[0], timed(by_hand, reps)[0]
        tp, tf = timed(points_only, reps)[0], timed(f_only, reps)[0]
        out.append(
            {
                "key": key,
                "label": label,
                "n": n,
                "t_integrate": ti,
                "t_hand": tb,
                "t_points": tp,
                "t_f": tf,
                "ratio": ti / tb,
                "same": same,
                "diff": abs(a - b),
                "reps": reps,
                "overhead_ns": (ti - tb) / n * 1e9,
            }
        )
        log(
            f"  b. {key}: integrate {ti:.4f}s  points+f {tb:.4f}s  ratio {ti / tb:.2f}  "
            f"(points {tp:.4f}s, f {tf:.4f}s, same estimate: {same})"
        )
    return out


# ---------------------------------------------------------------------------------------
# c. Equal-time error.


def bench_equal_time(q):
    budgets = [0.01, 0.05] if q else [0.1, 1.0]
    search_seeds = 1 if q else 3
    final_seeds = 3 if q else 7
    res = {"budgets": budgets, "final_seeds": final_seeds, "search_seeds": search_seeds, "sweep": {}, "pick": {}}
    for ikey, _, f, d, truth in INTEGRANDS:
        for ckey, _, run, n0, _ in CONTESTANTS:
            run(f, d, n0, 999)  # warm-up
            cache = {}

            def at(n, seeds):
                for s in seeds:
                    if (n, s) not in cache:
                        cache[(n, s)] = run(f, d, n, s)
                return [cache[(n, s)] for s in seeds]

            sweep, n, last = [], n0, {}
            # Grow N by 2 while the median time of the search seeds stays within the largest
            # budget; remember the largest N within each budget.
            while True:
                first = at(n, [0])[0]
                if first[3] > 2.5 * budgets[-1]:
                    rs = [first]
                else:
                    rs = at(n, range(search_seeds))
                tmed = float(np.median([r[3] for r in rs]))
                err = float(np.median([abs(r[0] - truth) for r in rs]))
                sweep.append({"n": n, "evals": int(np.median([r[2] for r in rs])), "t": tmed, "err": err})
                for bgt in budgets:
                    if tmed <= bgt:
                        last[bgt] = n
                if tmed > budgets[-1]:
                    break
                n *= 2
            res["sweep"][(ikey, ckey)] = sweep
            for bgt in budgets:
                n = last.get(bgt)
                if n is None:
                    res["pick"][(ikey, ckey, bgt)] = None
                    continue
                rs = at(n, range(final_seeds))
                tmed = float(np.median([r[3] for r in rs]))
                if tmed > bgt and n // 2 >= n0:  # noise pushed it over: one step back
                    n //= 2
                    rs = at(n, range(final_seeds))
                    tmed = float(np.median([r[3] for r in rs]))
                errs = [abs(r[0] - truth) for r in rs]
                evals = int(np.median([r[2] for r in rs]))
                res["pick"][(ikey, ckey, bgt)] = {
                    "n": n,
                    "evals": evals,
                    "t": tmed,
                    "err": float(np.median(errs)),
                    "err_max": float(np.max(errs)),
                    "se": float(np.median([r[1] for r in rs])),
                    "rate": evals / tmed,
                    "errs": [float(e) for e in errs],
                }
                p = res["pick"][(ikey, ckey, bgt)]
                log(
                    f"  c. {ikey:<8} {ckey:<15} budget {bgt:>5}s  N={fmt_n(p['evals']):>10}  "
                    f"t={p['t']:.3f}s  |err|={p['err']:.3e}  se={p['se']:.2e}  {p['rate'] / 1e6:.2f} M/s"
                )
    return res


# Seeds for the close calls: a cell where the best montelux method's median |err| is above
# the best other's is rerun (both contestants, same N) up to this many seeds in all.
CONFIRM_SEEDS = 40


def confirm_close_calls(eq, q):
    """Rerun the cells montelux loses by median for more seeds; one-sided Mann-Whitney test
    (H1: montelux's |err| is stochastically larger). The first seeds, the ones that made the
    cell a close call, stay in the sample, which only makes a 'worse' verdict easier."""
    from scipy.stats import mannwhitneyu

    total = 5 if q else CONFIRM_SEEDS
    runs = {c[0]: c[2] for c in CONTESTANTS}
    eq["confirm"] = {}
    for ikey, _, f, d, truth in INTEGRANDS:
        for bgt in eq["budgets"]:
            picks = {c[0]: eq["pick"].get((ikey, c[0], bgt)) for c in CONTESTANTS}
            mlb = min(((p["err"], k) for k, p in picks.items() if p and k.startswith("ml-")), default=None)
            oth = min(((p["err"], k) for k, p in picks.items() if p and not k.startswith("ml-")), default=None)
            if mlb is None or oth is None or mlb[0] <= oth[0]:
                continue
            errs, times = {}, {}
            for key in (mlb[1], oth[1]):
                p = picks[key]
                rs = [runs[key](f, d, p["n"], s) for s in range(len(p["errs"]), total)]
                errs[key] = p["errs"] + [abs(r[0] - truth) for r in rs]
                times[key] = float(np.median([p["t"]] + [r[3] for r in rs]))
            pval = float(mannwhitneyu(errs[mlb[1]], errs[oth[1]], alternative="greater").pvalue)
            c = eq["confirm"][(ikey, bgt)] = {
                "ml": mlb[1],
                "other": oth[1],
                "seeds": total,
                "errs": errs,
                "t": times,
                "p": pval,
                "ml_err": float(np.median(errs[mlb[1]])),
                "other_err": float(np.median(errs[oth[1]])),
            }
            log(
                f"  c. close call {ikey} @{bgt}s: {mlb[1]} {c['ml_err']:.3e} vs {oth[1]} "
                f"{c['other_err']:.3e} over {total} seeds, one-sided p = {pval:.3f}"
            )
    return eq


# ---------------------------------------------------------------------------------------
# d. Precision floor on the peaked integrand.


def owen_1d_rms(n, replicates=8):
    """RMS error of ml.integrate(sobol) on the peaked integrand predicted by theory: a scrambled
    1D net of M = n/R points is one uniform point per 1/M cell, so each replicate mean has
    variance ∫f'² / (12 M³) (to leading order), and the mean of R replicates 1/R of that."""
    m = n / replicates
    return np.sqrt(PEAK_FPRIME2 / 12.0 / m**3 / replicates)


def _peak_fprime2():
    from scipy.integrate import quad

    fp2 = lambda x: (2.0 * (x - 0.3) / ((x - 0.3) ** 2 + EPS) ** 2) ** 2
    return quad(fp2, 0.0, 0.3, limit=200)[0] + quad(fp2, 0.3, 1.0, limit=200)[0]


PEAK_FPRIME2 = _peak_fprime2()

try:
    with open("/sys/kernel/mm/transparent_hugepage/enabled") as _fh:
        THP_MODE = _fh.read().strip()
except OSError:
    THP_MODE = "unknown"


def bench_floor(q):
    exps = [16, 18] if q else [22, 24, 26, 28]
    seeds = 3 if q else 5
    rows = []
    _, _, f, d, truth = INTEGRANDS[2]
    runs = (
        [("ml-sobol", ml_contestant("sobol"))]
        + ([("ml-sobol-lms", ml_contestant("sobol-lms"))] if HAS_LMS else [])
        + [("qmc_quad", qmc_quad_run)]
    )
    for k in exps:
        n = 1 << k
        row = {"k": k, "predicted": float(owen_1d_rms(n))}
        for key, run in runs:
            rs = [run(f, d, n, s) for s in range(seeds)]
            signed = np.array([r[0] - truth for r in rs])
            row[key] = {
                "err": float(np.median(np.abs(signed))),
                "mean": float(signed.mean()),
                "sem": float(signed.std(ddof=1) / np.sqrt(len(signed))) if len(signed) > 1 else float("nan"),
                "se": float(np.median([r[1] for r in rs])),
                "t": float(np.median([r[3] for r in rs])),
                "signed": signed.tolist(),
            }
            log(
                f"  d. 2^{k} {key:<9} median |err| {row[key]['err']:.3e}  mean err {row[key]['mean']:+.3e} "
                f"± {row[key]['sem']:.1e}  reported se {row[key]['se']:.1e}  t {row[key]['t']:.2f}s"
            )
        rows.append(row)
    return {"rows": rows, "seeds": seeds, "runs": [k for k, _ in runs]}


# ---------------------------------------------------------------------------------------
# Plot and report.


def plot(eq, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    styles = {
        "ml-independent": ("C0", "o", "-"),
        "ml-sobol": ("C1", "s", "-"),
        "ml-halton": ("C2", "^", "-"),
        "ml-sobol-lms": ("C5", "P", "-"),
        "qmc_quad": ("C3", "D", "--"),
        "vegas": ("C4", "v", "--"),
    }
    fig, axes = plt.subplots(1, 3, figsize=(16, 5))
    for ax, (ikey, label, _, _, truth) in zip(axes, INTEGRANDS):
        ulp = float(np.spacing(truth))
        lowest = np.inf
        for ckey, clabel, _, _, _ in CONTESTANTS:
            sw = eq["sweep"][(ikey, ckey)]
            c, m, ls = styles[ckey]
            t = [s["t"] for s in sw]
            # An error of exactly 0 (the double nearest the truth) is drawn at half an ulp.
            e = [s["err"] if s["err"] > 0 else ulp / 2 for s in sw]
            lowest = min(lowest, min(e))
            ax.loglog(t, e, ls, color=c, marker=m, ms=4, lw=1.2, alpha=0.8, label=clabel)
            for bgt in eq["budgets"]:
                p = eq["pick"].get((ikey, ckey, bgt))
                if p:
                    ax.loglog(
                        [p["t"]], [p["err"] if p["err"] > 0 else ulp / 2], marker=m, color=c, ms=10, mfc="none", mew=2
                    )
        for bgt in eq["budgets"]:
            ax.axvline(bgt, color="grey", lw=0.8, ls=":")
        if lowest < 100 * ulp:
            ax.axhline(ulp, color="black", lw=0.8, ls="--")
            ax.annotate(
                "1 ulp of the truth (0 drawn at ½ ulp)",
                (0.02, ulp),
                xycoords=("axes fraction", "data"),
                xytext=(0, 3),
                textcoords="offset points",
                fontsize=7,
            )
        ax.set_title(label)
        ax.set_xlabel("wall time per run [s] (one thread)")
        ax.grid(True, which="major", alpha=0.3)
    axes[0].set_ylabel("|estimate − truth|")
    axes[0].legend(fontsize=8, loc="lower left")
    fig.suptitle(
        f"True error vs wall time (sweep: median over {eq['search_seeds']} seeds per N; "
        f"open markers: median over {eq['final_seeds']} seeds at the N picked for each budget)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def verdict(ok):
    return "**met**" if ok else "**not met**"


def report(info, pts, cargo, ov, eq, fl, q, elapsed):
    L = []
    L.append("# Integration benchmark: montelux vs scipy vs vegas")
    L.append("")
    if q:
        L.append(
            "> **QUICK RUN (`--quick`): tiny budgets and sizes, numbers not comparable. "
            "Run `bash benches/run.sh` for the real thing.**"
        )
        L.append("")
    L.append(
        "Made by `bash benches/run.sh` (`make bench`), which builds montelux in release mode "
        "into its own `benches/.venv` and runs `benches/integration.py`. Everything on one "
        "thread (`OMP_NUM_THREADS=1` etc.; montelux's `integrate` is single-threaded for "
        "Python integrands). Times are wall-clock medians; the machine is a shared 2-core VM, "
        "so expect ±10–20 % run to run."
    )
    L.append("")
    L.append(
        table(
            ["machine", ""],
            [
                ["CPU", f"{info['cpu']} ({info['cores']} cores), {info['mem_gib']} GiB"],
                ["OS kernel", info["kernel"]],
                [
                    "Python / numpy / scipy / vegas",
                    f"{info['python']} / {info['numpy']} / {info['scipy']} / {info['vegas']}",
                ],
                [
                    "montelux",
                    f"{info['montelux']} at {info['commit']}{' (+ uncommitted changes outside benches/)' if info['dirty'] else ''}",
                ],
                ["date", info["date"]],
                ["load average at start", ", ".join(f"{x:.2f}" for x in info["load"]) if info["load"] else "?"],
                ["run time of this script", f"{elapsed / 60:.1f} min"],
                [
                    "CPU used by other processes during the run",
                    (
                        f"{info['others'][0]:.2f} cores on average (hypervisor steal {info['others'][1]:.2f})"
                        if info.get("others")
                        else "?"
                    ),
                ],
            ],
        )
    )
    L.append("")
    if info.get("others") and info["others"][0] > 0.3:
        L.append(
            f"> **The machine was busy**: other processes used {info['others'][0]:.2f} of its "
            f"{info['cores']} cores on average during this run, so the timings (and the N "
            "picked for each time budget) are noisier than usual. Rerun on a quiet machine "
            "before quoting them."
        )
        L.append("")
    L.append(
        "N is always the **total** number of integrand evaluations: `ml.integrate(n=N)` splits "
        "it over 8 randomised replicates, so `qmc_quad` gets `n_points=N/8, n_estimates=8`; "
        "vegas gets `neval=N` per iteration for 10 adapting + 10 kept iterations and its N is "
        "the evaluations it reports (`sum_neval`, both phases)."
    )
    L.append("")

    # ---- targets
    scipy_sobol = pts["rows"]["scipy Sobol(scramble=True).random"][0]
    sob = pts["rows"]["montelux sobol"][0] / scipy_sobol
    scipy_small = pts["small"]["scipy Sobol"][0]
    sob_small = pts["small"]["montelux sobol"][0] / scipy_small
    if HAS_LMS:
        lms_a = pts["rows"]["montelux sobol-lms"][0] / scipy_sobol
        lms_small = pts["small"]["montelux sobol-lms"][0] / scipy_small
    rust_sobol = rust_sobol_small = None
    for line in cargo[0] or []:
        if line.split()[0] == "sobol":
            rust_sobol = float(line.split()[1])
            if "calls:" in line:
                rust_sobol_small = float(line.split("calls:")[1].split()[0])
    ov_ok = all(r["ratio"] <= 1.25 for r in ov)
    et_rows, et_ok_all = [], True
    for ikey, ilabel, _, _, _ in INTEGRANDS:
        for bgt in eq["budgets"]:
            picks = {c[0]: eq["pick"].get((ikey, c[0], bgt)) for c in CONTESTANTS}
            mlb = min((p["err"], k) for k, p in picks.items() if p and k.startswith("ml-"))
            others = min((p["err"], k) for k, p in picks.items() if p and not k.startswith("ml-"))
            s = picks["ml-sobol"]
            by_median = mlb[0] <= others[0]
            conf = eq.get("confirm", {}).get((ikey, bgt))
            try:
                from scipy.stats import mannwhitneyu

                pval = float(
                    mannwhitneyu(picks[mlb[1]]["errs"], picks[others[1]]["errs"], alternative="greater").pvalue
                )
            except Exception:  # pragma: no cover - informational only
                pval = float("nan")
            if by_median:
                word = "yes"
            elif conf is not None and conf["p"] >= 0.05:
                word = (
                    f"yes, within noise ({conf['seeds']} seeds: {fmt(conf['ml_err'])} vs "
                    f"{fmt(conf['other_err'])}, p = {conf['p']:.2g})"
                )
            else:
                word = "**no**" + (
                    f" ({conf['seeds']} seeds: {fmt(conf['ml_err'])} vs {fmt(conf['other_err'])}, p = {conf['p']:.2g})"
                    if conf
                    else ""
                )
            et_ok_all &= not word.startswith("**no**")
            et_rows.append(
                [
                    ilabel,
                    f"{bgt:g} s",
                    f"{fmt(mlb[0])} ({mlb[1][3:]})",
                    f"{fmt(s['err']) if s else '—'}",
                    f"{fmt(others[0])} ({others[1]})",
                    f"{mlb[0] / others[0]:.2g}" if others[0] > 0 else "—",
                    f"{pval:.2g}",
                    word,
                ]
            )
    floor_best = {k: min((r[k]["err"], r["k"]) for r in fl["rows"]) for k in fl["runs"] if k.startswith("ml-")}
    floor_ok = any(v[0] < 1e-12 for v in floor_best.values())
    L.append("## Targets")
    L.append("")
    L.append(
        table(
            ["target (from the issue)", "measured", "verdict"],
            [
                [
                    "Sobol 6D points ≥ 2× scipy's rate",
                    f"sobol (Owen): {sob:.2f}× with `ml.points(2^20, 6)`; {sob_small:.2f}× in 2^16-point calls"
                    + (f"; sobol-lms: {lms_a:.2f}× and {lms_small:.2f}×" if HAS_LMS else "")
                    + (
                        f"; Rust `fill` alone (`cargo bench`) in 2^16-point calls {rust_sobol_small / scipy_small:.2f}× scipy's 2^16-call rate"
                        if rust_sobol_small
                        else (
                            f"; Rust `fill` alone (`cargo bench`) {rust_sobol / scipy_small:.2f}× scipy's 2^16-call rate"
                            if rust_sobol
                            else ""
                        )
                    ),
                    verdict(sob >= 2.0 and sob_small >= 2.0),
                ],
                [
                    "`ml.integrate` overhead ≤ 25 % over points + integrand",
                    ", ".join(f"{r['key']} {100 * (r['ratio'] - 1):+.0f} %" for r in ov),
                    verdict(ov_ok),
                ],
                [
                    "equal-time error no worse than qmc_quad and vegas, every integrand",
                    f"{sum(r[-1] == 'yes' for r in et_rows)} of {len(et_rows)} (integrand, budget) cells no worse by "
                    f"median over {eq['final_seeds']} seeds"
                    + (
                        f"; {sum(r[-1].startswith('yes, within') for r in et_rows)} within noise (one-sided test, "
                        f"{CONFIRM_SEEDS if not q else 5} seeds)"
                        if any(r[-1].startswith("yes, within") for r in et_rows)
                        else ""
                    )
                    + f"; worse beyond noise in {sum(r[-1].startswith('**no**') for r in et_rows)}",
                    verdict(et_ok_all),
                ],
                [
                    "peaked integrand below 1e-12",
                    "; ".join(f"{k[3:]}: best median |err| {fmt(v[0])} (at 2^{v[1]})" for k, v in floor_best.items())
                    + " (figure d)",
                    verdict(floor_ok)
                    + (
                        " (by " + ", ".join(k[3:] for k, v in floor_best.items() if v[0] < 1e-12) + ")"
                        if floor_ok
                        else ""
                    ),
                ],
            ],
        )
    )
    L.append("")

    # ---- a
    L.append(f"## a. Point generation, {pts['d']}D, 2^20 points, one thread")
    L.append("")
    L.append(
        f"M points/s: median (and best) of {pts['reps']} calls, each making the whole "
        "(2^20, 6) float64 array from scratch (scipy: constructing the scrambled engine "
        "included, since each call is a new randomisation)."
    )
    L.append("")
    r = pts["rows"]
    ref = {
        "montelux sobol": "scipy Sobol(scramble=True).random",
        "montelux sobol-lms": "scipy Sobol(scramble=True).random",
        "montelux halton": "scipy Halton(scramble=True).random",
        "montelux independent": "numpy default_rng().random",
    }
    rows = []
    for name, (med, best) in r.items():
        ratio = ""
        if name in ref:
            ratio = f"{med / r[ref[name]][0]:.2f}× {ref[name].split('(')[0].replace('.random', '')}"
        rows.append([name, f"{med:.1f}", f"{best:.1f}", ratio])
    L.append(table(["generator", "M pts/s (median)", "best", "montelux / reference"], rows))
    L.append("")
    mv = pts.get("madvise")
    if mv:
        sm = pts["small"]
        keep_ml = r["montelux sobol"][0] / sm["montelux sobol"][0]
        keep_sc = r["scipy Sobol(scramble=True).random"][0] / sm["scipy Sobol"][0]
        L.append(
            "Why a fresh 48 MiB array matters: its first-touch page faults. numpy asks the "
            "kernel for transparent huge pages on large arrays (`madvise`; this kernel's THP "
            f"mode is `{THP_MODE}`); a buffer allocated outside numpy's allocator does not get "
            f"them. With numpy's madvise switched off, scipy Sobol drops to "
            f"**{mv['scipy_sobol_off']:.1f}** M pts/s and `np.ones((2^20, 6))` from "
            f"{mv['ones_on']:.0f} to {mv['ones_off']:.0f} M rows/s. Fresh-array rate as a share "
            f"of the 2^16-call rate below: montelux sobol {100 * keep_ml:.0f} %, scipy "
            f"Sobol {100 * keep_sc:.0f} %."
        )
        L.append("")
    L.append(
        "In smaller calls: the same 2^20 points as 16 calls of 2^16 points (3 MiB each, below "
        "numpy's 4 MiB huge-page threshold), each result dropped before the next; scipy as one "
        "scrambled engine and 16 `random(2^16)` calls:"
    )
    L.append("")
    sm = pts["small"]
    ref2 = {"montelux sobol": "scipy Sobol", "montelux sobol-lms": "scipy Sobol", "montelux halton": "scipy Halton"}
    L.append(
        table(
            ["generator", "M pts/s (median)", "best", "montelux / scipy"],
            [
                [k, f"{v[0]:.1f}", f"{v[1]:.1f}", f"{v[0] / sm[ref2[k]][0]:.2f}×" if k in ref2 else ""]
                for k, v in sm.items()
            ],
        )
    )
    L.append("")
    rates, why = cargo
    if rates:
        L.append(
            "Rust only, `cargo bench -p montelux --bench points` (`PointSet::fill`, best of 7; "
            "first into one 48 MiB buffer, reused, so the fast kinds are bound by memory writes; "
            "then as 16 calls of 2^16 points into a 3 MiB buffer):"
        )
        L.append("")
        L.append("```")
        L.extend(rates)
        L.append("```")
    else:
        L.append(f"Rust only (`cargo bench -p montelux --bench points`): **no numbers** — {why}.")
    L.append("")

    # ---- b
    L.append("## b. Overhead of `ml.integrate` over the integrand on its points")
    L.append("")
    L.append(
        f"N = {fmt_n(ov[0]['n'])} Sobol points (8 replicates × N/8). *integrate*: "
        '`ml.integrate(f, n=N, method="sobol")`. *points + f*: the same points made with '
        '`ml.points(65536, d, "sobol", replicate=r, start=s)` and `np.sum(f(x))` on each '
        "batch of 65536"
        + (" (both ways give the same estimate to 1e-12: checked)" if all(r["same"] for r in ov) else "")
        + f". Median of {ov[0]['reps']}. The last two columns split *points + f* into its parts."
    )
    L.append("")
    L.append(
        table(
            [
                "integrand",
                "integrate [s]",
                "points + f [s]",
                "ratio",
                "extra ns / point",
                "points alone [s]",
                "f alone [s]",
            ],
            [
                [
                    r["label"],
                    f"{r['t_integrate']:.4f}",
                    f"{r['t_hand']:.4f}",
                    f"**{r['ratio']:.2f}**",
                    f"{r['overhead_ns']:.1f}",
                    f"{r['t_points']:.4f}",
                    f"{r['t_f']:.4f}",
                ]
                for r in ov
            ],
        )
    )
    if not all(r["same"] for r in ov):
        L.append("")
        L.append(
            "**Warning**: the two ways gave different estimates: "
            + ", ".join(f"{r['key']} differ by {r['diff']:.2e}" for r in ov if not r["same"])
        )
    L.append("")

    # ---- c
    L.append("## c. Equal-time error")
    L.append("")
    L.append(
        f"For each contestant N doubles (median time of {eq['search_seeds']} seeds per N) until "
        "the time exceeds the budget; the last N within it is rerun for "
        f"{eq['final_seeds']} seeds (one step back if the rerun's median time went over). "
        "|err| = median over those seeds of |estimate − truth|; *se* = median reported "
        "standard error; *rate* = evaluations / wall time. Plot: `error_vs_time.png`."
    )
    L.append("")
    for ikey, ilabel, _, _, truth in INTEGRANDS:
        L.append(f"### {ilabel}, truth {truth:.15g}")
        L.append("")
        rows = []
        for ckey, clabel, _, _, _ in CONTESTANTS:
            row = [clabel]
            for bgt in eq["budgets"]:
                p = eq["pick"].get((ikey, ckey, bgt))
                if p is None:
                    row += ["—"] * 4
                else:
                    row += [fmt_n(p["evals"]), f"{p['t']:.3f}", fmt(p["err"]), fmt(p["se"])]
            p = eq["pick"].get((ikey, ckey, eq["budgets"][-1]))
            row.append(f"{p['rate'] / 1e6:.2f}" if p else "—")
            rows.append(row)
        hdr = ["contestant"]
        for bgt in eq["budgets"]:
            hdr += [f"N @{bgt:g}s", "t [s]", "|err|", "se"]
        hdr.append(f"M evals/s @{eq['budgets'][-1]:g}s")
        L.append(table(hdr, rows))
        L.append("")
    L.append(
        "Summary: the best montelux method against the better of qmc_quad and vegas, by "
        f"median |err| over {eq['final_seeds']} seeds; *p*: one-sided Mann–Whitney test on the "
        "per-seed errors of those two, against the hypothesis that montelux's errors are "
        "larger."
    )
    L.append("")
    L.append(
        "**Criterion** for *no worse*: montelux's median |err| is at most the other's, or, "
        "where it is above, the cell is not worse beyond the seed-to-seed noise: both "
        f"contestants are rerun at the same N for {CONFIRM_SEEDS if not q else 5} seeds in all "
        "(the first ones included) and a one-sided Mann–Whitney test of \"montelux's |err| "
        'is stochastically larger" gives p ≥ 0.05. A cell with p < 0.05 is **no**, and the '
        "target is met only if no cell is. This is a test for *worse*, not a proof of "
        "*equal*: simulated on half-normal errors, 40 seeds a side detect an error scale "
        "2× larger 94 % of the time, 1.5× larger 62 %, 1.2× larger 22 %."
    )
    L.append("")
    L.append(
        table(
            [
                "integrand",
                "budget",
                "best montelux |err|",
                "montelux sobol |err|",
                "best other |err|",
                "ratio montelux / other",
                "p",
                "montelux no worse?",
            ],
            et_rows,
        )
    )
    L.append("")
    L.append("![error vs time](error_vs_time.png)")
    L.append("")

    # ---- d
    L.append("## d. Precision floor: peaked 1D integrand at large N")
    L.append("")
    names = {"ml-sobol": "montelux sobol (Owen)", "ml-sobol-lms": "montelux sobol-lms", "qmc_quad": "scipy qmc_quad"}
    L.append(
        f"{fl['seeds']} seeds per N; `ml.integrate(n=N, method=...)` vs "
        "`qmc_quad(n_points=N/8, n_estimates=8)` (same total N). Signed mean error ± its "
        "standard error over the seeds shows a bias; *theory RMS* (Owen-scrambled sobol only) "
        "is explained below. One ulp of the truth (≈ 94.6) is 1.4e-14."
    )
    L.append("")
    rows = []
    for r in fl["rows"]:
        for key in fl["runs"]:
            m = r[key]
            rows.append(
                [
                    f"2^{r['k']}",
                    names[key],
                    fmt(m["err"]),
                    f"{m['mean']:+.2e} ± {m['sem']:.1e}",
                    fmt(m["se"]),
                    fmt(r["predicted"]) if key == "ml-sobol" else "",
                    f"{m['t']:.2f}",
                ]
            )
    L.append(table(["N", "method", "median |err|", "mean err ± sem", "reported se", "theory RMS", "t [s]"], rows))
    L.append("")
    L.extend(floor_reading(fl))
    L.append("")
    return "\n".join(L)


def floor_reading(fl):
    """What figure d says, from its numbers."""
    rows = fl["rows"]
    q = [r["qmc_quad"] for r in rows]
    m = [r["ml-sobol"] for r in rows]
    h = 2.0**-30
    f0, f1 = peak1(np.array([[0.0]]))[0], peak1(np.array([[1.0 - h]]))[0]
    grid_bias = 0.5 * h * (f0 - f1)
    last = q[-1]
    # N where the theory RMS of montelux reaches 1e-12, and how long that would take.
    need = 8 * (np.sqrt(PEAK_FPRIME2 / 12.0 / 8.0) / 1e-12) ** (2.0 / 3.0)
    rate = (1 << rows[-1]["k"]) / m[-1]["t"]
    below = [r["k"] for r in rows if r["ml-sobol"]["err"] < r["qmc_quad"]["err"]]
    L = ["### Reading figure d", ""]
    settled = abs(last["mean"] - grid_bias) < 0.05 * abs(grid_bias) and last["sem"] < 0.05 * abs(grid_bias)
    if settled:
        L.append(
            f"- **scipy's 30-bit floor**: at 2^{rows[-1]['k']} qmc_quad's error is {last['mean']:+.4g} "
            f"for every seed (spread ± {last['sem']:.1g}), while it reports a standard error of "
            f"{fmt(last['se'])}, so its error bar does not cover the truth. That is the bias of "
            f"points on a 2^-30 grid, ½·2^-30·(f(0) − f(1)) = {grid_bias:+.4g}."
        )
    else:
        L.append(
            f"- qmc_quad's error has not settled on the 2^-30 grid bias ½·2^-30·(f(0) − f(1)) = "
            f"{grid_bias:+.4g} at these N (last mean error {last['mean']:+.3g} ± {last['sem']:.1g})."
        )
    L.append(
        f"- **montelux sobol (Owen scrambling) has no floor**: its error follows the "
        f"Owen-scrambling rate N^-1.5 (*theory RMS*: √(∫f'²/(12 M³)/8), M = N/8, "
        f"∫f'² = {PEAK_FPRIME2:.4g}), and its reported standard error tracks that. "
        + (
            f"Its median error is below qmc_quad's at N = {', '.join(f'2^{k}' for k in below)}. "
            if below
            else "Its median error stays above qmc_quad's at these N. "
        )
        + f"At that rate 1e-12 needs N ≈ {need:.2g} ≈ 2^{np.log2(need):.1f} evaluations, about "
        f"{need / rate / 60:.0f} min at the {rate / 1e6:.0f} M evals/s measured at 2^{rows[-1]['k']}"
        + (" (and more than the 2^32 points a Sobol replicate allows, with 8 replicates)" if need / 8 > 2**32 else "")
        + ": out of reach by statistical error, not by a precision floor."
    )
    if "ml-sobol-lms" in rows[0]:
        lm = [r["ml-sobol-lms"] for r in rows]
        best = min((x["err"], r["k"]) for x, r in zip(lm, rows))
        L.append(
            f"- **montelux sobol-lms** (the scramble family scipy uses — linear matrix scramble + "
            f"digital shift — carried in 53 bits): its error is {fmt(lm[0]['err'])} at "
            f"2^{rows[0]['k']} already (qmc_quad: {fmt(q[0]['err'])}, montelux Owen: "
            f"{fmt(m[0]['err'])}) and reaches {fmt(best[0])} at 2^{best[1]}"
            + (
                ": the small variance of scipy's scramble on this integrand, without its 30-bit floor."
                if best[0] < 0.1 * abs(grid_bias)
                else "."
            )
        )
    L.append(
        f"- Above the floor, the linear-matrix-scramble family has a far smaller variance than "
        f"Owen scrambling on this 1D integrand: at 2^{rows[0]['k']} qmc_quad reports se "
        f"{fmt(q[0]['se'])} against montelux sobol's {fmt(m[0]['se'])}. This is what decides "
        "figure c's peaked rows for the Owen-scrambled sets."
    )
    return L


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="tiny sizes and budgets, for a smoke test")
    ap.add_argument("--out", default=HERE, help="folder for RESULTS.md and error_vs_time.png")
    args = ap.parse_args()
    q = args.quick
    t_start = time.perf_counter()
    c0 = cpu_counters()
    info = machine()
    log(
        f"montelux benchmark{' (quick)' if q else ''}: {info['cpu']}, {info['cores']} cores, "
        f"python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}, vegas {info['vegas']}"
    )
    log("a. point generation")
    pts = bench_points(q)
    cargo = cargo_bench_section()
    log("b. integrate overhead")
    ov = bench_overhead(q)
    log("c. equal-time error")
    eq = bench_equal_time(q)
    confirm_close_calls(eq, q)
    log("d. precision floor")
    fl = bench_floor(q)
    elapsed = time.perf_counter() - t_start
    info["others"] = others_load(c0, cpu_counters())
    if info["others"]:
        log(
            f"other processes used {info['others'][0]:.2f} cores on average during the run "
            f"(steal {info['others'][1]:.2f})"
        )
    os.makedirs(args.out, exist_ok=True)
    plot(eq, os.path.join(args.out, "error_vs_time.png"))
    text = report(info, pts, cargo, ov, eq, fl, q, elapsed)
    # The other benchmarks' sections of RESULTS.md (results_index.py) stay as they were.
    path = os.path.join(args.out, "RESULTS.md")
    kept = results_index.sections(open(path, encoding="utf-8").read()) if os.path.exists(path) else []
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text.rstrip() + "\n" + "".join("\n" + k for k in kept))
    # Raw numbers next to the report, for anyone who wants to re-plot.
    raw = {
        "machine": info,
        "points": pts,
        "overhead": ov,
        "floor": fl,
        "equal_time": {
            "budgets": eq["budgets"],
            "sweep": {f"{k[0]}/{k[1]}": v for k, v in eq["sweep"].items()},
            "pick": {f"{k[0]}/{k[1]}/{k[2]}": v for k, v in eq["pick"].items()},
            "confirm": {f"{k[0]}/{k[1]}": v for k, v in eq.get("confirm", {}).items()},
        },
    }
    with open(os.path.join(args.out, "results.json"), "w", encoding="utf-8") as fh:
        json.dump(raw, fh, indent=1, default=float)
    log(f"wrote {os.path.join(args.out, 'RESULTS.md')} in {elapsed / 60:.1f} min")


if __name__ == "__main__":
    sys.exit(main())
