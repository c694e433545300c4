"""The arenas a robot walks on, one class a module, named in one registry.

Adding a terrain: a new module with an `Arena` subclass (its options
are its dataclass fields) and one line in ARENAS below.
"""
from __future__ import annotations

from dataclasses import replace

from ...core.errors import HexcpgError, did_you_mean
from ...core.options import Option, options_of
from .base import Arena
from .field import Blocks, Gaps, Mixed, Rough
from .flat import Flat
from .ramp import Ramp
from .steps import Steps

ARENAS: dict[str, type[Arena]] = {cls.name: cls for cls in (Flat, Ramp, Steps, Gaps, Blocks, Mixed, Rough)}

#: Every [terrain] option: the arena's name, then each arena's own fields
#: (shared ones once).  OWNERS: the arenas that declare each option (empty
#: for the options every arena has); DEFAULTS: each owner's own default.  An
#: option two arenas declare with different defaults (mixed's lower blocks
#: and narrower gaps) shows every default in --help, and each arena applies
#: its own.
TERRAIN = Option("terrain", "terrain", str, "flat", help="the arena: " + ", ".join(
    f"{n} ({c.description})" for n, c in ARENAS.items()), choices=tuple(ARENAS))
TERRAIN_OPTIONS: dict[str, Option] = {"terrain": TERRAIN}
OWNERS: dict[str, tuple[str, ...]] = {"terrain": ()}
DEFAULTS: dict[str, dict[str, object]] = {}
_SHARED = {f.name for f in options_of(Arena, "terrain")}
for _name, _cls in ARENAS.items():
    for _o in options_of(_cls, "terrain"):
        first = TERRAIN_OPTIONS.setdefault(_o.name, _o)
        if (first.low, first.high, first.low_open, first.high_open, first.type) != \
                (_o.low, _o.high, _o.low_open, _o.high_open, _o.type):
            raise ValueError(f"terrain option {_o.name}: {_name} declares another range or type than "
                             f"{OWNERS[_o.name][0]} (one name, one range)")
        if _o.name not in _SHARED:
            OWNERS[_o.name] = (*OWNERS.get(_o.name, ()), _name)
        else:
            OWNERS.setdefault(_o.name, ())
        DEFAULTS.setdefault(_o.name, {})[_name] = _o.default
for _n, _by in DEFAULTS.items():
    if len(set(_by.values())) > 1:
        TERRAIN_OPTIONS[_n] = replace(TERRAIN_OPTIONS[_n], default_text=", ".join(
            f"{v:g} ({a})" if isinstance(v, float) else f"{v} ({a})" for a, v in _by.items()))
#: The first arena that declares each option (kept for callers of the earlier name).
OWNER: dict[str, str | None] = {k: (v[0] if v else None) for k, v in OWNERS.items()}


def make_arena(terrain: str = "flat", **options) -> Arena:
    """The arena named ``terrain`` with its options; an option of another
    arena is refused."""
    cls = ARENAS.get(terrain)
    if cls is None:
        raise HexcpgError(f"terrain must be one of {', '.join(ARENAS)}, got {terrain!r}{did_you_mean(terrain, ARENAS)}")
    mine = {o.name for o in options_of(cls, "terrain")}
    for k in options:
        if k not in mine:
            owners = OWNERS.get(k)
            raise HexcpgError(f"{k} is an option of terrain {' or '.join(map(repr, owners))}, not of {terrain!r}"
                              if owners else f"unknown terrain option {k!r}{did_you_mean(k, mine)}")
    return cls(**options).validated()


__all__ = ["ARENAS", "Arena", "DEFAULTS", "OWNER", "OWNERS", "TERRAIN_OPTIONS", "make_arena"]
