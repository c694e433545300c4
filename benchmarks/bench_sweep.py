"""Sweep throughput against bare mujoco.rollout.

In one run on this machine: the throughput (simulated seconds per wall
second) of a 256-point sweep of 10 s walks with 2 workers -- circuit
integration, physics, metrics and storage included -- divided by the
throughput of bare mujoco.rollout with 2 threads and constant controls on
the same model and step count (target >= 0.8); then the sweep's scaling
from 1 to 2 workers.

    .venv/bin/python benchmarks/bench_sweep.py [--points 256]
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

from hexcpg.app.experiments.runner import run_sweep
from hexcpg.app.experiments.spec import experiment_from_dict


def experiment(n: int, duration: float):
    phases = [round(float(p), 6) for p in np.linspace(20.0, 340.0, n)]
    return experiment_from_dict({"experiment": {"name": "bench"}, "base": {"duration": duration},
                                 "grid": {"phase": phases}})


def sweep_throughput(n, duration, workers):
    exp = experiment(n, duration)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        r = run_sweep(exp, Path(tmp) / "s", workers=workers, progress=False)
        wall = time.perf_counter() - t0
    assert r["recorded"] == n
    return n * duration / wall, wall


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
    ap.add_argument("--points", type=int, default=256)
    ap.add_argument("--duration", type=float, default=10.0)
    a = ap.parse_args()
    bare, t_bare = bare_rollout(a.points, a.duration)
    ours, t_ours = sweep_throughput(a.points, a.duration, 2)
    print(f"{a.points} points x {a.duration:g} s walks")
    print(f"  bare mujoco.rollout, 2 threads, constant controls: {bare:8.1f} sim s / wall s ({t_bare:.1f} s)")
    print(f"  hexcpg sweep, 2 workers (circuit, physics, metrics, store): {ours:8.1f} sim s / wall s ({t_ours:.1f} s)")
    print(f"  ratio {ours / bare:.3f} (target >= 0.8)")
    n1 = max(8, a.points // 4)
    one, _ = sweep_throughput(n1, a.duration, 1)
    two, _ = sweep_throughput(n1, a.duration, 2)
    print(f"  scaling on {n1} points: 1 worker {one:.1f}, 2 workers {two:.1f} sim s / wall s ({two / one:.2f}x)")


if __name__ == "__main__":
    main()
