"""`hexcpg sweep`, `hexcpg results`, `hexcpg plot`."""
from __future__ import annotations

import csv
import io
import logging
import os
from pathlib import Path


from ..analysis.metrics import BUILT_IN, BY_NAME
from ..app.experiments.runner import run_sweep
from ..app.experiments.spec import load_experiment
from ..app.experiments.store import metric_names, open_existing
from ..app.figures.sweep import heatmap_figure, line_figure, over_time_figure
from ..core.errors import HexcpgError, did_you_mean
from ..core.files import save_figure, write_text
from .commands import HELP
from .flags import out_folder
from ..core.lazy import lazy_import

plt = lazy_import("matplotlib.pyplot")

log = logging.getLogger("hexcpg")


def _cmd_sweep(a) -> int:
    exp = load_experiment(a.experiment)
    if a.workers is not None and a.workers < 1:
        raise HexcpgError(f"workers must be >= 1, got {a.workers}")
    if a.workers is not None and a.workers > (os.cpu_count() or 1):
        log.warning("%d workers on %d cores: they will slow each other down", a.workers, os.cpu_count())
    out = a.out or Path("runs") / exp.name
    print(f"{exp.name}: {len(exp.points)} points, varying {', '.join(exp.varied) or 'nothing'} -> {out}")
    r = run_sweep(exp, out, workers=a.workers, scheduler=a.scheduler, dask=a.dask,
                  keep_trajectories=a.keep_trajectories)
    print(f"ran {r['ran']} points ({r['already_done']} were already done) in {r['wall_s']:.1f} s; "
          f"{r['recorded']}/{r['points']} recorded in {out}/results.sqlite")
    return 0


def _table(store):
    names, rows = store.rows()
    cols = names + ["status"] + metric_names() + ["error"]
    return cols, rows


def _cmd_results(a) -> int:
    with open_existing(a.run) as store:
        return _results(a, store)


def _results(a, store) -> int:
    cols, rows = _table(store)
    if a.limit < 0:
        raise HexcpgError(f"--limit must be >= 0, got {a.limit}")
    if a.csv:
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
        write_text(a.csv, buf.getvalue())
        print(f"wrote {len(rows)} rows to {a.csv}")
    if a.parquet:
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise HexcpgError("--parquet needs pyarrow: pip install 'hexcpg[parquet]'") from None
        table = pa.Table.from_pylist([{c: r.get(c) for c in cols} for r in rows])
        pq.write_table(table, a.parquet)
        print(f"wrote {len(rows)} rows to {a.parquet}")
    if not a.csv and not a.parquet:
        varied = set(cols[:cols.index("status")])
        show = [c for c in cols if c in varied or c in
                ("status", "speed", "slip", "duty", "cot", "gait_class", "fell", "heading_change")
                or (c in BY_NAME and c not in BUILT_IN)]  # and every metric registered from outside
        print("  ".join(f"{_header(c):>12}" for c in show))
        for r in rows[: a.limit]:
            print("  ".join(f"{_fmt(c, r.get(c)):>12}" for c in show))
        if len(rows) > a.limit:
            print(f"... {len(rows) - a.limit} more rows (--limit, --csv or --parquet for all)")
    if store.damaged:
        print(f"{len(store.damaged)} damaged rows left out (their ids are in the warnings above): "
              + ", ".join(pid for pid, _why in store.damaged))
    return 0


def _header(column: str) -> str:
    """A column's name with its unit from the metric registry (parameters as named)."""
    m = BY_NAME.get(column)
    return f"{column} [{m.unit}]" if m and m.unit and m.unit != "-" else column


def _fmt(column: str, v) -> str:
    """A metric in its registry format (without the unit, which the header has); others as they are."""
    m = BY_NAME.get(column)
    if v is None or (isinstance(v, float) and v != v):
        return "-"
    if m and m.fmt != "s" and isinstance(v, (int, float)):
        return f"{v:{m.fmt}}"
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def _same(value, text: str) -> bool:
    """A stored parameter equals a --where value: as numbers when both are (1.5 == 1.50)."""
    try:
        return float(value) == float(text)
    except (TypeError, ValueError):
        return str(value) == text


def _title(meta: dict, what: str, where: list[str] | None) -> str:
    """A figure's default title: the sweep, what is drawn, and what was held fixed."""
    fixed = f" ({', '.join(c.replace('=', ' = ') for c in where)})" if where else ""
    return f"{meta.get('name', '')}: {what}{fixed}"


def _cmd_plot(a) -> int:
    with open_existing(a.run) as store:
        return _plot(a, store)


def _plot(a, store) -> int:
    names, rows = store.rows()
    meta = store.meta()
    if a.over_time:
        series = [(p, m["class_over_time"]) for p, m in store.full_metrics() if m.get("class_over_time")]
        if not series:
            raise HexcpgError(f"no point of {a.run} has a schedule (class over time is recorded for those)")
        fig = over_time_figure(series[0][0], series[0][1], title=a.title)
        out = a.out or Path(a.run) / "over_time.png"
        save_figure(fig, out)
        plt.close(fig)
        print(f"wrote {out}")
        return 0
    if not a.x or not a.y:
        raise HexcpgError("plot needs --x and --y (or --over-time)")
    for cond in a.where or []:
        if "=" not in cond:
            raise HexcpgError(f"--where takes PARAM=VALUE, got {cond!r}")
        k, v = cond.split("=", 1)
        if k not in names:
            raise HexcpgError(f"--where: {k!r} is not a varied parameter ({', '.join(names)})")
        rows = [r for r in rows if _same(r.get(k), v)]
        if not rows:
            raise HexcpgError(f"--where {cond}: no points match")
    for col in (a.x, a.y, a.hue, a.z, a.min_over, a.also):
        if col and col not in names and col not in metric_names():
            raise HexcpgError(f"{col!r} is neither a varied parameter ({', '.join(names)}) nor a metric"
                              f"{did_you_mean(col, [*names, *metric_names()])} (metrics: "
                              f"{', '.join(metric_names())})")
    if a.y in names:
        if not a.z:
            raise HexcpgError(f"--y {a.y} is a parameter: give --z METRIC for a heat map")
        marks = []
        for m in a.mark or []:
            try:
                mx, my = (float(v) for v in m.split(","))
            except ValueError:
                raise HexcpgError(f"--mark takes X,Y numbers, got {m!r}") from None
            marks.append((mx, my, f"marked: {a.x} = {mx:g}, {a.y} = {my:g}"))
        what = f"{a.z} over {a.x} and {a.y}" + (f", the lowest over {a.min_over}" if a.min_over else "")
        fig = heatmap_figure(rows, a.x, a.y, a.z, title=a.title or _title(meta, what, a.where), marks=marks,
                             min_over=a.min_over)
    else:
        what = f"{a.y} against {a.x}" + (f" by {a.hue}" if a.hue else "") + (f" (dashed: {a.also})" if a.also else "")
        fig = line_figure(rows, a.x, a.y, a.hue, title=a.title or _title(meta, what, a.where), also=a.also,
                          logy=a.logy)
    out = a.out or Path(a.run) / f"{a.y if not a.z else a.z}_vs_{a.x}{'_by_' + a.hue if a.hue else ''}.png"
    save_figure(fig, out)
    plt.close(fig)
    print(f"wrote {out}")
    return 0


def register(sub) -> None:
    s = sub.add_parser("sweep", allow_abbrev=False, help=HELP["sweep"],
                       description="Run every point of EXPERIMENT.toml (a [base] walk, [grid] values, "
                                   "[[points]], seeds) and record parameters and gait metrics in "
                                   "OUT/results.sqlite. Rerunning resumes with only the missing points.")
    s.add_argument("experiment", type=Path, help="an experiment file (EXPERIMENT.toml)")
    s.add_argument("--out", type=out_folder, help="output folder (default runs/NAME)")
    s.add_argument("--workers", type=int, help="worker processes (default: all cores)")
    s.add_argument("--scheduler", help="run on a Dask cluster at tcp://HOST:PORT")
    s.add_argument("--dask", action="store_true", help="run on a local Dask cluster of --workers processes")
    s.add_argument("--keep-trajectories", action="store_true", help="also keep each point's trajectory.csv")
    s.set_defaults(func=_cmd_sweep)
    r = sub.add_parser("results", allow_abbrev=False, help=HELP["results"],
                       description="Print RUN/results.sqlite's points (their varied parameters, status and "
                                   "headline metrics, units in the header), or write every row and metric as "
                                   "CSV or Parquet. Each row is checked against its checksum; a damaged one is "
                                   "named and left out.")
    r.add_argument("run", type=Path, help="a sweep folder (holding results.sqlite)")
    r.add_argument("--csv", type=Path, help="write every row to this CSV file instead of printing")
    r.add_argument("--parquet", type=Path, help="write every row to this Parquet file (needs hexcpg[parquet])")
    r.add_argument("--limit", type=int, default=40, help="rows to print (default 40)")
    r.set_defaults(func=_cmd_results)
    p = sub.add_parser("plot", allow_abbrev=False, help=HELP["plot"],
                       description="Draw a sweep's results: a metric against a parameter (lines split by --hue, "
                                   "mean and spread over seeds), a heat map of a metric over two parameters "
                                   "(--z), or a scheduled point's speed and gait class over time (--over-time). "
                                   "Axis labels carry the metrics' units.")
    p.add_argument("run", type=Path, help="a sweep folder (holding results.sqlite)")
    p.add_argument("--x", help="parameter (or metric) on the x axis")
    p.add_argument("--y", help="metric (line plot) or second parameter (heat map with --z)")
    p.add_argument("--over-time", action="store_true", help="speed and gait class over time of a scheduled point")
    p.add_argument("--hue", help="parameter that splits the lines")
    p.add_argument("--z", help="metric of a heat map")
    p.add_argument("--where", action="append", help="keep only points with PARAM=VALUE (repeatable)")
    p.add_argument("--also", help="a second metric drawn dashed on a line plot (e.g. a prediction)")
    p.add_argument("--logy", action="store_true", help="logarithmic y axis")
    p.add_argument("--min-over", help="heat map of the minimum over this parameter's values (e.g. gait)")
    p.add_argument("--mark", action="append", help="mark X,Y on a heat map (repeatable)")
    p.add_argument("--title", help="figure title")
    p.add_argument("--out", type=Path, help="PNG to write (default in the run folder)")
    p.set_defaults(func=_cmd_plot)
