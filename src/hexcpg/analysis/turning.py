"""Turning and climbing: pure functions of a trajectory.

Circle fit: algebraic (Kasa) start, refined by geometric least squares
(Levenberg-Marquardt on the three parameters, vectorized: scipy's
least_squares gives the same minimum, tests/test_turning.py, at ten times
the cost in Python callbacks, which a sweep pays per point) on the body
path over the steady window; the residual is the RMS
distance of the path from the circle.  Curvature over time from the path
smoothed over one stride (Savitzky-Golay).  The geometric prediction of the
radius treats the robot as a differential drive: R = (W/2)(L_o + L_i)/(L_o -
L_i), W the lateral distance between the left and right feet, L_o and L_i
the outer and inner sides' stance strokes.
"""
from __future__ import annotations

import math

import numpy as np

from ..core.errors import HexcpgError
from ..core.body import body_of_legs
from .motion import fall_state
from .smoothing import savgol

#: A path straighter than this radius [m] is reported as straight.
STRAIGHT_RADIUS = 50.0
#: The circle fit uses at most this many samples of the path.
FIT_POINTS = 500


def fit_circle(x: np.ndarray, y: np.ndarray) -> dict:
    """Least-squares circle through points: centre, radius, RMS residual [m]."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 3:
        raise HexcpgError("a circle fit needs at least three points")
    A = np.column_stack([x, y, np.ones_like(x)])
    b = x * x + y * y
    (c0, c1, c2), *_ = np.linalg.lstsq(A, b, rcond=None)
    cx, cy = c0 / 2, c1 / 2
    r0 = math.sqrt(max(c2 + cx * cx + cy * cy, 1e-12))

    p = np.array([cx, cy, r0])
    res, cost = _circle_residual(x, y, p)
    lam = 1e-6   # nearly Gauss-Newton: from the algebraic start it converges in a few steps
    for _ in range(100):
        d = np.maximum(np.hypot(x - p[0], y - p[1]), 1e-300)
        u, v = (x - p[0]) / d, (y - p[1]) / d   # the Jacobian's rows are -(u, v, 1)
        su, sv = u.sum(), v.sum()
        JTJ = np.array([[u @ u, u @ v, su], [u @ v, v @ v, sv], [su, sv, float(x.size)]])
        g = -np.array([u @ res, v @ res, res.sum()])
        try:
            step = np.linalg.solve(JTJ + lam * np.diag(np.diag(JTJ)), -g)
        except np.linalg.LinAlgError:
            break
        trial = p + step
        res_t, cost_t = _circle_residual(x, y, trial)
        if cost_t <= cost:
            # scipy's default tolerances (ftol = xtol = 1e-8), a little tighter
            converged = cost - cost_t <= 1e-10 * cost or np.all(np.abs(step) <= 1e-10 * (np.abs(p) + 1e-10))
            p, res, cost, lam = trial, res_t, cost_t, lam * 0.1
            if converged:
                break
        elif cost_t - cost <= 1e-10 * cost:  # at the minimum: only rounding is left to gain or lose
            break
        else:
            lam *= 10.0
            if lam > 1e12:
                break
    return {"cx": float(p[0]), "cy": float(p[1]), "radius": float(abs(p[2])),
            "residual_rms": float(np.sqrt(np.mean(res ** 2)))}


def _circle_residual(x, y, p) -> tuple[np.ndarray, float]:
    r = np.hypot(x - p[0], y - p[1]) - p[2]
    return r, float(r @ r)


def curvature(t: np.ndarray, x: np.ndarray, y: np.ndarray, window_s: float) -> np.ndarray:
    """Signed curvature [1/m] of the path (positive turning left)."""
    dt = float(np.median(np.diff(t)))
    n = max(5, int(round(window_s / dt)) | 1)
    if n >= len(t):
        n = (len(t) - 1) | 1
        if n < 5:
            return np.zeros_like(t)
    xs = savgol(x, n, 3)
    ys = savgol(y, n, 3)
    dx, dy = np.gradient(xs, t), np.gradient(ys, t)
    ddx, ddy = np.gradient(dx, t), np.gradient(dy, t)
    speed2 = dx * dx + dy * dy
    with np.errstate(divide="ignore", invalid="ignore"):
        k = (dx * ddy - dy * ddx) / np.power(speed2, 1.5)
    return np.where(speed2 > 1e-8, k, 0.0)


def path_length(traj, settle: float, stride_period: float) -> tuple[float, float]:
    """(length [m], time [s]) of the body's path from the settle time to
    the end, sampled once per stride so that the side-to-side sway of each
    step cancels (a straight walk's length is then its displacement)."""
    t, x, y = traj.t, traj.pos[:, 0], traj.pos[:, 1]
    t0, t1 = max(settle, float(t[0])), float(t[-1])
    if not stride_period > 0 or t1 - t0 < stride_period:
        return float("nan"), t1 - t0
    ts = np.arange(t0, t1 + 1e-9, stride_period)
    xs, ys = np.interp(ts, t, x), np.interp(ts, t, y)
    return float(np.hypot(np.diff(xs), np.diff(ys)).sum()), float(ts[-1] - ts[0])


def curvature_over_time(traj, settle: float, stride_period: float) -> dict:
    """The path's signed curvature [1/m] every 0.2 s of the steady window."""
    m = traj.t >= settle - 1e-9
    t, x, y = traj.t[m], traj.pos[m, 0], traj.pos[m, 1]
    k = curvature(t, x, y, stride_period)
    every = max(1, int(round(0.2 / float(np.median(np.diff(t))))))
    return {"t_s": [float(v) for v in t[::every]], "curvature_1_per_m": [float(v) for v in k[::every]]}


def turning_metrics(traj, settle: float, stride_period: float, per_leg: dict | None, track_width: float) -> dict:
    """Yaw rate, circle fit and (with per_leg strokes) the differential-drive
    prediction for feet ``track_width`` [m] apart."""
    m = traj.t >= settle - 1e-9
    t, x, y = traj.t[m], traj.pos[m, 0], traj.pos[m, 1]
    yaw = traj.euler[m, 2]
    yaw_rate = float(np.degrees(np.polyfit(t, yaw, 1)[0])) if len(t) > 2 else 0.0
    # the circle through at most FIT_POINTS samples evenly spaced in time: as
    # good a fit of a path sampled at hundreds of hertz, at a fraction of the cost
    every = max(1, -(-len(t) // FIT_POINTS))
    fit = fit_circle(x[::every], y[::every])
    if every > 1:
        fit["residual_rms"] = float(np.sqrt(np.mean((np.hypot(x - fit["cx"], y - fit["cy"]) - fit["radius"]) ** 2)))
    straight = fit["radius"] > STRAIGHT_RADIUS
    out = {"yaw_rate_deg_s": yaw_rate, "direction": "straight" if straight else
           ("left" if yaw_rate > 0 else "right"),
           "circle": {k2: v for k2, v in fit.items()}, "radius_m": None if straight else fit["radius"],
           "laps": abs(float(yaw[-1] - yaw[0])) / (2 * math.pi),
           "fit_window_s": [float(t[0]), float(t[-1])]}
    if per_leg:
        body = body_of_legs(traj.legs)
        left = np.mean([per_leg[leg]["stance_stroke_m"] for leg in body.side_legs(+1)])
        right = np.mean([per_leg[leg]["stance_stroke_m"] for leg in body.side_legs(-1)])
        outer, inner = (right, left) if yaw_rate > 0 else (left, right)
        pred = None if abs(outer - inner) < 1e-6 else track_width / 2 * (outer + inner) / (outer - inner)
        out["stroke_left_m"], out["stroke_right_m"] = float(left), float(right)
        out["predicted_radius_m"] = None if pred is None or not math.isfinite(pred) else float(pred)
    # the hips' achieved strokes: what the servos did (joint) and what they
    # were sent after the 5 rad/s rate limit (ctrl); their inner/outer ratio
    # against the command's says where the rate limit swallows a turn
    for key, angles in (("hip", traj.hip), ("hip_ctrl", traj.hip_target)):
        if angles is None or not np.any(angles[m]):
            continue
        a = angles[m]
        stroke = np.percentile(a, 99, axis=0) - np.percentile(a, 1, axis=0)
        sides = np.array([body_of_legs(traj.legs).leg(leg).side for leg in traj.legs])
        left, right = float(stroke[sides > 0].mean()), float(stroke[sides < 0].mean())
        outer, inner = (right, left) if yaw_rate > 0 else (left, right)
        out[f"{key}_stroke_left_rad"], out[f"{key}_stroke_right_rad"] = left, right
        out[f"{key}_stroke_ratio"] = inner / outer if outer > 0 else None
        if key == "hip" and outer > inner:
            out["predicted_radius_hip_m"] = float(track_width / 2 * (outer + inner) / (outer - inner))
    return out


def climb_metrics(traj, terrain, body_length: float) -> dict | None:
    """Whether the robot got onto the obstacle's top: its body centre past the
    top's start by half a body length, at least 80 % of the top's height up,
    without falling first.  Time to get there, and the mean forward speed from
    the front touching the obstacle to that moment (or to the end)."""
    if not terrain.has_goal or terrain.top_height <= 0:
        return None
    fell, fall_t, _ = fall_state(traj, terrain.height_at)
    goal_x = terrain.top_start + 0.5 * body_length
    front = traj.pos[:, 0] + 0.5 * body_length
    # standing height on the flat, once the robot has settled from its spawn
    flat = (traj.t >= 0.5) & (front < terrain.terrain_start)
    z_ref = float(np.median(traj.pos[flat, 2])) if np.any(flat) else float(traj.pos[0, 2])
    on_top = (traj.pos[:, 0] >= goal_x) & (traj.pos[:, 2] - z_ref >= 0.8 * terrain.top_height)
    reached = bool(np.any(on_top))
    t_top = float(traj.t[int(np.argmax(on_top))]) if reached else None
    if reached and fell and fall_t <= t_top:
        reached, t_top = False, None
    touch = np.flatnonzero(front >= terrain.terrain_start)
    speed = None
    if touch.size:
        i0 = touch[0]
        i1 = int(np.searchsorted(traj.t, t_top)) if t_top is not None else len(traj.t) - 1
        if i1 > i0:
            speed = float((traj.pos[i1, 0] - traj.pos[i0, 0]) / (traj.t[i1] - traj.t[i0]))
    return {"reached_top": reached, "time_to_top_s": t_top, "incline_speed_m_s": None if speed is None else speed,
            "top_height_m": terrain.top_height, "criterion": "body centre at least half a body length onto the "
            "top and 80 % of its height up, before any fall", "fell": fell, "fall_time_s": fall_t}
