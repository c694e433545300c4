"""What the Gymnasium environment costs: hexcpg/Hexapod-v0's steps per
second at a 20 Hz control period against the bare physics of the same
walk, side by side in one run.

The environment (goal task, descending commands, tripod, cpg) takes a
fixed sequence of actions that change every step (a steering sweep and a
speed sweep, so every step rebuilds the circuit for its new command), for
STEPS steps after its reset.  The bare physics is ``mujoco.rollout`` of
the same model replaying the walk's own targets at every physics step (the
walk recorded at the physics rate), from the same start: it retraces the
walk (its end state is checked).  Both take turns ROUNDS times and keep
their best.  Printed: environment steps per second, the bare physics'
rate in the same control periods per second, and their ratio (target >= 0.8);
also the bare physics run one ``mujoco.rollout`` call per control period,
as an environment steps it, and the step API alone without commands.

    .venv/bin/python benchmarks/bench_env.py
"""
from __future__ import annotations

import math
import time

import gymnasium as gym
import hexcpg
import hexcpg.envs  # noqa: F401  (registers the environment)

import numpy as np
from bare_replay import bare_replay

STEPS = 400       # 20 s at 20 Hz
ROUNDS = 21   # best of, in turns: on a shared machine the best of many rounds is each side's own cost
SEED = 7


def actions() -> np.ndarray:
    k = np.arange(STEPS)
    return np.column_stack([0.8 * np.sin(2 * math.pi * k / 160), 0.5 * np.cos(2 * math.pi * k / 120)]).astype(np.float32)


def env_run(acts: np.ndarray, **options):
    env = gym.make("hexcpg/Hexapod-v0", task="goal", options=options, max_episode_steps=10 * STEPS)
    env.reset(seed=SEED)

    def run():
        """The steps after a reset (the reset is not timed: the bare physics has none)."""
        env.reset(seed=SEED)
        t = time.perf_counter()
        for a in acts:
            env.step(a)
        run.seconds = time.perf_counter() - t
        return env
    return run


def step_run(**options):
    """The step API alone (no environment, no commands) at 20 Hz, for the same number of steps."""
    sim = hexcpg.Simulation({"gait": "tripod", "duration": 30.0, "video": False, **options}, control_period=0.05)

    def run():
        sim.reset(seed=SEED)
        t = time.perf_counter()
        for _ in range(STEPS):
            sim.step()
        run.seconds = time.perf_counter() - t
        return sim
    return run


def bare_runner(sim, per_call=None):
    """The bare rollout of a stepped walk (recorded at the physics rate), and its trajectory."""
    traj = sim.trajectory()
    return bare_replay(sim.model, traj, per_call=per_call), traj


def main() -> None:
    acts = actions()
    recorded = env_run(acts, sample_rate=500.0)().unwrapped.sim
    bare_env, traj = bare_runner(recorded)
    bare_periods, _ = bare_runner(recorded, per_call=int(round(0.05 / recorded.model.opt.timestep)))
    bare_step, traj_step = bare_runner(step_run(sample_rate=500.0)())
    walked, stepped = env_run(acts), step_run()
    gaps = [float(np.max(np.abs(walked().unwrapped.sim.trajectory().qpos[-1] - traj.qpos[-1]))),
            float(np.max(np.abs(stepped().trajectory().qpos[-1] - traj_step.qpos[-1])))]
    runs = {"env": walked, "bare env walk": bare_env, "bare per period": bare_periods, "steps": stepped,
            "bare stepped walk": bare_step}
    best = {k: math.inf for k in runs}
    for _ in range(ROUNDS):
        for name, fn in runs.items():
            t = time.perf_counter()
            fn()
            best[name] = min(best[name], getattr(fn, "seconds", time.perf_counter() - t))
    print(f"{STEPS} steps at 20 Hz, tripod; best of {ROUNDS}, in turns (the timed walks end where the ones "
          f"recorded at the physics rate for the replays end: {max(gaps):.2g} m apart)")
    env_rate, bare_rate = STEPS / best["env"], STEPS / best["bare env walk"]
    print(f"environment (goal task, both commands changing every step): {env_rate:6.0f} steps/s "
          f"({best['env'] * 1e3:.1f} ms); its bare physics {bare_rate:6.0f} control periods/s "
          f"({best['bare env walk'] * 1e3:.1f} ms, mujoco.rollout)")
    step_rate, bare_step_rate = STEPS / best["steps"], STEPS / best["bare stepped walk"]
    print(f"step API alone (no commands): {step_rate:6.0f} steps/s ({best['steps'] * 1e3:.1f} ms); its bare "
          f"physics {bare_step_rate:6.0f} ({best['bare stepped walk'] * 1e3:.1f} ms): "
          f"{step_rate / bare_step_rate:.3f} of it")
    per_period = STEPS / best["bare per period"]
    print(f"the same bare physics in one mujoco.rollout call per control period (as an environment steps it): "
          f"{per_period:6.0f} control periods/s ({best['bare per period'] * 1e3:.1f} ms); environment / that: "
          f"{env_rate / per_period:.3f}")
    ratio = env_rate / bare_rate
    print(f"environment / bare (one rollout call): {ratio:.3f} ({'meets' if ratio >= 0.8 else 'misses'} the 0.8 "
          f"target)")


if __name__ == "__main__":
    main()
