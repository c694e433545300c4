"""Python face of the C solver: adaptive RKF45 (with its dense output) and fixed-step RK4.

``rkf45`` integrates a user's own ODE given as a Python callable, or a
compiled circuit (then the right-hand side runs in C with no Python calls).
``solve_ivp`` from scipy is the accuracy reference the tests compare with.
"""
from __future__ import annotations

import ctypes as C
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..circuit.network import Circuit
from ..core import native as _core
from ..core.errors import HexcpgError, positive

__all__ = ["OdeResult", "rkf45", "rk4", "tableau", "STATUS_MESSAGES"]

STATUS_MESSAGES = _core.STATUS_MESSAGES


@dataclass
class OdeResult:
    """scipy-like result: ``y`` has shape (n_states, len(t))."""

    t: np.ndarray
    y: np.ndarray
    nfev: int
    n_accepted: int
    n_rejected: int
    n_switches: int
    status: int
    message: str
    t_fail: float | None = None

    @property
    def success(self) -> bool:
        return self.status == 0


def tableau(name: str = "rkf45") -> dict:
    """The Butcher tableau the C core uses, as arrays: c, a, b, e (= b - b_hat),
    and the dense output: ``dense`` ((stages + 1) x degree; the sample at
    fraction th of a step is y + h sum_j w_j(th) K_j with w_j(th) = sum_k
    dense[j, k] th^(k+1), K_stages = f at the step's end) and its order."""
    if name == "rkf45":
        return _core.tableau_arrays(_core.tableau_rkf45())
    if name == "rk4":
        return _core.tableau_arrays(_core.tableau_rk4())
    raise HexcpgError(f"tableau must be 'rkf45' or 'rk4', got {name!r}")


def _python_rhs(fun: Callable, n: int):
    """Wrap fun(t, y) -> dydt as a C callback; an exception aborts the run."""
    box: dict = {}

    def cb(t, yp, dp, _mode, _ctx):
        try:
            y = np.ctypeslib.as_array(yp, (n,))
            d = np.asarray(fun(t, y.copy()), dtype=float).reshape(-1)
            if d.shape[0] != n:
                raise HexcpgError(f"fun returned {d.shape[0]} derivatives for {n} states")
            out = np.ctypeslib.as_array(dp, (n,))
            out[:] = d
        except BaseException as exc:  # noqa: BLE001 - re-raised after the C call
            box.setdefault("error", exc)
            out = np.ctypeslib.as_array(dp, (n,))
            out[:] = np.nan

    return _core.RHS_FN(cb), box


def _check_span(t_span: Sequence[float], t_eval) -> tuple[float, float, np.ndarray | None]:
    if len(t_span) != 2:
        raise HexcpgError("t_span must be (t0, t1)")
    t0, t1 = float(t_span[0]), float(t_span[1])
    if not (np.isfinite(t0) and np.isfinite(t1)) or t1 <= t0:
        raise HexcpgError(f"t_span must be finite with t1 > t0, got ({t0}, {t1})")
    if t_eval is not None:
        t_eval = np.ascontiguousarray(t_eval, dtype=float)
        if t_eval.ndim != 1 or np.any(np.diff(t_eval) < 0):
            raise HexcpgError("t_eval must be a 1-D increasing sequence")
        if t_eval.size and (t_eval[0] < t0 or t_eval[-1] > t1):
            raise HexcpgError(f"t_eval must lie within t_span [{t0}, {t1}]")
    return t0, t1, t_eval


def rkf45(fun, t_span: Sequence[float], y0, *, t_eval=None, rtol: float = 1e-6,
          atol: float = 1e-9, first_step: float | None = None,
          max_step: float | None = None) -> OdeResult:
    """Integrate dy/dt = fun(t, y) with the C core's adaptive RKF45.

    ``fun`` is a Python callable ``fun(t, y) -> dydt`` or a compiled circuit
    (`hexcpg.circuit.Circuit`), whose threshold switches are located
    as events.  Without ``t_eval`` the result holds the end points only.
    The error test per component is Watts & Shampine's
    ``|err_i| <= rtol*|y_i| + atol``.
    """
    t0, t1, t_eval = _check_span(t_span, t_eval)
    y_init = np.array(y0, dtype=float).reshape(-1)
    n = y_init.size
    if n == 0 or not np.all(np.isfinite(y_init)):
        raise HexcpgError("y0 must be a non-empty vector of finite numbers")
    rtol = positive("rtol", rtol)
    atol = positive("atol", atol)
    if rtol >= 1:
        raise HexcpgError(f"rtol must be in (0, 1), got {rtol:g}")
    if t_eval is None:
        t_eval = np.array([t0, t1])
    tab = _core.tableau_rkf45()
    keep = []
    if isinstance(fun, Circuit):
        net = fun.network()
        keep.append(net)
        f_ptr, g_ptr, ctx, n_switch = (_core.network_rhs_ptr, _core.network_switch_ptr,
                                       C.addressof(net.struct), net.n_switch)
        if n != net.n_states:
            raise HexcpgError(f"y0 has {n} states, the circuit has {net.n_states}")
        box: dict = {}
    elif callable(fun):
        cb, box = _python_rhs(fun, n)
        keep.append(cb)
        f_ptr, g_ptr, ctx, n_switch = C.cast(cb, C.c_void_p).value, None, None, 0
    else:
        raise HexcpgError("fun must be a callable fun(t, y) or a hexcpg circuit")
    status = C.c_int(0)
    s = _core.solver_new(tab, n, f_ptr, g_ptr, n_switch, ctx, t0, _core.dptr(y_init), rtol, atol,
                         float(first_step or 0.0), C.byref(status))
    if not s:
        if status.value == _core.ERR_NO_MEMORY:
            raise MemoryError(STATUS_MESSAGES[status.value])
        raise HexcpgError(STATUS_MESSAGES[status.value])
    try:
        if isinstance(fun, Circuit):
            _core.solver_set_affine_switches(s, 1)  # a network's switches are input sums minus thresholds
        if max_step is not None:
            _core.solver_set_max_step(s, positive("max_step", max_step, "s"))
        y_out = np.zeros((t_eval.size, n))
        rc = _core.solver_advance(s, t1, _core.dptr(t_eval), t_eval.size, _core.dptr(y_out))
        st = _core.Stats()
        _core.solver_get_stats(s, C.byref(st))
        t_reached = _core.solver_time(s)
    finally:
        _core.solver_free(s)
    if "error" in box:
        raise box["error"]
    n_done = t_eval.size if rc == 0 else int(np.searchsorted(t_eval, t_reached, side="right"))
    return OdeResult(t=t_eval[:n_done].copy(), y=y_out[:n_done].T.copy(), nfev=st.nfev,
                     n_accepted=st.n_accepted, n_rejected=st.n_rejected,
                     n_switches=st.n_switches, status=rc, message=STATUS_MESSAGES[rc],
                     t_fail=None if rc == 0 else st.t_fail)


def rk4(fun: Callable, t_span: Sequence[float], y0, *, n_steps: int,
        save_every: int = 1) -> OdeResult:
    """Fixed-step classic RK4 with ``n_steps`` equal steps over ``t_span``."""
    t0, t1, _ = _check_span(t_span, None)
    if int(n_steps) < 1:
        raise HexcpgError(f"n_steps must be >= 1, got {n_steps}")
    n_steps = int(n_steps)
    save_every = max(1, int(save_every))
    y = np.array(y0, dtype=float).reshape(-1)
    n = y.size
    cb, box = _python_rhs(fun, n)
    tab = _core.tableau_rk4()
    h = (t1 - t0) / n_steps
    n_save = n_steps // save_every
    y_out = np.zeros((n_save, n))
    work = np.zeros((tab.contents.stages + 2) * n + 1)
    mode = np.zeros(1, dtype=np.intc)
    nfev = C.c_long(0)
    rc = _core.fixed_integrate(tab, n, C.cast(cb, C.c_void_p).value, None, 0, None, t0,
                               _core.dptr(y), h, n_steps, save_every, _core.dptr(y_out),
                               _core.dptr(work), _core.iptr(mode), C.byref(nfev))
    if "error" in box:
        raise box["error"]
    t = t0 + h * save_every * np.arange(1, n_save + 1)
    return OdeResult(t=t, y=y_out.T.copy(), nfev=nfev.value, n_accepted=n_steps, n_rejected=0,
                     n_switches=0, status=rc, message=STATUS_MESSAGES[rc])
