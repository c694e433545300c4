"""What the feedback costs: each controller's 20 s walk against the bare
physics of the same terrain, side by side in one run.

Per terrain (flat and the four seeded fields at their default difficulty,
terrain seed 0): the closed-loop walk of each controller (cpg, hybrid,
rules; circuit or rules, mapping, reflexes and recording, all in the C
loop) against a bare ``mujoco.rollout`` of the same model for the same
steps, replaying the hybrid walk's own recorded targets (held over each
sample), so the physics meets the same contacts.  Target: hybrid / bare
<= 1.3.  The circuit's 5 s warm-up before the physics is excluded (the
bare run has none); best of 3 each.

    .venv/bin/python benchmarks/bench_controllers.py
"""
from __future__ import annotations

import hexcpg  # first: it selects MuJoCo's headless OpenGL backend before mujoco loads

import mujoco
import numpy as np
from mujoco import rollout
from hexcpg.sim.config import resolve
from hexcpg.sim.physics import initial_data
from hexcpg.sim.walk import make_simulation

from bench_walk import best_of  # the same timing rule as the walk benchmark (this folder is on sys.path)

DURATION = 20.0
TERRAINS = ("flat", "gaps", "blocks", "mixed", "rough")


def timed_walk(terrain: str, controller: str):
    field = {} if terrain == "flat" else {"terrain_seed": 0}
    cfg = resolve(gait="tripod", controller=controller, terrain=terrain, duration=DURATION, video=False, **field)
    sim, _ = make_simulation(cfg)
    y_start = sim.controller.warm_start(sim.warmup, sim.seed)
    sim.controller.warm_start = lambda warmup, seed: y_start.copy()
    sim.run(DURATION, mode="closed")  # warm caches
    return best_of(lambda: sim.run(DURATION, mode="closed")), sim


def bare(sim, traj) -> float:
    model = sim.model
    n_steps, every = sim.samples(DURATION)
    targets = np.hstack([traj.hip_target, traj.foot_target])
    ctrl = np.repeat(targets[1:], every, axis=0)[:n_steps][None]
    d = initial_data(model, targets[0])
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.zeros(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, d, state0, spec)
    data = [mujoco.MjData(model)]
    run = lambda: rollout.rollout(model, data, state0, ctrl, nstep=n_steps)  # noqa: E731
    run()
    return best_of(run)


def main() -> None:
    print(f"{DURATION:g} s walks, tripod preset; ms per walk (best of 3) and ratio to the bare rollout")
    print(f"{'terrain':8s} {'bare':>8s} {'cpg':>8s} {'hybrid':>8s} {'rules':>8s}  hybrid/bare (target <= 1.3)")
    worst = 0.0
    for terrain in TERRAINS:
        times = {}
        for controller in ("cpg", "hybrid", "rules"):
            times[controller], sim = timed_walk(terrain, controller)
            if controller == "hybrid":
                traj = sim.run(DURATION, mode="closed")
                t_bare = bare(sim, traj)
        ratio = times["hybrid"] / t_bare
        worst = max(worst, ratio)
        print(f"{terrain:8s} {t_bare * 1e3:8.1f} {times['cpg'] * 1e3:8.1f} {times['hybrid'] * 1e3:8.1f} "
              f"{times['rules'] * 1e3:8.1f}  {ratio:.3f}  (cpg {times['cpg'] / t_bare:.3f}, "
              f"rules {times['rules'] / t_bare:.3f})")
    print(f"worst hybrid/bare ratio: {worst:.3f} ({'meets' if worst <= 1.3 else 'misses'} the 1.3 target)")


if __name__ == "__main__":
    main()
