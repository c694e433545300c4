"""Figures from a sweep: lines with spread over seeds, heat maps of two parameters."""
from __future__ import annotations

import numpy as np

from ...analysis.gait import GAIT_TABLES
from ...analysis.metrics import BY_NAME as METRICS
from ...core.errors import HexcpgError
from ...sim.config import OPTIONS
from ...sim.presets import GAITS
from ...core.lazy import lazy_import

plt = lazy_import("matplotlib.pyplot")

#: Gait classes in the order of their phase lag (wave, ripple, tetrapod, tripod), then the rest.
CLASS_ORDER = [*GAIT_TABLES, "regular", "irregular", "standing", "unknown"]
#: What a point without a class means on a figure.
NO_CLASS = "no gait (analysis failed)"


def category_order(name: str, values) -> list:
    """Categories in a meaningful order: gaits as wave, ripple, tripod; gait
    classes by their phase tables; an option's declared choices; else sorted."""
    vals = list(dict.fromkeys(values))
    if name == "gait":
        ref = list(GAITS)
    elif name == "gait_class":
        ref = CLASS_ORDER
    elif name in OPTIONS and OPTIONS[name].choices:
        ref = list(OPTIONS[name].choices)
    else:
        ref = []
    return sorted(vals, key=lambda v: (ref.index(v) if v in ref else len(ref), str(v)))


def axis_label(name: str) -> str:
    """A parameter's or a metric's name with its unit, from their
    declarations ("[-]" for a dimensionless number)."""
    if name in METRICS:
        m = METRICS[name]
        return f"{name}: {m.label} [{m.unit}]" if m.unit else f"{name}: {m.label}"
    o = OPTIONS.get(name)
    return f"{name} [{o.unit}]" if o is not None and o.unit else name


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a proportion (95 % for z = 1.96)."""
    if n == 0:
        return (np.nan, np.nan)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def is_outcome(rows: list[dict], y: str) -> bool:
    """Whether metric y is a pass/fail outcome (every value 0 or 1)."""
    vals = {_num(r.get(y)) for r in rows} - {np.nan}
    vals = {v for v in vals if np.isfinite(v)}
    return bool(vals) and vals <= {0.0, 1.0} and (y not in METRICS or METRICS[y].column == "INTEGER")


def _proportion(vals: np.ndarray) -> tuple[float, float, float, int]:
    """(share, interval low, interval high, n) of the 1s among finite 0/1 values."""
    vals = vals[np.isfinite(vals)]
    if vals.size == 0:
        return (np.nan, np.nan, np.nan, 0)
    k = int(vals.sum())
    lo, hi = wilson_interval(k, vals.size)
    return (k / vals.size, lo, hi, vals.size)


def _outcome_label(y: str, interval: str) -> str:
    """The axis label of a pass/fail metric drawn as a share."""
    return f"share of walks: {METRICS[y].label if y in METRICS else y}\n({interval})"


def _hue_label(hue: str, h) -> str:
    return f"{hue} = {h}"


def _num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return np.nan


def line_figure(rows: list[dict], x: str, y: str, hue: str | None = None, title: str = "", also: str | None = None,
                logy: bool = False):
    """Mean of y against x (one line per hue value), shaded +- one standard
    deviation over the points that share x and hue (seeds).  A pass/fail
    outcome is drawn as the share of walks that passed, with 95 % Wilson
    intervals; against a metric (not a parameter) every walk is a point,
    since walks do not share its values."""
    rows = [r for r in rows if r.get(x) is not None]
    left_out = 0
    if hue and any(r.get(hue) is None for r in rows) and any(r.get(hue) is not None for r in rows):
        left_out = sum(r.get(hue) is None for r in rows)  # e.g. a scheduled walk, which has no single gait
        rows = [r for r in rows if r.get(hue) is not None]
    hues = category_order(hue, [r.get(hue) for r in rows]) if hue else [None]
    numeric_y = any(isinstance(r.get(y), (int, float)) and not isinstance(r.get(y), bool) for r in rows)
    if not numeric_y:
        return category_figure(rows, x, y, title)
    categorical_x = any(np.isnan(_num(r.get(x))) for r in rows)
    if categorical_x:
        return bar_figure(rows, x, y, hue, hues, title, logy)
    outcome = is_outcome(rows, y)
    fig, ax = plt.subplots(figsize=(8, 4.8))
    for k, h in enumerate(hues):
        sel = [r for r in rows if hue is None or r.get(hue) == h]
        label = None if hue is None else _hue_label(hue, h)
        if x in METRICS:  # a metric on the x axis: one point per walk, nothing to join
            ax.plot([_num(r.get(x)) for r in sel], [_num(r.get(y)) for r in sel], "o", ms=4, alpha=0.8,
                    label=label)
            continue
        xs = sorted({r.get(x) for r in sel}, key=lambda v: (_num(v), str(v)))
        xv, stats = [], []
        for xx in xs:
            vals = np.array([_num(r.get(y)) for r in sel if r.get(x) == xx])
            if outcome:
                share, lo, hi, n = _proportion(vals)
                if n:
                    xv.append(_num(xx))
                    stats.append((share, lo, hi))
                continue
            vals = vals[np.isfinite(vals)]
            if vals.size:
                xv.append(_num(xx))
                stats.append((vals.mean(), vals.mean() - vals.std(), vals.mean() + vals.std()))
        if not xv:
            continue
        xp = np.array(xv)
        mean, lo, hi = (np.array(c) for c in zip(*stats))
        if outcome:  # shares at each tested value: markers with their intervals, no slope between them
            dx = 0.012 * (xp.max() - xp.min() if xp.size > 1 else 1.0) * (k - (len(hues) - 1) / 2)
            n = sorted({int(np.isfinite([_num(r.get(y)) for r in sel if r.get(x) == xx]).sum()) for xx in xs} - {0})
            counts = f"{n[0]}" if len(n) == 1 else f"{n[0]}-{n[-1]}"
            ax.errorbar(xp + dx, mean, yerr=[mean - lo, hi - mean], fmt="o", ms=5, capsize=3,
                        label=f"{label or y} (n = {counts} walk{'' if counts == '1' else 's'} per point)")
            continue
        line, = ax.plot(xp, mean, "o-", ms=3, label=label if not also else f"{label or y}: {y}")
        ax.fill_between(xp, lo, hi, alpha=0.2, color=line.get_color())
        if also:
            av = [np.nanmean([_num(r.get(also)) for r in sel if _num(r.get(x)) == xx]) for xx in xv]
            ax.plot(xp, av, "--", color=line.get_color(), label=f"{label or also}: {also}")
    ylabel = axis_label(y)
    if outcome:
        ylabel = _outcome_label(y, "95 % Wilson interval")
        ax.set_ylim(-0.05, 1.05)
    ax.set(xlabel=axis_label(x), ylabel=ylabel,
           title=(title or f"{y} against {x}" + (f" by {hue}" if hue else ""))
           + (f"\n({left_out} point(s) without a {hue} left out)" if left_out else ""))
    if logy:
        ax.set_yscale("log")
    if hue or also:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def bar_figure(rows, x, y, hue, hues, title="", logy=False):
    """A metric against a categorical parameter (e.g. the gait): bars of the
    mean with +- one standard deviation, categories in a meaningful order,
    one bar per hue value side by side."""
    cats = category_order(x, [r.get(x) for r in rows])
    outcome = is_outcome(rows, y)
    fig, ax = plt.subplots(figsize=(8, 4.8))
    width = 0.8 / max(1, len(hues))
    for k, h in enumerate(hues):
        sel = [r for r in rows if hue is None or r.get(hue) == h]
        stats = []
        for c in cats:
            vals = np.array([_num(r.get(y)) for r in sel if r.get(x) == c])
            if outcome:  # a share with its Wilson interval: never below 0 or above 1
                share, lo, hi, _n = _proportion(vals)
                stats.append((share, share - lo, hi - share))
                continue
            vals = vals[np.isfinite(vals)]
            stats.append((vals.mean(), vals.std(), vals.std()) if vals.size else (np.nan, np.nan, np.nan))
        pos = np.arange(len(cats)) + (k - (len(hues) - 1) / 2) * width
        ax.bar(pos, [m for m, _, _ in stats], width * 0.9, yerr=[[lo for _, lo, _ in stats], [hi for _, _, hi in stats]],
               capsize=3, label=None if hue is None else _hue_label(hue, h))
    ax.set_xticks(np.arange(len(cats)), [str(c) for c in cats])
    ylabel = (_outcome_label(y, "bar: 95 % Wilson interval") if outcome
              else axis_label(y) + " (mean, bar: +- 1 sd)")
    if outcome:
        ax.set_ylim(0, 1.05)
    ax.set(xlabel=axis_label(x), ylabel=ylabel,
           title=title or f"{y} by {x}" + (f" and {hue}" if hue else ""))
    if logy:
        ax.set_yscale("log")
    if hue:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    return fig


def category_figure(rows, x, y, title=""):
    """A categorical metric (e.g. the gait class) against x: one marker row
    per category, in a meaningful order; a point without a class is named."""
    fig, ax = plt.subplots(figsize=(8, 3.5))
    label = lambda v: NO_CLASS if v is None else str(v)  # noqa: E731
    cats = [label(c) for c in category_order(y, [r.get(y) for r in rows])]
    numeric_x = not any(np.isnan(_num(r.get(x))) for r in rows)
    xcats = None if numeric_x else category_order(x, [r.get(x) for r in rows])
    for r in rows:
        xv = _num(r.get(x)) if numeric_x else xcats.index(r.get(x))
        ax.plot(xv, cats.index(label(r.get(y))), "s", color="k", ms=4)
    ax.set_yticks(range(len(cats)), cats)
    if xcats is not None:
        ax.set_xticks(range(len(xcats)), [str(c) for c in xcats])
    ax.set(xlabel=axis_label(x), ylabel=axis_label(y), title=title or f"{y} against {x}")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def heatmap_figure(rows: list[dict], x: str, y: str, z: str, title: str = "", marks=(), min_over: str | None = None):
    """Mean of metric z over a grid of parameters x and y; with ``min_over``,
    the minimum over that parameter's values of the per-value means (e.g.
    the slowest gait at each mapping: where every gait walks)."""
    rows = [r for r in rows if r.get(x) is not None and r.get(y) is not None]
    if min_over:
        groups = sorted({str(r.get(min_over)) for r in rows})
        merged = {}
        for g in groups:
            for r in rows:
                if str(r.get(min_over)) != g:
                    continue
                key = (_num(r.get(x)), _num(r.get(y)))
                merged.setdefault(key, {}).setdefault(g, []).append(_num(r.get(z)))
        rows = [{x: k[0], y: k[1], z: (min(np.nanmean(v) for v in d.values()) if len(d) == len(groups) else np.nan)}
                for k, d in merged.items()]
    xs = sorted({_num(r.get(x)) for r in rows})
    ys = sorted({_num(r.get(y)) for r in rows})
    if len(xs) < 2 or len(ys) < 2:
        raise HexcpgError(f"a heat map needs at least two values of {x} and of {y}")
    grid = np.full((len(ys), len(xs)), np.nan)
    for i, yy in enumerate(ys):
        for j, xx in enumerate(xs):
            v = [_num(r.get(z)) for r in rows if _num(r.get(x)) == xx and _num(r.get(y)) == yy]
            v = [a for a in v if np.isfinite(a)]
            if v:
                grid[i, j] = np.mean(v)
    fig, ax = plt.subplots(figsize=(7, 5.5))
    im = ax.pcolormesh(_edges(xs), _edges(ys), grid, shading="flat", cmap="viridis")
    fig.colorbar(im, ax=ax, label=axis_label(z) if not min_over else f"min of {axis_label(z)} over {min_over}")
    for mx, my, label in marks:
        ax.plot(mx, my, "r*", ms=14, label=label)
    if marks:
        ax.legend(loc="upper right", fontsize=8)
    ax.set(xlabel=axis_label(x), ylabel=axis_label(y), title=title or f"{z} over {x} and {y}")
    fig.tight_layout()
    return fig


def _edges(v):
    v = np.asarray(v, dtype=float)
    mid = (v[:-1] + v[1:]) / 2
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def over_time_figure(params: dict, series: list[dict], title: str | None = None):
    """Speed and gait class in sliding windows, with the schedule's keyframes shaded."""
    t = np.array([r["t"] for r in series])
    v = np.array([r["speed_m_s"] for r in series], dtype=float)
    cls = [r["class"] for r in series]
    names = CLASS_ORDER
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    a1.plot(t, v, "k-")
    a2.plot(t, [names.index(c) for c in cls], "s", color="tab:blue", ms=4)
    a2.set_yticks(range(len(names)), names)
    for i, f in enumerate(params.get("schedule") or []):
        if i == 0 or not isinstance(f, dict):
            continue
        t0 = float(f.get("time", 0))
        tr = float(f.get("transition", params.get("transition", 1.0)))
        for ax in (a1, a2):
            ax.axvspan(t0, t0 + max(tr, 0.05), color="tab:red", alpha=0.2, lw=0)
        a1.text(t0, np.nanmax(v), f" -> {f.get('gait', '')}", fontsize=8, va="top")
    a1.set(ylabel="speed [m/s]", title=title or "Speed and gait class over time (sliding windows)")
    a2.set(xlabel="time [s]", ylabel="class")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig
