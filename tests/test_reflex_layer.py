"""The hybrid's reflex layer (csrc/hx_feedback.c) driven directly, its
sensors plain arrays and its leg neurons a made-up state: the climbing
posture's rule in situations that a walk reaches only by chance (a front
and a rear leg stumbling at the same moment)."""
from __future__ import annotations

import ctypes as C

import numpy as np
import pytest

from hexcpg.control.feedback import ControllerConfig
from hexcpg.control.hybrid import reflex_par
from hexcpg.core import native
from hexcpg.core.body import HEXAPOD

LF, LM, LR, RF, RM, RR = range(6)
TRIPOD_A, TRIPOD_B = (LF, RM, LR), (RF, LM, RR)
DT = 0.002          # one physics step [s]
STANCE = -0.02      # the stance legs' foot target: fully extended [m]
SWING = 0.015       # the swinging legs' foot target [m]
STANCE_LOAD = 10.0  # [N]: well above ground_load, so no stance leg retracts


def _pointers(a: np.ndarray):
    return (native.DP * len(a))(*(C.cast(C.c_void_p(a.ctypes.data + a.itemsize * i), native.DP)
                                  for i in range(len(a))))


class ReflexLayer:
    """One hx_reflex over arrays that stand for the physics' sensors."""

    def __init__(self, **gains):
        self.cfg = ControllerConfig(controller="hybrid", **gains).validated()
        self.load, self.shin, self.foot = np.zeros(6), np.zeros(6), np.full(6, STANCE)
        self.quat = np.array([1.0, 0.0, 0.0, 0.0])  # upright: no tilt
        self._arrays = [_pointers(a) for a in (self.load, self.shin, self.foot)]
        self._sensors = native.LegSensors(*(C.cast(a, C.POINTER(native.DP)) for a in self._arrays),
                                          native.dptr(self.quat))
        self._idx = np.arange(6, dtype=np.intc)
        self._par = reflex_par(self.cfg)
        self._body, self._body_arrays = native.body_layout(HEXAPOD)  # the seed's six legs, from the body model
        self.ptr = native.reflex_new(C.byref(self._body), native.iptr(self._idx), C.byref(self._par),
                                     C.byref(self._sensors))
        assert self.ptr
        self.y = np.zeros(6)
        self.lo, self.hi = np.array([-0.7, -0.02]), np.array([0.7, 0.02])

    def steps(self, swinging: tuple[int, ...], seconds: float) -> tuple[np.ndarray, np.ndarray]:
        """Run with the legs in ``swinging`` in swing (their neurons rising)
        and the others in stance; (each foot's offset from its target [m],
        each leg's active-reflex flags) at the end."""
        for i in range(6):
            stance = i not in swinging
            self.load[i] = STANCE_LOAD if stance else 0.0
            self.foot[i] = STANCE if stance else SWING
        for _ in range(int(round(seconds / DT))):
            self.y += np.where(np.isin(np.arange(6), swinging), 0.01, -0.01)
            ctrl = np.zeros(12)
            ctrl[6:] = [SWING if i in swinging else STANCE for i in range(6)]
            target = ctrl[6:].copy()
            native.reflex_apply(self.ptr, native.dptr(self.y), DT, native.dptr(self.lo), native.dptr(self.hi),
                                native.dptr(ctrl))
        flags = np.zeros(6, dtype=np.intc)
        native.reflex_active(self.ptr, native.iptr(flags))
        return ctrl[6:] - target, flags

    def close(self) -> None:
        native.reflex_free(self.ptr)


CLIMBING = 8  # hx_reflex_active's bit for the climbing posture


@pytest.fixture
def layer():
    r = ReflexLayer(climb_drop=0.015, stumble_lift=0.0, stumble_retract=0.0)
    yield r
    r.close()


def test_the_climbing_posture_pitches_the_body_towards_one_stumbling_end(layer):
    settle = 10 * layer.cfg.reflex_tau
    drop = layer.cfg.climb_drop
    off, flags = layer.steps(TRIPOD_A, 0.05)
    assert np.all(off == 0.0) and not np.any(flags & CLIMBING)   # no strike, no posture
    # the swinging left front shin strikes: the rear stance leg (RR) shortens, nothing else moves
    layer.shin[LF] = 1.0
    off, flags = layer.steps(TRIPOD_A, settle)
    assert off[RR] == pytest.approx(drop, rel=1e-3)
    assert np.all(off[[LF, LM, LR, RF, RM]] == 0.0)
    assert flags[RR] & CLIMBING and not np.any(np.delete(flags, RR) & CLIMBING)
    # the strikes stop: after the hold the posture is gone
    layer.shin[LF] = 0.0
    off, flags = layer.steps(TRIPOD_A, layer.cfg.stumble_hold + settle)
    assert abs(off[RR]) < 1e-4 * drop and not np.any(flags & CLIMBING)
    # a swinging rear leg (RR, tripod B now swinging) strikes: the front stance leg (LF) shortens
    layer.shin[RR] = 1.0
    off, flags = layer.steps(TRIPOD_B, settle)
    assert off[LF] == pytest.approx(drop, rel=1e-3)
    assert np.all(np.abs(off[[LM, LR, RF, RM, RR]]) < 1e-4 * drop)   # RR's own posture has died away


def test_no_posture_while_a_front_and_a_rear_leg_stumble_at_once(layer):
    settle = 10 * layer.cfg.reflex_tau
    drop = layer.cfg.climb_drop
    layer.steps(TRIPOD_A, 0.05)
    layer.shin[LF] = 1.0
    off, _ = layer.steps(TRIPOD_A, settle)
    assert off[RR] == pytest.approx(drop, rel=1e-3)
    # the swinging left rear leg strikes too: each end's posture would shorten the legs the
    # other end stands on, so neither acts and the raised rear foot comes back down
    layer.shin[LR] = 1.0
    off, flags = layer.steps(TRIPOD_A, settle)
    assert np.all(np.abs(off) < 1e-4 * drop) and not np.any(flags & CLIMBING)
    # the front strikes stop: once their hold is over, the rear end alone has the front stance leg shorten
    layer.shin[LF] = 0.0
    off, flags = layer.steps(TRIPOD_A, layer.cfg.stumble_hold + settle)
    assert off[RF] == pytest.approx(drop, rel=1e-3) and flags[RF] & CLIMBING
    assert np.all(np.abs(off[[LF, LM, LR, RM, RR]]) < 1e-4 * drop)


def _yawed(angle: float) -> np.ndarray:
    """The body's orientation quaternion (w, x, y, z) turned by ``angle`` about the vertical."""
    return np.array([np.cos(angle / 2), 0.0, 0.0, np.sin(angle / 2)])


def _hips(layer: ReflexLayer, hip: float = 0.3) -> np.ndarray:
    """One step's hip targets for a mapping that asks every hip for ``hip``."""
    ctrl = np.concatenate((np.full(6, hip), np.full(6, STANCE)))
    native.reflex_apply(layer.ptr, native.dptr(layer.y), DT, native.dptr(layer.lo), native.dptr(layer.hi),
                        native.dptr(ctrl))
    return ctrl[:6]


@pytest.mark.parametrize("start", [0.0, 3.0])   # 3.0 + 0.2: the heading wraps past pi
def test_the_heading_hold_scales_the_strokes_against_the_turn_since_the_start(start):
    r = ReflexLayer(heading_gain=1.5, stumble_lift=0.0, climb_drop=0.0)
    try:
        r.load[:] = STANCE_LOAD
        r.quat[:] = _yawed(start)
        assert np.allclose(_hips(r), 0.3)            # the start heading is the one held
        turned = 0.2                                 # turned left (counter-clockwise) since
        r.quat[:] = _yawed(start + turned)
        hips = _hips(r)
        assert np.allclose(hips[:3], 0.3 * (1 + 1.5 * turned))   # the left strokes lengthen
        assert np.allclose(hips[3:], 0.3 * (1 - 1.5 * turned))   # the right ones shorten: it turns back right
        r.quat[:] = _yawed(start - 3.0)              # far round to the right: the factor stops at [0, 2]
        hips = _hips(r)
        assert np.allclose(hips[:3], 0.0) and np.allclose(hips[3:], 0.6)
    finally:
        r.close()
