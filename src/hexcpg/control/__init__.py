"""Neuron outputs -> joint targets (scale, offset, clamp, rate limit), and
the controllers a simulation drives the robot with."""
from .cpg import CpgController, LoopParts
from .feedback import CONTROLLERS, ControllerConfig
from .hybrid import HybridController
from .mapping import Controller, JointLimits, MappingConfig
from .rules import RulesController

__all__ = ["CONTROLLERS", "Controller", "ControllerConfig", "CpgController", "HybridController", "JointLimits",
           "LoopParts", "MappingConfig", "RulesController"]
