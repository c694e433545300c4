"""Whether to show progress bars: asked for, on a terminal, and not turned
off with TQDM_DISABLE (logs and pipes get no carriage-return junk)."""
from __future__ import annotations

import os
import sys


def bar_disabled(requested: bool) -> bool:
    """tqdm's ``disable`` for a bar the caller asked for (or not)."""
    if not requested or os.environ.get("TQDM_DISABLE", "").strip().lower() not in ("", "0", "false", "no"):
        return True
    return not sys.stderr.isatty()
