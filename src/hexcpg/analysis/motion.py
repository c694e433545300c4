"""Body motion and falls: pure functions of a trajectory."""
from __future__ import annotations

import math

import numpy as np

from ..core.trajectory import Trajectory

#: The robot has fallen when its body touches anything or it rolls or
#: pitches past this angle [degrees].
FALL_TILT_DEG = 60.0


def fall_state(traj: Trajectory, ground_height=None) -> tuple[bool, float | None, str | None]:
    """(fell, when [s], why): the body touched anything, tipped past
    FALL_TILT_DEG, or (with ``ground_height(x, y)``) its centre went below the
    ground's surface, as a body falling through the floor does."""
    tilt = np.degrees(np.maximum(np.abs(traj.euler[:, 0]), np.abs(traj.euler[:, 1])))
    touched = traj.body_contact > 0.5
    tipped = tilt > FALL_TILT_DEG
    below = (traj.pos[:, 2] < ground_height(traj.pos[:, 0], traj.pos[:, 1]) if ground_height is not None
             else np.zeros_like(tipped))
    bad = touched | tipped | below
    if not np.any(bad):
        return False, None, None
    k = int(np.argmax(bad))
    reason = ("body went below the ground's surface" if below[k] else
              "body touched the ground" if touched[k] else f"tilted past {FALL_TILT_DEG:g} degrees")
    return True, float(traj.t[k]), reason


def motion_summary(traj: Trajectory, settle: float, body_length: float, ground_height=None) -> dict:
    """Speed, distance, drift, heading, body height (world z, and above the
    ground under the body when ``ground_height(x, y)`` is given) and work."""
    t, p = traj.t, traj.pos
    m = t >= settle - 1e-9
    i0 = int(np.argmax(m))
    span = t[-1] - t[i0]
    dist = float(p[-1, 0] - p[0, 0])
    speed = float((p[-1, 0] - p[i0, 0]) / span) if span > 0 else float("nan")
    drift = float(p[-1, 1] - p[0, 1])
    heading_change = math.degrees(traj.euler[-1, 2] - traj.euler[0, 2])
    z = p[m, 2]
    return {
        "settle_time_s": settle,
        "mean_forward_speed_m_s": speed,
        "mean_forward_speed_body_lengths_s": speed / body_length,
        "distance_m": dist,
        "lateral_drift_m": drift,
        "lateral_drift_fraction": abs(drift) / abs(dist) if abs(dist) > 1e-6 else None,
        "final_heading_deg": math.degrees(traj.euler[-1, 2]),
        "heading_change_deg": heading_change,
        "body_height_m": {"mean": float(z.mean()), "min": float(z.min()),
                          "max": float(z.max())},
        "body_height_above_ground_m": None if ground_height is None else _stats(z - ground_height(p[m, 0], p[m, 1])),
        "mechanical_work_J": float(traj.work[-1]),
    }


def _stats(v: np.ndarray) -> dict:
    return {"mean": float(v.mean()), "min": float(v.min()), "max": float(v.max())}
