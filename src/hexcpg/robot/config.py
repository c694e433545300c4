"""The reference robot and its terrains as frozen, validated dataclasses."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from ..errors import HexcpgError, finite_number, positive


@dataclass(frozen=True, kw_only=True)
class RobotConfig:
    """The classic 12-motor alternate-tripod hexapod (DESIGN.md section 3).

    Lengths in metres, angles in radians, masses from density [kg/m^3].
    """

    body_length: float = 0.48
    body_width: float = 0.10
    body_height: float = 0.05
    hip_x: tuple[float, float, float] = (0.20, 0.0, -0.20)  # front, middle, rear
    hip_y: float = 0.05
    femur_length: float = 0.10
    femur_radius: float = 0.008
    tibia_length: float = 0.06
    tibia_radius: float = 0.01
    hip_range: float = 0.7          # +- rad
    hip_max_speed: float = 5.0      # rad/s (the target is rate-limited to it)
    hip_kp: float = 20.0            # N m / rad
    hip_kv: float = 1.0             # N m s / rad
    hip_torque: float = 10.0        # +- N m
    foot_range: float = 0.02        # +- m, +z lifts the foot
    foot_kp: float = 5000.0         # N / m
    foot_kv: float = 50.0           # N s / m
    foot_force: float = 25.0        # +- N
    foot_armature: float = 0.05     # kg
    friction: float = 0.5
    density: float = 1000.0
    spawn_clearance: float = 0.005  # m the feet start above the ground

    def validated(self) -> "RobotConfig":
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "hip_x":
                if len(v) != 3:
                    raise HexcpgError("hip_x must list three x positions (front, middle, rear) [m]")
                for x in v:
                    finite_number("hip_x", x)
                continue
            if f.name == "spawn_clearance":
                if finite_number(f.name, v) < 0:
                    raise HexcpgError(f"spawn_clearance must be >= 0 m, got {v:g}")
                continue
            positive(f.name, v)
        if self.hip_range >= math.pi / 2:
            raise HexcpgError(f"hip_range must be < pi/2 rad, got {self.hip_range:g}")
        return self

    @property
    def stand_height(self) -> float:
        """Body-centre height with every foot fully extended on flat ground [m]."""
        return self.tibia_length + self.tibia_radius + self.foot_range


TERRAINS = ("flat", "ramp", "steps")


@dataclass(frozen=True, kw_only=True)
class TerrainConfig:
    """kind: flat, ramp or steps.  start: x where the obstacle begins [m];
    slope: ramp incline [degrees]; ramp_length: along the slope [m];
    step_height, step_depth [m] and steps (count) of the staircase;
    landing: flat length after the obstacle's top [m]."""

    kind: str = "flat"
    start: float = 1.0
    slope: float = 10.0
    ramp_length: float = 1.5
    step_height: float = 0.02
    step_depth: float = 0.25
    steps: int = 4
    landing: float = 20.0
    friction: float = 0.5

    def validated(self) -> "TerrainConfig":
        if self.kind not in TERRAINS:
            raise HexcpgError(f"terrain must be one of {', '.join(TERRAINS)}, got {self.kind!r}")
        if finite_number("terrain_start", self.start) < 0.3:
            raise HexcpgError(f"terrain_start must be >= 0.3 m (room for the robot), got {self.start:g}")
        s = finite_number("slope", self.slope)
        if not 0.0 <= s < 45.0:
            raise HexcpgError(f"slope must be in [0, 45) degrees, got {s:g}")
        if finite_number("step_height", self.step_height) < 0:
            raise HexcpgError(f"step_height must be >= 0 m, got {self.step_height:g}")
        if self.step_height > 0.2:
            raise HexcpgError(f"step_height must be <= 0.2 m, got {self.step_height:g}")
        positive("step_depth", self.step_depth, "m")
        positive("ramp_length", self.ramp_length, "m")
        positive("landing", self.landing, "m")
        positive("friction", self.friction)
        if isinstance(self.steps, bool) or int(self.steps) != self.steps or not 1 <= self.steps <= 100:
            raise HexcpgError(f"steps must be a whole number in [1, 100], got {self.steps!r}")
        return self

    @property
    def top_height(self) -> float:
        """Height of the obstacle's top [m] (0 for flat)."""
        if self.kind == "ramp":
            return self.ramp_length * math.sin(math.radians(self.slope))
        if self.kind == "steps":
            return self.steps * self.step_height
        return 0.0

    @property
    def top_start(self) -> float:
        """x where the obstacle's top begins [m]."""
        if self.kind == "ramp":
            return self.start + self.ramp_length * math.cos(math.radians(self.slope))
        if self.kind == "steps":
            return self.start + (self.steps - 1) * self.step_depth
        return self.start

    def height_at(self, x):
        """Ground height under x [m] (vectorised), for side views and checks."""
        import numpy as np

        x = np.asarray(x, dtype=float)
        if self.kind == "ramp":
            t = math.tan(math.radians(self.slope))
            return np.clip((x - self.start) * t, 0.0, self.top_height) * (x <= self.top_start + self.landing)
        if self.kind == "steps":
            k = np.floor((x - self.start) / self.step_depth) + 1
            h = np.clip(k, 0, self.steps) * self.step_height
            return np.where(x > self.top_start + self.step_depth + self.landing, 0.0, h)
        return np.zeros_like(x)


@dataclass(frozen=True, kw_only=True)
class PhysicsConfig:
    """timestep [s]; solref (time constant [s], damping ratio) of contacts."""

    timestep: float = 0.002
    solref_timeconst: float = 0.01
    solref_dampratio: float = 1.0
    integrator: str = "implicitfast"

    def validated(self) -> "PhysicsConfig":
        dt = finite_number("timestep", self.timestep)
        if not 0.0 < dt <= 0.02:
            raise HexcpgError(f"timestep must be in (0, 0.02] s, got {dt:g}")
        positive("solref_timeconst", self.solref_timeconst, "s")
        positive("solref_dampratio", self.solref_dampratio)
        if self.integrator not in ("implicitfast", "implicit", "euler", "rk4"):
            raise HexcpgError(f"integrator must be implicitfast, implicit, euler or rk4, got {self.integrator!r}")
        return self
