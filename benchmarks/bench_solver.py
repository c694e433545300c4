"""hexcpg's circuit solver against its peers at matched error, side by side.

One circuit: the reference tripod circuit (23 states, 6 threshold switches),
10 s sampled at 200 Hz.  The reference is scipy's DOP853 at rtol 1e-12,
restarted at every located switch (benchmarks/peers.py).  Each solver's
tolerance (rtol, atol = rtol * 1e-3) is set by bisection on log10(rtol) to
the loosest at which its maximum error over t >= 2 s is at most the target
(default 1.6e-5, the error of hexcpg's RKF45 at its default tolerances before
its dense output and PI control), then timed (best of several):

- hexcpg RKF45 (C, dense output, located switches);
- scipy solve_ivp RK45 and DOP853 as a user calls them (the drive read from
  the sign, no events);
- numbalsoda DOP853 with located switches (numba driver, the best of several
  window lengths), if installed: ``bash benchmarks/setup_peers.sh``.

Targets: >= 400x scipy RK45 and >= 3x numbalsoda on one circuit.

Batch: --batch circuits (phases 20..340 deg) at the tolerances found above:
hexcpg's integrate_batch on 1 and 2 threads, seven adjacent pairs of runs
(target: median scaling >= 1.8x, results bit-identical), against numbalsoda
in a 2-thread parallel numba loop (target >= 4x, against hexcpg's median).

    .venv/bin/python benchmarks/bench_solver.py [--batch 1000] [--target-error 1.6e-5]
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from peers import NetworkArrays, scipy_plain, scipy_reference  # noqa: E402

from hexcpg import reference_circuit  # noqa: E402


def best_of(fn, repeats: int) -> tuple[float, object]:
    best, out = math.inf, None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def loosest_rtol(error_at, target: float, lo: float = 1e-12, hi: float = 1e-3, iters: int = 10):
    """The loosest rtol in [lo, hi] whose error is <= target, by bisection on
    log10(rtol) (the error grows with rtol); (rtol, its error)."""
    e_hi = error_at(hi)
    if e_hi <= target:
        return hi, e_hi
    e_lo = error_at(lo)
    if e_lo > target:
        return lo, e_lo
    a, b, best = math.log10(lo), math.log10(hi), (lo, e_lo)
    for _ in range(iters):
        m = 0.5 * (a + b)
        e = error_at(10 ** m)
        if e <= target:
            a, best = m, (10 ** m, e)
        else:
            b = m
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--sample-rate", type=float, default=200.0)
    ap.add_argument("--target-error", type=float, default=1.6e-5)
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--threads", type=int, default=2, help="threads of the batch runs")
    ap.add_argument("--no-scipy", action="store_true", help="skip scipy (it takes a minute)")
    a = ap.parse_args()

    circuit = reference_circuit(gait="tripod")
    arrays = NetworkArrays(circuit)
    y0 = circuit.initial_state()
    t_eval = np.arange(int(round(a.duration * a.sample_rate)) + 1) / a.sample_rate
    judged = t_eval >= 2.0
    ref = scipy_reference(arrays, y0, t_eval)

    def max_error(y: np.ndarray) -> float:
        return float(np.max(np.abs(y[:, judged] - ref[:, judged])))

    print(f"reference tripod circuit: {circuit.n_states} states, {arrays.n_thresh} threshold switches, "
          f"{a.duration:g} s at {a.sample_rate:g} Hz; matched max error <= {a.target_error:.2g} (t >= 2 s) "
          "against scipy DOP853 rtol 1e-12 restarted at every switch")
    rows = {}

    def ours(rtol):
        return circuit.integrate(a.duration, rtol=rtol, atol=rtol * 1e-3, sample_rate=a.sample_rate)

    rt, err = loosest_rtol(lambda r: max_error(ours(r).y), a.target_error)
    sec, sol = best_of(lambda: ours(rt), 50)
    st = sol.stats
    rows["hexcpg"] = (sec, rt, err, f"nfev {st.nfev}, {st.n_accepted} steps, {st.n_rejected} rejected, "
                                    f"{st.n_switches} switches")

    if not a.no_scipy:
        for method in ("RK45", "DOP853"):
            rt_s, err_s = loosest_rtol(lambda r: max_error(scipy_plain(arrays, y0, t_eval, method, r, r * 1e-3)[0]),
                                       a.target_error, lo=1e-11, hi=1e-4, iters=8)
            sec_s, (_, nfev) = best_of(lambda: scipy_plain(arrays, y0, t_eval, method, rt_s, rt_s * 1e-3), 3)
            rows[f"scipy {method}"] = (sec_s, rt_s, err_s, f"nfev {nfev} (no events)")

    peer = None
    try:
        import peers_numba
    except ImportError as exc:
        print(f"  numbalsoda: not installed ({exc}); bash benchmarks/setup_peers.sh installs it")
    else:
        fptr, integrate, batch = peers_numba.build(arrays)
        data = peers_numba.pack(arrays)
        best = None
        for window in (2, 4, 8, 16):
            run = lambda r, w=window: integrate(y0, t_eval, data.copy(), r, r * 1e-3, w).T
            run(1e-6)  # compile
            rt_n, err_n = loosest_rtol(lambda r: max_error(run(r)), a.target_error, iters=8)
            sec_n, _ = best_of(lambda: run(rt_n), 10)
            if best is None or sec_n < best[0]:
                best = (sec_n, rt_n, err_n, window)
        sec_n, rt_n, err_n, window = best
        rows["numbalsoda DOP853"] = (sec_n, rt_n, err_n, f"window {window} outputs, switches located")
        peer = (batch, rt_n, window)

    width = max(len(k) for k in rows)
    for name, (sec, rt_, err_, note) in rows.items():
        print(f"  {name:<{width}} : {sec * 1e3:9.3f} ms  rtol {rt_:.3g}  max error {err_:.3g}  ({note})")
    t_ours = rows["hexcpg"][0]
    for name, target in (("scipy RK45", 400), ("scipy DOP853", None), ("numbalsoda DOP853", 3)):
        if name in rows:
            goal = f"   (target >= {target}x)" if target else ""
            print(f"  speed-up over {name}: {rows[name][0] / t_ours:.1f}x{goal}")

    if a.batch > 0:
        phases = np.linspace(20.0, 340.0, a.batch)
        variants = [reference_circuit(phase=float(p)) for p in phases]
        rt = rows["hexcpg"][1]
        run_b = lambda n: circuit.integrate_batch(variants, a.duration, rtol=rt, atol=rt * 1e-3,
                                                  sample_rate=a.sample_rate, threads=n)
        run_b(1)
        # 7 adjacent pairs (1 thread, then n): a VM's speed drifts between
        # runs, so the scaling is the median of the pairs' ratios
        pairs = []
        for _ in range(7):
            d1, s1 = best_of(lambda: run_b(1), 1)
            dn, sn = best_of(lambda: run_b(a.threads), 1)
            pairs.append((d1, dn))
        t1, tn = (float(np.median([p[k] for p in pairs])) for k in (0, 1))
        ratios = sorted(d1 / dn for d1, dn in pairs)
        same = all(np.array_equal(x.y, y.y) for x, y in zip(s1, sn))
        print(f"batch of {a.batch} circuits (phases 20..340 deg, {a.duration:g} s each):")
        print(f"  hexcpg 1 thread      : {t1:7.3f} s  {a.batch / t1:8.1f} circuits/s  (median of 7)")
        print(f"  hexcpg {a.threads} threads     : {tn:7.3f} s  {a.batch / tn:8.1f} circuits/s  (median of 7)  "
              f"bit-identical: {same}")
        print(f"  scaling 1 -> {a.threads} threads: {float(np.median(ratios)):.2f}x median of 7 adjacent pairs "
              f"(range {ratios[0]:.2f}-{ratios[-1]:.2f}; target >= 1.8x)")
        if peer is not None:
            import numba

            batch, rt_n, window = peer
            numba.set_num_threads(min(a.threads, numba.config.NUMBA_NUM_THREADS))
            ys = np.stack([c.initial_state() for c in variants])
            datas = np.stack([peers_numba.pack(NetworkArrays(c)) for c in variants])
            batch(ys[:2], t_eval, datas[:2], rt_n, rt_n * 1e-3, window)  # compile
            tb, _ = best_of(lambda: batch(ys, t_eval, datas, rt_n, rt_n * 1e-3, window), 2)
            print(f"  numbalsoda {numba.get_num_threads()} threads : {tb:7.3f} s  {a.batch / tb:8.1f} circuits/s  "
                  f"(parallel numba loop)")
            print(f"  speed-up over numbalsoda's {numba.get_num_threads()}-thread loop: {tb / tn:.1f}x   (target >= 4x)")


if __name__ == "__main__":
    main()
