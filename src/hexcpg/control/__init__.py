"""Neuron outputs -> joint targets (scale, offset, clamp, rate limit), and
the controllers a simulation drives the robot with."""
from .cpg import CpgController, LoopParts
from .feedback import CONTROLLERS, OPTIONS_CLASSES, ControllerConfig, CpgOptions, HybridOptions, RulesOptions
from .hybrid import HybridController
from .mapping import Controller, JointLimits, MappingConfig
from .registry import CONTROLLER_CLASSES, ControllerRequest, build_controller, register_controller
from .rules import RulesController

for _cls in (CpgController, HybridController, RulesController):  # the shipped controllers, by name
    register_controller(_cls)
assert tuple(CONTROLLER_CLASSES) == CONTROLLERS == tuple(OPTIONS_CLASSES), \
    "every declared controller has its class and its options class"

__all__ = ["CONTROLLERS", "CONTROLLER_CLASSES", "Controller", "ControllerConfig", "ControllerRequest",
           "CpgController", "CpgOptions", "HybridController", "HybridOptions", "JointLimits", "LoopParts",
           "MappingConfig", "OPTIONS_CLASSES", "RulesController", "RulesOptions", "build_controller",
           "register_controller"]
