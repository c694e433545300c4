"""ctypes face of the compiled C core (csrc/), built into the package."""
from __future__ import annotations

import ctypes as C
import glob
import os

import numpy as np

_here = os.path.dirname(os.path.abspath(__file__))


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
LP = C.POINTER(C.c_long)

RHS_FN = C.CFUNCTYPE(None, C.c_double, DP, DP, IP, C.c_void_p)
SWITCH_FN = C.CFUNCTYPE(None, C.c_double, DP, DP, C.c_void_p)

STATUS_MESSAGES = {
    0: "The solver successfully reached the end of the integration interval.",
    -1: "Required step size fell below the floating-point limit (stiff or singular problem).",
    -2: "The solution became non-finite (NaN or Inf).",
    -3: "The step budget was exhausted before the end of the interval.",
    -4: "Invalid arguments were passed to the solver.",
}


class Tableau(C.Structure):
    _fields_ = [("name", C.c_char_p), ("stages", C.c_int), ("order", C.c_int),
                ("error_order", C.c_int), ("c", DP), ("a", DP), ("b", DP), ("e", DP)]


class Solver(C.Structure):
    _fields_ = [
        ("n", C.c_int), ("f", C.c_void_p), ("g", C.c_void_p), ("n_switch", C.c_int),
        ("ctx", C.c_void_p), ("tab", C.POINTER(Tableau)),
        ("rtol", C.c_double), ("atol", C.c_double), ("h_max", C.c_double),
        ("max_steps", C.c_long),
        ("t", C.c_double), ("y", DP), ("mode", IP), ("h", C.c_double), ("k1_valid", C.c_int),
        ("nfev", C.c_long), ("n_accepted", C.c_long), ("n_rejected", C.c_long),
        ("n_switches", C.c_long), ("t_fail", C.c_double),
        ("k", DP), ("ytmp", DP), ("ynew", DP), ("yerr", DP), ("fnew", DP), ("yint", DP),
        ("ymid", DP), ("fmid", DP), ("mid_valid", C.c_int),
        ("g0", DP), ("g1", DP), ("gscratch", DP), ("theta", DP),
    ]


class Network(C.Structure):
    _fields_ = [
        ("n_states", C.c_int),
        ("n_hopf", C.c_int), ("hopf_idx", IP), ("hopf_par", DP),
        ("n_shift", C.c_int), ("shift_idx", IP), ("shift_par", DP),
        ("n_thresh", C.c_int), ("thresh_idx", IP), ("thresh_par", DP),
        ("in_ptr", IP), ("in_src", IP), ("in_w", DP),
    ]


def _sig(name, restype, *argtypes):
    fn = getattr(lib, name)
    fn.restype = restype
    fn.argtypes = list(argtypes)
    return fn


tableau_rkf45 = _sig("hx_tableau_rkf45", C.POINTER(Tableau))
tableau_rk4 = _sig("hx_tableau_rk4", C.POINTER(Tableau))
solver_work_doubles = _sig("hx_solver_work_doubles", C.c_size_t, C.c_int, C.c_int, C.POINTER(Tableau))
solver_work_ints = _sig("hx_solver_work_ints", C.c_size_t, C.c_int)
solver_init = _sig("hx_solver_init", C.c_int, C.POINTER(Solver), C.POINTER(Tableau), C.c_int,
                   C.c_void_p, C.c_void_p, C.c_int, C.c_void_p, C.c_double, DP,
                   C.c_double, C.c_double, C.c_double, DP, IP)
solver_advance = _sig("hx_solver_advance", C.c_int, C.POINTER(Solver), C.c_double, DP, C.c_int, DP)
fixed_integrate = _sig("hx_fixed_integrate", C.c_int, C.POINTER(Tableau), C.c_int, C.c_void_p,
                       C.c_void_p, C.c_int, C.c_void_p, C.c_double, DP, C.c_double, C.c_long,
                       C.c_int, DP, DP, IP, LP)
network_rhs_ptr = C.cast(lib.hx_network_rhs, C.c_void_p).value
network_switch_ptr = C.cast(lib.hx_network_switch, C.c_void_p).value
network_integrate = _sig("hx_network_integrate", C.c_int, C.POINTER(Network), DP, C.c_double,
                         C.c_double, DP, C.c_int, C.c_double, C.c_double, DP, LP, DP)
network_integrate_batch = _sig("hx_network_integrate_batch", C.c_int, C.POINTER(Network), C.c_int,
                               DP, DP, DP, DP, DP, C.c_double, C.c_double, DP, C.c_int,
                               C.c_double, C.c_double, DP, LP, DP, IP)
stepper_new = _sig("hx_stepper_new", C.c_void_p, C.POINTER(Network), DP, C.c_double, C.c_double,
                   C.c_double)
stepper_advance = _sig("hx_stepper_advance", C.c_int, C.c_void_p, C.c_double, DP, C.c_int, DP)
stepper_state = _sig("hx_stepper_state", DP, C.c_void_p)
stepper_time = _sig("hx_stepper_time", C.c_double, C.c_void_p)
stepper_stats = _sig("hx_stepper_stats", None, C.c_void_p, LP, DP)
stepper_params_changed = _sig("hx_stepper_params_changed", None, C.c_void_p)
stepper_free = _sig("hx_stepper_free", None, C.c_void_p)


def dptr(a: np.ndarray):
    return a.ctypes.data_as(DP)


def iptr(a: np.ndarray):
    return a.ctypes.data_as(IP)


def lptr(a: np.ndarray):
    return a.ctypes.data_as(LP)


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
    }
