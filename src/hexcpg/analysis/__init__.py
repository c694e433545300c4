"""Pure functions of recorded trajectories: motion, gait, turning,
climbing, and the registry of metrics with their units."""
from ..circuit.phases import fundamental, phase_table, steady_window, wrap180

__all__ = ["fundamental", "phase_table", "steady_window", "wrap180"]
