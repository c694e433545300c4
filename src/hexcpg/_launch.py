"""The `hexcpg` command's entry point: Ctrl-C at any moment, even while the
command's modules are still being imported, exits quietly with 130.

While the modules load (a second on a small machine) the handler leaves at
once: there is nothing to clean up, and a Ctrl-C inside the import of a C
extension would otherwise surface as ImportError ("initialization failed").
Only the interpreter's own start, before this module runs (~20 ms), keeps
Python's default.
Once interrupted, the process leaves through os._exit after flushing its
output, so a late signal in the interpreter's shutdown cannot print a
traceback (the work's own clean-up has already run in its finally blocks).
"""
from __future__ import annotations

import contextlib
import importlib
import os
import signal
import sys

#: The commands whose figures are drawn by forked drawers
#: (hexcpg.app.figures.pool), whose server is forked here, before anything
#: heavy loads, so that it imports matplotlib while the command imports the
#: simulator and walks.
DRAWS_FIGURES = ("walk", "analyze")

_interrupted = False
_working = False  # False while the command's modules load: nothing to clean up yet


def _on_interrupt(signum, frame):
    global _interrupted
    _interrupted = True
    if not _working:
        _leave_interrupted()
    raise KeyboardInterrupt  # the work's finally blocks clean up; main() says it and returns 130


def _leave_interrupted(said: bool = False) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C while leaving changes nothing
    if not said:
        print("hexcpg: interrupted", file=sys.stderr)
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(130)


def _figure_server(wanted: bool) -> contextlib.AbstractContextManager:
    if not wanted:
        return contextlib.nullcontext()
    return importlib.import_module("hexcpg.app.figures.pool").figures_in_parallel()  # light: stdlib until it draws


def run() -> None:
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:  # not when the caller ignores Ctrl-C
        signal.signal(signal.SIGINT, _on_interrupt)
    global _working
    command = next((w for w in sys.argv[1:] if not w.startswith("-")), None)
    try:
        with _figure_server(command in DRAWS_FIGURES):
            main = importlib.import_module("hexcpg.cli").main  # deferred on purpose: the handler is in place first
            _working = True
            code = main()
    except KeyboardInterrupt:
        _leave_interrupted()
    except ImportError:
        if _interrupted:
            _leave_interrupted()
        raise
    if _interrupted:  # main() caught it and said so
        _leave_interrupted(said=True)
    sys.exit(code)
