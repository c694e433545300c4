"""Many open-loop walks on one model in one mujoco.rollout call: MuJoCo's
own thread pool steps them side by side, as a bare rollout benchmark does,
with no Python between the steps.

Each walk gives the same trajectory as `OpenLoop.run` walking it
alone: one call over the whole duration continues exactly as the single
walk's one-second calls do (full physics state and warm start carried).
"""
from __future__ import annotations

import threading

import numpy as np

from .simulation import OpenLoopJob
from ..core.lazy import lazy_import

mujoco = lazy_import("mujoco")
rollout = lazy_import("mujoco.rollout")

#: The largest state + sensor output of one rollout call [bytes]; bigger
#: groups are split.
MAX_OUTPUT_BYTES = 256 * 2**20

_local = threading.local()


def _thread_data(model: mujoco.MjModel, threads: int) -> list[mujoco.MjData]:
    """Scratch MjData for rollout's threads, kept per calling thread and model."""
    cache = getattr(_local, "data", None)
    if cache is None or cache[0] is not model or len(cache[1]) < threads:
        cache = (model, [mujoco.MjData(model) for _ in range(threads)])
        _local.data = cache
    return cache[1][:threads]


def output_bytes(model: mujoco.MjModel, n_steps: int) -> int:
    """Bytes of rollout output one walk of n_steps needs."""
    nstate = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    return 8 * n_steps * (nstate + model.nsensordata)


def rollout_many(model: mujoco.MjModel, jobs: list[OpenLoopJob], threads: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(states, sensors) after every step of each job; jobs of one length
    share a call (split to stay under MAX_OUTPUT_BYTES)."""
    out: list[tuple[np.ndarray, np.ndarray] | None] = [None] * len(jobs)
    by_length: dict[int, list[int]] = {}
    for i, j in enumerate(jobs):
        by_length.setdefault(j.n_steps, []).append(i)
    for n_steps, idx in by_length.items():
        per_call = max(1, MAX_OUTPUT_BYTES // max(1, output_bytes(model, n_steps)))
        for k in range(0, len(idx), per_call):
            part = idx[k:k + per_call]
            init = np.stack([jobs[i].state0 for i in part])
            warm = np.stack([jobs[i].warm0 for i in part])
            ctrl = np.stack([jobs[i].ctrl[:n_steps] for i in part])
            st, sd = rollout.rollout(model, _thread_data(model, min(threads, len(part))), init, ctrl,
                                     nstep=n_steps, initial_warmstart=warm, chunk_size=1)
            for r, i in enumerate(part):
                out[i] = (st[r], sd[r])
    return out  # type: ignore[return-value]
