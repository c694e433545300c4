"""How an option is declared: once, with its unit, default, range and help.

A layer declares its options as the fields of a frozen dataclass, each
field made by `option`, or (for an option with no dataclass of its
own) as an `Option`.  Everything else is derived from these
declarations by the layers above: command-line flags, the TOML loader,
sweep and schedule validation, help text and the saved configuration.
"""
from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, field, fields
from functools import cache
from typing import Any, get_type_hints

from .errors import HexcpgError, did_you_mean

#: The tables of a configuration file, in the order they are written.
TABLES = ("circuit", "mapping", "controller", "robot", "terrain", "physics", "run", "video")
#: What changing an option changes (the table-driven test checks each).
AFFECTS = ("circuit", "controller", "model", "run", "output")


@dataclass(frozen=True)
class Option:
    """One declared option.

    type: float, int, bool, str, or ``list`` (time-value pairs) / ``dict``
    (schedule keyframes), which only files and special flags give.
    default: the value when not given; None when it is derived (then
    ``default_text`` says from what).  low/high: the allowed range (open
    ends with low_open/high_open).  sweep: may be a sweep axis; schedule:
    may change while walking; affects: what it changes (see AFFECTS).
    """

    name: str
    table: str
    type: type
    default: Any = None
    unit: str = ""
    help: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple | None = None
    sweep: bool = True
    schedule: bool = False
    affects: str = "model"
    default_text: str | None = None

    def __post_init__(self):
        if self.table not in TABLES:
            raise ValueError(f"option {self.name}: unknown table {self.table!r}")
        if self.affects not in AFFECTS:
            raise ValueError(f"option {self.name}: affects must be one of {AFFECTS}")

    @property
    def flag(self) -> str:
        return "--" + self.name.replace("_", "-")

    def range_text(self) -> str:
        if self.choices:
            return "one of " + ", ".join(map(str, self.choices))
        if self.low is None and self.high is None:
            return ""
        lo = "" if self.low is None else f"{self.low:g} {'<' if self.low_open else '<='} "
        hi = "" if self.high is None else f" {'<' if self.high_open else '<='} {self.high:g}"
        return f"{lo}{self.name}{hi}"

    def default_display(self) -> str:
        if self.default_text:
            return self.default_text
        if self.default is None:
            return "none"
        if isinstance(self.default, bool):
            return "true" if self.default else "false"
        return f"{self.default:g}" if isinstance(self.default, float) else str(self.default)

    def help_line(self) -> str:
        unit = f" [{self.unit}]" if self.unit else ""
        rng = self.range_text()
        rng = f"; {rng}" if rng and not self.choices else ""
        return f"{self.help}{unit}{rng} (default {self.default_display()})"

    def coerce(self, value: Any, where: str | None = None) -> Any:
        """The value checked against its type and range, or a one-line error
        naming the option (``where`` replaces the name, e.g. 'grid.freq')."""
        name = where or self.name
        if value is None:
            return None
        if self.type in (list, dict):
            return value  # structured values are checked by their owners
        if self.type is bool:
            if isinstance(value, bool):
                return value
            raise HexcpgError(f"{name} must be true or false, got {value!r}")
        if self.type is str:
            if not isinstance(value, str):
                raise HexcpgError(f"{name} must be a string, got {value!r}")
            if self.choices and value not in self.choices:
                raise HexcpgError(f"{name} must be one of {', '.join(self.choices)}, got {value!r}"
                                  + did_you_mean(value, self.choices))
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            if type(value).__module__ == "numpy" and hasattr(value, "item"):
                return self.coerce(value.item(), where)
            kind = "a whole number" if self.type is int else "a number"
            raise HexcpgError(f"{name} must be {kind}, got {value!r}")
        if self.type is int:
            if isinstance(value, float) and (not math.isfinite(value) or int(value) != value):
                raise HexcpgError(f"{name} must be a whole number, got {value!r}")
            value = int(value)
        else:
            value = float(value)
            if not math.isfinite(value):
                raise HexcpgError(f"{name} must be finite, got {value}")
        self.check_range(value, name)
        return value

    def check_range(self, value: float, name: str | None = None) -> None:
        name = name or self.name
        lo_bad = self.low is not None and (value < self.low or (self.low_open and value == self.low))
        hi_bad = self.high is not None and (value > self.high or (self.high_open and value == self.high))
        if lo_bad or hi_bad:
            unit = f" {self.unit}" if self.unit and self.unit not in ("-",) else ""
            rng = self.range_text()
            raise HexcpgError(f"{name} must satisfy {rng}{unit}, got {value:g}")


_META = "hexcpg.option"


def option(default: Any = None, *, unit: str = "", help: str = "", low: float | None = None,
           high: float | None = None, low_open: bool = False, high_open: bool = False,
           choices: tuple | None = None, sweep: bool = True, schedule: bool = False,
           affects: str = "model", default_text: str | None = None, flag: bool = True):
    """A dataclass field that declares an option (``flag=False``: a field
    that is configuration but no option, e.g. derived)."""
    meta = {_META: dict(unit=unit, help=help, low=low, high=high, low_open=low_open, high_open=high_open,
                        choices=choices, sweep=sweep, schedule=schedule, affects=affects,
                        default_text=default_text)} if flag else {}
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda: type(default)(default), metadata=meta)
    return field(default=default, metadata=meta)


@cache
def _declared(cls, table: str) -> tuple[Option, ...]:
    hints = get_type_hints(cls)
    out = []
    for f in fields(cls):
        if _META not in f.metadata:
            continue
        t = hints[f.name]
        base = t if isinstance(t, type) else next((a for a in getattr(t, "__args__", ()) if a is not type(None)),
                                                  float)
        if getattr(base, "__origin__", None) in (list, tuple):
            base = list
        default = f.default if f.default is not MISSING else (f.default_factory() if f.default_factory
                                                               is not MISSING else None)
        out.append(Option(f.name, table, base, default, **f.metadata[_META]))
    return tuple(out)


def options_of(cls, table: str) -> list[Option]:
    """The options declared by the fields of dataclass ``cls`` (an option is
    named as its field)."""
    return list(_declared(cls, table))


#: (option, type, value) already found valid: a check is pure, and a sweep
#: validates the same defaults once per point (100000 points took 41 s).
_VALID: set = set()


def validate_fields(obj, table: str) -> None:
    """Check every declared field of ``obj`` against its declaration."""
    for o in _declared(type(obj), table):
        v = getattr(obj, o.name)
        if v is not None and o.type in (float, int, bool, str):
            key = (id(o), type(v), v)
            if key not in _VALID:
                o.coerce(v)
                if len(_VALID) < 100_000:
                    _VALID.add(key)
