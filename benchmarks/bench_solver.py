"""Our C-core RKF45 against scipy's solve_ivp(RK45) on the reference circuit.

Prints both wall times, their ratio (target: ours >= 100x faster), both
maximum errors against a DOP853 solution at rtol 1e-10 judged after the first
2 s (target: ours no worse), and the per-circuit cost of a batch of 1000
circuits with different phases.

    .venv/bin/python benchmarks/bench_solver.py [--batch 1000]
"""
from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.integrate import solve_ivp

from hexcpg import reference_circuit


def best_of(fn, repeats):
    best, out = float("inf"), None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--sample-rate", type=float, default=200.0)
    ap.add_argument("--batch", type=int, default=1000)
    a = ap.parse_args()
    rtol, atol = 1e-6, 1e-9
    circuit = reference_circuit(gait="tripod")
    f, y0 = circuit.python_rhs(), circuit.initial_state()
    t_eval = np.arange(int(a.duration * a.sample_rate) + 1) / a.sample_rate

    ref = solve_ivp(f, (0, a.duration), y0, method="DOP853", rtol=1e-10, atol=1e-12, t_eval=t_eval)
    t_scipy, sp = best_of(lambda: solve_ivp(f, (0, a.duration), y0, method="RK45", rtol=rtol,
                                            atol=atol, t_eval=t_eval), 3)
    t_ours, ours = best_of(lambda: circuit.integrate(a.duration, rtol=rtol, atol=atol,
                                                     sample_rate=a.sample_rate), 50)
    judged = t_eval >= 2.0
    err_sp = np.max(np.abs(sp.y[:, judged] - ref.y[:, judged]))
    err_ours = np.max(np.abs(ours.y[:, judged] - ref.y[:, judged]))
    print(f"reference circuit (23 states, tripod), {a.duration:g} s, rtol {rtol:g}, atol {atol:g}, "
          f"{a.sample_rate:g} Hz output")
    print(f"  scipy solve_ivp RK45 : {t_scipy * 1e3:9.2f} ms  nfev {sp.nfev:6d}  max error {err_sp:.3e}")
    print(f"  hexcpg rkf45 (C)     : {t_ours * 1e3:9.2f} ms  nfev {ours.stats.nfev:6d}  max error {err_ours:.3e}"
          f"  ({ours.stats.n_accepted} steps, {ours.stats.n_rejected} rejected, {ours.stats.n_switches} switches)")
    print(f"  speed-up ratio (scipy / ours): {t_scipy / t_ours:.1f}x   (target >= 100x)")
    print(f"  error ratio (ours / scipy)   : {err_ours / err_sp:.3f}   (target <= 1)")

    phases = np.linspace(20.0, 340.0, a.batch)
    variants = [reference_circuit(phase=float(p)) for p in phases]
    t0 = time.perf_counter()
    circuit.integrate_batch(variants, a.duration, rtol=rtol, atol=atol, sample_rate=a.sample_rate)
    t_batch = time.perf_counter() - t0
    print(f"batch of {a.batch} circuits (phases 20..340 deg): {t_batch:.2f} s, "
          f"{t_batch / a.batch * 1e3:.2f} ms per circuit")


if __name__ == "__main__":
    main()
