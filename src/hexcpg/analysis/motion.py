"""Body motion and falls: pure functions of a trajectory."""
from __future__ import annotations

import math

import numpy as np

from ..core.trajectory import Trajectory

#: The robot has fallen when it rolls or pitches past this angle [degrees] ...
FALL_TILT_DEG = 60.0
#: ... or its body rests on something: touches it for this long without a
#: break [s].  A shorter touch is a scrape (a body edge brushing a block or
#: a gap's rim in a stride; ``body_touch_time`` counts them), not a fall.
FALL_REST_S = 0.5


def _first_rest(touching: np.ndarray, t: np.ndarray, rest: float) -> int | None:
    """The sample at which the first run of ``touching`` lasting ``rest`` or longer begins."""
    on = touching.astype(bool)
    before = np.concatenate(([False], on[:-1]))
    after = np.concatenate((on[1:], [False]))
    starts, ends = np.flatnonzero(on & ~before), np.flatnonzero(on & ~after)
    long = np.flatnonzero(t[ends] - t[starts] >= rest - 1e-9)
    return int(starts[long[0]]) if long.size else None


def body_touch_time(traj: Trajectory) -> float:
    """How long the body touched anything in all [s] (scrapes and rests)."""
    on = traj.body_contact > 0.5
    if len(traj.t) < 2:
        return 0.0
    dt = np.diff(traj.t, append=traj.t[-1] + (traj.t[-1] - traj.t[-2]))
    return float(dt[on].sum())


def fall_state(traj: Trajectory, ground_height=None) -> tuple[bool, float | None, str | None]:
    """(fell, when [s], why): the body rested on something (touched it for
    FALL_REST_S without a break; the time is when the touch began), tipped
    past FALL_TILT_DEG, or (with ``ground_height(x, y)``) its centre went
    below the ground's surface, as a body falling through the floor does."""
    tilt = np.degrees(np.maximum(np.abs(traj.euler[:, 0]), np.abs(traj.euler[:, 1])))
    touching = traj.body_contact > 0.5
    touched = np.zeros_like(touching)
    k = _first_rest(touching, traj.t, FALL_REST_S)
    if k is not None:  # the fall began when that touch did
        touched[k] = True
    tipped = tilt > FALL_TILT_DEG
    below = (traj.pos[:, 2] < ground_height(traj.pos[:, 0], traj.pos[:, 1]) if ground_height is not None
             else np.zeros_like(tipped))
    bad = touched | tipped | below
    if not np.any(bad):
        return False, None, None
    k = int(np.argmax(bad))
    reason = ("body went below the ground's surface" if below[k] else
              f"body rested on something for {FALL_REST_S:g} s" if touched[k] else f"tilted past {FALL_TILT_DEG:g} degrees")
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
        "body_touch_s": body_touch_time(traj),
    }


def _stats(v: np.ndarray) -> dict:
    return {"mean": float(v.mean()), "min": float(v.min()), "max": float(v.max())}


#: The rough-ground benchmark's success criterion: at least CROSS_DISTANCE
#: forward within CROSS_TIME, without a fall.  A walk is stuck when it
#: gains less than STUCK_PROGRESS in some STUCK_WINDOW before that.
CROSS_DISTANCE, CROSS_TIME = 2.0, 20.0
STUCK_WINDOW, STUCK_PROGRESS = 3.0, 0.05
#: The stricter criterion beside it: the body centre reaches the field's far
#: end within the walk, never more than CORRIDOR_HALF_WIDTH off the start's
#: line before then (a 0.6 m corridor: a walk may not go around the field),
#: without a fall before it.
CORRIDOR_HALF_WIDTH = 0.3
#: How long each gait's walk has to reach a field's far end by it [s]: about three times what each
#: takes on flat ground to the far end, 5 m (tripod 17 s, wave 53 s, ripple 46 s).  The held-out
#: benchmark (benchmarks/terrain_heldout.py) and the scripts that tune or study it walk these.
FAR_END_ALLOWANCE = {"tripod": 60.0, "wave": 180.0, "ripple": 180.0}


def crossing_metrics(traj: Trajectory, ground_height=None, *, distance: float = CROSS_DISTANCE,
                     within: float = CROSS_TIME, window: float = STUCK_WINDOW,
                     progress: float = STUCK_PROGRESS, field_end: float | None = None,
                     corridor: float = CORRIDOR_HALF_WIDTH) -> dict:
    """Whether the walk got ``distance`` forward within ``within`` seconds
    without falling first, when, and whether (and where) it got stuck: a
    ``window``-second stretch with less than ``progress`` forward, from
    t = 1 s (after the spawn settles) to success or the end."""
    t, x = traj.t, traj.pos[:, 0] - traj.pos[0, 0]
    fell, fall_t, _ = fall_state(traj, ground_height)
    hit = np.flatnonzero((x >= distance) & (t <= within + 1e-9))
    t_goal = float(t[hit[0]]) if hit.size else None
    crossed = t_goal is not None and not (fell and fall_t <= t_goal)
    end = t_goal if crossed else float(t[-1])
    stuck_t = stuck_x = None
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    k = int(round(window / dt)) if dt > 0 else 0
    if k > 0:
        i = np.flatnonzero((t[:-k] >= 1.0) & (t[k:] <= end + 1e-9) & (x[k:] - x[:-k] < progress))
        if i.size:
            stuck_t, stuck_x = float(t[i[0]]), float(traj.pos[i[0], 0])
    strict = far_end_metrics(traj, t, fell, fall_t, field_end, corridor)
    return {**strict, "crossed": bool(crossed), "crossing_time_s": t_goal if crossed else None,
            "progress_m": float(x[t <= within + 1e-9].max()), "fell": fell, "fall_time_s": fall_t,
            "stuck": stuck_t is not None, "stuck_time_s": stuck_t, "stuck_x_m": stuck_x,
            "criterion": f"at least {distance:g} m forward within {within:g} s, no fall before it; stuck: "
                         f"less than {progress:g} m forward in some {window:g} s"}


def far_end_metrics(traj: Trajectory, t: np.ndarray, fell: bool, fall_t, field_end: float | None,
                    corridor: float) -> dict:
    """The stricter criterion (see CORRIDOR_HALF_WIDTH): whether and when the
    body centre reached ``field_end`` within the walk, whether it left the
    corridor before then, and both together without a fall first (None
    without a field)."""
    if field_end is None:
        return {"reached_end": None, "end_time_s": None, "left_corridor": None, "crossed_to_end": None}
    x, y = traj.pos[:, 0], traj.pos[:, 1] - traj.pos[0, 1]
    hit = np.flatnonzero(x >= field_end)
    t_end = float(t[hit[0]]) if hit.size else None
    upto = t <= (t_end if t_end is not None else t[-1]) + 1e-9
    left = bool(np.any(np.abs(y[upto]) > corridor))
    reached = t_end is not None and not (fell and fall_t is not None and fall_t <= t_end)
    return {"reached_end": bool(reached), "end_time_s": t_end if reached else None, "left_corridor": left,
            "crossed_to_end": bool(reached and not left)}
