"""ctypes face of the compiled C core (csrc/), built into the package.

Every struct mirrored here is checked field by field, by name, against the
library's own layout table when it loads (``hx_abi_fields``: each struct's
sizeof and each field's offsetof and size), and the ABI version must match:
a library built from other headers is refused, naming the first field that
differs, instead of corrupting memory.  Parameter
arrays are numpy structured arrays whose dtypes mirror the C structs.
"""
from __future__ import annotations

import ctypes as C
import glob
import os

import numpy as np

_here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: The one place the ABI version is written: setup.py and csrc/Makefile read
#: this line and compile it into the library as HX_ABI_VERSION.
ABI_VERSION = 14


def _load() -> C.CDLL:
    candidates = sorted(glob.glob(os.path.join(_here, "libhexcpg*.so")) +
                        glob.glob(os.path.join(_here, "libhexcpg*.pyd")) +
                        glob.glob(os.path.join(_here, "libhexcpg*.dylib")))
    if not candidates:
        raise ImportError(
            "hexcpg's compiled core is missing: install the package with "
            "'pip install .' (it needs a C compiler), or run scripts/setup.sh")
    return C.CDLL(candidates[0])


lib = _load()

DP = C.POINTER(C.c_double)
IP = C.POINTER(C.c_int)

RHS_FN = C.CFUNCTYPE(None, C.c_double, DP, DP, IP, C.c_void_p)

OK, ERR_STEP_TOO_SMALL, ERR_NONFINITE, ERR_MAX_STEPS, ERR_BAD_ARGUMENT, ERR_NO_MEMORY = 0, -1, -2, -3, -4, -5
STATUS_MESSAGES = {
    OK: "The solver successfully reached the end of the integration interval.",
    ERR_STEP_TOO_SMALL: "Required step size is less than the spacing between numbers (stiff or singular problem).",
    ERR_NONFINITE: "The solution became non-finite (NaN or Inf).",
    ERR_MAX_STEPS: "The step budget was exhausted before the end of the interval (a stiff or chattering problem).",
    ERR_BAD_ARGUMENT: "Invalid arguments were passed to the solver.",
    ERR_NO_MEMORY: "The solver could not allocate its workspace (out of memory).",
}


class Tableau(C.Structure):
    _fields_ = [("name", C.c_char_p), ("stages", C.c_int), ("order", C.c_int),
                ("error_order", C.c_int), ("c", DP), ("a", DP), ("b", DP), ("e", DP),
                ("dense_order", C.c_int), ("dense_degree", C.c_int), ("dense", DP)]


class Stats(C.Structure):
    _fields_ = [("nfev", C.c_long), ("n_accepted", C.c_long), ("n_rejected", C.c_long),
                ("n_switches", C.c_long), ("t_fail", C.c_double), ("sample_absmax", C.c_double)]


class JointLimits(C.Structure):
    _fields_ = [("hip_lo", C.c_double), ("hip_hi", C.c_double), ("foot_lo", C.c_double),
                ("foot_hi", C.c_double), ("hip_rate", C.c_double)]


class LegMapping(C.Structure):
    _fields_ = [("hip_scale", C.c_double), ("hip_offset", C.c_double), ("foot_scale", C.c_double),
                ("foot_offset", C.c_double)]


class ReflexPar(C.Structure):
    """hx_reflex_par (hx_feedback.h)."""
    _fields_ = [(n, C.c_double) for n in ("stumble_force", "stumble_lift", "stumble_retract", "stumble_hold",
                                          "ground_load", "search_delay", "search_lift", "search_retract",
                                          "search_hold", "extend_tol", "support_drop", "support_tilt",
                                          "smooth_tau", "climb_drop", "tip_stumble", "heading_gain",
                                          "line_gain", "seesaw_tilt", "seesaw_shift")]


class RulesPar(C.Structure):
    """hx_rules_par (hx_feedback.h)."""
    _fields_ = [(n, C.c_double) for n in ("tau", "gain", "y_aep", "y_pep", "p_min", "w2", "w2c", "w3", "w3c",
                                          "early", "late", "contra1", "foot_amp", "foot_tau", "touch_load")]


class BodyLayout(C.Structure):
    """hx_body_layout (hx_feedback.h): the body's legs as the C loop needs them."""
    _fields_ = [("n_legs", C.c_int), ("side", IP), ("anterior", IP), ("posterior", IP), ("contralateral", IP)]


def body_layout(body) -> tuple[BodyLayout, list]:
    """The layout of a core.body.Body for the C core, and the arrays it
    points into (keep them alive as long as the layout is used)."""
    names = body.leg_names
    index = {leg: i for i, leg in enumerate(names)}
    at = lambda leg: -1 if leg is None else index[leg]  # noqa: E731 - C's "no such leg"
    arrays = [np.array(v, dtype=np.intc) for v in (
        [body.leg(leg).side for leg in names], [at(body.anterior(leg)) for leg in names],
        [at(body.posterior(leg)) for leg in names], [index[body.partner(leg)] for leg in names])]
    return BodyLayout(len(names), *(a.ctypes.data_as(IP) for a in arrays)), arrays


class LegSensors(C.Structure):
    """hx_leg_sensors: per leg, where its foot load and shin force are read."""
    _fields_ = [("load", C.POINTER(DP)), ("shin", C.POINTER(DP)), ("foot", C.POINTER(DP)), ("body_quat", DP),
                ("body_pos", DP)]


#: numpy mirrors of the neuron parameter structs (hx_network.h).
HOPF_PAR = np.dtype([("alpha", "f8"), ("mu", "f8"), ("omega", "f8"), ("cx", "f8"), ("cy", "f8")])
SHIFT_PAR = np.dtype([("tau", "f8"), ("k", "f8")])
THRESH_PAR = np.dtype([("tau", "f8"), ("gain", "f8"), ("thresh", "f8"), ("bias", "f8")])


class Network(C.Structure):
    _fields_ = [
        ("n_states", C.c_int),
        ("n_hopf", C.c_int), ("hopf_idx", IP), ("hopf_par", C.c_void_p),
        ("n_shift", C.c_int), ("shift_idx", IP), ("shift_par", C.c_void_p),
        ("n_thresh", C.c_int), ("thresh_idx", IP), ("thresh_par", C.c_void_p),
        ("in_ptr", IP), ("in_src", IP), ("in_w", DP),
    ]


class Sensing(C.Structure):
    """hx_sensing: circuit state slots fed from physics arrays each step."""
    _fields_ = [("n", C.c_int), ("slot", IP), ("src", C.POINTER(DP)), ("scale", DP), ("values", DP)]


class LoopParts(C.Structure):
    """hx_loop_parts: what one closed loop steps (hx_cosim.h)."""
    _fields_ = [("stepper", C.c_void_p), ("rules", C.c_void_p), ("controller", C.c_void_p),
                ("sense", C.POINTER(Sensing)), ("reflex", C.c_void_p), ("lo", C.c_double * 2),
                ("hi", C.c_double * 2)]


class StepCtx(C.Structure):
    """hx_step_ctx: one physics step's context, passed along a closed loop's stages (hx_cosim.h)."""
    _fields_ = [("t", C.c_double), ("dt", C.c_double), ("y", DP), ("ctrl", DP), ("t_fail", C.c_double)]


#: A stage's function: int run(void *self, hx_step_ctx *ctx) (HX_OK, or an error code with ctx.t_fail set).
STAGE_FN = C.CFUNCTYPE(C.c_int, C.c_void_p, C.POINTER(StepCtx))


class Stage(C.Structure):
    """hx_stage: one stage of a closed loop, its function and what it acts on."""
    _fields_ = [("run", C.c_void_p), ("self", C.c_void_p)]


class CircuitStage(C.Structure):
    """hx_circuit_stage: the circuit's stepper and its sensor inputs (NULL: none)."""
    _fields_ = [("stepper", C.c_void_p), ("sense", C.POINTER(Sensing))]


class LegIK(C.Structure):
    """hx_leg_ik (hx_ik.h): one three-joint leg's segments, tip constants and joint limits."""
    _fields_ = [("coxa_length", C.c_double), ("femur_length", C.c_double), ("tibia_length", C.c_double),
                ("stance_width", C.c_double), ("body_height", C.c_double), ("stride_gain", C.c_double),
                ("lift_gain", C.c_double), ("foot_lo", C.c_double), ("mount", C.c_double), ("x0", C.c_double),
                ("lo", C.c_double * 3), ("hi", C.c_double * 3), ("femur_z", C.c_double), ("offset", C.c_double * 3)]


class IKStage(C.Structure):
    """hx_ik_stage (hx_ik.h): the legs, the servos' speed limit, where the joint targets go."""
    _fields_ = [("n_legs", C.c_int), ("legs", C.POINTER(LegIK)), ("rate", C.c_double), ("out", C.POINTER(C.c_double)),
                ("prev", C.POINTER(C.c_double)), ("first", C.c_int), ("qpos", C.POINTER(C.c_double)),
                ("q_adr", C.POINTER(C.c_int)), ("measured", C.POINTER(C.c_double))]


class ReflexStage(C.Structure):
    """hx_reflex_stage: the reflex layer and the joint limits it clamps to ({hip, foot})."""
    _fields_ = [("reflex", C.c_void_p), ("lo", C.c_double * 2), ("hi", C.c_double * 2)]


class Recorder(C.Structure):
    """hx_recorder (hx_step.h): a recorded closed loop's arguments, kept for a call per control period."""
    _fields_ = [("stages", C.POINTER(Stage)), ("n_stages", C.c_int), ("step", C.c_void_p), ("model", C.c_void_p),
                ("data", C.c_void_p), ("ctrl", DP), ("n_ctrl", C.c_int), ("act_force", DP), ("act_vel", DP),
                ("n_act", C.c_int), ("qpos", DP), ("nq", C.c_int), ("qvel", DP), ("nv", C.c_int), ("sens", DP),
                ("ns", C.c_int), ("dt", C.c_double), ("every", C.c_int), ("work", DP), ("t_fail", DP),
                ("out_qpos", DP), ("out_qvel", DP), ("out_sens", DP), ("out_ctrl", DP), ("out_work", DP),
                ("done", C.c_int)]


class Steering(C.Structure):
    """hx_steering (hx_step.h): where a turn or frequency command goes in a running network."""
    _fields_ = [("hopf", C.c_void_p), ("shift", C.c_void_p), ("n_shift", C.c_int), ("lag", IP),
                ("thresh", C.c_void_p), ("n_legs", C.c_int), ("leg_row", IP), ("leg_side", IP),
                ("base_gain", DP), ("base_bias", DP), ("swing", DP)]


class BodyReader(C.Structure):
    """hx_body_reader (hx_step.h): where the body's state is in the physics' arrays."""
    _fields_ = [("qpos", DP), ("qvel", DP), ("sens", DP), ("n_legs", C.c_int), ("touch", IP), ("tip", IP),
                ("leg_qpos", IP), ("torso", C.c_int), ("tip_radius", C.c_double), ("contact_force", C.c_double),
                ("contact_clearance", C.c_double), ("y", DP), ("osc_x", C.c_int), ("osc_y", C.c_int),
                ("hopf", C.c_void_p)]


#: The values hx_read_body writes before the per-leg ones (hx_step.h).
READ_HEAD = 14


def _sig_of(library: C.CDLL, name, restype, *argtypes):
    fn = getattr(library, name)
    fn.restype = restype
    fn.argtypes = list(argtypes)
    return fn


def _sig(name, restype, *argtypes):
    fn = getattr(lib, name)
    fn.restype = restype
    fn.argtypes = list(argtypes)
    return fn


class AbiField(C.Structure):
    """hx_abi_field (hx_abi.h): one row of the library's layout table."""
    _fields_ = [("type", C.c_char_p), ("field", C.c_char_p), ("offset", C.c_size_t), ("size", C.c_size_t)]


#: The C struct each mirror above stands for, by the name hx_abi_fields gives it.
MIRRORS = {"hx_tableau": Tableau, "hx_stats": Stats, "hx_network": Network, "hx_hopf_par": HOPF_PAR,
           "hx_shift_par": SHIFT_PAR, "hx_thresh_par": THRESH_PAR, "hx_leg_mapping": LegMapping,
           "hx_joint_limits": JointLimits, "hx_reflex_par": ReflexPar, "hx_rules_par": RulesPar,
           "hx_leg_sensors": LegSensors, "hx_body_layout": BodyLayout, "hx_sensing": Sensing, "hx_loop_parts": LoopParts,
           "hx_step_ctx": StepCtx, "hx_stage": Stage, "hx_circuit_stage": CircuitStage, "hx_reflex_stage": ReflexStage,
           "hx_leg_ik": LegIK, "hx_ik_stage": IKStage, "hx_recorder": Recorder, "hx_steering": Steering,
           "hx_body_reader": BodyReader}


def mirror_layout(mirror) -> dict[str, tuple[int, int]]:
    """field name -> (offset, size) of a ctypes Structure or numpy structured dtype; '' -> (0, sizeof)."""
    if isinstance(mirror, np.dtype):
        out = {name: (off, dt.itemsize) for name, (dt, off, *_r) in mirror.fields.items()}
        return {"": (0, mirror.itemsize), **out}
    return {"": (0, C.sizeof(mirror)), **{name: (getattr(mirror, name).offset, getattr(mirror, name).size)
                                          for name, *_t in mirror._fields_}}


def library_layout(library: C.CDLL) -> dict[str, dict[str, tuple[int, int]]]:
    """struct name -> field name -> (offset, size), as the library was compiled."""
    fields = library.hx_abi_fields
    fields.restype, fields.argtypes = C.POINTER(AbiField), [IP]
    n = C.c_int(0)
    rows = fields(C.byref(n))
    out: dict[str, dict[str, tuple[int, int]]] = {}
    for i in range(n.value):
        r = rows[i]
        out.setdefault(r.type.decode(), {})[r.field.decode()] = (int(r.offset), int(r.size))
    return out


def check_layout(library: C.CDLL) -> None:
    """Refuse a library built for another ABI version, or whose structs differ
    from the mirrors here in any field's name, offset or size (named)."""
    version = _sig_of(library, "hx_abi_version", C.c_int)()
    if version != ABI_VERSION:
        raise ImportError(f"hexcpg's compiled core has ABI {version}, this Python code expects {ABI_VERSION}: "
                          "reinstall the package (scripts/setup.sh)")
    theirs_all = library_layout(library)
    if set(theirs_all) != set(MIRRORS):
        raise ImportError(f"hexcpg's compiled core describes the structs {sorted(set(theirs_all) ^ set(MIRRORS))} "
                          "differently from this Python code: reinstall the package")
    for name, mirror in MIRRORS.items():
        ours, theirs = mirror_layout(mirror), theirs_all[name]
        for field in sorted(set(ours) | set(theirs), key=lambda f: (theirs.get(f, ours.get(f, (0,)))[0], f)):
            if ours.get(field) != theirs.get(field):
                what = f"{name}.{field}" if field else f"sizeof({name})"
                raise ImportError(f"hexcpg's compiled core disagrees on {what}: offset, size "
                                  f"{theirs.get(field, 'missing')} in C, {ours.get(field, 'missing')} here: "
                                  "reinstall the package (or update the mirror in hexcpg/core/native.py)")


check_layout(lib)

tableau_rkf45 = _sig("hx_tableau_rkf45", C.POINTER(Tableau))
tableau_rk4 = _sig("hx_tableau_rk4", C.POINTER(Tableau))
solver_new = _sig("hx_solver_new", C.c_void_p, C.POINTER(Tableau), C.c_int, C.c_void_p, C.c_void_p,
                  C.c_int, C.c_void_p, C.c_double, DP, C.c_double, C.c_double, C.c_double, IP)
solver_free = _sig("hx_solver_free", None, C.c_void_p)
solver_set_affine_switches = _sig("hx_solver_set_affine_switches", None, C.c_void_p, C.c_int)
solver_set_max_step = _sig("hx_solver_set_max_step", None, C.c_void_p, C.c_double)
solver_set_step_budget = _sig("hx_solver_set_step_budget", None, C.c_void_p, C.c_long)
solver_get_stats = _sig("hx_solver_get_stats", None, C.c_void_p, C.POINTER(Stats))
solver_time = _sig("hx_solver_time", C.c_double, C.c_void_p)
solver_advance = _sig("hx_solver_advance", C.c_int, C.c_void_p, C.c_double, DP, C.c_int, DP)
fixed_integrate = _sig("hx_fixed_integrate", C.c_int, C.POINTER(Tableau), C.c_int, C.c_void_p,
                       C.c_void_p, C.c_int, C.c_void_p, C.c_double, DP, C.c_double, C.c_long,
                       C.c_int, DP, DP, IP, C.POINTER(C.c_long))
network_rhs_ptr = C.cast(lib.hx_network_rhs, C.c_void_p).value
network_switch_ptr = C.cast(lib.hx_network_switch, C.c_void_p).value
network_integrate = _sig("hx_network_integrate", C.c_int, C.POINTER(Network), DP, C.c_double,
                         C.c_double, DP, C.c_int, C.c_double, C.c_double, DP, C.POINTER(Stats))
network_integrate_batch = _sig("hx_network_integrate_batch", C.c_int, C.POINTER(Network), C.c_int,
                               C.c_void_p, C.c_void_p, C.c_void_p, DP, DP, C.c_double, C.c_double, DP,
                               C.c_int, C.c_double, C.c_double, DP, C.c_void_p, IP, C.c_int)
cpu_count = _sig("hx_cpu_count", C.c_int)
stepper_new = _sig("hx_stepper_new", C.c_void_p, C.POINTER(Network), DP, C.c_double, C.c_double,
                   C.c_double, IP)
stepper_advance = _sig("hx_stepper_advance", C.c_int, C.c_void_p, C.c_double, DP, C.c_int, DP)
stepper_state = _sig("hx_stepper_state", DP, C.c_void_p)
stepper_time = _sig("hx_stepper_time", C.c_double, C.c_void_p)
stepper_stats = _sig("hx_stepper_stats", None, C.c_void_p, C.POINTER(Stats))
stepper_params_changed = _sig("hx_stepper_params_changed", None, C.c_void_p)
stepper_free = _sig("hx_stepper_free", None, C.c_void_p)
controller_new = _sig("hx_controller_new", C.c_void_p, C.c_int, C.c_int, IP, DP, C.POINTER(JointLimits))
controller_free = _sig("hx_controller_free", None, C.c_void_p)
controller_set_mapping = _sig("hx_controller_set_mapping", None, C.c_void_p, C.c_int, C.POINTER(LegMapping))
controller_set_outputs = _sig("hx_controller_set_outputs", None, C.c_void_p, DP)
controller_reset = _sig("hx_controller_reset", None, C.c_void_p)
controller_targets = _sig("hx_controller_targets", None, C.c_void_p, DP, C.c_double, DP)
controller_map = _sig("hx_controller_map", None, C.c_void_p, C.c_int, DP, C.c_double, DP)
closed_loop_parts = _sig("hx_closed_loop_parts", C.c_int, C.POINTER(LoopParts), C.c_void_p, C.c_void_p, C.c_void_p,
                         DP, DP, DP, C.c_int, DP, C.c_int, C.c_double, C.c_double, C.c_int, DP, DP)
closed_loop_stages = _sig("hx_closed_loop_stages", C.c_int, C.POINTER(Stage), C.c_int, C.c_void_p, C.c_void_p,
                          C.c_void_p, DP, DP, DP, C.c_int, DP, C.c_int, C.c_double, C.c_double, C.c_int, DP, DP)
#: the step API's per-period calls take their structs and arrays as addresses (ints): converting a pointer
#: argument costs more than the work some of them do (hx_step.h)
VP = C.c_void_p
recorder_run = _sig("hx_recorder_run", C.c_int, C.c_void_p, C.c_double, C.c_int, C.c_int)
steer = _sig("hx_steer", None, C.c_void_p, C.c_int, C.c_double, VP, VP, C.c_int, C.c_double, C.c_double)
read_body = _sig("hx_read_body", None, C.c_void_p, VP, VP)
#: The built-in stages' functions (hx_cosim.h), for Stage.run.
STAGE_CIRCUIT, STAGE_RULES, STAGE_MAPPING, STAGE_REFLEX, STAGE_IK, STAGE_LEG_SENSE = (
    C.cast(getattr(lib, f"hx_stage_{k}"), C.c_void_p).value
    for k in ("circuit", "rules", "mapping", "reflex", "ik", "leg_sense"))
ik_solve = _sig("hx_ik_solve", C.c_int, C.POINTER(LegIK), DP, DP)
ik_forward = _sig("hx_ik_forward", None, C.POINTER(LegIK), DP, DP)
ik_map = _sig("hx_ik_map", None, C.POINTER(IKStage), C.c_int, DP, C.c_double, DP)
reflex_new = _sig("hx_reflex_new", C.c_void_p, C.POINTER(BodyLayout), IP, C.POINTER(ReflexPar), C.POINTER(LegSensors))
reflex_free = _sig("hx_reflex_free", None, C.c_void_p)
reflex_counts = _sig("hx_reflex_counts", None, C.c_void_p, C.POINTER(C.c_long), C.POINTER(C.c_long))
reflex_apply = _sig("hx_reflex_apply", None, C.c_void_p, DP, C.c_double, DP, DP, DP)
reflex_active = _sig("hx_reflex_active", None, C.c_void_p, IP)
rules_new = _sig("hx_rules_new", C.c_void_p, C.POINTER(BodyLayout), C.POINTER(RulesPar), DP, C.POINTER(DP))
rules_free = _sig("hx_rules_free", None, C.c_void_p)
rules_step = _sig("hx_rules_step", DP, C.c_void_p, C.c_double)
rules_state = _sig("hx_rules_state", DP, C.c_void_p)


def dptr(a: np.ndarray):
    return a.ctypes.data_as(DP)


def iptr(a: np.ndarray):
    return a.ctypes.data_as(IP)


def vptr(a: np.ndarray) -> C.c_void_p:
    return C.c_void_p(a.ctypes.data)


def tableau_arrays(tab) -> dict:
    """The tableau the C core steps with, as numpy arrays (for tests and docs)."""
    t = tab.contents
    s = t.stages
    return {
        "name": t.name.decode(), "stages": s, "order": t.order, "error_order": t.error_order,
        "c": np.ctypeslib.as_array(t.c, (s,)).copy(),
        "a": np.ctypeslib.as_array(t.a, (s * s,)).reshape(s, s).copy(),
        "b": np.ctypeslib.as_array(t.b, (s,)).copy(),
        "e": np.ctypeslib.as_array(t.e, (s,)).copy(),
        "dense_order": t.dense_order,
        # (stages + 1) x degree: w_j(th) = sum_k dense[j, k] th^(k+1); row `stages` weighs f(t + h, y_new)
        "dense": (np.ctypeslib.as_array(t.dense, ((s + 1) * t.dense_degree,)).reshape(s + 1, t.dense_degree).copy()
                  if t.dense_degree else np.zeros((s + 1, 0))),
    }


class Stepper:
    """A network stepper (an opaque C handle) advanced tick by tick."""

    def __init__(self, network: Network, keep: object, y0: np.ndarray, rtol: float, atol: float):
        self._keep = keep  # the arrays the network points at must outlive the handle
        status = C.c_int(0)
        self.ptr = stepper_new(C.byref(network), dptr(np.ascontiguousarray(y0, dtype=float)), 0.0, rtol, atol,
                               C.byref(status))
        if not self.ptr:
            if status.value == ERR_NO_MEMORY:
                raise MemoryError(STATUS_MESSAGES[ERR_NO_MEMORY])
            raise ValueError(STATUS_MESSAGES.get(status.value, "bad arguments for the circuit stepper"))

    def stats(self) -> Stats:
        s = Stats()
        stepper_stats(self.ptr, C.byref(s))
        return s

    def __del__(self, _free=stepper_free):
        # the free function is bound when the class is made: at interpreter exit the module's names are gone
        if getattr(self, "ptr", None):
            _free(self.ptr)
            self.ptr = None
