"""A finished walk as one object: simulation, analysis and summary."""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import mujoco

from ..analysis.results import WalkAnalysis, analyze_walk
from ..circuit import Circuit
from ..circuit.spec import silent_legs
from ..core.trajectory import Trajectory
from ..sim.config import WalkConfig
from ..sim.walk import SimResult, simulate
from .versions import software_versions


@dataclass
class WalkResult:
    """A finished walk: its trajectory, analysis, summary, configuration and model."""

    trajectory: Trajectory
    analysis: WalkAnalysis
    summary: dict
    config: WalkConfig
    model: mujoco.MjModel
    circuit: Circuit

    def __repr__(self) -> str:
        s = self.summary
        return (f"WalkResult({s['parameters']['circuit']['circuit']}, gait {self.config.gait}, "
                f"{self.config.run.duration:g} s, {s['mean_forward_speed_m_s']:.4f} m/s, "
                f"class {self.analysis.gait_class})")


log = logging.getLogger("hexcpg")
#: Fewer trajectory samples per stride than this and contact events alias.
MIN_SAMPLES_PER_STRIDE = 20


def run_warnings(cfg: WalkConfig, circuit: Circuit) -> list[str]:
    """Settings that run but cannot mean what was asked: legs that never
    step, a sample rate too low to resolve the steps."""
    out = silent_legs(circuit.spec)
    freq = circuit.spec.oscillator.omega / (2 * math.pi)
    per_stride = cfg.run.sample_rate / freq
    if per_stride < MIN_SAMPLES_PER_STRIDE:
        out.append(f"sample_rate {cfg.run.sample_rate:g} Hz records {per_stride:.3g} samples per stride at "
                   f"{freq:.3g} Hz: contacts alias and the gait analysis cannot be trusted; use at least "
                   f"{MIN_SAMPLES_PER_STRIDE * freq:.3g} Hz")
    return out


def build_summary(r: SimResult, a: WalkAnalysis) -> dict:
    """summary.json's content: the configuration, the software, the motion,
    falls, the gait's headline numbers, climbing and how the run went."""
    cfg = r.config
    s = {"parameters": cfg.tables(), "circuit_resolved": r.circuit.options, "circuit_name": r.circuit.name,
         "versions": software_versions(), **a.motion, **a.fall_block(),
         "target_phases_deg": r.circuit.targets, "robot_mass_kg": float(r.model.body_mass.sum()),
         "gait": a.short()}
    if a.climb:
        s["climb"] = a.climb
    s["mujoco_warnings"] = r.trajectory.meta.get("mujoco_warnings", [])
    s["warnings"] = run_warnings(cfg, r.circuit)
    if "circuit_solver" in r.trajectory.meta:
        s["circuit_solver"] = r.trajectory.meta["circuit_solver"]
    wall = r.wall_time_s
    s["run"] = {"mode": r.mode, "wall_time_s": round(wall, 4),
                "real_time_factor": round(cfg.run.duration / wall, 2) if wall > 0 else None}
    return s


def run_walk(cfg: WalkConfig, progress: bool = False) -> WalkResult:
    r = simulate(cfg, progress=progress)
    for w in run_warnings(cfg, r.circuit):
        log.warning(w)
    a = analyze_walk(r.trajectory, cfg, r.circuit.targets, float(r.model.body_mass.sum()))
    return WalkResult(r.trajectory, a, build_summary(r, a), cfg, r.model, r.circuit)
