"""Neural circuits: neuron models, phase-shift maths, wiring as data.

This layer knows no gaits: presets live above it (``hexcpg.sim.presets``).
"""
from ..core.errors import HexcpgError
from ..core.layout import LEGS
from .builders import quadrature_circuit, reference_circuit, target_phases
from .network import Circuit, CircuitSolution, FlatNetwork
from .neurons import chain_plan, phase_shift_constants, steady_state_response
from .options import CircuitOptions
from .spec import CircuitSpec, Oscillator, PhaseShiftNeuron, ThresholdNeuron
from .toml_io import load_circuit, spec_to_toml

BUILT_IN = ("reference", "quadrature")


def make_circuit(circuit: str = "reference", **options) -> Circuit:
    """``circuit`` is 'reference', 'quadrature' or the path of a TOML file."""
    if circuit == "reference":
        return reference_circuit(**options)
    if circuit == "quadrature":
        return quadrature_circuit(**options)
    if isinstance(circuit, str) and circuit.endswith(".toml"):
        return load_circuit(circuit, **options)
    raise HexcpgError(f"circuit must be reference, quadrature or a FILE.toml, got {circuit!r}")


__all__ = ["BUILT_IN", "Circuit", "CircuitOptions", "CircuitSolution", "CircuitSpec", "FlatNetwork", "LEGS",
           "Oscillator", "PhaseShiftNeuron", "ThresholdNeuron", "chain_plan", "load_circuit", "make_circuit",
           "phase_shift_constants", "quadrature_circuit", "reference_circuit", "spec_to_toml",
           "steady_state_response", "target_phases"]
