"""``integrate`` on a Dask cluster: ``montelux.integrate(f, ..., client=client)``.

The integration is the engine's own plan (``_core._IntegratePlan``, the one that
``integrate`` runs in one process): rounds of batches of sample indices, each batch's
points a pure function of (seed, replicate, index). Here the batches of a round go to the
workers as tasks, several consecutive batches a task, each task returning its batches'
estimates (count, mean, M2 per output of ``f``); this process merges them in the plan's
order and decides, after each merged round, whether a target error is met. Task
boundaries only group batches, they do not change them, so the result is the same to the
bit as ``integrate`` without ``client`` for the same arguments, however many workers there
are and whichever of them ran what (and when a worker dies, Dask reruns its tasks
elsewhere; the result does not change).

Dask is the engine (``pip install montelux[distributed]``); the tasks show on its
dashboard as ``montelux-integrate-batch``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from numpy.typing import ArrayLike, NDArray

import montelux._core as _core

from ._dask import cancel, check_client, gather, run_token, task_key, worker_threads

if TYPE_CHECKING:
    import numpy as np

    from ._core import Integral

TASK_PREFIX = "montelux-integrate-batch"
"""The key prefix of the tasks (``montelux-integrate-batch-<i>-<run>``)."""

TASKS_PER_THREAD = 4
"""Tasks per worker thread in a round, by default: enough for Dask to balance the load
(and to rerun little when a worker dies), few enough that its per-task cost stays small
beside the batches' own."""


def _run_batches(
    f: Callable[[NDArray[np.float64]], ArrayLike],
    domain: list[tuple[float, float]],
    method: str,
    batches: list[tuple[int, int, int, int, int]],
    density: object | None,
) -> bytes:
    """A task: the estimates of ``f`` at some batches of the plan (on a worker)."""
    return _core._integrate_batches(f, domain, method, batches, density)


def _tasks(batches: list[tuple[int, int, int, int, int]], per_task: int) -> list[list[tuple[int, int, int, int, int]]]:
    """Consecutive runs of ``per_task`` batches (the last may be shorter)."""
    return [batches[i : i + per_task] for i in range(0, len(batches), per_task)]


def integrate_distributed(
    f: Callable[[NDArray[np.float64]], ArrayLike],
    domain: Sequence[tuple[float, float]],
    *,
    client: object,
    n: int = 100_000,
    method: str = "independent",
    seed: int = 0,
    replicates: int = 8,
    target_abs_error: float | None = None,
    target_rel_error: float | None = None,
    max_n: int | None = None,
    density: object | None = None,
    points: ArrayLike | None = None,
    batch: int = 65_536,
    batches_per_task: int | None = None,
) -> Integral:
    """``integrate`` with its batches run as tasks on the Dask cluster of ``client``.

    The arguments are those of ``montelux.integrate`` (which calls this when given
    ``client``), and the result is the same to the bit. ``batches_per_task`` (default:
    about ``TASKS_PER_THREAD`` tasks per worker thread each round) groups consecutive
    batches into one task; it changes the speed, never the result. ``points`` cannot be
    given: given points are evaluated where they are, without a cluster. ``f`` and
    ``density`` travel to the workers by pickle (cloudpickle for lambdas and closures).
    """
    dask_client = check_client(client)
    if points is not None:
        raise ValueError(
            "`points` cannot be used with `client`: given points are evaluated in this process "
            "(call integrate without client=); with client= the workers draw the engine's own points"
        )
    if not callable(f):
        raise ValueError("`f` must be callable")
    if batches_per_task is not None and batches_per_task < 1:
        raise ValueError(f"`batches_per_task` must be at least 1, got {batches_per_task}")
    plan = _core._IntegratePlan(domain, n, method, seed, replicates, target_abs_error, target_rel_error, max_n, batch)
    box = [(float(a), float(b)) for a, b in domain]
    token = run_token()
    submitted = 0
    while (batches := plan.next_round()) is not None:
        if batches_per_task is not None:
            per_task = batches_per_task
        else:
            per_task = max(1, -(-len(batches) // (TASKS_PER_THREAD * worker_threads(dask_client))))
        futures: list[Any] = []
        try:
            for group in _tasks(batches, per_task):
                futures.append(
                    dask_client.submit(
                        _run_batches,
                        f,
                        box,
                        plan.method,
                        group,
                        density,
                        key=task_key(TASK_PREFIX, submitted, token),
                        pure=False,
                    )
                )
                submitted += 1
            results: list[bytes] = gather(dask_client, futures)
        except BaseException:
            cancel(dask_client, futures)
            raise
        plan.absorb(b"".join(results))
        del futures, results
    return plan.result()
