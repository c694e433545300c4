"""From raw physics samples to a Trajectory (shared by both run modes)."""
from __future__ import annotations

import math

import numpy as np

from ..core.trajectory import Trajectory

#: A foot counts as on the ground when it carries more than this normal force
#: [N] or its tip is within CONTACT_CLEARANCE of the ground [m]: in wave and
#: ripple a stance foot often stands on the ground unloaded.
CONTACT_FORCE = 0.05
CONTACT_CLEARANCE = 0.003
#: Contact flags ignore on/off runs shorter than this [s]: in stance the
#: touch force drops out for single physics steps (single-step force dropouts).
CONTACT_DEBOUNCE = 0.02


def _zyx(w, x, y, z, atan2, asin, clip):
    """Roll, pitch, yaw (ZYX) of quaternions (w, x, y, z): arrays or floats, by the functions given."""
    return (atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)), asin(clip(2 * (w * y - z * x))),
            atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def quat_to_euler(q: np.ndarray) -> np.ndarray:
    """(T,4) quaternions (w,x,y,z) -> (T,3) roll, pitch, yaw [rad] (ZYX), yaw unwrapped."""
    roll, pitch, yaw = _zyx(*q.T, np.arctan2, np.arcsin, lambda v: np.clip(v, -1, 1))
    return np.column_stack([roll, pitch, np.unwrap(yaw)])


def _clip_unit(v: float) -> float:
    return min(1.0, max(-1.0, v))


def euler_of(q) -> tuple[float, float, float]:
    """One quaternion (w,x,y,z) -> roll, pitch, yaw [rad] (ZYX; yaw in [-pi, pi]), in floats: the same
    formula as quat_to_euler's, without numpy's per-call cost (a step's state reads it every step)."""
    w, x, y, z = (float(v) for v in q)
    return euler_from(w, x, y, z)


def euler_from(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """`euler_of` of a quaternion given as four floats."""
    return _zyx(w, x, y, z, math.atan2, math.asin, _clip_unit)


def debounce(flags: np.ndarray, min_samples: int) -> np.ndarray:
    """Remove on/off runs shorter than min_samples (along axis 0), keeping the first state."""
    out = np.array(flags, dtype=float, copy=True)
    if min_samples <= 1 or len(out) == 0:
        return out
    cols = out.reshape(len(out), -1)
    for c in range(cols.shape[1]):
        x = cols[:, c]
        change = np.flatnonzero(np.diff(x)) + 1
        starts = np.concatenate([[0], change])
        ends = np.concatenate([change, [len(x)]])
        for s, e in zip(starts[1:], ends[1:]):  # never the first run: nothing before it
            if e - s < min_samples and e < len(x):
                x[s:e] = x[s - 1]
    return cols.reshape(out.shape)


def make_trajectory(t, qpos, qvel, sensordata, work, ctrl, sensor_slices: dict, sample_rate: float,
                    ground_height=None, tip_radius: float = 0.0, *, legs: tuple[str, ...],
                    leg_space) -> Trajectory:
    """Raw arrays sampled at ``t`` -> Trajectory of the body with ``legs``.
    ``sensor_slices`` maps a sensor group name to its columns in sensordata;
    ``leg_space`` qpos -> the hips' and feet's positions in the controls'
    units (sim.physics.leg_space_reader); ``ctrl`` the controller's targets."""
    s, n = sensor_slices, len(legs)
    hip, foot = leg_space(qpos)
    vel = sensordata[:, s["vel"]]
    if vel.shape[1] == 2 * n:   # the seed's robot: the hip's and the foot slide's actuator velocities
        hip_vel, foot_vel = vel[:, :n].copy(), vel[:, n:].copy()
    else:  # three joints: the coxa's velocity, and the lift's rate from the recorded lift
        hip_vel = vel[:, :n].copy()
        foot_vel = np.gradient(foot, np.asarray(t), axis=0) if len(t) > 1 else np.zeros_like(foot)
    touch = sensordata[:, s["touch"]]
    tips = sensordata[:, s["tippos"]].reshape(len(t), n, 3)
    ground = ground_height(tips[:, :, 0], tips[:, :, 1]) if ground_height is not None else 0.0
    clearance = tips[:, :, 2] - tip_radius - ground
    contact_raw = ((touch > CONTACT_FORCE) | (clearance < CONTACT_CLEARANCE)).astype(float)
    contact = debounce(contact_raw, max(1, int(round(CONTACT_DEBOUNCE * sample_rate))))
    body_touch = (sensordata[:, s["torso_touch"]][:, 0] > CONTACT_FORCE).astype(float)
    return Trajectory(t=np.asarray(t), pos=qpos[:, 0:3].copy(), euler=quat_to_euler(qpos[:, 3:7]),
                      vel=qvel[:, 0:3].copy(), hip=np.array(hip), foot=np.array(foot),
                      contact=contact, foot_pos=tips, grf=touch.copy(), body_contact=body_touch,
                      work=np.asarray(work, dtype=float), hip_target=ctrl[:, :n].copy(),
                      foot_target=ctrl[:, n:].copy(), qpos=qpos.copy(),
                      stumble=sensordata[:, s["shin"]].copy(), hip_vel=hip_vel, foot_vel=foot_vel, legs=tuple(legs))
