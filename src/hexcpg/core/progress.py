"""Whether to show progress bars: asked for, on a terminal, not turned off
with TQDM_DISABLE (logs and pipes get no carriage-return junk) and not
silenced by ``hexcpg -q``."""
from __future__ import annotations

import os
import sys


_quiet = [False]


def set_quiet(quiet: bool) -> None:
    """No progress bars at all (the CLI's -q/--quiet)."""
    _quiet[0] = bool(quiet)


def bar_disabled(requested: bool) -> bool:
    """tqdm's ``disable`` for a bar the caller asked for (or not)."""
    if not requested or _quiet[0] or os.environ.get("TQDM_DISABLE", "").strip().lower() not in ("", "0", "false", "no"):
        return True
    return not sys.stderr.isatty()
