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
    """A parameter's or a metric's name with its unit, from their declarations."""
    if name in METRICS:
        return f"{name}: {METRICS[name].axis_label()}"
    o = OPTIONS.get(name)
    return f"{name} [{o.unit}]" if o is not None and o.unit and o.unit != "-" else name


def _num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return np.nan


def line_figure(rows: list[dict], x: str, y: str, hue: str | None = None, title: str = "", also: str | None = None,
                logy: bool = False):
    """Mean of y against x (one line per hue value), shaded +- one standard
    deviation over the points that share x and hue (seeds)."""
    rows = [r for r in rows if r.get(x) is not None]
    fig, ax = plt.subplots(figsize=(8, 4.8))
    hues = sorted({r.get(hue) for r in rows}, key=lambda v: (str(type(v)), v)) if hue else [None]
    numeric_y = any(isinstance(r.get(y), (int, float)) and not isinstance(r.get(y), bool) for r in rows)
    if not numeric_y:
        return category_figure(rows, x, y, title)
    categorical_x = any(np.isnan(_num(r.get(x))) for r in rows)
    if categorical_x:
        return bar_figure(rows, x, y, hue, hues, title, logy)
    for h in hues:
        sel = [r for r in rows if hue is None or r.get(hue) == h]
        xs = sorted({r.get(x) for r in sel}, key=lambda v: (_num(v), str(v)))
        mean, sd, xv = [], [], []
        for xx in xs:
            vals = np.array([_num(r.get(y)) for r in sel if r.get(x) == xx])
            vals = vals[np.isfinite(vals)]
            if vals.size == 0:
                continue
            xv.append(xx)
            mean.append(vals.mean())
            sd.append(vals.std())
        if not xv:
            continue
        xp = np.array([_num(v) for v in xv])
        mean, sd = np.array(mean), np.array(sd)
        label = None if hue is None else f"{hue} = {h}"
        line, = ax.plot(xp, mean, "o-", ms=3, label=label if not also else f"{label or y}: {y}")
        ax.fill_between(xp, mean - sd, mean + sd, alpha=0.2, color=line.get_color())
        if also:
            av = [np.nanmean([_num(r.get(also)) for r in sel if r.get(x) == xx]) for xx in xv]
            ax.plot(xp, av, "--", color=line.get_color(), label=f"{label or also}: {also}")
    ax.set(xlabel=axis_label(x), ylabel=axis_label(y), title=title or f"{y} against {x}" + (f" by {hue}" if hue else ""))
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
    fig, ax = plt.subplots(figsize=(8, 4.8))
    width = 0.8 / max(1, len(hues))
    for k, h in enumerate(hues):
        sel = [r for r in rows if hue is None or r.get(hue) == h]
        stats = []
        for c in cats:
            vals = np.array([_num(r.get(y)) for r in sel if r.get(x) == c])
            vals = vals[np.isfinite(vals)]
            stats.append((vals.mean(), vals.std()) if vals.size else (np.nan, np.nan))
        pos = np.arange(len(cats)) + (k - (len(hues) - 1) / 2) * width
        ax.bar(pos, [m for m, _ in stats], width * 0.9, yerr=[sd for _, sd in stats], capsize=3,
               label=None if hue is None else f"{hue} = {h}")
    ax.set_xticks(np.arange(len(cats)), [str(c) for c in cats])
    ax.set(xlabel=axis_label(x), ylabel=axis_label(y) + " (mean, bar: +- 1 sd)",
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
