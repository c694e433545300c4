"""Footfall diagram and the seed's phase-difference picture."""
from __future__ import annotations

import numpy as np

from ...circuit.phases import wrap180
from ...core.body import body_of_legs
from ...core.layout import LEGS
from ...core.lazy import lazy_import

plt = lazy_import("matplotlib.pyplot")
Line2D = lazy_import("matplotlib.lines", "Line2D")
Patch = lazy_import("matplotlib.patches", "Patch")


def _bars(ax, t, lifted, title, legs):
    for row, leg in enumerate(legs):
        up = lifted[:, row]
        d = np.diff(np.concatenate([[0], up.astype(int), [0]]))
        starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
        dt = t[1] - t[0] if len(t) > 1 else 0.01
        spans = [(t[s], t[min(e, len(t)) - 1] - t[s] + dt) for s, e in zip(starts, ends)]
        if spans:  # one collection per leg: drawing cost does not grow with the number of steps
            ax.broken_barh(spans, (row - 0.4, 0.8), color="k")
    ax.set_yticks(range(len(legs)), legs)
    ax.set_ylim(len(legs) - 0.5, -0.5)
    ax.set(xlabel="time [s]", title=title)


def gait_figure(t, contact, target_phases: dict, target_duty: float, period: float, window: float = 4.0,
                measured_label: str = "", schedule_marks=(), classes=None, legs: tuple[str, ...] = LEGS):
    """Left: the measured footfall diagram (black = leg off the ground; a
    row per leg of ``legs``, the columns of ``contact``), with a schedule's
    transitions shaded and the class over time above it; right: the ideal
    one from the (first) target phases and duty factor."""
    wide = window > 8
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(16 if wide else 12, 3.8),
                                 gridspec_kw={"width_ratios": [5 if wide else 3, 2]})
    m = t >= t[-1] - window
    _bars(a1, t[m], contact[m] < 0.5, f"Measured footfall pattern {measured_label}".strip(), legs)
    for x0, x1 in schedule_marks:
        a1.axvspan(x0, max(x1, x0 + 0.05), color="tab:red", alpha=0.25, lw=0)
    if classes:
        for c in classes[::4]:
            a1.text(c["t"], -0.75, c["class"][:3], fontsize=7, ha="center", color="tab:blue")
        a1.set_ylim(len(legs) - 0.5, -1.0)
    ti = np.arange(0, 3 * period, period / 200)
    ideal = np.zeros((len(ti), len(legs)), dtype=bool)
    for i, leg in enumerate(legs):
        ph = ((ti / period) - target_phases.get(leg, 0.0) / 360.0) % 1.0
        ideal[:, i] = ph < (1 - target_duty)   # swing right after its phase point
    _bars(a2, ti, ideal, f"Ideal: target phases, duty {target_duty:.2f}", legs)
    handles = [Patch(color="k", label="foot raised (swing)"), Patch(facecolor="w", edgecolor="0.5",
                                                                   label="foot down (stance)")]
    if schedule_marks:
        handles.append(Patch(color="tab:red", alpha=0.25, label="schedule transition"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, frameon=False)
    # fixed margins (the layout never changes): tight_layout would cost more than drawing the figure
    fig.subplots_adjust(left=0.045 if not wide else 0.035, right=0.99, bottom=0.22, top=0.9, wspace=0.1)
    return fig


def phases_figure(measured: dict, target: dict, title: str = ""):
    """Legs placed as on the body (the body whose legs ``measured`` names,
    in its order): black = phase behind the first leg, red = phase
    difference between neighbours; measured (target in brackets)."""
    body = body_of_legs(tuple(measured))
    _POS = {leg: body.plan_position(leg) for leg in body.leg_names}
    first = body.leg_names[0]
    fig, ax = plt.subplots(figsize=(6.5, 6.5 if body.positions(+1) <= 3 else 8.0))
    half = max(y for _x, y in _POS.values()) + 0.35  # the body's half length in the figure: its legs' span
    ax.add_patch(plt.Rectangle((-0.45, -half), 0.9, 2 * half, color="0.85"))
    ax.annotate("", xy=(0, half + 0.2), xytext=(0, half - 0.25), arrowprops=dict(arrowstyle="->"))
    ax.text(0, half + 0.25, "forward", ha="center")
    for leg, (x, y) in _POS.items():
        ax.plot(x, y, "o", ms=28, color="white", mec="k")
        ax.text(x, y + 0.02, leg, ha="center", va="center", fontsize=9, weight="bold")
        tgt = target.get(leg)
        lab = f"{measured[leg]:.0f}" + ("" if tgt is None else f" ({tgt:.0f})")
        ax.text(x + 0.42 * np.sign(x), y, lab, ha="center", va="center", fontsize=10)
    for a, b in body.neighbour_pairs():
        (x1, y1), (x2, y2) = _POS[a], _POS[b]
        d = wrap180(measured[b] - measured[a]) % 360
        tg = "" if target.get(a) is None or target.get(b) is None else f" ({(target[b] - target[a]) % 360:.0f})"
        ax.plot([x1, x2], [y1, y2], color="tab:red", lw=0.8, alpha=0.4)
        ax.text((x1 + x2) / 2 + (0.12 if x1 == x2 else 0), (y1 + y2) / 2 + (0.1 if y1 == y2 else 0),
                f"{d:.0f}{tg}", color="tab:red", ha="center", va="center", fontsize=9)
    ax.set(xlim=(-2, 2), ylim=(-half - 0.35, half + 0.55), aspect="equal",
           title=title or f"Phase of each leg behind {first} [deg] (target)")
    ax.axis("off")
    ax.legend(handles=[Line2D([], [], color="k", marker="o", ls="", mfc="w", label=f"leg: phase behind {first}, "
                              "measured (target) [deg]"),
                       Line2D([], [], color="tab:red", label="neighbours: phase difference, measured (target) [deg]")],
              loc="lower center", fontsize=8, frameon=False, bbox_to_anchor=(0.5, -0.02))
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.04, top=0.94)  # axes off: no layout to compute
    return fig
