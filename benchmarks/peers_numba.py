"""numbalsoda's DOP853 with located switches, in numba (one circuit, or a
batch in a parallel numba loop).  Imported only where numbalsoda is
installed (``bash benchmarks/setup_peers.sh``).

numbalsoda has no events and no dense output, so the driver integrates
``window`` output intervals at a time, finds the first output at which a
switching function changed sign against its mode, locates that crossing by
Illinois iteration (each iterate one DOP853 call from the last good output),
flips the mode there and restarts.  The right-hand side is a numba cfunc
over the same prepared constants as the C core (reciprocal time constants,
gains folded into weights); the modes travel in the data array.
"""
from __future__ import annotations

import numba as nb
import numpy as np
from numba import njit, prange
from numbalsoda import dop853, lsoda_sig

from peers import NetworkArrays


def pack(a: NetworkArrays) -> np.ndarray:
    """One circuit's parameters as the cfunc reads them (modes first, zeroed)."""
    shift_rate = 1.0 / a.shift_tau
    n_in_shift = int(a.in_ptr[a.n_shift])
    shift_w = np.empty(n_in_shift)
    for q in range(a.n_shift):
        for p in range(a.in_ptr[q], a.in_ptr[q + 1]):
            shift_w[p] = a.in_w[p] * a.shift_k[q] * shift_rate[q]
    rate = 1.0 / a.thresh_tau
    return np.concatenate([np.zeros(a.n_thresh), a.hopf, shift_rate, shift_w, rate,
                           (a.gain + a.bias) * rate, a.bias * rate])


def build(a: NetworkArrays):
    """(cfunc address, integrate(y0, t_eval, data, rtol, atol, window), batch(...))."""
    n, ns, nt = a.n, a.n_shift, a.n_thresh
    ix, iy = a.ix, a.iy
    shift_idx, thresh_idx, free = a.shift_idx.copy(), a.thresh_idx.copy(), a.free.copy()
    in_ptr, in_src, in_w = a.in_ptr.copy(), a.in_src.copy(), a.in_w.copy()
    thresh = a.thresh.copy()
    n_in_shift = int(in_ptr[ns])
    o_hopf, o_rate = nt, nt + 5
    o_w = o_rate + ns
    o_trate = o_w + n_in_shift
    o_on, o_off = o_trate + nt, o_trate + 2 * nt

    @nb.cfunc(lsoda_sig)
    def rhs(t, y, dy, p):
        for i in range(free.size):
            dy[free[i]] = 0.0
        alpha, mu, omega, cx, cy = p[o_hopf], p[o_hopf + 1], p[o_hopf + 2], p[o_hopf + 3], p[o_hopf + 4]
        x = y[ix] - cx
        v = y[iy] - cy
        rad = alpha * (mu - (x * x + v * v))
        dy[ix] = rad * x - omega * v
        dy[iy] = omega * x + rad * v
        for q in range(ns):
            i = shift_idx[q]
            acc = -p[o_rate + q] * y[i]
            for k in range(in_ptr[q], in_ptr[q + 1]):
                acc += p[o_w + k] * y[in_src[k]]
            dy[i] = acc
        for r in range(nt):
            i = thresh_idx[r]
            level = p[o_on + r] if p[r] > 0.5 else p[o_off + r]
            dy[i] = level - p[o_trate + r] * y[i]

    fptr = rhs.address

    @njit
    def g_of(y, r):
        acc = 0.0
        for k in range(in_ptr[ns + r], in_ptr[ns + r + 1]):
            acc += in_w[k] * y[in_src[k]]
        return acc - thresh[r]

    @njit
    def advance(ya, ta, tb, data, rtol, atol):
        """The state at tb from (ta, ya).  Below DOP853's step floor the state
        is kept: over 1e-11 s it moves by at most |f| 1e-11 (~3e-10 here)."""
        if tb - ta <= 1e-11 * max(1.0, abs(tb)):
            return ya.copy()
        te = np.empty(2)
        te[0], te[1] = ta, tb
        us, _ok = dop853(fptr, ya, te, data, rtol, atol, 1000000)
        return us[1].copy()

    @njit
    def locate(ya, ta, tb, yb_guess_g, r, data, rtol, atol):
        """Crossing time of switch r in (ta, tb] and the state just past it."""
        a_, b_ = ta, tb
        ga = g_of(ya, r)
        gb = yb_guess_g
        yb = ya.copy()
        side = 0
        for _ in range(60):
            if b_ - a_ <= 1e-12 * max(1.0, abs(b_)):
                break
            c = (a_ * gb - b_ * ga) / (gb - ga)
            if not (c > a_ and c < b_):
                c = 0.5 * (a_ + b_)
            yc = advance(ya, ta, c, data, rtol, atol)
            gc = g_of(yc, r)
            if (gc > 0.0) == (ga > 0.0):
                a_, ga = c, gc
                if side == -1:
                    gb *= 0.5
                side = -1
            else:
                b_, gb = c, gc
                yb = yc
                if side == 1:
                    ga *= 0.5
                side = 1
        if b_ == tb:  # never iterated onto the far side: integrate to it
            yb = advance(ya, ta, tb, data, rtol, atol)
        return b_, yb

    @njit
    def integrate(y0, t_eval, data, rtol, atol, window):
        n_out = t_eval.size
        out = np.empty((n_out, n))
        out[0] = y0
        y = y0.copy()
        t = t_eval[0]
        for r in range(nt):
            data[r] = 1.0 if g_of(y, r) > 0.0 else 0.0
        k = 1
        while k < n_out:
            if t_eval[k] <= t:
                out[k] = y
                k += 1
                continue
            k_end = min(k + window, n_out)
            te = np.empty(k_end - k + 1)
            te[0] = t
            te[1:] = t_eval[k:k_end]
            us, _ok = dop853(fptr, y, te, data, rtol, atol, 1000000)
            hit = -1
            for i in range(1, te.size):
                for r in range(nt):
                    if (g_of(us[i], r) > 0.0) != (data[r] > 0.5):
                        hit = i
                        break
                if hit >= 0:
                    break
            if hit < 0:
                out[k:k_end] = us[1:]
                y = us[-1].copy()
                t = te[-1]
                k = k_end
                continue
            out[k:k + hit - 1] = us[1:hit]
            k += hit - 1
            ta, ya, tb = te[hit - 1], us[hit - 1].copy(), te[hit]
            # locate the switch whose crossing a straight line between the
            # outputs puts first; the flip rule below catches any other that
            # crossed by then (legs in phase cross at one instant)
            r_best, est_best = -1, 2.0
            for r in range(nt):
                gb_ = g_of(us[hit], r)
                if (gb_ > 0.0) != (data[r] > 0.5):
                    ga_ = g_of(ya, r)
                    est = ga_ / (ga_ - gb_) if ga_ != gb_ else 0.0
                    if est < est_best:
                        r_best, est_best = r, est
            t, y = locate(ya, ta, tb, g_of(us[hit], r_best), r_best, data, rtol, atol)
            for r in range(nt):  # flip every switch the state past the crossing shows crossed
                if (g_of(y, r) > 0.0) != (data[r] > 0.5) or r == r_best:
                    data[r] = 1.0 - data[r]
        return out

    @njit(parallel=True)
    def batch(y0s, t_eval, datas, rtol, atol, window):
        B = y0s.shape[0]
        out = np.empty((B, t_eval.size, n))
        for b in prange(B):
            d = datas[b].copy()
            out[b] = integrate(y0s[b], t_eval, d, rtol, atol, window)
        return out

    return fptr, integrate, batch
