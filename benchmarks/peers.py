"""The solvers bench_solver.py races hexcpg against, on one circuit's equations.

Each peer integrates exactly the equations the C core does (hx_network.h):
the network is read from hexcpg's own flat arrays, and the threshold drive is
held in an explicit mode that flips at located switching times.

- ``scipy_reference``: scipy DOP853 with terminal events, one restart per
  switch (the tight, event-located reference every error is measured on).
- ``scipy_plain``: scipy RK45 / DOP853 as a user would call them, the drive
  read from the sign inside the right-hand side (no events).
- ``NumbaLsodaPeer``: numbalsoda's DOP853 (a compiled Hairer DOP853) called
  from numba, with the switches located by Illinois iteration on repeated
  DOP853 calls (numbalsoda has no events or dense output); set up with
  ``bash benchmarks/setup_peers.sh``.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from hexcpg.circuit.network import Circuit


class NetworkArrays:
    """A circuit's structure (indices) and its parameters, flattened."""

    def __init__(self, circuit: Circuit):
        net = circuit.network()
        self.n = net.n_states
        self.ix, self.iy = (int(i) for i in net.hopf_idx)
        hp = net.hopf_par[0]
        self.hopf = np.array([hp["alpha"], hp["mu"], hp["omega"], hp["cx"], hp["cy"]])
        ns, nt = net.n_shift, net.n_switch
        self.shift_idx = net.shift_idx[:ns].astype(np.int64)
        self.thresh_idx = net.thresh_idx[:nt].astype(np.int64)
        self.in_ptr = net.in_ptr.astype(np.int64)
        self.in_src = net.in_src.astype(np.int64)
        self.in_w = net.in_w.copy()
        self.shift_tau, self.shift_k = net.shift_par["tau"][:ns].copy(), net.shift_par["k"][:ns].copy()
        tp = net.thresh_par[:nt]
        self.thresh_tau, self.gain, self.thresh, self.bias = (tp[k].copy() for k in ("tau", "gain", "thresh", "bias"))
        self.n_shift, self.n_thresh = ns, nt
        owned = set(self.shift_idx) | set(self.thresh_idx) | {self.ix, self.iy}
        self.free = np.array([i for i in range(self.n) if i not in owned], dtype=np.int64)
        # dense input rows, for the numpy right-hand side
        self.rows = np.zeros((ns + nt, self.n))
        for r in range(ns + nt):
            for p in range(self.in_ptr[r], self.in_ptr[r + 1]):
                self.rows[r, self.in_src[p]] += self.in_w[p]

    def switch(self, y: np.ndarray) -> np.ndarray:
        return self.rows[self.n_shift:] @ y - self.thresh

    def rhs(self, modes: np.ndarray | None):
        """f(t, y) with the drive held in ``modes`` (None: read from the sign)."""
        a, mu, w, cx, cy = self.hopf
        ix, iy, si, ti = self.ix, self.iy, self.shift_idx, self.thresh_idx
        ws, wt = self.rows[:self.n_shift], self.rows[self.n_shift:]

        def f(t, y):
            d = np.zeros_like(y)
            u, v = y[ix] - cx, y[iy] - cy
            rad = a * (mu - (u * u + v * v))
            d[ix] = rad * u - w * v
            d[iy] = w * u + rad * v
            d[si] = (-y[si] + self.shift_k * (ws @ y)) / self.shift_tau
            drive = modes if modes is not None else (wt @ y > self.thresh)
            d[ti] = (-y[ti] + self.gain * drive + self.bias) / self.thresh_tau
            return d

        return f


def scipy_reference(arrays: NetworkArrays, y0: np.ndarray, t_eval: np.ndarray, rtol: float = 1e-12,
                    atol: float = 1e-14) -> np.ndarray:
    """(n, len(t_eval)): scipy DOP853 restarted at every located switch."""
    modes = (arrays.switch(y0) > 0).astype(float)
    t, y, t_end = float(t_eval[0]), y0.astype(float).copy(), float(t_eval[-1])
    out = np.zeros((arrays.n, t_eval.size))
    out[:, 0] = y
    done = 1
    while t < t_end:
        events = []
        for r in range(arrays.n_thresh):
            ev = (lambda r: lambda tt, yy: arrays.rows[arrays.n_shift + r] @ yy - arrays.thresh[r])(r)
            ev.terminal = True
            ev.direction = -1.0 if modes[r] else 1.0   # only the crossing that flips this mode
            events.append(ev)
        sol = solve_ivp(arrays.rhs(modes), (t, t_end), y, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True, events=events)
        t_stop = sol.t[-1]
        upto = done + int(np.searchsorted(t_eval[done:], t_stop, side="right"))
        if upto > done:
            out[:, done:upto] = sol.sol(t_eval[done:upto])
        done = upto
        if sol.status != 1:  # reached t_end
            break
        fired = [r for r in range(arrays.n_thresh) if sol.t_events[r].size]
        t = float(min(sol.t_events[r][0] for r in fired))
        y = sol.sol(t)
        g = arrays.switch(y)
        g_rate = arrays.rows[arrays.n_shift:] @ arrays.rhs(modes)(t, y)
        for r in range(arrays.n_thresh):
            # the switch that stopped the run, and any other at its threshold
            # and heading across it (two legs in phase cross at one instant,
            # and scipy reports only the first terminal event)
            at_t = r in fired and abs(sol.t_events[r][0] - t) <= 1e-12 * max(1.0, abs(t))
            heading = g_rate[r] < 0 if modes[r] > 0.5 else g_rate[r] > 0
            if at_t or (abs(g[r]) <= 1e-9 and heading):
                modes[r] = 1.0 - modes[r]
    return out


def scipy_plain(arrays: NetworkArrays, y0, t_eval, method: str, rtol: float, atol: float):
    """scipy's solve_ivp as a user calls it: no events, the drive from the sign.
    (samples, nfev); the samples are all inf where it failed."""
    sol = solve_ivp(arrays.rhs(None), (t_eval[0], t_eval[-1]), y0, method=method, rtol=rtol, atol=atol,
                    t_eval=t_eval)
    if sol.status != 0 or sol.y.shape[1] != t_eval.size:
        return np.full((arrays.n, t_eval.size), np.inf), sol.nfev
    return sol.y, sol.nfev
