"""``integrate(..., client=)`` on a Dask cluster: the same bits as one process.

One module-wide ``LocalCluster`` of 2 worker processes with 1 thread each (its dashboard
on a free port), as a CI machine runs it: bit-identical integrals for every method, with
target-error rounds, vector integrands and densities; a worker killed mid-integration (Dask
reruns its tasks, the result does not change); errors from the integrand reaching the
caller; the task names the dashboard shows; nothing left running after an integration, an
error, or ``client.close()``; and the error naming ``pip install montelux[distributed]``
without Dask."""

import os
import signal
import sys
import threading
import time

import numpy as np
import pytest

import montelux as ml
import montelux._core as _core

dask = pytest.importorskip("dask")
distributed = pytest.importorskip("distributed")
cloudpickle = pytest.importorskip("cloudpickle")

# the integrands and densities below travel to the workers by value (the workers need not
# import this file)
cloudpickle.register_pickle_by_value(sys.modules[__name__])


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def bits(r):
    """Everything an Integral reports but its time, floats as their exact hex."""
    estimates = [(e.n, e.mean.hex(), e.m2.hex()) for e in r.estimates()]
    return (r.n, r.evaluations, r.units, r.method, r.converged, estimates)


def smooth(x):
    return np.prod(1 + 0.5 * np.cos(2 * np.pi * x), axis=1)


def pair(x):
    return np.stack([x[:, 0] * np.sin(x[:, 1]) + 2, np.exp(-x[:, 0] * x[:, 1])], axis=1)


class Linear:
    """A Python density on [0, 1]: p(x) = 2x, sampled by x = √u."""

    def sample(self, u):
        return np.sqrt(u)

    def pdf(self, x):
        return 2 * np.asarray(x).reshape(-1)


CASES = {
    "independent": dict(f=smooth, domain=[(0, 1)] * 3, n=50_000, batch=4096, seed=3),
    "independent-target": dict(f=smooth, domain=[(0, 1)] * 3, n=2000, batch=1500, target_rel_error=2e-3, seed=4),
    "sobol-target": dict(f=smooth, domain=[(0, 1)] * 3, n=2048, batch=1000, method="sobol", target_rel_error=1e-4),
    "stratified-target": dict(
        f=smooth, domain=[(0, 1)] * 2, n=4000, batch=900, method="stratified", target_abs_error=1e-4
    ),
    "lhs": dict(f=smooth, domain=[(0, 1)] * 4, n=20_000, batch=3000, method="lhs", replicates=5, seed=2**63 + 1),
    "halton": dict(f=smooth, domain=[(0, 1)] * 3, n=20_000, batch=3000, method="halton"),
    "sobol-lms": dict(f=smooth, domain=[(0, 1)] * 3, n=20_000, batch=3000, method="sobol-lms", seed=8),
    "vector-box": dict(f=pair, domain=[(1, 3), (-1, 0.5)], n=30_000, batch=2500, seed=5),
    "python-density": dict(f=lambda x: 3 * x[:, 0] ** 2, domain=[(0, 1)], n=20_000, batch=3000, density=Linear()),
    "piecewise1d": dict(
        f=lambda x: 3 * x[:, 0] ** 2, domain=[(0, 2)], n=20_000, batch=3000, density=ml.Piecewise1D([1, 2, 5], 0, 2)
    ),
    "piecewise2d": dict(
        f=pair,
        domain=[(0, 1), (0, 1)],
        n=20_000,
        batch=3000,
        method="sobol",
        density=ml.Piecewise2D([[1, 2], [3, 0.5]]),
    ),
    "analytic": dict(
        f=lambda x: 5 * x[:, 0] ** 4 + 1, domain=[(0, 1)], n=20_000, batch=3000, density=ml.Analytic.power(3)
    ),
}


@pytest.mark.parametrize(
    "density",
    [
        ml.Piecewise1D([1, 0, 3.5], min=-1, max=2),
        ml.Piecewise2D(np.arange(6.0).reshape(2, 3) + 0.5, domain=[(0, 3), (1, 2)]),
        ml.Analytic.power(4),
        ml.Analytic.exponential(2.0),
        ml.Analytic.exponential(1.5, max=3.0),
        ml.Analytic.linear(1, 3),
    ],
    ids=repr,
)
def test_native_densities_pickle_to_the_same_density(density):
    import pickle

    again = pickle.loads(pickle.dumps(density))
    assert type(again) is type(density) and repr(again) == repr(density)
    u = ml.points(64, 2 if isinstance(density, ml.Piecewise2D) else 1, seed=3)
    u = u if isinstance(density, ml.Piecewise2D) else u[:, 0]
    x = density.sample(u)
    assert np.array_equal(again.sample(u), x) and np.array_equal(again.pdf(x), density.pdf(x))


def test_densities_take_misaligned_arrays():
    # as pickle protocol 5 may hand them over (Dask's out-of-band buffers)
    raw = bytes(8 * 6 + 1)
    weights = np.frombuffer(raw, dtype=np.float64, offset=1, count=6) + 0  # aligned copy …
    odd = np.frombuffer(bytearray(raw), dtype=np.float64, offset=1, count=6)
    odd[:] = weights + np.arange(1.0, 7.0)  # … and a misaligned array with the same values + 1..6
    assert not odd.flags.aligned
    assert ml.Piecewise1D(odd).integral == ml.Piecewise1D(odd.copy()).integral
    image = odd.reshape(2, 3)
    assert ml.Piecewise2D(image).integral == ml.Piecewise2D(image.copy()).integral


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_bit_identical_to_one_process(client, case):
    kw = CASES[case]
    here = ml.integrate(**kw)
    there = ml.integrate(**kw, client=client)
    assert bits(there) == bits(here)
    assert str(there) == str(here)
    if "target" in case:
        assert here.evaluations > kw["n"], "the target took more than one round"


def test_task_grouping_changes_nothing(client):
    kw = CASES["independent-target"]
    from montelux.integrate_distributed import integrate_distributed

    expected = bits(ml.integrate(**kw))
    for per_task in (1, 3, 1000):
        assert bits(integrate_distributed(**kw, client=client, batches_per_task=per_task)) == expected


def test_the_plan_merges_batches_evaluated_in_any_order():
    # what the workers and the client do, without Dask: the last batch first, then merged
    plan = _core._IntegratePlan([(0, 1)] * 3, n=3000, batch=700, target_rel_error=3e-3)
    while (batches := plan.next_round()) is not None:
        parts = [_core._integrate_batches(smooth, [(0, 1)] * 3, plan.method, [b]) for b in reversed(batches)]
        plan.absorb(b"".join(reversed(parts)))
    assert bits(plan.result()) == bits(ml.integrate(smooth, [(0, 1)] * 3, n=3000, batch=700, target_rel_error=3e-3))
    with pytest.raises(ValueError, match="bytes are not the estimates"):
        plan = _core._IntegratePlan([(0, 1)], n=10)
        plan.next_round()
        plan.absorb(b"short")


def slow(x):
    time.sleep(0.03)
    return np.sin(x).sum(axis=1)


def test_a_killed_worker_changes_nothing(client):
    kw = dict(f=slow, domain=[(0, 1)] * 3, n=64 * 2048, batch=2048, seed=11)
    expected = bits(ml.integrate(**kw))
    pids = client.run(os.getpid)
    out = {}

    def run():
        try:
            out["result"] = ml.integrate(**kw, client=client)
        except BaseException as e:  # reported below
            out["error"] = e

    runner = threading.Thread(target=run)
    runner.start()
    victim = None
    deadline = time.monotonic() + 30
    while victim is None and time.monotonic() < deadline:
        for worker, keys in client.processing().items():
            if any(str(k).startswith("montelux-integrate-batch-") for k in keys):
                victim = worker
                break
        time.sleep(0.005)
    assert victim is not None, "no task of the integration reached a worker"
    os.kill(pids[victim], signal.SIGKILL)
    runner.join(timeout=120)
    assert not runner.is_alive()
    assert "error" not in out, out.get("error")
    assert bits(out["result"]) == expected
    # the nanny starts a new worker in its place
    client.wait_for_workers(2, timeout=60)
    assert victim not in client.scheduler_info()["workers"]


def test_an_error_in_f_reaches_the_caller_and_cancels_the_rest(client):
    def bad(x):
        if x[:, 0].min() < 0.01 and len(x) > 1:
            raise ZeroDivisionError("boom in f")
        return x[:, 0]

    with pytest.raises(ZeroDivisionError, match="boom in f"):
        ml.integrate(bad, [(0, 1)], n=40_000, batch=1000, client=client)
    nan = lambda x: np.where(x[:, 0] > 0.999, np.nan, x[:, 0])
    with pytest.raises(ValueError, match="non-finite"):
        ml.integrate(nan, [(0, 1)], n=40_000, batch=1000, client=client)
    assert not ours_on_the_scheduler(client)


def ours_on_the_scheduler(client, wait=10.0):
    """Our task keys the scheduler still holds, once they have had `wait` seconds to go."""

    def keys(dask_scheduler):
        return [str(k) for k in dask_scheduler.tasks if str(k).startswith("montelux-")]

    deadline = time.monotonic() + wait
    while (left := client.run_on_scheduler(keys)) and time.monotonic() < deadline:
        time.sleep(0.05)
    return left


def test_the_dashboard_shows_named_tasks_and_none_stay(client):
    with distributed.get_task_stream(client) as stream:
        ml.integrate(smooth, [(0, 1)] * 3, n=40_000, batch=4096, client=client)
    keys = [str(t["key"]) for t in stream.data]
    assert keys and all(k.startswith("montelux-integrate-batch-") for k in keys), keys
    assert {dask.utils.key_split(k) for k in keys} == {"montelux-integrate-batch"}
    assert not ours_on_the_scheduler(client)


def test_closing_the_client_leaves_nothing_running():
    import psutil

    me = psutil.Process()
    before = {p.pid for p in me.children(recursive=True)}
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0")
    c = distributed.Client(cluster)
    worker = c.run(os.getpid)
    r = ml.integrate(smooth, [(0, 1)] * 2, n=10_000, batch=4096, client=c)
    assert r.n == 10_000
    c.close()
    cluster.close()
    (pid,) = worker.values()
    deadline = time.monotonic() + 20
    while psutil.pid_exists(pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE
    # what the cluster started is gone (multiprocessing's resource tracker, started once
    # for the whole interpreter, stays by design)
    left = [p for p in me.children(recursive=True) if p.pid not in before and p.is_running()]
    left = [p for p in left if p.status() != psutil.STATUS_ZOMBIE and "resource_tracker" not in " ".join(p.cmdline())]
    assert not left, [p.cmdline() for p in left]


def test_without_dask_the_error_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # `import distributed` raises ImportError
    with pytest.raises(ImportError, match=r"pip install montelux\[distributed\]"):
        ml.integrate(smooth, [(0, 1)], n=100, client=object())
    assert ml.integrate(smooth, [(0, 1)], n=100).n == 100  # without client, no Dask needed


def test_bad_arguments_name_the_parameter(client):
    with pytest.raises(TypeError, match="`client` must be a distributed.Client"):
        ml.integrate(smooth, [(0, 1)], n=100, client="tcp://localhost:8786")
    with pytest.raises(ValueError, match="`points` cannot be used with `client`"):
        ml.integrate(smooth, [(0, 1)], points=np.array([[0.5]]), client=client)
    with pytest.raises(ValueError, match="`f` must be callable"):
        ml.integrate(42, [(0, 1)], client=client)
    with pytest.raises(ValueError, match="replicates"):
        ml.integrate(smooth, [(0, 1)], method="sobol", replicates=1, client=client)
    with pytest.raises(ValueError, match="domain"):
        ml.integrate(smooth, [(1, 0)], client=client)
    closed = distributed.Client(client.scheduler.address)
    closed.close()
    with pytest.raises(ValueError, match="`client` is closed"):
        ml.integrate(smooth, [(0, 1)], client=closed)
