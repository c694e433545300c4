"""Neuron outputs -> joint targets (scale, offset, clamp, rate limit)."""
from .mapping import Controller, MappingConfig

__all__ = ["Controller", "MappingConfig"]
