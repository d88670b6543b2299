"""The Dask plumbing shared by the distributed forms of ``integrate`` and ``render``.

Dask's distributed scheduler (the ``dask`` and ``distributed`` packages, the
``distributed`` extra: ``pip install montelux[distributed]``) is the engine: montelux makes
the tasks and merges their results; Dask places them on the workers, moves the data and
reruns the tasks of a worker that died. Nothing here imports ``distributed`` until a
``client`` is given, so ``import montelux`` works without it.

    >>> from montelux._dask import EXTRA, task_key
    >>> EXTRA
    'pip install montelux[distributed]'
    >>> task_key("montelux-integrate-batch", 3, "1f2e3d4c")
    'montelux-integrate-batch-3-1f2e3d4c'
"""

from __future__ import annotations

import importlib
import uuid
from types import ModuleType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from distributed import Client

EXTRA = "pip install montelux[distributed]"
"""The install line that brings Dask: the ``distributed`` extra of montelux."""


def require_distributed() -> ModuleType:
    """The ``distributed`` module, or ImportError naming the extra that installs it.

    ``distributed`` is imported here, on first use, and never by ``import montelux``.
    """
    try:
        return importlib.import_module("distributed")
    except ImportError as e:
        raise ImportError(
            f"`client=` runs the work on a Dask cluster and needs the `dask` and `distributed` "
            f"packages, which are not installed: {EXTRA} (or pip install 'dask[distributed]')"
        ) from e


def check_client(client: object, name: str = "client") -> Client:
    """``client`` itself when it is a ``distributed.Client`` (made with a scheduler to talk
    to); otherwise ImportError as ``require_distributed`` gives it, or TypeError naming the
    parameter.
    """
    distributed = require_distributed()
    if not isinstance(client, distributed.Client):
        raise TypeError(
            f"`{name}` must be a distributed.Client (e.g. distributed.Client(LocalCluster()) or "
            f"Client('tcp://scheduler:8786')), got {type(client).__name__}"
        )
    if client.status not in ("running", "connecting", "newly-created"):
        raise ValueError(f"`{name}` is {client.status}: its connection to the scheduler is closed")
    c: Client = client
    return c


def run_token() -> str:
    """Eight hex digits that tell one run's task keys from another's (so two runs on one
    client never share a key)."""
    return uuid.uuid4().hex[:8]


def task_key(prefix: str, index: int, token: str) -> str:
    """The key of a task, ``<prefix>-<index>-<token>``: the dashboard groups tasks by the
    words before the index (Dask's ``key_split``), so a run's tasks show as ``prefix``."""
    return f"{prefix}-{index}-{token}"


def worker_threads(client: Client) -> int:
    """The threads of the cluster's workers, all together (at least 1)."""
    untyped: Any = client  # distributed leaves these methods unannotated
    threads: dict[str, Any] = untyped.nthreads()
    return max(1, sum(int(t) for t in threads.values()))


def gather(client: Client, futures: list[Any]) -> list[Any]:
    """The results of ``futures``, in order (the first task's exception, re-raised here, if
    one failed)."""
    untyped: Any = client
    results: list[Any] = untyped.gather(futures)
    return results


def cancel(client: Client, futures: list[Any]) -> None:
    """After an error or an interrupt: cancel the tasks of ``futures`` (those still pending
    or running stop, the scheduler forgets those done or erred) and empty the list, so that
    nothing of the run stays on the cluster, even while the caller holds the exception (whose
    traceback holds the list)."""
    if futures:
        untyped: Any = client
        untyped.cancel(list(futures), force=True)
        futures.clear()
