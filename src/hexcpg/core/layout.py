"""The body layout every layer shares: leg names, sides, counts.

Legs are named side (L/R) then position (F/M/R: front, middle, rear).  The
order below is the order of every per-leg array in hexcpg (controls are
[hips in this order, feet in this order]).
"""
from __future__ import annotations

LEGS: tuple[str, ...] = ("LF", "LM", "LR", "RF", "RM", "RR")
N_LEGS = len(LEGS)
#: Joints per leg: the hip (swing) and the foot (lift).
JOINTS_PER_LEG = 2
N_CONTROLS = JOINTS_PER_LEG * N_LEGS
POSITIONS = ("F", "M", "R")


def side_of(leg: str) -> str:
    """'L' or 'R'."""
    return leg[0]


def side_sign(leg: str) -> float:
    """+1 for a left leg (+y), -1 for a right leg."""
    return 1.0 if leg[0] == "L" else -1.0


def position_index(leg: str) -> int:
    """0 front, 1 middle, 2 rear."""
    return POSITIONS.index(leg[1])


#: What a circuit may read from the robot, per leg: an input named
#: ``sensor.KIND_LEG`` in a circuit file is that signal, each physics step
#: (closed loop only): the foot's normal load [N], the shin's contact force
#: (a stumble) [N], the hip angle [rad], the hip's velocity [rad/s] and the
#: foot slide's position [m, +z lifted].
SENSOR_KINDS: dict[str, str] = {"load": "N", "stumble": "N", "hip": "rad", "hip_vel": "rad/s", "foot": "m"}
SENSOR_PREFIX = "sensor."
SENSORS: tuple[str, ...] = tuple(f"{SENSOR_PREFIX}{k}_{leg}" for k in SENSOR_KINDS for leg in LEGS)
