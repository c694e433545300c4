"""Phase-shift neuron maths from the seed (its Appendix A).

A first-order neuron ``dy/dt = (-y + k*I)/tau`` driven by a sinusoid of
angular frequency omega lags it by ``atan(tau*omega)`` and scales it by
``k / sqrt(1 + tau^2 omega^2)``.  Choosing ``tau = tan(phi)/omega`` and
``k = sqrt(1 + tau^2 omega^2)`` gives lag phi at unit gain, which is why one
neuron can only lag by less than 90 degrees.
"""
from __future__ import annotations

import math

from ..core.errors import HexcpgError, finite_number, positive

#: Lags (degrees) that a three-neuron chain splits into thirds, as in the
#: seed (this covers its 60, 90 and 180 degree chains).  Outside this band a
#: chain is built as an inverting input (weight -1, a free 180 degrees)
#: followed by three neurons sharing the rest, so every neuron lags by 5 to
#: 65 degrees: at or above 90 is impossible, near 90 the time constant (and
#: the chain's settling time) grows without bound, and below 5 degrees it is
#: a stiff near-zero time constant.
CHAIN_MIN_PLAIN_DEG = 15.0
CHAIN_MAX_PLAIN_DEG = 195.0


def phase_shift_constants(phase_deg: float, omega: float) -> tuple[float, float]:
    """(tau [s], k [-]) for one neuron lagging by ``phase_deg`` at ``omega`` rad/s."""
    phase_deg = finite_number("phase shift of one neuron", phase_deg)
    omega = positive("omega", omega, "rad/s")
    if not 0.0 < phase_deg < 90.0:
        raise HexcpgError(
            f"phase shift of one neuron must be in (0, 90) degrees, got {phase_deg:g}: "
            "a first-order neuron lags by less than 90 degrees; use a chain of 3")
    return shift_constants(phase_deg, omega)


def shift_constants(phase_deg: float, omega: float) -> tuple[float, float]:
    """`phase_shift_constants` for a lag and omega already checked (a running walk's re-tuning for a
    new frequency, every control period)."""
    tau = math.tan(math.radians(phase_deg)) / omega
    return tau, math.sqrt(1.0 + (tau * omega) ** 2)


def steady_state_response(tau: float, k: float, omega: float) -> tuple[float, float]:
    """(lag in degrees, gain) of one neuron for a sinusoid at omega rad/s."""
    wt = tau * omega
    return math.degrees(math.atan(wt)), k / math.sqrt(1.0 + wt * wt)


def chain_plan(phase_deg: float, n_neurons: int = 3) -> tuple[float, float]:
    """(input weight, per-neuron lag in degrees) for a chain lagging by phase_deg.

    Plain chains split the lag in thirds as in the seed.  Lags below 15 or
    from 195 degrees use an inverting input: lag = 180 + 3 * per-neuron lag.
    """
    phase_deg = finite_number("phase", phase_deg) % 360.0
    if CHAIN_MIN_PLAIN_DEG <= phase_deg < CHAIN_MAX_PLAIN_DEG:
        return 1.0, phase_deg / n_neurons
    return -1.0, ((phase_deg - 180.0) % 360.0) / n_neurons
