"""MuJoCo plumbing shared by the run modes: sensor layout, initial state,
mj_step pointer, and MuJoCo's warnings (to Python logging, never to a
MUJOCO_LOG.TXT in the working folder)."""
from __future__ import annotations

import ctypes as C
import functools
import glob
import logging
import os
import re

import numpy as np

from ..core.layout import SENSOR_PREFIX
from ..core.lazy import lazy_import, when_loaded

mujoco = lazy_import("mujoco")

_mj_lib = None
log = logging.getLogger("hexcpg.mujoco")


@functools.cache
def warning_names() -> list[str]:
    """MuJoCo's warning kinds, in the order of mjData.warning."""
    return [name[len("mjWARN_"):].lower() for name in sorted(
        (n for n in dir(mujoco.mjtWarning) if n.startswith("mjWARN_")), key=lambda n: int(getattr(mujoco.mjtWarning, n)))]


_TIME = re.compile(r"Time = ([-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)")
#: The simulated time in MuJoCo's latest instability warning (it resets the
#: state then); the closed loop, which sees the reset only at the end of a
#: sample, reads the exact step from it.
_last_instability: list[float | None] = [None]


def _to_logging(message: str) -> None:
    log.warning("MuJoCo: %s", message.strip())
    found = _TIME.search(message)
    if "unstable" in message and found:
        _last_instability[0] = float(found.group(1))


def take_instability_time() -> float | None:
    """The time of MuJoCo's last instability warning since the previous call (then forgotten)."""
    t, _last_instability[0] = _last_instability[0], None
    return t


# Without a handler MuJoCo appends its warnings to MUJOCO_LOG.TXT in the current folder.
when_loaded("mujoco", lambda module: module.set_mju_user_warning(_to_logging))


def warning_counts(data: mujoco.MjData) -> dict[str, int]:
    """MuJoCo's warning counters of ``data`` that are not zero, by kind."""
    return {name: int(data.warning[i].number) for i, name in enumerate(warning_names()) if data.warning[i].number}


def report_warnings(data: mujoco.MjData, seen: dict[str, int], t: float, out: list[dict]) -> None:
    """Log and record the warnings that appeared since ``seen`` (updated), at simulated time ``t``."""
    for name, n in warning_counts(data).items():
        before = seen.get(name, 0)
        new = n - before if n >= before else n  # a reset state restarts the counters
        if new > 0:
            out.append({"warning": name, "count": new, "by_time_s": round(t, 6)})
            log.warning("MuJoCo warning %s (%d) by t = %.3f s", name, new, t)
        seen[name] = n


def mj_step_pointer() -> int:
    """Address of mj_step in the MuJoCo library the Python bindings use."""
    global _mj_lib
    if _mj_lib is None:
        here = os.path.dirname(mujoco.__file__)
        libs = sorted(glob.glob(os.path.join(here, "libmujoco.so*")) + glob.glob(os.path.join(here, "libmujoco*.dylib"))
                      + glob.glob(os.path.join(here, "mujoco.dll")))
        if not libs:
            raise RuntimeError("cannot find MuJoCo's shared library next to the Python bindings")
        _mj_lib = C.CDLL(libs[0])
    return C.cast(_mj_lib.mj_step, C.c_void_p).value


def model_legs(model: mujoco.MjModel) -> tuple[str, ...]:
    """The legs of a built robot, in the body's order: its hip joints' names
    (hip_LF ...) in the order they were built."""
    names = (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or "" for j in range(model.njnt))
    return tuple(n[len("hip_"):] for n in names if n.startswith("hip_"))


def sensor_slices(model: mujoco.MjModel) -> dict[str, np.ndarray]:
    legs = model_legs(model)

    def cols(names):
        idx = []
        for nm in names:
            sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, nm)
            adr, dim = model.sensor_adr[sid], model.sensor_dim[sid]
            idx.extend(range(adr, adr + dim))
        return np.array(idx)

    kinds = actuator_kinds(model)
    return {"touch": cols([f"touch_{l}" for l in legs]), "tippos": cols([f"tippos_{l}" for l in legs]),
            "torso_touch": cols(["torso_touch"]), "shin": cols([f"shin_{l}" for l in legs]),
            "frc": cols([f"frc_{k}_{l}" for k in kinds for l in legs]),
            "vel": cols([f"vel_{k}_{l}" for k in kinds for l in legs])}


def actuator_kinds(model: mujoco.MjModel) -> tuple[str, ...]:
    """The joint kinds the model's actuators drive, in their order (hip, foot; or hip, femur, tibia)."""
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or "" for a in range(model.nu)]
    return tuple(dict.fromkeys(n.rsplit("_", 1)[0] for n in names))


def actuated_qpos(model: mujoco.MjModel) -> np.ndarray:
    """The qpos column of each actuator's joint, in the actuators' order."""
    return np.array([model.jnt_qposadr[model.actuator_trnid[a, 0]] for a in range(model.nu)])


def leg_space_reader(model: mujoco.MjModel, kinematics=None):
    """A function qpos (..., nq) -> (hip, foot) per leg in the controls' units: the joints themselves for
    the seed's robot; for a three-joint body the swing angle and lift its joints' pose makes (forward
    kinematics, hexcpg.robot.three_joint.LegKinematics.leg_space)."""
    if kinematics is None:
        hip, foot = joint_qpos_index(model)
        return lambda q: (q[..., hip], q[..., foot])
    cols = actuated_qpos(model)
    return lambda q: kinematics.leg_space(q[..., cols])


def joint_qpos_index(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    legs = model_legs(model)
    hip = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"hip_{l}")] for l in legs]
    foot = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"foot_{l}")] for l in legs]
    return np.array(hip), np.array(foot)


def initial_data(model: mujoco.MjModel, ctrl0: np.ndarray) -> mujoco.MjData:
    """Data at t = 0 with the joints at the first targets (no jump at the start): ``ctrl0`` the physics'
    controls, one per actuator."""
    d = mujoco.MjData(model)
    d.qpos[actuated_qpos(model)] = ctrl0
    d.ctrl[:] = ctrl0
    mujoco.mj_forward(model, d)
    return d


def sensor_pointers(model: mujoco.MjModel, data: mujoco.MjData, names, measured: np.ndarray | None = None) -> list:
    """For each circuit sensor input (``sensor.KIND_LEG``), a C pointer to
    the value in ``data`` it reads: the foot's touch sensor (load), the
    shin's (stumble), the hip's or the foot slide's qpos (hip, foot) or the
    hip's actuator velocity (hip_vel); ``body.pos``, ``body.quat``: the body's
    position and orientation.
    A three-joint body's hip and foot are its measured swing and lift
    (``measured``: [swing x n, lift x n], kept up to date by the loop)."""
    base_s = C.cast(data.sensordata.ctypes.data, C.c_void_p).value
    base_q = C.cast(data.qpos.ctypes.data, C.c_void_p).value
    legs = model_legs(model)
    out = []
    for name in names:
        if name in ("body.pos", "body.quat"):  # the free joint's position qpos[0:3], orientation qpos[3:7]
            out.append(C.cast(C.c_void_p(base_q + 8 * (3 if name == "body.quat" else 0)), C.POINTER(C.c_double)))
            continue
        kind, leg = name[len(SENSOR_PREFIX):].rsplit("_", 1)
        if kind in ("hip", "foot") and measured is not None:
            i = legs.index(leg) + (len(legs) if kind == "foot" else 0)
            out.append(C.cast(C.c_void_p(measured.ctypes.data + 8 * i), C.POINTER(C.c_double)))
            continue
        if kind in ("hip", "foot"):
            joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{kind}_{leg}")
            adr, base = int(model.jnt_qposadr[joint]), base_q
        else:
            sensor = {"load": f"touch_{leg}", "stumble": f"shin_{leg}", "hip_vel": f"vel_hip_{leg}"}[kind]
            adr, base = int(model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, sensor)]), base_s
        out.append(C.cast(C.c_void_p(base + 8 * adr), C.POINTER(C.c_double)))
    return out
