"""hexcpg: hexapod robots driven by a Central Pattern Generator.

The data flow mirrors the packages: circuit -> solver -> control -> robot
-> sim -> analysis -> figures / video.
"""
import os as _os
import sys as _sys

# Headless by default: MuJoCo picks its OpenGL backend when it is imported,
# so choose EGL before that, or switch its choice if mujoco came first.
if "MUJOCO_GL" not in _os.environ and _sys.platform.startswith("linux") and not _os.environ.get("DISPLAY"):
    _os.environ["MUJOCO_GL"] = "egl"
    if "mujoco" in _sys.modules:
        try:
            from mujoco.egl import GLContext as _EGLContext
            from mujoco.rendering.classic import gl_context as _gl_context

            _gl_context.GLContext = _EGLContext
        except (ImportError, AttributeError, OSError):  # pragma: no cover - no EGL here
            pass

from .circuit import (GAITS, LEGS, Circuit, CircuitSolution, load_circuit, make_circuit,
                      quadrature_circuit, reference_circuit)
from .errors import DivergenceError, HexcpgError

from .sim.walk import WalkResult, build_model, walk

__version__ = "0.1.0"

__all__ = ["WalkResult", "build_model", "walk", "GAITS", "LEGS", "Circuit", "CircuitSolution", "DivergenceError", "HexcpgError",
           "load_circuit", "make_circuit", "quadrature_circuit", "reference_circuit"]
