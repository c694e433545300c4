"""The arenas a robot walks on, one class a module, named in one registry.

Adding a terrain: a new module with an :class:`Arena` subclass (its options
are its dataclass fields) and one line in ARENAS below.
"""
from __future__ import annotations

from ...core.errors import HexcpgError
from ...core.options import Option, options_of
from .base import Arena
from .field import Blocks, Gaps, Mixed, Rough
from .flat import Flat
from .ramp import Ramp
from .steps import Steps

ARENAS: dict[str, type[Arena]] = {cls.name: cls for cls in (Flat, Ramp, Steps, Gaps, Blocks, Mixed, Rough)}

#: Every [terrain] option: the arena's name, then each arena's own fields
#: (shared ones once), with the arena that owns each.
TERRAIN = Option("terrain", "terrain", str, "flat", help="the arena: " + ", ".join(
    f"{n} ({c.description})" for n, c in ARENAS.items()), choices=tuple(ARENAS))
TERRAIN_OPTIONS: dict[str, Option] = {"terrain": TERRAIN}
OWNER: dict[str, str | None] = {"terrain": None}
for _name, _cls in ARENAS.items():
    for _o in options_of(_cls, "terrain"):
        if _o.name not in TERRAIN_OPTIONS:
            TERRAIN_OPTIONS[_o.name] = _o
            shared = any(_o.name == f.name for f in options_of(Arena, "terrain"))
            OWNER[_o.name] = None if shared else _name


def make_arena(terrain: str = "flat", **options) -> Arena:
    """The arena named ``terrain`` with its options; an option of another
    arena is refused."""
    cls = ARENAS.get(terrain)
    if cls is None:
        raise HexcpgError(f"terrain must be one of {', '.join(ARENAS)}, got {terrain!r}")
    mine = {o.name for o in options_of(cls, "terrain")}
    for k in options:
        if k not in mine:
            owner = OWNER.get(k)
            raise HexcpgError(f"{k} is an option of terrain {owner!r}, not of {terrain!r}" if owner
                              else f"unknown terrain option {k!r}")
    return cls(**options).validated()


__all__ = ["ARENAS", "Arena", "OWNER", "TERRAIN_OPTIONS", "make_arena"]
