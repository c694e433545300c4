"""Figures drawn beside the work instead of after it, several at once.

A walk's three figures cost about a second of matplotlib (0.5 s to import
and warm it, 0.25-0.35 s per figure at 200 dpi), several times the
simulation of a 10 s walk.  Inside ``with figures_in_parallel():`` (entered
by the ``hexcpg`` program for ``walk`` and ``analyze`` before anything heavy
loads) a figure server is forked: it imports matplotlib while the walk is
simulated, then forks one drawer per figure, so that the figures are drawn
side by side while the rest of the run folder is written (forking a warm
process costs milliseconds; a fresh worker would import matplotlib again).  Outside it, figures are drawn in the calling
process.  Either way ``Drawing.wait`` returns only once the file is
written, so the run folder is committed complete.

The server and its drawers ignore Ctrl-C (the parent handles it and stops
them), die with their parent (PR_SET_PDEATHSIG) and send errors back, which
the parent raises as its own; a drawer or server that dies without a word
makes the parent draw that figure itself.

This module stays light to import (no numpy, no matplotlib): the program
imports it before anything else.  The server unpickles each job itself, so
that a figure's modules load once and every later drawer inherits them.
"""
from __future__ import annotations

import contextlib
import contextvars
import os
import pickle
import signal
from collections import deque
from pathlib import Path
from typing import Any, Callable, Iterator

from ...core.files import extra_figure_formats, save_figure, set_figure_format
from ...core.lazy import lazy_import

plt = lazy_import("matplotlib.pyplot")

_server: contextvars.ContextVar["_FigureServer | None"] = contextvars.ContextVar("figure_server", default=None)


class _Died(Exception):
    """The server, or a drawer, ended without sending its figure's result."""


def _die_with_parent() -> None:
    try:  # Linux; elsewhere the parent's close() still ends the server
        import ctypes

        ctypes.CDLL(None).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _warm_up() -> None:
    """Load matplotlib and take a tiny figure through the whole path: the
    first figure of a process also loads the fonts and the PNG writer."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as pyplot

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


def _sendable(error: BaseException) -> BaseException:
    try:
        pickle.loads(pickle.dumps(error))
        return error
    except Exception:  # an exception that does not pickle still comes back, as its text
        return RuntimeError(f"{type(error).__name__}: {error}")


def _drawer(job_id: int, job: tuple, out) -> None:
    """In a forked drawer: draw one figure, send back its paths or its error."""
    _die_with_parent()
    try:
        reply = (job_id, True, _draw_here(*job))
    except BaseException as e:  # noqa: BLE001 - every failure goes back to the parent
        reply = (job_id, False, _sendable(e))
    out.send(reply)


def _serve(conn, max_drawers: int) -> None:
    """The server's loop: jobs in from the parent, one forked drawer each
    (at most ``max_drawers`` at a time), results back in the order they end."""
    from multiprocessing import Pipe
    from multiprocessing.connection import wait

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    _die_with_parent()
    devnull = os.open(os.devnull, os.O_WRONLY)  # nothing from here reaches the terminal: errors come back
    os.dup2(devnull, 2)
    try:
        _warm_up()
    except Exception:  # noqa: BLE001 - a drawer meets the same failure and sends it back
        pass
    waiting: deque = deque()
    running: dict[Any, tuple[int, int]] = {}  # a drawer's reply pipe -> (job id, pid)
    while True:
        for ready in wait([conn, *running]):
            if ready is conn:
                try:
                    waiting.append(conn.recv())
                except (EOFError, OSError):
                    return  # the parent closed: nothing more to draw
                continue
            job_id, pid = running.pop(ready)
            try:
                reply = ready.recv()
            except (EOFError, OSError):
                reply = (job_id, None, None)  # it died without a word
            ready.close()
            os.waitpid(pid, 0)
            conn.send(reply)
        while waiting and len(running) < max_drawers:
            job_id, payload = waiting.popleft()
            try:  # here, once: the figure's modules load in the server, and every later drawer has them
                job = pickle.loads(payload)
            except Exception as e:  # noqa: BLE001 - it goes back to the parent
                conn.send((job_id, False, _sendable(e)))
                continue
            reader, writer = Pipe(duplex=False)
            pid = os.fork()
            if pid == 0:
                try:
                    reader.close()
                    _drawer(job_id, job, writer)
                finally:
                    os._exit(0)
            writer.close()
            running[reader] = (job_id, pid)


class _FigureServer:
    """The parent's end: forks the server, sends it jobs, collects replies."""

    def __init__(self, max_drawers: int):
        import queue
        import threading
        from multiprocessing import Pipe

        self._conn, theirs = Pipe()
        # Ctrl-C held back across the fork: the server must never run the parent's handler (a terminal's
        # Ctrl-C reaches the whole process group), and the parent's own is handled once the fork is done
        held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        self._pid = os.fork()
        if self._pid == 0:
            try:
                signal.signal(signal.SIGINT, signal.SIG_IGN)
                signal.pthread_sigmask(signal.SIG_SETMASK, held)
                self._conn.close()
                _serve(theirs, max_drawers)
            finally:
                os._exit(0)
        signal.pthread_sigmask(signal.SIG_SETMASK, held)
        theirs.close()
        self._replies: dict[int, tuple] = {}
        self._next = 0
        # A job can be larger than the pipe holds and the server reads only
        # once warm: a thread sends, so that the walk goes on meanwhile.
        self._outbox: queue.SimpleQueue = queue.SimpleQueue()
        threading.Thread(target=self._send_all, daemon=True, name="figure-jobs").start()

    def _send_all(self) -> None:
        while (item := self._outbox.get()) is not None:
            try:
                self._conn.send(item)
            except (OSError, ValueError):
                return  # the server is gone: wait() finds out and draws here

    def submit(self, make: Callable, path: Path, kwargs: dict, formats: list[str]) -> int:
        payload = pickle.dumps((make, path, kwargs, formats))  # now: later changes to kwargs do not count
        job_id, self._next = self._next, self._next + 1
        self._outbox.put((job_id, payload))
        return job_id

    def result(self, job_id: int) -> list[Path]:
        while job_id not in self._replies:
            try:
                rid, ok, value = self._conn.recv()
            except (EOFError, OSError):
                raise _Died from None
            self._replies[rid] = (ok, value)
        ok, value = self._replies.pop(job_id)
        if ok is None:
            raise _Died
        if not ok:
            raise value
        return value

    def close(self) -> None:
        """Stop the server and any drawer still running (their figures are
        no longer wanted once the block is left)."""
        self._outbox.put(None)
        with contextlib.suppress(OSError):
            os.kill(self._pid, signal.SIGKILL)  # its drawers follow it (PR_SET_PDEATHSIG)
        with contextlib.suppress(ChildProcessError):
            os.waitpid(self._pid, 0)
        self._conn.close()


@contextlib.contextmanager
def figures_in_parallel(max_drawers: int | None = None) -> Iterator[None]:
    """Draw the figures of the work inside this block in forked drawers."""
    if os.name != "posix" or not hasattr(os, "fork"):
        yield  # no fork here: draw in this process
        return
    server = _FigureServer(max_drawers or max(3, os.cpu_count() or 1))
    token = _server.set(server)
    try:
        yield
    finally:
        _server.reset(token)
        server.close()


class Drawing:
    """A figure being drawn; ``wait()`` returns the paths written."""

    def __init__(self, server: _FigureServer | None = None, job_id: int = -1, paths: list[Path] | None = None,
                 fallback: Callable[[], list[Path]] | None = None):
        self._server, self._job, self._paths, self._fallback = server, job_id, paths, fallback

    def wait(self) -> list[Path]:
        if self._paths is None:
            try:
                self._paths = self._server.result(self._job)
            except _Died:  # killed, or out of memory: draw it here instead
                self._paths = self._fallback()
        return self._paths


def draw(make: Callable, path: Path, **kwargs) -> Drawing:
    """Draw ``make(**kwargs)`` into ``path`` (and its vector copies), by a
    drawer when inside figures_in_parallel, else here and now."""
    formats = extra_figure_formats()
    server = _server.get()
    here = lambda: _draw_here(make, Path(path), kwargs, formats)  # noqa: E731
    if server is None:
        return Drawing(paths=here())
    try:
        return Drawing(server, server.submit(make, Path(path), kwargs, formats), fallback=here)
    except (pickle.PicklingError, TypeError, AttributeError):  # something in it does not pickle: draw it here
        return Drawing(paths=here())
