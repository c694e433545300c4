"""Command-line interface: a thin layer that parses, calls the library, prints.

Every command registers itself from its own module here; their flags come
from the option declarations (hexcpg.cli.flags).
"""
from __future__ import annotations

import argparse
import sys

from ..core.errors import HexcpgError
from . import cpg, sweep, walk

COMMANDS = (cpg, walk, sweep)


class Parser(argparse.ArgumentParser):
    """Bad flags get one line (and a pointer to --help), not the usage block."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="hexcpg", allow_abbrev=False,
        description="Hexapod robots driven by a Central Pattern Generator (CPG). "
                    "Units are SI: seconds, metres, radians unless a flag says degrees or Hz.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for module in COMMANDS:
        module.register(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    a = parser.parse_args(argv)
    if not getattr(a, "func", None):
        parser.print_help()
        return 0
    try:
        return int(a.func(a) or 0)
    except HexcpgError as e:
        print(f"hexcpg: error: {e}", file=sys.stderr)
        return 2
    except MemoryError as e:
        print(f"hexcpg: error: out of memory ({e})", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("hexcpg: interrupted", file=sys.stderr)
        return 130
