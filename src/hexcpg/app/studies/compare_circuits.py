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


def upward_crossings(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Times [s] where y crosses zero going up (linear between samples)."""
    i = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    return t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])


def crossing_errors(sol, targets: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each leg's phase error at each of its upward zero crossings: its lag
    behind LF's latest upward crossing, in periods of the oscillator, minus
    its target.  A zero crossing does not move when the amplitude grows (a
    signal A(t) cos(wt - phi) crosses zero where wt - phi = -pi/2, whatever
    A is), so this separates phase from amplitude; a one-period fit does
    not.  Returns (times [s], errors [deg], leg index) over all legs."""
    period = 2 * math.pi / sol.circuit.omega
    ref = upward_crossings(sol.t, sol.outputs[0])
    times, errs, legs = [], [], []
    for i, leg in enumerate(LEGS):
        tc = upward_crossings(sol.t, sol.outputs[i])
        k = np.searchsorted(ref, tc + 1e-12, side="right") - 1
        ok = k >= 0
        lag = (tc[ok] - ref[k[ok]]) / period * 360.0
        times.append(tc[ok])
        errs.append(np.abs(wrap180(lag - targets[leg])))
        legs.append(np.full(ok.sum(), i))
    order = np.argsort(np.concatenate(times))
    return np.concatenate(times)[order], np.concatenate(errs)[order], np.concatenate(legs)[order]


def lock_time(times: np.ndarray, errs: np.ndarray, legs: np.ndarray, tol: float = 2.0) -> float | None:
    """When every leg has crossed zero within tol of its target phase and
    stays there: per leg, its first crossing after its last one off by tol
    or more; the latest of these over the legs [s] (None if a leg never
    locks).  A circuit in phase from the start locks at its legs' first
    crossings."""
    out = 0.0
    for i in np.unique(legs):
        m = legs == i
        t, e = times[m], errs[m]
        bad = np.flatnonzero(e >= tol)
        if bad.size and bad[-1] == len(e) - 1:
            return None
        out = max(out, float(t[bad[-1] + 1] if bad.size else t[0]))
    return out


def error_series(times: np.ndarray, errs: np.ndarray, legs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The max over legs of each leg's latest crossing error, at every crossing."""
    latest = {}
    out = []
    for t, e, i in zip(times, errs, legs):
        latest[int(i)] = e
        out.append(max(latest.values()) if len(latest) == len(LEGS) else np.nan)
    return times, np.array(out)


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
            crossings = crossing_errors(sol, c.targets)
            lock = lock_time(*crossings)
            ends, errs = error_series(*crossings)
            mism = {r: round(mismatch_error(make, f0, r), 3) for r in RATIOS}
            kw = {"circuit": kind, "duration": walk_duration, "video": False}
            if gait:
                kw["gait"] = gait
            w = walk(**kw)
            s = w.summary
            cls = w.analysis.gait_class or f"n/a ({w.analysis.gait_error})"
            name = c.name if kind in ("reference", "quadrature") else kind
            row = {"circuit": name, "gait": gait or "-", "neurons": c.n_states,
                   "lock_time_s": None if lock is None else round(lock, 3),
                   # the earliest a zero-crossing measure can tell: every leg has crossed once
                   "first_crossings_s": round(max(float(crossings[0][crossings[2] == i][0]) for i in range(len(LEGS))), 3),
                   "steady_error_deg": round(steady_error(sol), 4),
                   **{f"error_at_{r:g}x_deg": v for r, v in mism.items()},
                   "walk_speed_m_s": s["mean_forward_speed_m_s"], "walk_class": cls, "fell": s["fell"]}
            rows.append(row)
            curves[(name, gait)] = (ends, errs, mism)
            if progress:
                progress(row)
    return {"rows": rows, "curves": curves}
