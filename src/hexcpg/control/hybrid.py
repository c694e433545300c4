"""The hybrid controller: the CPG plus sensory feedback, all in the C loop.

- Load feedback (on the circuit's state): each foot's normal load enters
  its own leg neuron's input with weight ``load_feedback`` (a ``sensor.load``
  input, as a circuit file could give it).  Negative: a leg that carries
  weight lifts off later, so its neighbours' missing support (over a gap, on
  a block's edge) keeps it down.
- Support gating (on the circuit's state): each leg neuron reads its
  neighbours' loads too, so it lifts off late while they carry little.
- Stumbling correction (a shin, or with ``tip_stumble`` a foot's tip, that
  strikes something in swing), leg retraction, support by the neighbours,
  the climbing posture and the heading hold (on the joint targets after the
  mapping): see csrc/hx_feedback.h and `HybridOptions`.
"""
from __future__ import annotations

import ctypes as C
import math
from dataclasses import replace

import numpy as np

from ..circuit.network import Circuit
from ..circuit.spec import with_leg_sensors, with_neighbour_loads
from ..core import native
from ..core.body import Body
from ..core.layout import BODY, SENSOR_PREFIX
from .cpg import CpgController, LoopParts
from .feedback import HybridOptions
from .mapping import JointLimits, MappingConfig



def leg_inputs(kind: str, body: Body = BODY) -> tuple[str, ...]:
    """The sensor input of one kind for every leg of ``body``, in its order."""
    return tuple(f"{SENSOR_PREFIX}{kind}_{leg}" for leg in body.leg_names)


def neighbours(body: Body = BODY) -> dict[str, tuple[str, ...]]:
    """Each leg's front, rear and opposite neighbours."""
    return {leg: body.neighbours(leg) for leg in body.leg_names}


#: The reference body's (the hexapod's) neighbours.
NEIGHBOURS: dict[str, tuple[str, ...]] = neighbours()
#: The body's orientation quaternion and position (not circuit inputs: the reflexes read them).
BODY_QUAT, BODY_POS = "body.quat", "body.pos"


def reflex_par(cfg: HybridOptions) -> native.ReflexPar:
    return native.ReflexPar(cfg.stumble_force, cfg.stumble_lift, cfg.stumble_retract, cfg.stumble_hold,
                            cfg.ground_load, cfg.search_delay, cfg.search_lift, cfg.search_retract,
                            cfg.search_hold, cfg.extend_tol, cfg.support_drop, math.radians(cfg.support_tilt),
                            cfg.reflex_tau, cfg.climb_drop, cfg.tip_stumble, cfg.heading_gain,
                            cfg.line_gain, math.radians(cfg.seesaw_tilt), cfg.seesaw_shift)


class Reflexes:
    """The C reflex layer (an opaque handle) for ``body``, reading the feet's
    loads and the shins' forces through ``pointers``."""

    def __init__(self, leg_index: np.ndarray, cfg: HybridOptions, pointers, body: Body = BODY):
        self.legs = body.leg_names
        n = len(self.legs)
        self._load = (native.DP * n)(*pointers(leg_inputs("load", body)))
        self._shin = (native.DP * n)(*pointers(leg_inputs("stumble", body)))
        self._foot = (native.DP * n)(*pointers(leg_inputs("foot", body)))
        self._quat, self._pos = pointers((BODY_QUAT, BODY_POS))
        self._sensors = native.LegSensors(*(C.cast(a, C.POINTER(native.DP)) for a in (self._load, self._shin,
                                                                                   self._foot)), self._quat, self._pos)
        self._idx = np.ascontiguousarray(leg_index, dtype=np.intc)
        self._par = reflex_par(cfg)
        self._body, self._body_arrays = native.body_layout(body)  # the neighbours and sides, from the body model
        self.ptr = native.reflex_new(C.byref(self._body), native.iptr(self._idx), C.byref(self._par),
                                     C.byref(self._sensors))
        if not self.ptr:
            raise MemoryError("could not create the reflex layer")

    def counts(self) -> dict[str, dict[str, int]]:
        """How often each reflex triggered, per leg."""
        st, se = (C.c_long * len(self.legs))(), (C.c_long * len(self.legs))()
        native.reflex_counts(self.ptr, st, se)
        return {"stumble_corrections": dict(zip(self.legs, map(int, st))),
                "retractions": dict(zip(self.legs, map(int, se)))}

    def __del__(self, _free=native.reflex_free):
        # the free function is bound when the class is made: at interpreter exit the module's names are gone
        if getattr(self, "ptr", None):
            _free(self.ptr)
            self.ptr = None


class HybridController(CpgController):
    """The circuit (with load feedback) -> mapping -> reflexes -> targets;
    always closed loop."""

    name = "hybrid"
    reads_sensors = True

    @classmethod
    def build(cls, request) -> "HybridController":
        """For one walk; the heading hold keeps the start heading, so it is
        off while the walk is told to steer (it would undo the turn)."""
        own = request.options.of(cls.name)  # its own options class: the hybrid's gains only
        feedback = replace(own, heading_gain=0.0) if request.steering else own
        return cls(request.circuit, request.mapping, request.limits, feedback, rtol=request.rtol, atol=request.atol)

    def __init__(self, circuit: Circuit, mapping: MappingConfig, limits: JointLimits, feedback: HybridOptions,
                 *, rtol: float = 1e-6, atol: float = 1e-9):
        self.feedback = feedback
        spec = circuit.spec
        self.body = spec.body
        if feedback.load_feedback != 0.0:
            spec = with_leg_sensors(spec, "load", feedback.load_feedback)
        if feedback.support_gating != 0.0:
            spec = with_neighbour_loads(spec, neighbours(self.body), feedback.support_gating, feedback.support_load)
        if spec is not circuit.spec:
            circuit = Circuit(spec, circuit.options, circuit.base_spec)
        super().__init__(circuit, mapping, limits, rtol=rtol, atol=atol)
        self.reflexes: Reflexes | None = None

    @property
    def sensor_inputs(self) -> tuple[str, ...]:
        inputs = (leg_inputs(k, self.body) for k in ("load", "stumble", "foot"))
        return tuple(dict.fromkeys((*self.circuit.spec.sensors, *(i for group in inputs for i in group), BODY_QUAT,
                                     BODY_POS)))

    def closed_loop(self, y0: np.ndarray, pointers) -> LoopParts:
        loop = super().closed_loop(y0, pointers)
        self.reflexes = Reflexes(self.circuit.leg_index, self.feedback, pointers, self.body)
        lim = self.limits
        foot_lo, foot_hi = lim.reflex_range
        stage = native.ReflexStage(self.reflexes.ptr, (-lim.hip_range, foot_lo), (lim.hip_range, foot_hi))
        loop.add(native.STAGE_REFLEX, C.cast(C.pointer(stage), C.c_void_p), keep=[stage, self.reflexes])
        return loop
