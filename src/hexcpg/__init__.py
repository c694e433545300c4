"""hexcpg: hexapod robots driven by a Central Pattern Generator.

The data flow mirrors the packages: circuit -> solver -> control -> robot
-> sim -> analysis -> figures / video.
"""
from .circuit import (GAITS, LEGS, Circuit, CircuitSolution, load_circuit, make_circuit,
                      quadrature_circuit, reference_circuit)
from .errors import DivergenceError, HexcpgError

__version__ = "0.1.0"

__all__ = ["GAITS", "LEGS", "Circuit", "CircuitSolution", "DivergenceError", "HexcpgError",
           "load_circuit", "make_circuit", "quadrature_circuit", "reference_circuit"]
