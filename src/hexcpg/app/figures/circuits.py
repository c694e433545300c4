"""Figures of the circuit comparison."""
from __future__ import annotations

import numpy as np

from ...core.lazy import lazy_import

plt = lazy_import("matplotlib.pyplot")


def _finish(fig, ax):
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def lock_figure(curves: dict):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for (name, gait), (ends, errs, _m) in curves.items():
        ax.semilogy(ends, np.maximum(errs, 1e-4), label=f"{name} {gait or ''}".strip(),
                    ls="-" if name == "reference" else "--", drawstyle="steps-post")
    ax.axhline(2.0, color="k", lw=0.8, ls=":", label="2 degrees")
    ax.set(xlabel="time from rest [s]", ylabel="max phase error over legs [deg]",
           title="Locking to the target phases from rest (zero crossings)")
    return _finish(fig, ax)


def mismatch_figure(curves: dict):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for (name, gait), (_e, _r, mism) in curves.items():
        r = np.array(sorted(mism))
        ax.plot(r, [max(mism[x], 1e-4) for x in r], "o-" if name == "reference" else "s--", ms=3,
                label=f"{name} {gait or ''}".strip())
    ax.set_yscale("log")
    ax.set(xlabel="frequency / frequency the chains were tuned for", ylabel="steady max phase error [deg]",
           title="Phase error when the frequency changes (no re-tuning)")
    return _finish(fig, ax)
