"""Sweeps: experiment files, a durable results store, local and Dask runners."""
from .spec import Experiment, load_experiment
from .store import ResultStore

__all__ = ["Experiment", "ResultStore", "load_experiment"]
