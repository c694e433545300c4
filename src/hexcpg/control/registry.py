"""The controllers, by name: what ``--controller NAME`` builds.

A controller class registers itself with `register_controller`; it
declares ``name`` and a classmethod ``build(request)`` that makes it for one
walk from a `ControllerRequest` (the circuit, mapping, joint limits, the
[controller] options, solver tolerances, and whether the walk is told to
steer).  Rules that belong to a controller live in its ``build`` (the
hybrid turns its heading hold off while the walk steers).  The interface a
built controller offers the simulation is described in `control/cpg.py`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Protocol

from ..circuit.network import Circuit
from ..core.errors import HexcpgError, did_you_mean
from .feedback import ControllerConfig
from .mapping import JointLimits, MappingConfig


@dataclass(frozen=True)
class ControllerRequest:
    """What a controller is built from for one walk."""

    circuit: Circuit
    mapping: MappingConfig
    limits: JointLimits
    options: ControllerConfig
    rtol: float = 1e-6
    atol: float = 1e-9
    steering: bool = False  # the walk is told to turn (turn, a turn schedule, the oscillator's shift)


class ControllerClass(Protocol):
    name: str

    @classmethod
    def build(cls, request: ControllerRequest) -> Any: ...


CONTROLLER_CLASSES: dict[str, ControllerClass] = {}


def register_controller(cls: Callable) -> Callable:
    """Class decorator: make ``cls`` buildable by its ``name``."""
    if not getattr(cls, "name", None) or not callable(getattr(cls, "build", None)):
        raise TypeError(f"{cls!r}: a controller needs a name and a build(request) classmethod")
    CONTROLLER_CLASSES[cls.name] = cls
    return cls


def build_controller(name: str, request: ControllerRequest):
    """The controller ``name`` built for ``request``, or a one-line error."""
    cls = CONTROLLER_CLASSES.get(name)
    if cls is None:
        raise HexcpgError(f"controller must be one of {', '.join(CONTROLLER_CLASSES)}, got {name!r}"
                          + did_you_mean(name, CONTROLLER_CLASSES))
    return cls.build(request)
