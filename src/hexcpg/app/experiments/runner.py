"""Running an experiment's points: local processes or a Dask cluster.

Workers only compute; the parent process alone writes the store, each
result in its own transaction as it arrives, so an interrupted sweep keeps
every finished point and a rerun computes only the missing ones.
"""
from __future__ import annotations

import ctypes
import multiprocessing as mp
import signal
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from ...analysis.metrics import metric_values
from ...core.errors import HexcpgError
from ...core.progress import bar_disabled
from ...sim.config import resolve
from ..runs import run_walk
from .spec import Experiment, point_id
from .store import ResultStore


def evaluate_point(options: dict, keep_dir: str | None = None) -> dict:
    """Walk one point and return its status and metrics (no store access)."""
    t0 = time.perf_counter()
    try:
        r = run_walk(resolve(**options))
    except HexcpgError as e:
        return {"status": "failed", "error": str(e), "metrics": {"wall_s": time.perf_counter() - t0}}
    except Exception as e:  # noqa: BLE001 - any failure of one point is that point's result
        return {"status": "failed", "error": f"{type(e).__name__}: {e}", "metrics": {"wall_s": time.perf_counter() - t0}}
    a = r.analysis
    error = None if a.gait else f"gait analysis: {a.gait_error}"
    if keep_dir:
        r.trajectory.to_csv(Path(keep_dir) / f"{point_id(options)}.csv")
    m = metric_values(a)
    if a.gait and r.config.schedule:  # the series is only worth storing for scheduled walks
        m["class_over_time"] = a.gait["class_over_time"]
    m["wall_s"] = time.perf_counter() - t0
    return {"status": "ok", "error": error, "metrics": m}


def _die_with_parent() -> None:
    """A pool worker ends when the sweep's process dies (Linux), instead of
    living on as an orphan."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, ctypes.c_ulong(int(signal.SIGTERM)), 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # not Linux: the pool's own shutdown still applies
        return
    parent = mp.parent_process()
    # the parent may have died while this worker was importing, before the
    # death signal was armed: then nobody would ever send it
    if parent is not None and os.getppid() != parent.pid:
        os._exit(1)


def _bar(total: int, done: int, enabled: bool):
    from tqdm import tqdm
    return tqdm(total=total, initial=done, unit="pt", disable=bar_disabled(enabled), smoothing=0.1,
                bar_format="{l_bar}{bar}| {n}/{total} points [{elapsed}<{remaining}, {rate_fmt}]")


def run_sweep(exp: Experiment, out: Path, *, workers: int | None = None, scheduler: str | None = None,
              dask: bool = False, keep_trajectories: bool = False, progress: bool = True) -> dict:
    """Run every point of ``exp`` not yet in ``out``'s store."""
    store = ResultStore(out)
    store.attach(exp)
    done = store.done_ids()
    ids = exp.point_ids
    pending = [(pid, p) for pid, p in zip(ids, exp.points) if pid not in done]
    keep = None
    if keep_trajectories:
        keep = str(Path(out) / "trajectories")
        os.makedirs(keep, exist_ok=True)
    workers = workers or os.cpu_count() or 1
    # one process per core: keep each worker's BLAS/OpenMP to one thread, or the
    # small linear algebra of the metrics oversubscribes the cores
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    bar = _bar(len(ids), len(ids) - len(pending), progress)
    t0 = time.perf_counter()
    n_new = 0
    try:
        if pending and (scheduler or dask):
            n_new = _run_dask(pending, store, bar, keep, scheduler, workers)
        elif pending and workers == 1:
            for pid, p in pending:
                n_new += store.record(pid, evaluate_point(p, keep))
                bar.update(1)
        elif pending:
            ctx = mp.get_context("spawn")  # workers start clean (no inherited threads or GL state)
            with ProcessPoolExecutor(max_workers=min(workers, len(pending)), mp_context=ctx,
                                     initializer=_die_with_parent) as ex:
                futs = {ex.submit(evaluate_point, p, keep): pid for pid, p in pending}
                try:
                    for f in as_completed(futs):
                        n_new += store.record(futs[f], f.result())
                        bar.update(1)
                except BaseException:
                    ex.shutdown(wait=False, cancel_futures=True)
                    raise
    finally:
        bar.close()
        total = store.count()
        store.close()
    return {"points": len(ids), "already_done": len(ids) - len(pending), "ran": n_new, "recorded": total,
            "wall_s": time.perf_counter() - t0}


def _run_dask(pending, store, bar, keep, scheduler, workers) -> int:
    from distributed import Client, LocalCluster
    from distributed import as_completed as dask_completed

    cluster = None
    if scheduler:
        try:
            client = Client(scheduler, timeout=30)
        except (OSError, TimeoutError) as e:
            raise HexcpgError(f"cannot reach the Dask scheduler at {scheduler}: {e}") from None
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    n_new = 0
    try:
        futs = [client.submit(evaluate_point, p, keep, key=f"hexcpg-point-{pid}", pure=False) for pid, p in pending]
        owner = {f.key: pid for f, (pid, _p) in zip(futs, pending)}
        for f, res in dask_completed(futs, with_results=True):
            n_new += store.record(owner[f.key], res)
            bar.update(1)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return n_new
