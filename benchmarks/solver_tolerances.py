"""Error and work of hexcpg's circuit solver across tolerances (no timing).

The reference tripod circuit, 10 s sampled at 200 Hz, at rtol 1e-4 .. 1e-8
(atol = rtol * 1e-3): the maximum error over t >= 2 s against scipy's
DOP853 at rtol 1e-12 restarted at every located switch (benchmarks/peers.py),
right-hand-side evaluations, accepted and rejected steps, and switches.

Run it on another checkout to compare solvers, e.g. the one before the dense
output (commit 159df2b):

    git worktree add /tmp/before 159df2b
    (cd /tmp/before && ../main/.venv/bin/python setup.py build_ext --inplace)
    PYTHONPATH=/tmp/before/src .venv/bin/python benchmarks/solver_tolerances.py
"""
from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from peers import NetworkArrays, scipy_reference  # noqa: E402

import hexcpg  # noqa: E402
from hexcpg import reference_circuit  # noqa: E402


def main() -> None:
    circuit = reference_circuit(gait="tripod")
    t = np.arange(2001) / 200.0
    ref = scipy_reference(NetworkArrays(circuit), circuit.initial_state(), t)
    judged = t >= 2.0
    print(f"hexcpg from {os.path.dirname(hexcpg.__file__)}")
    print(f"{'rtol':>8} {'max error':>10} {'nfev':>7} {'accepted':>9} {'rejected':>9} {'switches':>9}")
    for rtol in (1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 1e-8):
        sol = circuit.integrate(10.0, rtol=rtol, atol=rtol * 1e-3, sample_rate=200.0)
        st = sol.stats
        err = np.max(np.abs(sol.y[:, judged] - ref[:, judged]))
        print(f"{rtol:8.0e} {err:10.3g} {st.nfev:7d} {st.n_accepted:9d} {st.n_rejected:9d} {st.n_switches:9d}")


if __name__ == "__main__":
    main()
