"""Pure functions of recorded signals and trajectories."""
from .phases import fundamental, phase_table, steady_window, wrap180

__all__ = ["fundamental", "phase_table", "steady_window", "wrap180"]
