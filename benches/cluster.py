"""Cluster overhead of a distributed render (issue 20), side by side on this machine.

The Cornell box (256², path, max_depth 8) at SPP samples per pixel: one process with 2 threads
vs a 2-worker LocalCluster (1 thread each, processes), alternated, REPEATS times each; and
Dask's per-task overhead (trivial tasks on the same cluster). Writes
benches/RESULTS-distributed.md. Run from the project root with the project's venv:

    .venv/bin/python benches/cluster.py            # 1024 spp, 3 repeats (~6 min on 2 cores)
    .venv/bin/python benches/cluster.py --quick    # 64 spp, 1 repeat
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

from distributed import Client, LocalCluster

import montelux as ml


def main() -> None:
    quick = "--quick" in sys.argv
    spp, repeats = (64, 1) if quick else (1024, 3)
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    scene = ml.Scene.cornell_box()
    ml.render(scene, spp=2, client=client)  # the workers load the scene once, as a long render would
    local, remote, passes = [], [], 0
    for _ in range(repeats):
        t = time.perf_counter()
        a = ml.render(scene, spp=spp, seed=1, threads=2)
        local.append(time.perf_counter() - t)
        t = time.perf_counter()
        b = ml.render(scene, spp=spp, seed=1, client=client)
        remote.append(time.perf_counter() - t)
        passes = b.passes
        assert a.image.tobytes() == b.image.tobytes(), "the cluster's image differs"
    # Dask's own cost per task: many trivial tasks, submitted and gathered together
    n = 400
    t = time.perf_counter()
    client.gather([client.submit(int, k, pure=False) for k in range(n)])
    per_task = (time.perf_counter() - t) / n
    client.close()
    cluster.close()
    lm, rm = statistics.median(local), statistics.median(remote)
    overhead = (rm - lm) / rm
    lines = [
        "# Distributed render: cluster overhead (benches/cluster.py)",
        "",
        f"Cornell box 256², path max_depth 8, {spp} spp, seed 1; {repeats} runs each, alternated; median [min, max].",
        "",
        "| run | wall time (s) |",
        "|---|---|",
        f"| one process, 2 threads | {lm:.2f} [{min(local):.2f}, {max(local):.2f}] |",
        f"| LocalCluster, 2 workers × 1 thread | {rm:.2f} [{min(remote):.2f}, {max(remote):.2f}] |",
        "",
        f"Cluster overhead (T_cluster − T_one) / T_cluster: **{100 * overhead:.1f} %**, over {passes} passes "
        f"of 4 bands each; the images are identical to the bit.",
        f"Dask's per-task cost on this machine ({n} trivial tasks): {1e3 * per_task:.2f} ms a task.",
        "",
    ]
    out = Path(__file__).with_name("RESULTS-distributed.md") if not quick else Path("/tmp/RESULTS-distributed-quick.md")
    out.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
