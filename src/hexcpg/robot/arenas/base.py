"""What every arena is: a ground with friction, built into an MjSpec, with
its height under any point and its climbing goal.

An arena is a frozen dataclass whose fields are options of the [terrain]
table (declared with `hexcpg.core.options.option`).  The robot always
spawns on flat ground at x = 0 facing +x; an obstacle starts at
``terrain_start``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ...core.options import option, validate_fields
from ...core.lazy import lazy_import

mujoco = lazy_import("mujoco")

G = lazy_import("mujoco", "mjtGeom")
OBSTACLE_RGBA = (0.55, 0.5, 0.45, 1.0)
OBSTACLE_RGBA_ALT = (0.62, 0.56, 0.5, 1.0)
#: Obstacles span the path this far to each side [m].
HALF_WIDTH = 5.0


@dataclass(frozen=True, kw_only=True)
class Arena:
    """The flat ground every arena starts with."""

    name: ClassVar[str] = "arena"
    description: ClassVar[str] = ""
    #: What a walk on this arena is measured by beyond its motion and gait:
    #: "crossing" (the rough-ground benchmark's criterion: progress and
    #: whether the body crossed). Declared, never guessed from attributes.
    measures: ClassVar[frozenset[str]] = frozenset()

    terrain_start: float = option(1.0, unit="m", help="x where the obstacle begins (room for the robot "
                                  "before it)", low=0.3, high=100.0)
    ground_friction: float = option(0.5, unit="-", help="friction coefficient of the ground and obstacles",
                                    low=0.0, low_open=True, high=5.0)
    landing: float = option(20.0, unit="m", help="flat length after the obstacle's top", low=0.0,
                            low_open=True, high=1000.0)

    @property
    def kind(self) -> str:
        return self.name

    def validated(self) -> "Arena":
        validate_fields(self, "terrain")
        return self

    # -- geometry ------------------------------------------------------------
    def surface(self, **kw) -> dict:
        """Geom attributes of the ground's surface."""
        return {"friction": [self.ground_friction, 0.005, 0.0001], **kw}

    def build(self, spec: mujoco.MjSpec, contact: dict) -> None:
        """Add the floor and this arena's obstacles to ``spec``'s world;
        ``contact`` holds the solver attributes every ground geom gets."""
        spec.worldbody.add_geom(name="floor", type=G.mjGEOM_PLANE, size=[0, 0, 0.05], material="grid",
                                rgba=[1, 1, 1, 1], **self.surface(**contact))
        self.add_obstacles(spec, contact)

    def add_obstacles(self, spec: mujoco.MjSpec, contact: dict) -> None:
        """Subclasses add their obstacles here (flat ground has none)."""

    def add_box(self, spec: mujoco.MjSpec, contact: dict, name: str, centre, half_size, quat=None,
                rgba=OBSTACLE_RGBA) -> None:
        kw = {} if quat is None else {"quat": list(quat)}
        spec.worldbody.add_geom(name=name, type=G.mjGEOM_BOX, size=list(half_size), pos=list(centre),
                                rgba=list(rgba), **kw, **self.surface(**contact))

    def height_at(self, x, y=None) -> np.ndarray:
        """Ground height under (x, y) [m] (vectorised; y is ignored where the
        ground does not vary across the path)."""
        return np.zeros_like(np.asarray(x, dtype=float))

    # -- goal ----------------------------------------------------------------
    @property
    def top_height(self) -> float:
        """Height of the obstacle's top [m] (0 for flat ground)."""
        return 0.0

    @property
    def top_start(self) -> float:
        """x where the obstacle's top begins [m]."""
        return self.terrain_start

    @property
    def has_goal(self) -> bool:
        """Whether walks on this arena report climbing (reached the top, when)."""
        return False
