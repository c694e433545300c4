"""Neural circuits: neuron models, phase-shift maths, wiring as data."""
from .builders import quadrature_circuit, reference_circuit, target_phases
from .network import Circuit, CircuitSolution
from .neurons import chain_plan, phase_shift_constants, steady_state_response
from .params import GAITS, CpgOptions
from .spec import LEGS, CircuitSpec, Oscillator, PhaseShiftNeuron, ThresholdNeuron
from .toml_io import load_circuit, spec_to_toml


def make_circuit(circuit: str = "reference", **options) -> Circuit:
    """``circuit`` is 'reference', 'quadrature' or the path of a TOML file."""
    from ..errors import HexcpgError

    if circuit == "reference":
        return reference_circuit(**options)
    if circuit == "quadrature":
        return quadrature_circuit(**options)
    if isinstance(circuit, str) and circuit.endswith(".toml"):
        return load_circuit(circuit, **options)
    raise HexcpgError(f"circuit must be reference, quadrature or a FILE.toml, got {circuit!r}")


__all__ = ["Circuit", "CircuitSolution", "CircuitSpec", "CpgOptions", "GAITS", "LEGS", "Oscillator",
           "PhaseShiftNeuron", "ThresholdNeuron", "chain_plan", "load_circuit", "make_circuit",
           "phase_shift_constants", "quadrature_circuit", "reference_circuit", "spec_to_toml",
           "steady_state_response", "target_phases"]
