"""Steering by changing each side's leg neurons (the oscillator's downstream circuit).

A leg neuron integrates ``dy/dt = (-y + g*[I > thresh] + b)/tau1``.  Its
swing timing comes from the chain output I and the threshold, untouched by
steering, so the footfall pattern (the gait) is kept.  Steering scales the
inner side's drive level g by a factor f and adds the bias b = g (1 - f) s
(s: the swing fraction, acos(thresh / A) / pi for an output of amplitude A),
so the neuron's mean, and with it the centre of the hip's stroke, stays put
while the stroke's length scales by f:

- ``amplitude``: f = 1 - |T| on the inner side.  The inner legs' strokes
  shrink to nothing at |T| = 1 (a pivot about the inner legs).
- ``reverse``: f = 1 - 2|T| on the inner side.  At |T| = 1/2 the inner legs
  stand still; beyond, their strokes reverse (they swing backwards while
  lifted), and at |T| = 1 the two sides step in opposite directions: a turn
  on the spot.

T > 0 turns left (counter-clockwise seen from above): the left side is the
inner side.  As a differential drive with track width W (left to right
feet) and stroke ratio f, the radius is R = (W/2)(1 + f)/(1 - f).

Steering by the oscillator itself (``osc_shift`` s, the seed's
investigation 7) moves the Hopf limit cycle's centre: the pair becomes
``dy0 = a(mu - r^2)(y0 - cx) - w (y1 - cy)``,
``dy1 = w (y0 - cx) + a(mu - r^2)(y1 - cy)``, ``r^2 = (y0 - cx)^2 + (y1 - cy)^2``,
so y0 = cx + sqrt(mu) cos(wt), y1 = cy + sqrt(mu) sin(wt).  The centre
moves by s away from the left legs' mean phase psi (the angle of the sum of
exp(i theta) over the left legs' target lags theta): (cx, cy) = -s (cos psi,
sin psi).  In the quadrature circuit a leg with lag theta reads
cos(theta) y0 + sin(theta) y1, so its input gains the constant
-s cos(theta - psi): the left legs' inputs drop (their swing windows, and
with them their strokes, shrink) and their right partners' rise.  Which way
the robot then turns is measured, not implied: the ripple turns left, the
tripod right (its legs' strokes change by tripod group, not by side).
The seed's reference circuit reaches its legs through
chains of phase-shift neurons, each passing a constant with gain k =
1/cos(phi) (8 across a 180-degree chain), so there the shift reaches the
rear right leg 512-fold in the tripod and does not steer.
"""
from __future__ import annotations

import math
from dataclasses import replace

from ..core.errors import HexcpgError
from .options import TURN_MODES

__all__ = ["TURN_MODES", "oscillator_centre", "side_factors", "spec_with_oscillator_shift", "spec_with_turn",
           "swing_fraction"]


def side_factors(turn: float, mode: str = "amplitude") -> tuple[float, float]:
    """(f_left, f_right): the stroke factor of each side for a turn command."""
    m = abs(turn)
    inner = 1.0 - m if mode == "amplitude" else 1.0 - 2.0 * m
    return (inner, 1.0) if turn > 0 else ((1.0, inner) if turn < 0 else (1.0, 1.0))


def swing_fraction(neuron, mu: float) -> float:
    """Fraction of a cycle the neuron's drive is on, for inputs on the limit cycle."""
    amp = math.sqrt(mu) * sum(abs(w) for _s, w in neuron.inputs)
    if amp <= 0:
        return 0.0
    return math.acos(max(-1.0, min(1.0, neuron.thresh / amp))) / math.pi


def spec_with_turn(spec, turn: float, mode: str = "amplitude"):
    """``spec`` with its leg neurons' gain and bias set for a turn command."""
    if turn == 0:
        return spec
    f_left, f_right = side_factors(turn, mode)
    side_of = {name: leg[0] for leg, name in spec.legs.items()}
    mu = spec.oscillator.mu
    neurons = []
    for n in spec.neurons:
        if n.name in side_of:
            f = f_left if side_of[n.name] == "L" else f_right
            n = replace(n, gain=n.gain * f, bias=n.bias + n.gain * (1.0 - f) * swing_fraction(n, mu))
        neurons.append(n)
    return replace(spec, neurons=tuple(neurons))


def oscillator_centre(targets: dict, shift: float) -> tuple[float, float]:
    """The limit cycle's centre for an oscillator shift ``shift``: moved by
    ``shift`` away from the left legs' mean phase (see the module's text)."""
    z = sum(complex(math.cos(math.radians(v)), math.sin(math.radians(v)))
            for leg, v in targets.items() if leg.startswith("L"))
    if shift == 0 or abs(z) < 1e-9:
        return (0.0, 0.0)
    return (-shift * z.real / abs(z), -shift * z.imag / abs(z))


def spec_with_oscillator_shift(spec, shift: float):
    """``spec`` with its oscillator's limit cycle moved for ``shift``."""
    if not shift:
        return spec
    if not spec.targets:
        raise HexcpgError("osc_shift needs the circuit's [targets] (the left legs' phases) to know its direction")
    return replace(spec, oscillator=replace(spec.oscillator, centre=oscillator_centre(spec.targets, shift)))
