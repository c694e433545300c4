"""A ramp: a slope from terrain_start, then a flat top."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...core.options import option
from .base import HALF_WIDTH, Arena
from ...core.lazy import lazy_import

mujoco = lazy_import("mujoco")

#: Thickness of the ramp's board [m].
THICKNESS = 0.05


def _axis_quat(axis, angle) -> list[float]:
    q = np.zeros(4)
    mujoco.mju_axisAngle2Quat(q, np.asarray(axis, dtype=float), angle)
    return list(q)


@dataclass(frozen=True, kw_only=True)
class Ramp(Arena):
    name = "ramp"
    description = "a slope, then a flat top"

    slope: float = option(10.0, unit="deg", help="ramp incline", low=0.0, high=45.0, high_open=True)
    ramp_length: float = option(1.5, unit="m", help="ramp length along the slope", low=0.0, low_open=True,
                                high=100.0)

    def add_obstacles(self, spec: mujoco.MjSpec, contact: dict) -> None:
        if self.slope <= 0:
            return
        th, L = math.radians(self.slope), self.ramp_length
        # top surface from (start, 0) to the top edge; the board hangs below it
        cx = self.terrain_start + 0.5 * L * math.cos(th) + 0.5 * THICKNESS * math.sin(th)
        cz = 0.5 * L * math.sin(th) - 0.5 * THICKNESS * math.cos(th)
        self.add_box(spec, contact, "ramp", [cx, 0, cz], [0.5 * L, HALF_WIDTH, 0.5 * THICKNESS],
                     quat=_axis_quat([0, 1, 0], -th))
        h = self.top_height
        self.add_box(spec, contact, "ramp_top", [self.top_start + 0.5 * self.landing, 0, 0.5 * h],
                     [0.5 * self.landing, HALF_WIDTH, 0.5 * h])

    @property
    def top_height(self) -> float:
        return self.ramp_length * math.sin(math.radians(self.slope))

    @property
    def top_start(self) -> float:
        return self.terrain_start + self.ramp_length * math.cos(math.radians(self.slope))

    @property
    def has_goal(self) -> bool:
        return True

    def height_at(self, x, y=None) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        t = math.tan(math.radians(self.slope))
        return np.clip((x - self.terrain_start) * t, 0.0, self.top_height) * (x <= self.top_start + self.landing)
