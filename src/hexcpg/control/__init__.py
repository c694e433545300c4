"""Neuron outputs -> joint targets (scale, offset, clamp, rate limit), and
the controllers a simulation drives the robot with."""
from .cpg import CpgController
from .mapping import Controller, JointLimits, MappingConfig

__all__ = ["Controller", "CpgController", "JointLimits", "MappingConfig"]
