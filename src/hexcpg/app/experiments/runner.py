"""Running an experiment's points: in this process, or on a Dask cluster.

Locally with N workers: N processes (forked where that is safe, so they
start in milliseconds with everything imported; they die with the sweep),
a point per task, each prepared, stepped in one mujoco.rollout call and
analysed by its worker.  With one worker everything runs in this process,
in batches whose physics shares one rollout call; each Dask task is such a
batch.  Only this process writes the store, a group of points per
transaction; a point is reported done once its group has committed, so an
interrupted sweep keeps every point it reported and a rerun computes only
the missing ones.
"""
from __future__ import annotations

import asyncio
import contextlib
import ctypes
import logging
import importlib.util
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from collections.abc import Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from ...core.errors import HexcpgError
from ...core.files import write_text
from ...core.folders import check_inside, check_writable
from ...core.progress import bar_disabled
from .points import evaluate_batch, evaluate_point
from .spec import Experiment
from .store import ResultStore

__all__ = ["evaluate_point", "run_sweep"]

log = logging.getLogger("hexcpg")

#: Points per worker in one commit (at most 0.5 s apart), and in one batch with one worker.
BATCH_PER_THREAD = 8
#: Points per Dask task: few, so no worker idles long at the end of a sweep.
DASK_BATCH = 2


def _bar(total: int, done: int, enabled: bool):
    from tqdm import tqdm
    tqdm.monitor_interval = 0  # no monitor thread: the pool's workers are forked from a single thread
    return tqdm(total=total, initial=done, unit="pt", disable=bar_disabled(enabled), smoothing=0.1,
                bar_format="{l_bar}{bar}| {n}/{total} points [{elapsed}<{remaining}, {rate_fmt}]")


def run_sweep(exp: Experiment, out: Path, *, workers: int | None = None, scheduler: str | None = None,
              dask: bool = False, keep_trajectories: bool = False, progress: bool = True) -> dict:
    """Run every point of ``exp`` not yet in ``out``'s store."""
    out = check_writable(Path(out))
    store = ResultStore(out)
    try:
        store.attach(exp)
        if exp.source_text is not None:  # the experiment as run, beside its results
            write_text(out / "experiment.toml", exp.source_text)
        done = store.done_ids()
    except BaseException:
        store.close()
        raise
    ids = exp.point_ids
    pending = Pending(exp, [i for i, pid in enumerate(ids) if pid not in done])
    keep = None
    if keep_trajectories:
        keep = str(check_inside(out, out / "trajectories"))
        try:
            os.makedirs(keep, exist_ok=True)
        except OSError as e:
            store.close()
            raise HexcpgError(f"cannot make {keep}: {e.strerror or e}") from None
    workers = workers or os.cpu_count() or 1
    # Dask's worker processes, one per core: each keeps its BLAS/OpenMP to one
    # thread, or the small linear algebra of the metrics oversubscribes the cores
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    bar = _bar(len(ids), len(ids) - len(pending), progress)
    t0 = time.perf_counter()
    n_new = 0
    cost = Cost()
    finished = False
    try:
        if pending and (scheduler or dask):
            n_new = _run_dask(pending, store, bar, keep, scheduler, workers, cost)
        elif pending:
            n_new = _run_local(pending, store, bar, keep, workers, cost)
        finished = True
    finally:
        bar.close()
        store.close(finished=finished)
    total = recorded_on_disk(out, store)
    wall = time.perf_counter() - t0
    return {"points": len(ids), "already_done": len(ids) - len(pending), "ran": n_new, "recorded": total,
            "wall_s": wall, "cost_s": cost.totals(wall)}


def recorded_on_disk(out: Path, written: ResultStore) -> int:
    """How many results the store on disk holds, read through a new
    connection after the sweep closed its own: what "recorded" reports."""
    written.check_present()
    check = ResultStore(out, readonly=True)
    try:
        return check.count()
    finally:
        check.close()


class Pending(Sequence):
    """The (point id, options) still to run, each built when it is submitted."""

    def __init__(self, exp: Experiment, index: list[int]):
        self._ids, self._points, self._index = exp.point_ids, exp.points, index

    def __len__(self) -> int:
        return len(self._index)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [(self._ids[j], self._points[j]) for j in self._index[i]]
        j = self._index[i]
        return self._ids[j], self._points[j]


#: Tasks in flight per worker: enough to keep every worker busy, few enough
#: that a 100000-point sweep never holds all its points at once.
IN_FLIGHT_PER_WORKER = 4


class Cost:
    """Where a sweep's time went, summed over its points [s]."""

    def __init__(self):
        self.parts = {"prepare": 0.0, "physics": 0.0, "analysis": 0.0, "walk": 0.0, "store": 0.0}

    def add(self, results: list[tuple[str, dict]]) -> None:
        for _pid, r in results:
            for k, v in r.get("timing", {}).items():
                self.parts[k] = self.parts.get(k, 0.0) + v

    def totals(self, wall: float) -> dict:
        return {**self.parts, "wall": wall}


def _commit(store: ResultStore, results: list[tuple[str, dict]], bar, cost: Cost) -> int:
    t0 = time.perf_counter()
    n = store.record_many(results)
    cost.parts["store"] += time.perf_counter() - t0
    cost.add(results)
    bar.update(len(results))  # reported only now that they are durable
    return n


def _die_with_parent() -> None:
    """A pool worker ends when the sweep's process dies (Linux), instead of
    living on as an orphan."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, ctypes.c_ulong(int(signal.SIGTERM)), 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # not Linux: the pool's own shutdown still applies
        return
    parent = mp.parent_process()
    # the parent may have died before the death signal was armed: then nobody would send it
    if parent is not None and os.getppid() != parent.pid:
        os._exit(1)


def _pool_context():
    """fork where it is safe (Linux, this process single-threaded): workers
    start in milliseconds with everything already imported; else spawn."""
    if "fork" in mp.get_all_start_methods() and threading.active_count() == 1:
        return mp.get_context("fork")
    return mp.get_context("spawn")


def _run_local(pending, store, bar, keep, workers, cost: Cost) -> int:
    size = BATCH_PER_THREAD * workers
    n_new = 0
    if workers == 1:  # one core: everything in turn, in this process
        for i in range(0, len(pending), size):
            n_new += _commit(store, evaluate_batch(pending[i:i + size], keep, 1), bar, cost)
        return n_new
    # one point per task: a worker never waits for another at the end of a batch;
    # at most IN_FLIGHT_PER_WORKER tasks per worker submitted at a time
    done: list[tuple[str, dict]] = []
    last = time.perf_counter()
    window = IN_FLIGHT_PER_WORKER * workers
    with ProcessPoolExecutor(max_workers=min(workers, len(pending)), mp_context=_pool_context(),
                             initializer=_die_with_parent) as ex:
        try:
            nxt, running = 0, set()
            while nxt < len(pending) or running:
                while nxt < len(pending) and len(running) < window:
                    # a worker that died since the last wait breaks the pool here too, not only in result()
                    running.add(ex.submit(evaluate_batch, [pending[nxt]], keep, 1))
                    nxt += 1
                finished, running = wait(running, return_when=FIRST_COMPLETED)
                broken = None
                for f in finished:  # every point that did finish is kept, before a broken pool is reported
                    try:
                        done += f.result()
                    except BrokenProcessPool as e:
                        broken = e
                if broken is not None:
                    raise broken
                if len(done) >= size or time.perf_counter() - last > 0.5 or not (running or nxt < len(pending)):
                    n_new += _commit(store, done, bar, cost)
                    done, last = [], time.perf_counter()
        except BrokenProcessPool:
            ex.shutdown(wait=False, cancel_futures=True)
            n_new += _commit(store, done, bar, cost)  # what finished before stays recorded
            raise HexcpgError(f"a sweep worker process died (killed, or out of memory); the "
                              f"{store.count()} points recorded so far are kept: rerun the same command "
                              "to compute the rest") from None
        except BaseException:
            ex.shutdown(wait=False, cancel_futures=True)
            raise
    return n_new


#: Dask's periodic work, slowed: on a busy 2-core machine its default ticks,
#: memory and system monitors and profiler take several % of the cores.
QUIET_DASK = {"distributed.admin.tick.interval": "500ms", "distributed.worker.memory.monitor-interval": "2s",
              "distributed.admin.system-monitor.interval": "5s", "distributed.worker.profile.enabled": False}


def _need_dask() -> None:
    for module in ("dask", "distributed"):
        try:
            found = importlib.util.find_spec(module) is not None and sys.modules.get(module, True) is not None
        except (ImportError, ValueError):
            found = False
        if not found:
            raise HexcpgError("--dask and --scheduler need Dask: pip install 'hexcpg[dask]'")


def local_cluster(workers: int):
    """A local Dask cluster for sweeps: a process per worker, one thread each."""
    _need_dask()
    import dask
    from distributed import LocalCluster
    with dask.config.set(QUIET_DASK):  # read when the workers start
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)


def _dask_result(future) -> list[tuple[str, dict]]:
    """A task's (point id, result) list, or an error naming what the cluster
    returned instead (a lost scheduler gives an exception, not results)."""
    results = future.result()  # a lost scheduler or worker raises here
    if not isinstance(results, list):
        raise HexcpgError(f"a Dask task returned {type(results).__name__} instead of results; the points "
                          "recorded so far are kept: rerun the same command to compute the rest")
    return results


def _run_dask(pending, store, bar, keep, scheduler, workers, cost: Cost) -> int:
    _need_dask()
    from distributed import Client
    from distributed import as_completed as dask_completed

    if not log.isEnabledFor(logging.DEBUG):  # its own tracebacks on a lost scheduler: the error below says it once
        for name in ["distributed", *(n for n in logging.root.manager.loggerDict if n.startswith("distributed."))]:
            logging.getLogger(name).setLevel(logging.CRITICAL)
    cluster = None
    if scheduler:
        try:
            client = Client(scheduler, timeout=30)
        except (OSError, TimeoutError) as e:
            raise HexcpgError(f"cannot reach the Dask scheduler at {scheduler}: {e}") from None
    else:
        cluster = local_cluster(workers)
        client = Client(cluster)
    n_new = 0
    try:
        starts = iter(range(0, len(pending), DASK_BATCH))

        def submit(i: int):
            chunk = pending[i:i + DASK_BATCH]
            return client.submit(evaluate_batch, chunk, keep, 1, key=f"hexcpg-points-{chunk[0][0]}", pure=False)

        try:  # at most IN_FLIGHT_PER_WORKER tasks per worker on the cluster at a time
            cores = max(workers, sum(w.get("nthreads", 1) for w in client.scheduler_info().get("workers", {}).values()))
            queue = dask_completed([submit(i) for _n, i in zip(range(IN_FLIGHT_PER_WORKER * cores), starts)])
            for f in queue:
                n_new += _commit(store, _dask_result(f), bar, cost)
                i = next(starts, None)
                if i is not None:
                    queue.add(submit(i))
        except HexcpgError:
            raise
        except (Exception, asyncio.CancelledError) as e:  # noqa: BLE001 - points never raise: the cluster failed
            raise HexcpgError(f"the Dask cluster failed ({type(e).__name__}: {e}); the {store.count()} points "
                              "recorded so far are kept: rerun the same command to compute the rest") from None
    finally:
        with contextlib.suppress(Exception, asyncio.CancelledError):  # a dead scheduler cannot be told goodbye
            client.close(timeout=5)
        if cluster is not None:
            cluster.close()
    return n_new
