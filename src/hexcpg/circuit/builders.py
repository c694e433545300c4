"""The two shipped circuits, built as `CircuitSpec` data.

Reference (the seed's 23-state circuit, indices as in the seed):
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
from .spec import LEGS, CircuitSpec, Oscillator, PhaseShiftNeuron, ThresholdNeuron
from .turning import spec_with_oscillator_shift, spec_with_turn


def target_phases(phi: float) -> dict[str, float]:
    """Lag of each leg relative to LF [degrees]: left legs phi apart, right
    legs 180 degrees from their left partners."""
    left = {"LF": 0.0, "LM": phi, "LR": 2.0 * phi}
    right = {"R" + k[1]: v + 180.0 for k, v in left.items()}
    return {leg: round({**left, **right}[leg] % 360.0, 9) for leg in LEGS}


def _chain(first_index: int, source: str, phase: float, omega: float) -> list[PhaseShiftNeuron]:
    weight, per_neuron = chain_plan(phase)
    tau, k = phase_shift_constants(per_neuron, omega)
    neurons, src, w = [], source, weight
    for i in range(3):
        name = f"y{first_index + i}"
        neurons.append(PhaseShiftNeuron(name, ((src, w),), tau, k, per_neuron))
        src, w = name, 1.0
    return neurons


def _leg_neurons(first_index: int, drivers: dict[str, tuple], opts: CircuitOptions) -> list[ThresholdNeuron]:
    return [ThresholdNeuron(f"y{first_index + i}", drivers[leg], opts.tau1, opts.gain, opts.threshold)
            for i, leg in enumerate(LEGS)]


def reference_spec(opts: CircuitOptions) -> CircuitSpec:
    w, phi = opts.tuning_omega, opts.lag
    chains = (_chain(2, "y0", phi, w) + _chain(5, "y4", phi, w) + _chain(8, "y0", 180.0, w)
              + _chain(11, "y4", 180.0, w) + _chain(14, "y7", 180.0, w))
    out_names = {"LF": "y0", "LM": "y4", "LR": "y7", "RF": "y10", "RM": "y13", "RR": "y16"}
    outputs = {leg: ((nm, 1.0),) for leg, nm in out_names.items()}
    legs = _leg_neurons(17, outputs, opts)
    return CircuitSpec(
        name="reference", oscillator=Oscillator(("y0", "y1"), opts.alpha, opts.mu, opts.omega_used),
        neurons=tuple(chains + legs), outputs=outputs,
        legs={leg: n.name for leg, n in zip(LEGS, legs)}, targets=target_phases(phi),
        gait=opts.gait, phase=phi)


def quadrature_spec(opts: CircuitOptions) -> CircuitSpec:
    targets = target_phases(opts.lag)
    outputs = {}
    for leg in LEGS:
        th = math.radians(targets[leg])
        terms = tuple((nm, round(v, 15)) for nm, v in (("y0", math.cos(th)), ("y1", math.sin(th)))
                      if abs(v) > 1e-12)
        outputs[leg] = terms
    legs = _leg_neurons(2, outputs, opts)
    return CircuitSpec(
        name="quadrature", oscillator=Oscillator(("y0", "y1"), opts.alpha, opts.mu, opts.omega_used),
        neurons=tuple(legs), outputs=outputs, legs={leg: n.name for leg, n in zip(LEGS, legs)},
        targets=targets, gait=opts.gait, phase=opts.lag)


def reference_circuit(**options) -> Circuit:
    """The seed's circuit.  Options: phase [deg], alpha, mu, freq [Hz] or
    omega [rad/s], thresh, tau1 [s], gain, turn, turn_mode (see
    `CircuitOptions`; gait presets are applied above this layer)."""
    opts = CircuitOptions.from_kwargs(**options)
    base = spec_with_oscillator_shift(reference_spec(opts), opts.osc_shift)
    return Circuit(spec_with_turn(base, opts.turn, opts.turn_mode), {"circuit": "reference", **_as_dict(opts)},
                   base_spec=base)


def quadrature_circuit(**options) -> Circuit:
    """The quadrature circuit (investigation 6); same options as the reference."""
    opts = CircuitOptions.from_kwargs(**options)
    base = spec_with_oscillator_shift(quadrature_spec(opts), opts.osc_shift)
    return Circuit(spec_with_turn(base, opts.turn, opts.turn_mode), {"circuit": "quadrature", **_as_dict(opts)},
                   base_spec=base)


def _as_dict(opts: CircuitOptions) -> dict:
    return opts.resolved()
