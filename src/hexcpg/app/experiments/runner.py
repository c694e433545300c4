"""Running an experiment's points: in this process, or on a Dask cluster.

Locally, points go in batches: each batch's configurations, circuits and
targets are prepared in Python, its physics runs in one mujoco.rollout call
on ``workers`` MuJoCo threads (no Python between steps, the GIL released),
and while it runs the previous batch is analysed and committed.  Only this
process writes the store, a batch per transaction; a point is reported done
once its batch has committed, so an interrupted sweep keeps every point it
reported and a rerun computes only the missing ones.  Closed-loop points
are walked whole, one at a time, in the same pipeline.
"""
from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ...core.errors import HexcpgError
from ...core.progress import bar_disabled
from .points import evaluate_batch, evaluate_point, finish, physics, prepare
from .spec import Experiment
from .store import ResultStore

__all__ = ["evaluate_point", "run_sweep"]

#: Points per MuJoCo thread in one rollout call: enough that the threads
#: stay busy to the end of a batch, few enough to pipeline.
BATCH_PER_THREAD = 8
#: Points per Dask task.
DASK_BATCH = 8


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
    # Dask's worker processes, one per core: each keeps its BLAS/OpenMP to one
    # thread, or the small linear algebra of the metrics oversubscribes the cores
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    bar = _bar(len(ids), len(ids) - len(pending), progress)
    t0 = time.perf_counter()
    n_new = 0
    cost = Cost()
    try:
        if pending and (scheduler or dask):
            n_new = _run_dask(pending, store, bar, keep, scheduler, workers, cost)
        elif pending:
            n_new = _run_local(pending, store, bar, keep, workers, cost)
    finally:
        bar.close()
        total = store.count()
        store.close()
    wall = time.perf_counter() - t0
    return {"points": len(ids), "already_done": len(ids) - len(pending), "ran": n_new, "recorded": total,
            "wall_s": wall, "cost_s": cost.totals(wall)}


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


def _run_local(pending, store, bar, keep, workers, cost: Cost) -> int:
    size = BATCH_PER_THREAD * workers
    batches = [pending[i:i + size] for i in range(0, len(pending), size)]
    n_new = 0
    if workers == 1:  # one core: no pipeline, everything in turn
        for b in batches:
            n_new += _commit(store, evaluate_batch(b, keep, 1), bar, cost)
        return n_new
    with ThreadPoolExecutor(1, thread_name_prefix="hexcpg-physics") as pool:
        prev, prev_physics = None, None
        for b in batches:
            ready = [prepare(pid, opts, keep) for pid, opts in b]  # while the previous batch's physics runs
            if prev_physics is not None:
                prev_physics.result()
            running = pool.submit(physics, ready, workers)
            if prev is not None:  # analysed while this batch's physics runs
                n_new += _commit(store, [(p.pid, finish(p, keep)) for p in prev], bar, cost)
            prev, prev_physics = ready, running
        if prev is not None:
            prev_physics.result()
            n_new += _commit(store, [(p.pid, finish(p, keep)) for p in prev], bar, cost)
    return n_new


def _run_dask(pending, store, bar, keep, scheduler, workers, cost: Cost) -> int:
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
        chunks = [pending[i:i + DASK_BATCH] for i in range(0, len(pending), DASK_BATCH)]
        futs = [client.submit(evaluate_batch, c, keep, 1, key=f"hexcpg-points-{c[0][0]}", pure=False)
                for c in chunks]
        for _f, results in dask_completed(futs, with_results=True):
            n_new += _commit(store, results, bar, cost)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return n_new
