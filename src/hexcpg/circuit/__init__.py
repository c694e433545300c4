"""Neural circuits: neuron models, phase-shift maths, wiring as data.

This layer knows no gaits: presets live above it (``hexcpg.sim.presets``).
"""
from ..core.errors import HexcpgError
from ..core.body import Body
from ..core.layout import BODY, LEGS
from .builders import quadrature_circuit, reference_circuit, target_phases
from .network import Circuit, CircuitSolution, FlatNetwork
from .neurons import chain_plan, phase_shift_constants, steady_state_response
from .options import CircuitOptions
from .spec import CircuitSpec, Oscillator, PhaseShiftNeuron, ThresholdNeuron
from .toml_io import load_circuit, spec_to_toml

BUILT_IN = ("reference", "quadrature")


def make_circuit(circuit: str = "reference", *, body: Body = BODY, **options) -> Circuit:
    """``circuit`` is 'reference', 'quadrature' (built for ``body``) or the
    path of a TOML file (whose legs must be the body's)."""
    if circuit == "reference":
        return reference_circuit(body=body, **options)
    if circuit == "quadrature":
        return quadrature_circuit(body=body, **options)
    if isinstance(circuit, str) and circuit.endswith(".toml"):
        loaded = load_circuit(circuit, **options)
        if tuple(loaded.spec.legs) != body.leg_names:
            raise HexcpgError(f"circuit file {circuit} drives the legs {', '.join(loaded.spec.legs)}, but the body "
                              f"{body.name} has {', '.join(body.leg_names)}")
        return loaded
    raise HexcpgError(f"circuit must be reference, quadrature or a FILE.toml, got {circuit!r}")


__all__ = ["BUILT_IN", "Circuit", "CircuitOptions", "CircuitSolution", "CircuitSpec", "FlatNetwork", "LEGS",
           "Oscillator", "PhaseShiftNeuron", "ThresholdNeuron", "chain_plan", "load_circuit", "make_circuit",
           "phase_shift_constants", "quadrature_circuit", "reference_circuit", "spec_to_toml",
           "steady_state_response", "target_phases"]
