"""A staircase: ``steps`` steps up from terrain_start, then a flat top."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.options import option
from .base import HALF_WIDTH, OBSTACLE_RGBA, OBSTACLE_RGBA_ALT, Arena
from ...core.lazy import lazy_import

mujoco = lazy_import("mujoco")


@dataclass(frozen=True, kw_only=True)
class Steps(Arena):
    name = "steps"
    description = "a staircase, then a flat top"

    step_height: float = option(0.02, unit="m", help="height of each step", low=0.0, high=0.2)
    step_depth: float = option(0.25, unit="m", help="depth of each step", low=0.0, low_open=True, high=10.0)
    steps: int = option(4, unit="-", help="number of steps", low=1, high=100)

    def add_obstacles(self, spec: mujoco.MjSpec, contact: dict) -> None:
        if self.step_height <= 0:
            return
        for i in range(self.steps):
            top = (i + 1) * self.step_height
            depth = self.step_depth + (self.landing if i == self.steps - 1 else 0.0)
            x0 = self.terrain_start + i * self.step_depth
            rgba = OBSTACLE_RGBA_ALT if i % 2 else OBSTACLE_RGBA  # alternate, so each step shows
            self.add_box(spec, contact, f"step{i}", [x0 + 0.5 * depth, 0, 0.5 * top],
                         [0.5 * depth, HALF_WIDTH, 0.5 * top], rgba=rgba)

    @property
    def top_height(self) -> float:
        return self.steps * self.step_height

    @property
    def top_start(self) -> float:
        return self.terrain_start + (self.steps - 1) * self.step_depth

    @property
    def has_goal(self) -> bool:
        return True

    def height_at(self, x, y=None) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        k = np.floor((x - self.terrain_start) / self.step_depth) + 1
        h = np.clip(k, 0, self.steps) * self.step_height
        return np.where(x > self.top_start + self.step_depth + self.landing, 0.0, h)
