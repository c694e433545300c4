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
import itertools
import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ...core.errors import HexcpgError
from ...core.files import read_toml, safe_name
from ...sim.config import OPTIONS, resolve

#: Options a sweep point may not set (a sweep never writes video): those
#: declared sweep=False.
_FORBIDDEN = {name for name, o in OPTIONS.items() if not o.sweep and o.table == "video"}


@dataclass(frozen=True)
class Experiment:
    name: str
    description: str
    points: tuple[dict, ...]        # full option dicts, in run order
    varied: tuple[str, ...]         # parameter names that differ between points
    source_hash: str
    source_text: str | None = None  # the experiment file as read (kept in the sweep folder)

    @property
    def point_ids(self) -> list[str]:
        return [point_id(p) for p in self.points]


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


def _values(name: str, v) -> list:
    where = f"grid.{name}"
    if isinstance(v, dict):
        unknown = set(v) - {"start", "stop", "num", "step"}
        if unknown:
            raise HexcpgError(f"{where}: unknown range field {sorted(unknown)[0]!r} (use start, stop, num or step)")
        try:
            start, stop = float(v["start"]), float(v["stop"])
        except (KeyError, TypeError, ValueError):
            raise HexcpgError(f"{where}: a range needs numeric start and stop") from None
        if "num" in v and "step" in v:
            raise HexcpgError(f"{where}: give num or step, not both")
        if "num" in v:
            num = v["num"]
            if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= MAX_POINTS:
                raise HexcpgError(f"{where}.num must be a whole number in [1, {MAX_POINTS}], got {num!r}")
            vals = np.linspace(start, stop, num)
        elif "step" in v:
            step = float(v["step"])
            if not step > 0:
                raise HexcpgError(f"{where}.step must be > 0, got {step:g}")
            if (stop - start) / step + 1 > MAX_POINTS:
                raise HexcpgError(f"{where}: {(stop - start) / step + 1:.3g} values; at most {MAX_POINTS}")
            vals = np.arange(start, stop + 0.5 * step, step)
            vals = vals[vals <= stop + 1e-9]
        else:
            raise HexcpgError(f"{where}: a range needs num or step")
        vals = [round(float(x), 10) for x in vals]
        if OPTIONS[name].type is int:
            vals = [int(round(x)) for x in vals]
        return vals
    if not isinstance(v, list):
        raise HexcpgError(f"{where} must be a list of values or a range table {{start, stop, num}}")
    if not v:
        raise HexcpgError(f"{where} is empty: give at least one value")
    vals = [OPTIONS[name].coerce(x, where) for x in v]  # 2 and 2.0 are one value
    seen: list = []
    for x in vals:
        if x in seen and not isinstance(x, (list, dict)):
            raise HexcpgError(f"{where} lists {x!r} twice")
        seen.append(x)
    return vals


def _check_name(name: str, where: str) -> None:
    if name in _FORBIDDEN:
        raise HexcpgError(f"{where}.{name}: sweeps do not render video")
    if name not in OPTIONS:
        raise HexcpgError(f"{where}: unknown parameter {name!r} (it must be an option of hexcpg walk)")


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
    combos: list[dict] = []
    for gi, g in enumerate(grids):
        g = _normalised(g, "grid")
        n_combos = math.prod(len(v) if isinstance(v, list) else 1 for v in g.values()) * len(seeds)
        if n_combos > MAX_POINTS:
            raise HexcpgError(f"grid: {n_combos:.3g} points; at most {MAX_POINTS}")
        names = list(g)
        for n in names:
            _check_name(n, "grid")
        if "seed" in names and seeds != [None]:
            raise HexcpgError("grid.seed: give seeds in [experiment], not in the grid")
        lists = [_values(n, v) for n, v in zip(names, g.values())]
        for vals in itertools.product(*lists):
            combos.append(dict(zip(names, vals)))
    for i, p in enumerate(extra):
        for k in p:
            _check_name(k.replace("-", "_"), f"points[{i}]")
        combos.append(_normalised(p, f"points[{i}]"))
    if not combos:
        combos = [{}]
    points, seen = [], set()
    for c in combos:
        for s in seeds:
            opts = {**base, **c, "video": False}
            if s is not None:
                opts["seed"] = s
            pid = point_id(opts)
            if pid in seen:
                continue
            seen.add(pid)
            points.append(opts)
    for i, p in enumerate(points):
        try:
            resolve(**p)
        except HexcpgError as e:
            shown = {k: v for k, v in p.items() if k != "video"}
            raise HexcpgError(f"point {i + 1} {json.dumps(shown, default=str)}: {e}") from None
    varied = tuple(k for k in dict.fromkeys(k for p in points for k in p)
                   if k != "video" and len({json.dumps(p.get(k), default=str) for p in points}) > 1)
    src = hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]
    return Experiment(safe_name(meta.get("name", source)), str(meta.get("description", "")), tuple(points), varied, src)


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
                              f"(shipped: {', '.join(sorted(shipped))})")
        p = shipped[str(p)]
    data = read_toml(p, "experiment")
    exp = experiment_from_dict(data, p.stem)
    return replace(exp, source_text=p.read_text(encoding="utf-8"))


