"""Steady-state phase and amplitude of periodic signals (pure functions)."""
from __future__ import annotations

import math

import numpy as np

from ..core.errors import HexcpgError
from ..core.layout import LEGS


def wrap180(deg):
    """Angle(s) wrapped to (-180, 180] degrees."""
    w = (np.asarray(deg, dtype=float) + 180.0) % 360.0 - 180.0
    w = np.where(w == -180.0, 180.0, w)
    return float(w) if np.ndim(w) == 0 else w


def steady_window(t: np.ndarray, omega: float, fraction: float = 0.5) -> np.ndarray:
    """Mask of the steady part: the last ``fraction`` of the run, trimmed to a
    whole number of periods (at least one) so the fit sees full cycles."""
    t = np.asarray(t)
    period = 2 * math.pi / omega
    span = (t[-1] - t[0]) * fraction
    n_periods = math.floor(span / period + 1e-9)
    if n_periods < 1:
        raise HexcpgError(f"the run is too short to measure phases: its steady part ({span:.3g} s) "
                          f"is shorter than one period ({period:.3g} s); raise duration")
    return t >= t[-1] - n_periods * period - 1e-12


def fundamental(t: np.ndarray, x: np.ndarray, omega: float) -> tuple[float, float]:
    """(amplitude, phase lag in degrees) of x ~ c + A cos(omega t - lag),
    fitted by least squares (x may be (T,) or (m, T))."""
    t = np.asarray(t, dtype=float)
    x = np.atleast_2d(np.asarray(x, dtype=float))
    basis = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    coef, *_ = np.linalg.lstsq(basis, x.T, rcond=None)
    a, b = coef[1], coef[2]
    amp = np.hypot(a, b)
    lag = np.degrees(np.arctan2(b, a)) % 360.0
    if amp.size == 1:
        return float(amp[0]), float(lag[0])
    return amp, lag


def phase_table(t: np.ndarray, outputs: np.ndarray, omega: float, targets: dict[str, float],
                fraction: float = 0.5, legs: tuple[str, ...] = LEGS) -> list[dict]:
    """Per leg (rows of ``outputs``, in ``legs`` order): target and measured
    lag relative to the first leg [deg], its error, amplitude."""
    mask = steady_window(t, omega, fraction)
    amp, lag = fundamental(t[mask], outputs[:, mask], omega)
    rows = []
    for i, leg in enumerate(legs):
        measured = (lag[i] - lag[0]) % 360.0
        target = targets.get(leg)
        rows.append({
            "leg": leg, "target_deg": target, "measured_deg": round(float(measured), 4),
            "error_deg": None if target is None else round(float(wrap180(measured - target)), 4),
            "amplitude": round(float(amp[i]), 6)})
    return rows
