"""Figures drawn beside the work instead of after it.

A walk's three figures cost about a second of matplotlib (0.45 s to import
it, 0.15-0.3 s per figure at 200 dpi), more than the simulation of a 10 s
walk.  Inside ``with figures_in_parallel():`` (the ``hexcpg walk`` and
``analyze`` commands, entered before their modules load), a worker process
is forked before anything heavy is loaded; it imports matplotlib while the
walk is simulated, and then draws the figures while the rest of the run
folder is written.  Outside it, figures are drawn
in the calling process, as before.  Either way ``draw`` returns only once
the file is written (``wait``), so the run folder is committed complete.

Workers ignore Ctrl-C (the parent handles it and stops them), die with
their parent (PR_SET_PDEATHSIG), and report errors back to the parent,
which raises them as its own.
"""
from __future__ import annotations

import contextlib
import contextvars
import ctypes
import multiprocessing
import os
import signal
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Callable, Iterator

from ...core.files import extra_figure_formats, save_figure, set_figure_format
from ...core.lazy import lazy_import

plt = lazy_import("matplotlib.pyplot")

_pool: contextvars.ContextVar[ProcessPoolExecutor | None] = contextvars.ContextVar("figure_pool", default=None)
WORKERS = 1


def _worker_start() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    try:  # die with the parent, whatever ends it (Linux; elsewhere the pool's own shutdown does it)
        ctypes.CDLL(None).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    devnull = os.open(os.devnull, os.O_WRONLY)  # nothing from a worker reaches the terminal: errors come back
    os.dup2(devnull, 2)
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as pyplot

    # A tiny figure through the whole path now, while the parent simulates:
    # the first figure of a process also loads the fonts and the PNG writer.
    fig = pyplot.figure(figsize=(1, 1))
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 1], "o-", label="x")
    ax.legend()
    ax.set(xlabel="x [m]", title="x")
    fig.savefig(io.BytesIO(), format="png", dpi=20)
    pyplot.close(fig)


def _draw_here(make: Callable, path: Path, kwargs: dict, formats: list[str]) -> list[Path]:
    if formats != extra_figure_formats():
        set_figure_format(formats[0] if formats else "png")
    fig = make(**kwargs)
    try:
        return save_figure(fig, path)
    finally:
        plt.close(fig)


@contextlib.contextmanager
def figures_in_parallel() -> Iterator[None]:
    """Draw the figures of the work inside this block in worker processes."""
    if multiprocessing.get_start_method(allow_none=True) not in (None, "fork") or os.name != "posix":
        yield  # no fork here: draw in this process
        return
    pool = ProcessPoolExecutor(WORKERS, mp_context=multiprocessing.get_context("fork"), initializer=_worker_start)
    for _ in range(WORKERS):
        pool.submit(int)  # start the workers now, so that they warm up while the walk runs
    token = _pool.set(pool)
    try:
        yield
    finally:
        _pool.reset(token)
        pool.shutdown(wait=False, cancel_futures=True)


class Drawing:
    """A figure being drawn; ``wait()`` returns the paths written."""

    def __init__(self, future: Future | None = None, paths: list[Path] | None = None, fallback=None):
        self._future, self._paths, self._fallback = future, paths, fallback

    def wait(self) -> list[Path]:
        if self._paths is None:
            try:
                self._paths = self._future.result()
            except BrokenProcessPool:  # a worker was killed: draw it here instead
                self._paths = self._fallback()
        return self._paths


def draw(make: Callable, path: Path, **kwargs) -> Drawing:
    """Draw ``make(**kwargs)`` into ``path`` (and its vector copies), in a
    worker when inside figures_in_parallel, else here and now."""
    formats = extra_figure_formats()
    pool = _pool.get()
    here = lambda: _draw_here(make, Path(path), kwargs, formats)  # noqa: E731
    if pool is None:
        return Drawing(paths=here())
    try:
        return Drawing(pool.submit(_draw_here, make, Path(path), kwargs, formats), fallback=here)
    except (BrokenProcessPool, RuntimeError):
        return Drawing(paths=here())
