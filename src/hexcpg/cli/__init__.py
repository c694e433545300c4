"""Command-line interface: a thin layer that parses, calls the library, prints.

Every command registers itself from its own module (named in
hexcpg.cli.commands, loaded only for the command that runs); their flags
come from the option declarations (hexcpg.cli.flags).
"""
from __future__ import annotations

import argparse
import importlib
import logging
import re
import sqlite3
import sys

from ..core.errors import HexcpgError, describe_os_error, did_you_mean
from ..app.versions import hexcpg_version
from ..core.files import set_figure_format
from ..core.lazy import when_loaded
from ..core.progress import set_quiet
from .commands import COMMANDS, HELP, requested_command


class Parser(argparse.ArgumentParser):
    """Bad flags get one line (and a pointer to --help), not the usage block;
    a negative number in any notation (-1e3, -.5) is a value, not a flag."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")

    def error(self, message: str):
        m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if m:  # a misspelled command, gait, terrain, controller...: the closest one
            message += did_you_mean(m.group(1), re.findall(r"'([^']*)'", m.group(2)))
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

    def parse_args(self, args=None, namespace=None):
        ns, extras = self.parse_known_args(args, namespace)
        if extras:  # an unknown option: the closest of the command's own
            command = getattr(self, "commands", {}).get(getattr(ns, "command", None), self)
            options = [s for a in command._actions for s in a.option_strings]
            flags = [e.split("=", 1)[0] for e in extras if e.startswith("--")]
            hint = did_you_mean(flags[0], options) if flags else ""
            (command if command is not self else self).error(f"unrecognized arguments: {' '.join(extras)}{hint}")
        return ns


class _Version(argparse.Action):
    """--version, with the version read only when asked for."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"hexcpg {hexcpg_version()}")  # on stdout, as argparse's own version action
        parser.exit()


def build_parser(command: str | None = None, *, everything: bool = True) -> argparse.ArgumentParser:
    """The parser.  With ``everything`` every command is complete (as the
    docs and tests need); otherwise only ``command``'s module is loaded and
    the other commands are listed by name and help alone."""
    p = Parser(
        prog="hexcpg", allow_abbrev=False,
        description="Hexapod robots driven by a Central Pattern Generator (CPG). "
                    "Units are SI: seconds, metres, radians unless a flag says degrees or Hz.")
    p.add_argument("--version", action=_Version, help="print hexcpg's version and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    wanted = {m for m, _help in COMMANDS.values()} if everything else {COMMANDS[command][0]} if command else set()
    registered: set[str] = set()
    for name, (module, _help) in COMMANDS.items():
        if module in wanted and module not in registered:  # it registers all of its commands, in table order
            importlib.import_module(f"{__name__}.{module}").register(sub)
            registered.add(module)
        elif module not in wanted:
            sub.add_parser(name, help=HELP[name], add_help=False)
    p.commands = dict(sub.choices)
    for command in sub.choices.values():
        g = command.add_argument_group("output")
        g.add_argument("-q", "--quiet", action="store_true",
                       help="errors only: no warnings, no progress bars (results are still printed)")
        g.add_argument("-v", "--verbose", action="count", default=0,
                       help="more detail on stderr through Python logging (-v info, -vv debug)")
        g.add_argument("--format", choices=("png", "pdf", "svg"), default="png",
                       help="figures as PNG (200 dpi), or also as vector PDF or SVG beside each PNG (default png)")
    return p


class _Lowercase(logging.Formatter):
    def format(self, record: logging.LogRecord) -> str:
        return f"hexcpg: {record.levelname.lower()}: {record.getMessage()}"


def configure_logging(quiet: bool, verbose: int) -> None:
    """hexcpg's log records (its own warnings and MuJoCo's) to stderr, one line each."""
    log = logging.getLogger("hexcpg")
    for h in list(log.handlers):
        if getattr(h, "_hexcpg_cli", False):
            log.removeHandler(h)
    h = logging.StreamHandler(sys.stderr)
    h._hexcpg_cli = True  # type: ignore[attr-defined]
    h.setFormatter(_Lowercase())
    log.addHandler(h)
    log.propagate = False
    log.setLevel(logging.ERROR if quiet else logging.DEBUG if verbose > 1 else
                 logging.INFO if verbose == 1 else logging.WARNING)
    set_quiet(quiet)


def use_file_backend() -> None:
    """The command line only writes files: matplotlib's non-interactive Agg,
    whatever the display.  Set when pyplot is first loaded (through the
    figures' lazy_import), so that commands that draw nothing never load
    matplotlib, and nothing leaks into the environment of other processes
    (a notebook kernel started later keeps its inline backend)."""
    if "matplotlib" in sys.modules:
        sys.modules["matplotlib"].use("Agg")
    else:
        when_loaded("matplotlib.pyplot", lambda pyplot: sys.modules["matplotlib"].use("Agg"))


def main(argv: list[str] | None = None) -> int:
    """Run one command; its exit code."""
    use_file_backend()
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(requested_command(argv), everything=False)
    a = parser.parse_args(argv)
    if not getattr(a, "func", None):
        parser.print_help()
        return 0
    configure_logging(a.quiet, a.verbose)
    set_figure_format(a.format)
    try:
        return int(a.func(a) or 0)
    except HexcpgError as e:
        print(f"hexcpg: error: {' '.join(str(e).split())}", file=sys.stderr)  # one line, whatever it quotes
        return 2
    except MemoryError as e:
        print(f"hexcpg: error: out of memory ({e})", file=sys.stderr)
        return 2
    except OSError as e:  # a file fault not met where it happened: still one line naming the path
        print(f"hexcpg: error: {describe_os_error(e)}", file=sys.stderr)
        return 2
    except sqlite3.Error as e:
        print(f"hexcpg: error: the results store: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("hexcpg: interrupted", file=sys.stderr)
        return 130
