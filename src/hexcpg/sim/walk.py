"""A walk: options -> model + circuit -> physics -> trajectory -> summary."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from ..circuit import make_circuit
from ..circuit.network import Circuit
from ..control.mapping import Controller
from ..robot.builder import build_model as _build
from .options import WalkConfig, resolve
from .run import run_closed_loop, run_open_loop
from .summary import summarize
from .trajectory import Trajectory


@dataclass
class WalkResult:
    """A finished walk: its trajectory, summary, configuration and model."""

    trajectory: Trajectory
    summary: dict
    config: WalkConfig
    model: mujoco.MjModel
    circuit: Circuit


def build_model(**options) -> mujoco.MjModel:
    """The compiled MuJoCo model for these walk options (robot + terrain + physics)."""
    cfg = options if isinstance(options, WalkConfig) else resolve(**options)
    return _build(cfg.robot, cfg.terrain, cfg.physics)


def circuit_start(circuit: Circuit, cfg: WalkConfig) -> np.ndarray:
    """Circuit state when the physics starts: after ``warmup`` seconds from
    near rest (with ``seed``, the oscillator starts at a random phase)."""
    y0 = circuit.initial_state()
    if cfg.run.seed:
        rng = np.random.default_rng(cfg.run.seed)
        ang = rng.uniform(0, 2 * math.pi)
        ix = circuit.state_names.index(circuit.spec.oscillator.states[0])
        iy = circuit.state_names.index(circuit.spec.oscillator.states[1])
        r = y0[ix]
        y0[ix], y0[iy] = r * math.cos(ang), r * math.sin(ang)
    if cfg.run.warmup <= 0:
        return y0
    sol = circuit.integrate(cfg.run.warmup, rtol=cfg.run.rtol, atol=cfg.run.atol,
                            sample_rate=1.0 / cfg.run.warmup, y0=y0)
    return sol.y[:, -1].copy()


@lru_cache(maxsize=16)
def _cached_model(robot, terrain, physics) -> mujoco.MjModel:
    # sweeps walk many points on one model; MuJoCo only reads it while stepping
    return _build(robot, terrain, physics)


def make_updater(cfg: WalkConfig):
    """What changes the circuit (and mapping) during the walk, if anything."""
    from .schedule import ScheduleUpdater, TurnUpdater
    if cfg.schedule:
        return ScheduleUpdater(cfg.schedule, cfg.circuit.get("circuit", "reference"), cfg.circuit, cfg.retune)
    if cfg.turn_schedule:
        return TurnUpdater(cfg.turn_at, cfg.circuit.get("turn_mode", "amplitude"))
    return None


def simulate(cfg: WalkConfig, progress: bool = False) -> WalkResult:
    model = _cached_model(cfg.robot, cfg.terrain, cfg.physics)
    circuit = make_circuit(**cfg.circuit)
    controller = Controller(circuit, cfg.mapping, cfg.robot)
    y_start = circuit_start(circuit, cfg)
    mode = "open" if cfg.run.mode == "auto" else cfg.run.mode  # nothing feeds back yet
    runner = run_open_loop if mode == "open" else run_closed_loop
    t0 = time.perf_counter()
    traj = runner(model, circuit, controller, y_start, cfg.run.duration, cfg.run.sample_rate,
                  cfg.run.rtol, cfg.run.atol, progress=progress,
                  ground=(cfg.terrain.height_at, cfg.robot.tibia_radius), updater=make_updater(cfg))
    wall = time.perf_counter() - t0
    summary = summarize(traj, cfg, circuit, mass=float(model.body_mass.sum()))
    summary["run"] = {"mode": mode, "wall_time_s": round(wall, 4),
                      "real_time_factor": round(cfg.run.duration / wall, 2) if wall > 0 else None}
    return WalkResult(traj, summary, cfg, model, circuit)


def walk(out: str | Path | None = None, *, progress: bool = False, **options) -> WalkResult:
    """Simulate the robot walking; with ``out``, also write trajectory.csv,
    summary.json, path.png, the gait analysis and (unless video=False) walk.mp4.
    Options are those of ``hexcpg walk`` (see :data:`hexcpg.sim.options.OPTIONS`)."""
    cfg = resolve(**options)
    result = simulate(cfg, progress=progress)
    if out is not None:
        from .outputs import write_outputs
        write_outputs(result, Path(out), progress=progress)
    return result
