"""Circuits compared: neuron count, lock-in from rest, steady phase error,
phase error when the frequency is not the one the chains were tuned for,
and what happens when the frequency changes mid-run."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ...circuit import BUILT_IN, Circuit, load_circuit
from ...circuit.phases import fundamental, wrap180
from ...core import native
from ...core.errors import HexcpgError
from ...core.layout import LEGS
from ...sim.presets import quadrature_circuit, reference_circuit
from ..walk import walk


def windowed_errors(sol, targets: dict, step_fraction: float = 0.1):
    """(window end times, max |phase error| over legs) in one-period windows."""
    omega = sol.circuit.omega
    period = 2 * math.pi / omega
    t, out = sol.t, sol.outputs
    ends, errs = [], []
    te = t[0] + period
    while te <= t[-1] + 1e-9:
        m = (t >= te - period - 1e-12) & (t <= te + 1e-12)
        amp, lag = fundamental(t[m], out[:, m], omega)
        rel = (lag - lag[0]) % 360.0
        e = max(abs(float(wrap180(rel[i] - targets[leg]))) for i, leg in enumerate(LEGS))
        if np.min(amp) < 1e-3:
            e = 180.0
        ends.append(te)
        errs.append(e)
        te += step_fraction * period
    return np.array(ends), np.array(errs)


def lock_time(ends: np.ndarray, errs: np.ndarray, tol: float = 2.0) -> float | None:
    """First time after which every window's error stays below tol [s]."""
    bad = np.flatnonzero(errs >= tol)
    if bad.size == 0:
        return float(ends[0])
    if bad[-1] == len(errs) - 1:
        return None
    return float(ends[bad[-1] + 1])


def steady_error(sol) -> float:
    return max(abs(r["error_deg"]) for r in sol.phase_table)


def mismatch_error(make, f0: float, ratio: float, duration: float = 30.0) -> float:
    """Steady phase error of a circuit running at ratio x f0 with its chains tuned for f0."""
    c = make(freq=f0 * ratio, tuning_freq=f0)
    return steady_error(c.integrate(duration, sample_rate=100))


def change_mid_run(make, f0: float, f1: float, t_change: float, duration: float, retune: bool = False,
                   sample_rate: float = 100.0):
    """Integrate from rest at f0, switch to f1 at t_change (rebuilding the
    circuit's numbers in place, the state carried over); returns (t, outputs,
    circuit after the change)."""
    c0 = make(freq=f0)
    c1 = make(freq=f1) if retune else make(freq=f1, tuning_freq=f0)
    net = c0.network()
    st = net.stepper(c0.initial_state(), 1e-8, 1e-11)
    n = int(round(duration * sample_rate))
    t = np.arange(1, n + 1) / sample_rate
    Y = np.zeros((n, c0.n_states))
    k = int(np.searchsorted(t, t_change - 1e-12))
    for a, b, circ in ((0, k, None), (k, n, c1)):
        if circ is not None:
            net.copy_params_from(circ.network())
            native.stepper_params_changed(st.ptr)
        if b > a:
            out = np.zeros((b - a, c0.n_states))
            rc = native.stepper_advance(st.ptr, t[b - 1], native.dptr(np.ascontiguousarray(t[a:b])), b - a,
                                        native.dptr(out))
            if rc != 0:
                raise RuntimeError(native.STATUS_MESSAGES[rc])
            Y[a:b] = out
    outputs = (c0.output_matrix if c0.name == "reference" else c1.output_matrix) @ Y.T
    return t, outputs, c1


def phase_error_after(t, outputs, circuit, t_from: float) -> float:
    m = t >= t_from
    omega = circuit.omega
    period = 2 * math.pi / omega
    n_per = math.floor((t[m][-1] - t[m][0]) / period)
    m &= t >= t[-1] - n_per * period
    amp, lag = fundamental(t[m], outputs[:, m], omega)
    rel = (lag - lag[0]) % 360.0
    return max(abs(float(wrap180(rel[i] - circuit.targets[leg]))) for i, leg in enumerate(LEGS))


RATIOS = (0.5, 0.625, 0.75, 0.875, 1.0, 1.25, 1.5, 1.75, 2.0)


def circuit_maker(kind: str, gait: str | None):
    """make(freq=..., tuning_freq=...) for a built-in circuit and gait, or a file."""
    if kind in BUILT_IN:
        mk = reference_circuit if kind == "reference" else quadrature_circuit

        def make(freq=None, tuning_freq=None):
            return mk(gait=gait, freq=freq, tuning_freq=tuning_freq)
        return make

    def make_file(freq=None, tuning_freq=None):
        if tuning_freq is None:
            return load_circuit(kind, freq=freq)
        c = load_circuit(kind, freq=tuning_freq)
        spec = replace(c.spec, oscillator=replace(c.spec.oscillator, omega=2 * math.pi * freq))
        return Circuit(spec, {**c.options, "freq": freq}, base_spec=spec)
    return make_file


def compare_circuits(kinds, gaits=("wave", "ripple", "tripod"), walk_duration: float = 20.0, progress=None) -> dict:
    rows, curves = [], {}
    for kind in kinds:
        for gait in (gaits if kind in ("reference", "quadrature") else (None,)):
            make = circuit_maker(kind, gait)
            c = make()
            missing = [leg for leg in LEGS if leg not in c.targets]
            if missing:
                raise HexcpgError(f"{kind}: compare-circuits measures phase errors against [targets], which "
                                  f"lacks {', '.join(missing)} (give each leg's intended lag behind LF in degrees)")
            f0 = c.omega / (2 * math.pi)
            sol = c.integrate(20.0, sample_rate=100)
            ends, errs = windowed_errors(sol, c.targets)
            mism = {r: round(mismatch_error(make, f0, r), 3) for r in RATIOS}
            kw = {"circuit": kind, "duration": walk_duration, "video": False}
            if gait:
                kw["gait"] = gait
            w = walk(**kw)
            s = w.summary
            cls = w.analysis.gait_class or f"n/a ({w.analysis.gait_error})"
            name = c.name if kind in ("reference", "quadrature") else kind
            row = {"circuit": name, "gait": gait or "-", "neurons": c.n_states,
                   "lock_time_s": None if lock_time(ends, errs) is None else round(lock_time(ends, errs), 3),
                   "steady_error_deg": round(steady_error(sol), 4),
                   **{f"error_at_{r:g}x_deg": v for r, v in mism.items()},
                   "walk_speed_m_s": s["mean_forward_speed_m_s"], "walk_class": cls, "fell": s["fell"]}
            rows.append(row)
            curves[(name, gait)] = (ends, errs, mism)
            if progress:
                progress(row)
    return {"rows": rows, "curves": curves}
