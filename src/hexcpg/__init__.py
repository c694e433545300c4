"""hexcpg: hexapod robots driven by a Central Pattern Generator.

The packages are layers that follow the data flow and import only downward
(docs/architecture.md): core -> circuit -> solver -> control -> robot ->
sim -> analysis -> app -> cli.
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

from .app.versions import hexcpg_version as _hexcpg_version  # noqa: E402
from .app.walk import WalkResult, walk  # noqa: E402
from .circuit import Circuit, CircuitSolution, load_circuit, make_circuit  # noqa: E402
from .core.errors import DivergenceError, HexcpgError  # noqa: E402
from .core.layout import LEGS  # noqa: E402
from .core.trajectory import Trajectory  # noqa: E402
from .sim import Simulation, build_model, resolve  # noqa: E402
from .sim.presets import GAITS, quadrature_circuit, reference_circuit  # noqa: E402

__version__ = _hexcpg_version()

__all__ = ["Circuit", "CircuitSolution", "DivergenceError", "GAITS", "HexcpgError", "LEGS", "Simulation",
           "Trajectory", "WalkResult", "build_model", "load_circuit", "make_circuit", "quadrature_circuit",
           "reference_circuit", "resolve", "walk"]
