"""The walk at one instant: a `State` (read by name, each field worked out
when first read), where it finds its fields in MuJoCo's and the circuit's
arrays (`StateLayout`), and the body read in one C call (hx_read_body)
for a caller that reads it every control period."""
from __future__ import annotations

import ctypes as C
import math
from dataclasses import dataclass

import numpy as np

from ..core import native
from ..robot.arenas.base import Arena
from ..sim.closed_loop import ClosedLoopRun
from ..sim.record import CONTACT_CLEARANCE, CONTACT_FORCE, euler_of

__all__ = ["State", "StateLayout", "foot_contact", "oscillator_phase", "ground_is_level", "body_reader"]


class _lazy:
    """A field worked out when first read, then kept (functools.cached_property
    takes a lock on every first read: 10 us, more than the field itself)."""

    def __init__(self, fn):
        self.fn, self.name = fn, fn.__name__

    def __get__(self, obj, owner=None):
        if obj is None:
            return self
        value = obj.__dict__[self.name] = self.fn(obj)
        return value


class State:
    """The walk at one instant (SI units; world frame unless stated).

    t [s]; pos [m] body centre; quat (w, x, y, z) body orientation; euler
    [rad] roll, pitch, yaw; heading [rad] the yaw, in (-pi, pi]; vel [m/s]
    body centre; ang_vel [rad/s] in the body frame; speed [m/s] along the
    heading; legs: the body's legs, the order of every per-leg array; hip
    [rad] and foot [m] the legs' swing and lift (the seed's robot: its joint
    positions; a three-joint body: what its joints' pose makes, in the same
    units); joints: every actuator's joint position (rad, or m for a slide);
    hip_vel [rad/s] and foot_vel [m/s] (None for a three-joint body);
    contact: per foot, loaded above 0.05 N or within 3 mm of the ground
    (this instant, not debounced as the trajectory's is); foot_force [N] the
    foot touch sensors; body_contact: the body box touches something
    (above 0.05 N); phase [rad] the oscillator's angle about its limit
    cycle's centre (None without a circuit); circuit: the circuit's state by
    name; commands: the descending command values in force.

    A state is a snapshot of the physics and the circuit taken when it is
    made; each field is worked out from it when first read."""

    NAMES = ("t", "pos", "quat", "euler", "heading", "vel", "ang_vel", "speed", "legs", "hip", "foot", "joints", "hip_vel",
             "foot_vel", "contact", "foot_force", "body_contact", "phase", "circuit", "commands")

    def __init__(self, t: float, qpos: np.ndarray, qvel: np.ndarray, sensors: np.ndarray, y: np.ndarray | None,
                 centre: tuple[float, float] | None, commands: dict | None, layout: "StateLayout"):
        self.t, self.commands, self.legs = t, commands, layout.legs
        self._q, self._v, self._s, self._y, self._centre, self._layout = qpos, qvel, sensors, y, centre, layout

    def __repr__(self) -> str:
        return f"State(t={self.t:g}, pos={np.round(self.pos, 4).tolist()}, heading={self.heading:.4f})"

    def __getitem__(self, name: str):
        if name in self.NAMES:
            return getattr(self, name)
        raise KeyError(f"state has no {name!r} (names: {', '.join(self.NAMES)})")

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return cls.NAMES

    @_lazy
    def pos(self) -> np.ndarray:
        return self._q[0:3].copy()

    @_lazy
    def quat(self) -> np.ndarray:
        return self._q[3:7].copy()

    @_lazy
    def euler(self) -> np.ndarray:
        return np.array(euler_of(self._q[3:7]))   # the trajectory's own formula (one row: yaw as atan2 gives it)

    @_lazy
    def heading(self) -> float:
        return euler_of(self._q[3:7])[2]

    @_lazy
    def vel(self) -> np.ndarray:
        return self._v[0:3].copy()

    @_lazy
    def ang_vel(self) -> np.ndarray:
        return self._v[3:][:3].copy()   # the free joint: 3 linear, then 3 angular velocities

    @_lazy
    def speed(self) -> float:
        yaw = self.heading
        return float(self._v[0] * math.cos(yaw) + self._v[1] * math.sin(yaw))

    @_lazy
    def hip(self) -> np.ndarray:
        return self._leg_space[0]

    @_lazy
    def foot(self) -> np.ndarray:
        return self._leg_space[1]

    @_lazy
    def _leg_space(self) -> tuple[np.ndarray, np.ndarray]:
        return self._layout.leg_space(self._q)

    @_lazy
    def joints(self) -> np.ndarray:
        return self._q[self._layout.joints]

    @_lazy
    def hip_vel(self) -> np.ndarray:
        return self._s[self._layout.vel][:len(self.legs)]

    @_lazy
    def foot_vel(self) -> np.ndarray:
        """The foot slides' velocities (the seed's robot; None for a three-joint body, which has none)."""
        v = self._s[self._layout.vel]
        return v[len(self.legs):] if len(v) == 2 * len(self.legs) else None

    @_lazy
    def foot_force(self) -> np.ndarray:
        return self._s[self._layout.touch]

    @_lazy
    def contact(self) -> np.ndarray:
        return foot_contact(self._s, self._layout)

    @_lazy
    def body_contact(self) -> bool:
        return bool(self._s[self._layout.torso] > CONTACT_FORCE)

    @_lazy
    def phase(self) -> float | None:
        return oscillator_phase(self._y, self._centre, self._layout)

    @_lazy
    def circuit(self) -> dict | None:
        return None if self._y is None else dict(zip(self._layout.state_names, map(float, self._y)))


def body_reader(run: ClosedLoopRun, layout: StateLayout) -> tuple:
    """hx_body_reader over the walk's physics and circuit, its output buffer and their addresses (the
    arrays it points at are kept with it)."""
    d, n = run.data, len(layout.legs)
    arrays = [np.ascontiguousarray(a, dtype=np.intc) for a in (layout.touch, layout.tippos[0::3])]
    leg_qpos = None if layout.leg_qpos is None else np.ascontiguousarray(layout.leg_qpos, dtype=np.intc)
    y = run.circuit_view()
    osc = layout.oscillator if y is not None and layout.oscillator is not None else None
    reader = native.BodyReader(native.dptr(d.qpos), native.dptr(d.qvel), native.dptr(d.sensordata), n,
                               *(native.iptr(a) for a in arrays), None if leg_qpos is None else native.iptr(leg_qpos),
                               layout.torso, layout.tip_radius, CONTACT_FORCE, CONTACT_CLEARANCE,
                               None if osc is None else native.dptr(y), *(osc or (0, 0)),
                               None if osc is None else run.loop.net.hopf_par.ctypes.data)
    reader._keep = (arrays, leg_qpos, y, d, run.loop.net if osc else None)
    out = np.zeros(native.READ_HEAD + 3 * n)
    return C.addressof(reader), out, out.ctypes.data, reader


def ground_is_level(arena) -> bool:
    """Whether the arena's ground is at height 0 everywhere (it keeps the base arena's height_at)."""
    return type(arena).height_at is Arena.height_at


def foot_contact(sensors: np.ndarray, layout: "StateLayout") -> np.ndarray:
    """Per foot: loaded above CONTACT_FORCE or its tip within CONTACT_CLEARANCE of the ground, from the
    sensors' values now (a State's contact; the environment reads it from the data itself)."""
    if layout.flat:   # the ground's height is 0 everywhere (the same numbers, without asking for it)
        clearance = sensors[layout.tip_z] - layout.tip_radius
    else:
        tips = sensors[layout.tippos].reshape(len(layout.legs), 3)
        clearance = tips[:, 2] - layout.tip_radius - layout.ground(tips[:, 0], tips[:, 1])
    return (sensors[layout.touch] > CONTACT_FORCE) | (clearance < CONTACT_CLEARANCE)


def oscillator_phase(y: np.ndarray | None, centre: tuple[float, float] | None, layout: "StateLayout") -> float | None:
    """The oscillator's angle [rad] about its limit cycle's centre (None without a circuit)."""
    if y is None or centre is None:
        return None
    ix, iy = layout.oscillator
    return math.atan2(y[iy] - centre[1], y[ix] - centre[0])


@dataclass(frozen=True)
class StateLayout:
    """Where a State finds its fields in MuJoCo's arrays and the circuit's."""

    legs: tuple[str, ...]
    leg_space: object       # qpos -> (hip, foot) in the controls' units (sim.physics.leg_space_reader)
    joints: np.ndarray      # every actuator's joint column in qpos
    vel: np.ndarray
    touch: np.ndarray
    tippos: np.ndarray
    tip_radius: float
    ground: object
    state_names: tuple[str, ...]
    oscillator: tuple[int, int] | None
    torso: int
    flat: bool              # the ground is flat (height 0)
    leg_qpos: np.ndarray | None   # the seed's robot: the hips' then the feet's qpos columns (None: three joints)

    @property
    def tip_z(self) -> np.ndarray:
        return self.tippos[2::3]
