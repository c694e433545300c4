"""The `hexcpg` command's entry point: Ctrl-C at any moment, even while the
command's modules are still being imported, exits quietly with 130."""
from __future__ import annotations

import sys


def run() -> None:
    try:
        from .cli import main
        code = main()
    except KeyboardInterrupt:
        print("hexcpg: interrupted", file=sys.stderr)
        code = 130
    sys.exit(code)
