"""What Dask costs `integrate(..., client=)` on this machine: the per-task overhead of a
LocalCluster of worker processes, and one integral of a cheap integrand in one process
against the cluster (the same bits, checked).

    python benches/dask_overhead.py                  # 2 workers x 1 thread, n = 10**7
    python benches/dask_overhead.py --workers 2 --n 10000000 --tasks 200

Needs montelux built into the environment and the `distributed` extra
(``pip install montelux[distributed]``). Prints one line per measurement; medians of
``--repeats`` runs.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import montelux as ml


def cheap(x: np.ndarray) -> np.ndarray:
    return np.prod(1 + 0.5 * np.cos(2 * np.pi * x), axis=1)


def noop(i: int) -> int:
    return i


def main() -> None:
    from distributed import Client, LocalCluster

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--n", type=int, default=10_000_000)
    p.add_argument("--dim", type=int, default=3)
    p.add_argument("--tasks", type=int, default=200)
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args()

    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=":0")
    client = Client(cluster)
    print(f"cluster of {a.workers} worker processes x 1 thread up in {time.perf_counter() - t0:.2f} s")
    try:
        # per-task overhead: trivial tasks, submitted together, gathered
        client.gather(client.map(noop, range(a.tasks), pure=False))  # warm
        runs = []
        for _ in range(a.repeats):
            t = time.perf_counter()
            client.gather(client.map(noop, range(a.tasks), pure=False))
            runs.append(time.perf_counter() - t)
        per = statistics.median(runs) / a.tasks
        print(f"{a.tasks} trivial tasks: {statistics.median(runs):.3f} s, {per * 1e3:.2f} ms per task (wall)")

        domain = [(0.0, 1.0)] * a.dim
        kw = dict(domain=domain, n=a.n, seed=1)
        here, there = [], []
        for _ in range(a.repeats):
            t = time.perf_counter()
            r1 = ml.integrate(cheap, **kw)
            here.append(time.perf_counter() - t)
            t = time.perf_counter()
            r2 = ml.integrate(cheap, **kw, client=client)
            there.append(time.perf_counter() - t)
            assert r1.estimates()[0].m2 == r2.estimates()[0].m2 and r1.mean == r2.mean
        batches = -(-a.n // 65_536)
        print(
            f"integrate, {a.dim}-D cheap integrand, n = {a.n:.0e} ({batches} batches): "
            f"1 process {statistics.median(here):.2f} s, cluster {statistics.median(there):.2f} s "
            f"({statistics.median(here) / statistics.median(there):.2f}x), the same bits"
        )
    finally:
        client.close()
        cluster.close()


if __name__ == "__main__":
    main()
