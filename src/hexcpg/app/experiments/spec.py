"""Experiment files: a base walk, grids of values over it, extra points, seeds.

    [experiment]
    name = "gait-speeds"
    seeds = [1, 2, 3]            # or repeats = 3 (seeds 1..3); default one run, seed 0
    [base]                       # anything `hexcpg walk` accepts
    duration = 20.0
    [grid]                       # cartesian product over the base
    gait = ["wave", "ripple", "tripod"]
    freq = { start = 0.5, stop = 3.0, num = 11 }   # or { start, stop, step }
    [[points]]                   # extra single points (over the base)
    gait = "tripod"
    phase = 150.0

Several grids (``[[grid]]``) are run one after the other (a union of
products), e.g. one scan per parameter.  Every point is validated before
anything runs.
"""
from __future__ import annotations

from importlib import resources

import hashlib
import json
import math
from array import array
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ...core.errors import HexcpgError, did_you_mean
from ...core.files import read_toml, safe_name
from ...sim.config import OPTIONS, resolve

#: Options a sweep point may not set (a sweep never writes video): those
#: declared sweep=False.
_FORBIDDEN = {name for name, o in OPTIONS.items() if not o.sweep and o.table == "video"}


class LazyPoints(Sequence):
    """An experiment's points, each built when it is asked for from the
    grids' value lists (so 100000 points hold a few MB, not every dict)."""

    def __init__(self, make: Callable[[int], dict], index: array):
        self._make, self._index = make, index

    def __len__(self) -> int:
        return len(self._index)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self._make(j) for j in self._index[i]]
        return self._make(self._index[i])


@dataclass(frozen=True)
class Experiment:
    name: str
    description: str
    points: Sequence[dict]          # full option dicts, in run order (built lazily)
    varied: tuple[str, ...]         # parameter names that differ between points
    source_hash: str
    source_text: str | None = None  # the experiment file as read (kept in the sweep folder)
    ids: tuple[str, ...] = ()       # each point's id, in run order

    @property
    def point_ids(self) -> list[str]:
        return list(self.ids) if self.ids else [point_id(p) for p in self.points]


#: Most points one experiment may have (checked before any point is built).
MAX_POINTS = 100_000


def _normalised(table: dict, where: str) -> dict:
    """Keys with dashes as underscores; the same key twice is refused."""
    out: dict = {}
    for k, v in table.items():
        name = k.replace("-", "_")
        if name in out:
            raise HexcpgError(f"{where}: {name!r} is given twice")
        out[name] = v
    return out


def point_id(options: dict) -> str:
    """A stable id of a point: the hash of its canonical options."""
    blob = json.dumps(options, sort_keys=True, separators=(",", ":"), default=float)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _range_size(where: str, v: dict) -> int:
    """How many values a range table {start, stop, num | step} holds, without
    making them; an empty or oversized range is refused by name."""
    try:
        start, stop = float(v["start"]), float(v["stop"])
    except (KeyError, TypeError, ValueError):
        raise HexcpgError(f"{where}: a range needs numeric start and stop") from None
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise HexcpgError(f"{where}: start and stop must be finite")
    if "num" in v and "step" in v:
        raise HexcpgError(f"{where}: give num or step, not both")
    if "num" in v:
        num = v["num"]
        if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= MAX_POINTS:
            raise HexcpgError(f"{where}.num must be a whole number in [1, {MAX_POINTS}], got {num!r}")
        return num
    if "step" not in v:
        raise HexcpgError(f"{where}: a range needs num or step")
    try:
        step = float(v["step"])
    except (TypeError, ValueError):
        raise HexcpgError(f"{where}.step must be a number, got {v['step']!r}") from None
    if not (step > 0 and math.isfinite(step)):
        raise HexcpgError(f"{where}.step must be > 0, got {step:g}")
    if stop < start:
        raise HexcpgError(f"{where}: the range from {start:g} to {stop:g} by {step:g} is empty (stop < start)")
    n = (stop - start) / step + 1
    if n > MAX_POINTS:
        raise HexcpgError(f"{where}: {n:.3g} values; at most {MAX_POINTS}")
    return int(math.floor(n + 1e-9))


def _size(name: str, v) -> int:
    """How many values grid entry ``name`` holds (checked before any is made)."""
    if isinstance(v, dict):
        unknown = set(v) - {"start", "stop", "num", "step"}
        if unknown:
            raise HexcpgError(f"grid.{name}: unknown range field {sorted(unknown)[0]!r} (use start, stop, num or step)")
        return _range_size(f"grid.{name}", v)
    if not isinstance(v, list):
        raise HexcpgError(f"grid.{name} must be a list of values or a range table {{start, stop, num}}")
    if not v:
        raise HexcpgError(f"grid.{name} is empty: give at least one value")
    return len(v)


def _values(name: str, v) -> list:
    """The values of grid entry ``name`` (a list, or a range table made into one)."""
    where = f"grid.{name}"
    n = _size(name, v)  # every check of the entry's form and size
    if isinstance(v, dict):
        start, stop = float(v["start"]), float(v["stop"])
        if "num" in v:
            vals = np.linspace(start, stop, n)
        else:
            vals = start + float(v["step"]) * np.arange(n)
            vals = vals[vals <= stop + 1e-9]
        vals = [round(float(x), 10) for x in vals]
        if OPTIONS[name].type is int:
            vals = [int(round(x)) for x in vals]
        return vals
    vals = [OPTIONS[name].coerce(x, where) for x in v]  # 2 and 2.0 are one value
    seen: set = set()
    for x in vals:
        if isinstance(x, (list, dict)):
            continue
        if x in seen:
            raise HexcpgError(f"{where} lists {x!r} twice")
        seen.add(x)
    return vals


def _check_name(name: str, where: str) -> None:
    if name in _FORBIDDEN:
        raise HexcpgError(f"{where}.{name}: sweeps do not render video")
    if name not in OPTIONS:
        raise HexcpgError(f"{where}: unknown parameter {name!r} (it must be an option of hexcpg walk)"
                          + did_you_mean(name, OPTIONS))


def experiment_from_dict(data: dict, source: str = "experiment") -> Experiment:
    unknown = set(data) - {"experiment", "base", "grid", "points"}
    if unknown:
        raise HexcpgError(f"{source}: unknown table {sorted(unknown)[0]!r} (use experiment, base, grid, points)")
    meta = data.get("experiment", {})
    bad = set(meta) - {"name", "description", "seeds", "repeats"}
    if bad:
        raise HexcpgError(f"experiment: unknown field {sorted(bad)[0]!r}")
    base = _normalised(data.get("base", {}), "base")
    for k in base:
        _check_name(k, "base")
    grids = data.get("grid", [])
    grids = [grids] if isinstance(grids, dict) else grids
    if not isinstance(grids, list) or not all(isinstance(g, dict) for g in grids):
        raise HexcpgError(f"{source}: grid must be a table or an array of tables")
    extra = data.get("points", [])
    if not isinstance(extra, list) or not all(isinstance(p, dict) for p in extra):
        raise HexcpgError(f"{source}: points must be an array of tables ([[points]])")
    if "seeds" in meta and "repeats" in meta:
        raise HexcpgError("experiment: give seeds or repeats, not both")
    if "repeats" in meta:
        r = meta["repeats"]
        if isinstance(r, bool) or not isinstance(r, int) or not 1 <= r <= MAX_POINTS:
            raise HexcpgError(f"experiment.repeats must be a whole number in [1, {MAX_POINTS}], got {r!r}")
        seeds = list(range(1, r + 1))
    else:
        seeds = meta.get("seeds", [None])
        if not isinstance(seeds, list) or not seeds:
            raise HexcpgError("experiment.seeds must be a non-empty list of whole numbers")
        if seeds != [None]:
            seeds = [OPTIONS["seed"].coerce(x, "experiment.seeds") for x in seeds]
            if len(set(seeds)) != len(seeds):
                raise HexcpgError("experiment.seeds lists a seed twice")
    if not grids and not extra and not base:
        raise HexcpgError(f"{source}: the experiment is empty: give [base], [grid] or [[points]]")
    grids = [_normalised(g, "grid" if len(grids) == 1 else f"grid[{gi}]") for gi, g in enumerate(grids)]
    # sized before anything is expanded: ranges by arithmetic, grids by product, all of it times the seeds
    sizes = []
    for gi, g in enumerate(grids):
        where = "grid" if len(grids) == 1 else f"grid[{gi}]"
        if not g:
            raise HexcpgError(f"{where} is empty: give at least one parameter with its values")
        for n in g:
            _check_name(n, where)
        if "seed" in g and seeds != [None]:
            raise HexcpgError("grid.seed: give seeds in [experiment], not in the grid")
        sizes.append(math.prod(_size(n, v) for n, v in g.items()))
    total = (sum(sizes) + len(extra)) * len(seeds)
    if total > MAX_POINTS:
        raise HexcpgError(f"the experiment has {total:.4g} points ({' + '.join(map(str, sizes)) or 0} grid "
                          f"points + {len(extra)} [[points]], times {len(seeds)} seeds); at most {MAX_POINTS}")
    sources = [(list(g), [_values(n, v) for n, v in g.items()]) for g in grids]
    for i, p in enumerate(extra):
        for k in p:
            _check_name(k.replace("-", "_"), f"points[{i}]")
        q = _normalised(p, f"points[{i}]")
        sources.append((list(q), [[v] for v in q.values()]))
    if not sources:
        sources = [([], [])]  # the base alone
    make = _point_maker(base, sources, seeds)
    index, ids, seen, validated = array("q"), [], set(), set()
    values_of: dict[str, set] = {}   # up to two distinct values of each key: enough to know it varies
    present: dict[str, int] = {}     # how many points set each key (one only some set varies)
    for raw in range(sum(math.prod(len(v) for v in vals) for _n, vals in sources) * len(seeds)):
        opts = make(raw)
        pid = point_id(opts)
        if pid in seen:
            continue
        seen.add(pid)
        key = json.dumps({k: v for k, v in opts.items() if k != "seed"}, sort_keys=True, default=str)
        if key not in validated:  # a seed never changes whether a point is valid
            try:
                resolve(**opts)
            except HexcpgError as e:
                shown = {k: v for k, v in opts.items() if k != "video"}
                raise HexcpgError(f"point {len(ids) + 1} {json.dumps(shown, default=str)}: {e}") from None
            validated.add(key)
        index.append(raw)
        ids.append(pid)
        for k, v in opts.items():
            present[k] = present.get(k, 0) + 1
            vs = values_of.setdefault(k, set())
            if len(vs) < 2:
                vs.add(json.dumps(v, default=str))
    varied = [k for k, vs in values_of.items() if k != "video" and (len(vs) > 1 or present[k] < len(ids))]
    src = hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]
    return Experiment(safe_name(meta.get("name", source)), str(meta.get("description", "")),
                      LazyPoints(make, index), tuple(varied), src, ids=tuple(ids))


def _point_maker(base: dict, sources: list[tuple[list[str], list[list]]], seeds: list) -> Callable[[int], dict]:
    """raw index -> the point's options: grids (then [[points]]) in order, each
    its cartesian product (last name fastest), each combination once per seed."""
    blocks, start = [], 0
    for names, vals in sources:
        n = math.prod(len(v) for v in vals) * len(seeds)
        blocks.append((start, start + n, names, vals))
        start += n

    def make(raw: int) -> dict:
        for lo, hi, names, vals in blocks:
            if raw < hi:
                combo, s = divmod(raw - lo, len(seeds))
                chosen = []
                for v in reversed(vals):
                    combo, j = divmod(combo, len(v))
                    chosen.append(v[j])
                opts = {**base, **dict(zip(names, reversed(chosen))), "video": False}
                if seeds[s] is not None:
                    opts["seed"] = seeds[s]
                return opts
        raise IndexError(raw)

    return make


def shipped_experiments() -> dict[str, Path]:
    """The experiments that come with hexcpg (the seed's investigations), by name."""
    folder = resources.files(__package__).joinpath("shipped")
    return {Path(str(f)).stem: Path(str(f)) for f in folder.iterdir() if str(f).endswith(".toml")}


def load_experiment(path: str | Path) -> Experiment:
    """An experiment file, or a shipped experiment by name (``gait-speeds``)."""
    p = Path(path)
    if not p.exists() and p.suffix == "" and len(p.parts) == 1:
        shipped = shipped_experiments()
        if str(p) not in shipped:
            raise HexcpgError(f"{str(p)!r} is neither an experiment file nor a shipped experiment "
                              f"(shipped: {', '.join(sorted(shipped))}){did_you_mean(p, shipped)}")
        p = shipped[str(p)]
    data = read_toml(p, "experiment")
    exp = experiment_from_dict(data, p.stem)
    return replace(exp, source_text=p.read_text(encoding="utf-8"))


