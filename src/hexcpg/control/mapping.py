"""The seed's "scaling/H and offset/H": how neuron outputs become joint targets.

hip target  = hip_scale * (y_leg - hip_offset)   [rad], clamped, rate-limited
foot target = foot_offset + foot_scale * y_out   [m, +z lifts], clamped

A leg neuron rises towards 5 while its output is above the threshold (the
swing) and decays otherwise (the stance), so the hip swings forward in swing
and back in stance; its mean is about 5 x the swing fraction, which is where
hip_offset centres the stroke.  The foot lifts while its output is high, a
window that brackets the swing window.
"""
from __future__ import annotations

import ctypes as C
from dataclasses import dataclass

import numpy as np

from .. import _core
from ..circuit.network import Circuit
from ..errors import finite_number, positive
from ..robot.config import RobotConfig


@dataclass(frozen=True, kw_only=True)
class MappingConfig:
    """hip_scale [rad per unit], hip_offset [state units], foot_scale [m per
    unit], foot_offset [m].  Defaults walk all three gaits forward."""

    hip_scale: float = 0.277
    hip_offset: float = 1.21
    foot_scale: float = 0.028
    foot_offset: float = -0.040

    def validated(self) -> "MappingConfig":
        for name in ("hip_scale", "hip_offset", "foot_scale", "foot_offset"):
            finite_number(name, getattr(self, name))
        positive("hip_scale", self.hip_scale, "rad per unit")
        return self


class _CController(C.Structure):
    L = 8
    _fields_ = [("n_legs", C.c_int), ("n_states", C.c_int), ("leg_idx", _core.IP), ("out_w", _core.DP),
                ("hip_scale", C.c_double * L), ("hip_offset", C.c_double * L),
                ("foot_scale", C.c_double * L), ("foot_offset", C.c_double * L),
                ("hip_lo", C.c_double), ("hip_hi", C.c_double), ("foot_lo", C.c_double),
                ("foot_hi", C.c_double), ("hip_rate", C.c_double),
                ("prev_hip", C.c_double * L), ("has_prev", C.c_int)]


_core.lib.hx_controller_map.restype = None
_core.lib.hx_controller_map.argtypes = [C.POINTER(_CController), C.c_int, _core.DP, C.c_double, _core.DP]
_core.lib.hx_closed_loop.restype = C.c_int
_core.lib.hx_closed_loop.argtypes = [C.c_void_p, C.POINTER(_CController), C.c_void_p, C.c_void_p,
                                     C.c_void_p, _core.DP, _core.DP, _core.DP, C.c_int, C.c_double,
                                     C.c_double, C.c_int, _core.DP, _core.DP]


class Controller:
    """The C controller for one circuit, mapping and robot (holds its state:
    the rate limiter's last hip targets)."""

    def __init__(self, circuit: Circuit, mapping: MappingConfig, robot: RobotConfig):
        self.leg_idx = np.ascontiguousarray(circuit.leg_index, dtype=np.intc)
        self.out_w = np.ascontiguousarray(circuit.output_matrix, dtype=float)
        s = _CController()
        s.n_legs, s.n_states = 6, circuit.n_states
        s.leg_idx, s.out_w = _core.iptr(self.leg_idx), _core.dptr(self.out_w)
        for i in range(6):
            s.hip_scale[i], s.hip_offset[i] = mapping.hip_scale, mapping.hip_offset
            s.foot_scale[i], s.foot_offset[i] = mapping.foot_scale, mapping.foot_offset
        s.hip_lo, s.hip_hi = -robot.hip_range, robot.hip_range
        s.foot_lo, s.foot_hi = -robot.foot_range, robot.foot_range
        s.hip_rate = robot.hip_max_speed
        self.struct = s

    def map(self, states: np.ndarray, dt: float) -> np.ndarray:
        """(n_steps, 12) controls for circuit states (n_steps, n_states) at ticks dt apart."""
        y = np.ascontiguousarray(states, dtype=float)
        ctrl = np.zeros((y.shape[0], 12))
        _core.lib.hx_controller_map(C.byref(self.struct), y.shape[0], _core.dptr(y), dt, _core.dptr(ctrl))
        return ctrl

    def reset(self) -> None:
        self.struct.has_prev = 0

    def set_mapping(self, mapping: dict, new_outputs=None) -> None:
        """Change the mapping (and, optionally, the output weights) in place."""
        for i in range(6):
            self.struct.hip_scale[i] = mapping["hip_scale"]
            self.struct.hip_offset[i] = mapping["hip_offset"]
            self.struct.foot_scale[i] = mapping["foot_scale"]
            self.struct.foot_offset[i] = mapping["foot_offset"]
        if new_outputs is not None:
            self.out_w[:] = new_outputs
