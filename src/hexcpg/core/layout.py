"""The body layout every layer shares: leg names, sides, counts, read from
the reference body (`core/body.py`, the one place a body is described).

Legs are named side (L/R) then position (F/M/R: front, middle, rear).  The
order below is the order of every per-leg array in hexcpg (controls are
[hips in this order, feet in this order]).
"""
from __future__ import annotations

from .body import HEXAPOD, SENSOR_KINDS, Body

#: The body every walk uses today.
BODY: Body = HEXAPOD
LEGS: tuple[str, ...] = BODY.leg_names
N_LEGS = BODY.n_legs
#: Joints per leg: the hip (swing) and the foot (lift).
JOINTS_PER_LEG = len(BODY.joints)
N_CONTROLS = BODY.n_controls
POSITIONS = ("F", "M", "R")


def side_of(leg: str) -> str:
    """'L' or 'R'."""
    return "L" if BODY.leg(leg).side > 0 else "R"


def side_sign(leg: str) -> float:
    """+1 for a left leg (+y), -1 for a right leg."""
    return float(BODY.leg(leg).side)


def position_index(leg: str) -> int:
    """0 front, 1 middle, 2 rear."""
    return BODY.leg(leg).position


#: What a circuit may read from the robot, per leg: an input named
#: ``sensor.KIND_LEG`` in a circuit file is that signal, each physics step
#: (closed loop only): the foot's normal load [N], the shin's contact force
#: (a stumble) [N], the hip angle [rad], the hip's velocity [rad/s] and the
#: foot slide's position [m, +z lifted].  (Declared with the body.)
__all__ = ["BODY", "JOINTS_PER_LEG", "LEGS", "N_CONTROLS", "N_LEGS", "POSITIONS", "SENSORS", "SENSOR_KINDS",
           "SENSOR_PREFIX", "position_index", "side_of", "side_sign"]
SENSOR_PREFIX = "sensor."
SENSORS: tuple[str, ...] = BODY.sensors
