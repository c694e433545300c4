"""Sweeps: experiment files, a durable results store, local and Dask runners."""
from .spec import Experiment, load_experiment
from .store import ResultStore, open_existing

__all__ = ["Experiment", "ResultStore", "load_experiment", "open_existing", "sweep_dataframe"]


def sweep_dataframe(folder):
    """A sweep folder's results as a pandas DataFrame, one row per point."""
    store = open_existing(folder)
    try:
        return store.to_dataframe()
    finally:
        store.close()
