"""A walk's resolved configuration as a TOML file that ``hexcpg walk
--config`` reads back (config.toml in every run folder)."""
from __future__ import annotations

import math

from ..core.options import TABLES
from ..sim.config import WalkConfig


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write {v} to TOML")
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def config_toml(cfg: WalkConfig, header: dict[str, str] | None = None) -> str:
    """Every option of the walk, table by table; ``header`` lines (e.g. the
    software versions) go first as comments."""
    lines = [f"# {k}: {v}" for k, v in (header or {}).items()]
    tables = cfg.tables()
    for name in TABLES:
        lines += ["", f"[{name}]"] + [f"{k} = {_value(v)}" for k, v in tables[name].items() if v is not None]
    for frame in tables.get("schedule", []):
        lines += ["", "[[schedule]]"] + [f"{k} = {_value(v)}" for k, v in frame.items() if v is not None]
    return "\n".join(lines).lstrip("\n") + "\n"
