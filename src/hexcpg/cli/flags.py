"""Command-line flags made from option declarations (hexcpg.core.options)."""
from __future__ import annotations

import argparse
from pathlib import Path

from ..core.options import Option
from ..sim.config import OPTIONS, load_config_file

TITLES = {"circuit": "circuit", "mapping": "mapping (neuron outputs -> joint targets)",
          "controller": "controller (cpg, hybrid reflexes, rules)", "robot": "robot",
          "terrain": "terrain", "physics": "physics", "run": "run", "video": "video"}


def add_flag(group, o: Option) -> None:
    help_text = o.help_line().replace("%", "%%")
    if o.type in (list, dict):
        group.add_argument(o.flag, dest=o.name, type=str, default=None, metavar="SPEC", help=help_text)
    elif o.type is bool:
        if o.default:
            group.add_argument("--no-" + o.flag[2:], dest=o.name, action="store_const", const=False, default=None,
                               help=f"do not: {help_text}")
        else:
            group.add_argument(o.flag, dest=o.name, action="store_const", const=True, default=None, help=help_text)
    else:
        group.add_argument(o.flag, dest=o.name, type=o.type, choices=o.choices, default=None,
                           metavar=None if o.choices else o.name.upper(), help=help_text)


def add_option_flags(p: argparse.ArgumentParser, tables: tuple[str, ...], names: set[str] | None = None,
                     config: bool = True) -> None:
    """A flag for every declared option of these tables (or only ``names``)."""
    groups = {t: p.add_argument_group(TITLES[t]) for t in tables}
    for o in OPTIONS.values():
        if o.table in groups and (names is None or o.name in names):
            add_flag(groups[o.table], o)
    if config:
        p.add_argument("--config", type=Path, help="TOML file with any of these options, at the top level or "
                       "in [circuit], [mapping], ... tables (command-line flags win)")


def gather_options(a: argparse.Namespace) -> dict:
    """The options a command was given: its --config file, then its flags."""
    opts = load_config_file(a.config) if getattr(a, "config", None) else {}
    for name in OPTIONS:
        v = getattr(a, name, None)
        if v is not None:
            opts[name] = v
    return opts


def out_folder(text: str) -> Path:
    """An --out value: a folder name, never empty (Path('') would be the working folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must name a folder, got ''")
    return Path(text)
