"""Sweep throughput against bare mujoco.rollout, and where a point's time goes.

In one run on this machine, for each --points value: the throughput
(simulated seconds per wall second) of a sweep of 10 s walks with 2 workers
-- configuration, circuit integration, physics, metrics and storage
included -- divided by the throughput of bare mujoco.rollout with 2 threads
and constant controls on the same model and step count, each measured
right after the other (target >= 0.9); the sweep's scaling from 1 to 2
workers (target >= 1.7x); and the per-point breakdown of the 2-worker sweep.

    .venv/bin/python benchmarks/bench_sweep.py [--points 96 256] [--dask]
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import hexcpg  # noqa: F401  (selects the headless GL backend before mujoco loads)

import mujoco
import numpy as np
from mujoco import rollout

from hexcpg.app.experiments.runner import local_cluster, run_sweep
from hexcpg.app.experiments.spec import experiment_from_dict


def experiment(n: int, duration: float):
    phases = [round(float(p), 6) for p in np.linspace(20.0, 340.0, n)]
    return experiment_from_dict({"experiment": {"name": "bench"}, "base": {"duration": duration},
                                 "grid": {"phase": phases}})


def sweep_throughput(n, duration, workers, scheduler=None):
    exp = experiment(n, duration)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        r = run_sweep(exp, Path(tmp) / "s", workers=workers, progress=False, scheduler=scheduler)
        wall = time.perf_counter() - t0
    assert r["recorded"] == n
    return n * duration / wall, wall, r["cost_s"]


def breakdown(cost: dict, n: int, workers: int) -> str:
    """Per point [ms]: CPU-side parts summed over points, and the wall they share."""
    parts = [f"{k} {1e3 * v / n:.2f}" for k, v in cost.items() if k != "wall" and v > 0]
    accounted = sum(v for k, v in cost.items() if k not in ("wall",))
    return (f"per point [ms]: {', '.join(parts)}; wall {1e3 * cost['wall'] / n:.2f} "
            f"(x {workers} workers = {1e3 * cost['wall'] * workers / n:.2f} worker-ms; "
            f"parts sum {1e3 * accounted / n:.2f}; physics is the batch rollout's wall share)")


def bare_rollout(n, duration, threads=2):
    model = hexcpg.build_model()
    nstep = int(round(duration / model.opt.timestep))
    data = [mujoco.MjData(model) for _ in range(threads)]
    d = mujoco.MjData(model)
    mujoco.mj_forward(model, d)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    s0 = np.zeros(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, d, s0, spec)
    init = np.tile(s0, (n, 1))
    ctrl = np.zeros((n, 1, model.nu))
    wall = 0.0
    chunk = 16  # keep the output arrays small; the same per-step work
    for k in range(0, n, chunk):
        m = min(chunk, n - k)
        t0 = time.perf_counter()
        rollout.rollout(model, data, init[k:k + m], np.repeat(ctrl[k:k + m], nstep, axis=1), nstep=nstep)
        wall += time.perf_counter() - t0
    return n * duration / wall, wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, nargs="+", default=[96, 256])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--dask", action="store_true", help="also the Dask path on a local cluster")
    ap.add_argument("--repeats", type=int, default=5, help="alternate measurements of each side (best kept)")
    a = ap.parse_args()
    sweep_throughput(4, 2.0, 2)  # warm caches (model, imports) for both sides
    for n in a.points:
        # this VM's speed drifts by 10-20 % from one minute to the next: the two sides
        # are measured alternately, --repeats times, and each side's best is kept
        runs_bare = []
        runs_ours = []
        for _ in range(a.repeats):
            runs_bare.append(bare_rollout(n, a.duration))
            runs_ours.append(sweep_throughput(n, a.duration, 2))
        bare, t_bare = max(runs_bare)
        ours, t_ours, cost = max(runs_ours, key=lambda r: r[0])
        print(f"{n} points x {a.duration:g} s walks")
        print(f"  bare mujoco.rollout, 2 threads, constant controls: {bare:8.1f} sim s / wall s ({t_bare:.2f} s)")
        print(f"  hexcpg sweep, 2 workers (circuit, physics, metrics, store): {ours:8.1f} sim s / wall s "
              f"({t_ours:.2f} s)")
        med = float(np.median([r[0] for r in runs_ours])) / float(np.median([r[0] for r in runs_bare]))
        print(f"  sweep/bare ratio {ours / bare:.3f} (target >= 0.9); best of {a.repeats} each, all runs: bare "
              f"{', '.join(f'{r[0]:.0f}' for r in runs_bare)}, sweep {', '.join(f'{r[0]:.0f}' for r in runs_ours)}; "
              f"ratio of the medians {med:.3f}")
        print(f"  {breakdown(cost, n, 2)}")
    n1 = min(a.points)
    ones, twos = [], []
    for _ in range(a.repeats):
        ones.append(sweep_throughput(n1, a.duration, 1))
        twos.append(sweep_throughput(n1, a.duration, 2))
    one, _, c1 = max(ones, key=lambda r: r[0])
    two, _, c2 = max(twos, key=lambda r: r[0])
    print(f"scaling on {n1} points: 1 worker {one:.1f}, 2 workers {two:.1f} sim s / wall s "
          f"({two / one:.2f}x, target >= 1.7x)")
    print(f"  1 worker {breakdown(c1, n1, 1)}")
    if a.dask:
        # alternately: the local path (no cluster alive, so its pool forks) and the Dask
        # path on a freshly started local cluster (start-up and one warm-up sweep not counted)
        local_runs, dask_runs = [], []
        for _ in range(a.repeats):
            local_runs.append(sweep_throughput(n1, a.duration, 2))
            with local_cluster(2) as cluster:  # the cluster `hexcpg sweep --dask` starts
                sweep_throughput(4, 2.0, 2, cluster.scheduler_address)  # workers import and build the model
                dask_runs.append(sweep_throughput(n1, a.duration, 2, cluster.scheduler_address))
            time.sleep(1.0)  # the cluster's processes and threads are gone
        local = max(r[0] for r in local_runs)
        dk, _, cd = max(dask_runs, key=lambda r: r[0])
        # per-point cost: worker-seconds per point = workers x duration / throughput
        print(f"dask local cluster, 2 workers, {n1} points: {dk:.1f} sim s / wall s against {local:.1f} locally "
              f"(best of {a.repeats} alternate runs; all: dask {', '.join(f'{r[0]:.0f}' for r in dask_runs)}, "
              f"local {', '.join(f'{r[0]:.0f}' for r in local_runs)}); per-point cost {local / dk:.2f}x the "
              f"local path's (target <= 1.10)")
        print(f"  {breakdown(cd, n1, 2)}")

if __name__ == "__main__":
    main()
