"""The two shipped circuits, built as `CircuitSpec` data.

Both are built for a body (core/body.py; the seed's hexapod unless given),
with the seed's rule for any number of leg pairs.  Reference (the seed's
23-state circuit for the hexapod, indices as in the seed):
  y0, y1   Hopf pair; y0 drives LF
  y2-y4    LF -> LM, lag phi      y5-y7    LM -> LR, lag phi
  y8-y10   LF -> RF, 180 deg      y11-y13  LM -> RM, 180 deg
  y14-y16  LR -> RR, 180 deg      y17-y22  leg neurons LF' LM' LR' RF' RM' RR'
Outputs LF=y0, LM=y4, LR=y7, RF=y10, RM=y13, RR=y16.  The wave runs front
to back (LF leads, LR lags); insects run it back to front.

Quadrature (the seed's investigation 6): on the limit cycle y0 = R cos wt,
y1 = R sin wt, so the output lagging by theta is cos(theta) y0 + sin(theta) y1
-- a weighted sum, exact at every omega, with no 180-degree chains.
"""
from __future__ import annotations

import math

from .network import Circuit
from .neurons import chain_plan, phase_shift_constants
from .options import CircuitOptions
from ..core.body import Body
from ..core.layout import BODY
from .spec import CircuitSpec, Oscillator, PhaseShiftNeuron, ThresholdNeuron
from .turning import spec_with_oscillator_shift, spec_with_turn


def target_phases(phi: float, body: Body = BODY) -> dict[str, float]:
    """Lag of each leg relative to the first (front left) [degrees]: down
    the left side phi apart, each right leg 180 degrees from its partner."""
    lag = {}
    for leg in body.legs:
        base = leg.position * phi
        lag[leg.name] = base if leg.side > 0 else base + 180.0
    return {leg: round(lag[leg] % 360.0, 9) for leg in body.leg_names}


def _chain(first_index: int, source: str, phase: float, omega: float) -> list[PhaseShiftNeuron]:
    weight, per_neuron = chain_plan(phase)
    tau, k = phase_shift_constants(per_neuron, omega)
    neurons, src, w = [], source, weight
    for i in range(3):
        name = f"y{first_index + i}"
        neurons.append(PhaseShiftNeuron(name, ((src, w),), tau, k, per_neuron))
        src, w = name, 1.0
    return neurons


def _leg_neurons(first_index: int, drivers: dict[str, tuple], opts: CircuitOptions,
                 body: Body) -> list[ThresholdNeuron]:
    return [ThresholdNeuron(f"y{first_index + i}", drivers[leg], opts.tau1, opts.gain, opts.threshold)
            for i, leg in enumerate(body.leg_names)]


def reference_spec(opts: CircuitOptions, body: Body = BODY) -> CircuitSpec:
    """The seed's rule for any body: chains of three phase-shift neurons
    down the left side (each leg lags its front neighbour by phi), then one
    chain across to each right leg (180 degrees), then a leg neuron per leg.
    For the hexapod this numbers the states exactly as the seed does."""
    w, phi = opts.tuning_omega, opts.lag
    left, right = body.side_legs(+1), body.side_legs(-1)
    out_names = {left[0]: "y0"}
    chains: list[PhaseShiftNeuron] = []
    for leg in left[1:]:  # down the left side
        chains += _chain(2 + len(chains), out_names[left[len(out_names) - 1]], phi, w)
        out_names[leg] = chains[-1].name
    for l_leg, r_leg in zip(left, right):  # across, 180 degrees
        chains += _chain(2 + len(chains), out_names[l_leg], 180.0, w)
        out_names[r_leg] = chains[-1].name
    outputs = {leg: ((out_names[leg], 1.0),) for leg in body.leg_names}
    legs = _leg_neurons(2 + len(chains), outputs, opts, body)
    return CircuitSpec(
        name="reference", oscillator=Oscillator(("y0", "y1"), opts.alpha, opts.mu, opts.omega_used),
        neurons=tuple(chains + legs), outputs=outputs,
        legs={leg: n.name for leg, n in zip(body.leg_names, legs)}, targets=target_phases(phi, body),
        gait=opts.gait, phase=phi, body=body)


def quadrature_spec(opts: CircuitOptions, body: Body = BODY) -> CircuitSpec:
    targets = target_phases(opts.lag, body)
    outputs = {}
    for leg in body.leg_names:
        th = math.radians(targets[leg])
        terms = tuple((nm, round(v, 15)) for nm, v in (("y0", math.cos(th)), ("y1", math.sin(th)))
                      if abs(v) > 1e-12)
        outputs[leg] = terms
    legs = _leg_neurons(2, outputs, opts, body)
    return CircuitSpec(
        name="quadrature", oscillator=Oscillator(("y0", "y1"), opts.alpha, opts.mu, opts.omega_used),
        neurons=tuple(legs), outputs=outputs, legs={leg: n.name for leg, n in zip(body.leg_names, legs)},
        targets=targets, gait=opts.gait, phase=opts.lag, body=body)


def reference_circuit(*, body: Body = BODY, **options) -> Circuit:
    """The seed's circuit (for ``body``: the seed's hexapod unless given).
    Options: phase [deg], alpha, mu, freq [Hz] or omega [rad/s], thresh,
    tau1 [s], gain, turn, turn_mode (see `CircuitOptions`; gait presets are
    applied above this layer)."""
    opts = CircuitOptions.from_kwargs(**options)
    base = spec_with_oscillator_shift(reference_spec(opts, body), opts.osc_shift)
    return Circuit(spec_with_turn(base, opts.turn, opts.turn_mode), {"circuit": "reference", **_as_dict(opts)},
                   base_spec=base)


def quadrature_circuit(*, body: Body = BODY, **options) -> Circuit:
    """The quadrature circuit (investigation 6); same options as the reference."""
    opts = CircuitOptions.from_kwargs(**options)
    base = spec_with_oscillator_shift(quadrature_spec(opts, body), opts.osc_shift)
    return Circuit(spec_with_turn(base, opts.turn, opts.turn_mode), {"circuit": "quadrature", **_as_dict(opts)},
                   base_spec=base)


def _as_dict(opts: CircuitOptions) -> dict:
    return opts.resolved()
