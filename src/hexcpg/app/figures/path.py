"""The seed's pens: the body's path from above and each foot's ground marks."""
from __future__ import annotations

import numpy as np

from ...core.trajectory import Trajectory
from .style import leg_colours
from ...core.lazy import lazy_import

plt = lazy_import("matplotlib.pyplot")


def path_figure(traj: Trajectory, terrain=None, title: str = "", circle=None):
    side = terrain is not None and terrain.kind != "flat"
    fig, axes = plt.subplots(2 if side else 1, 1, figsize=(9, 7.5 if side else 5), squeeze=False)
    ax = axes[0, 0]
    view = terrain.top_view() if hasattr(terrain, "top_view") else None
    if view is not None:   # a rough field: its heights from above, under the pens
        heights, extent = view
        im = ax.imshow(heights, extent=extent, origin="lower", cmap="Greys", alpha=0.55, aspect="auto",
                       interpolation="nearest")
        fig.colorbar(im, ax=ax, fraction=0.03, pad=0.01, label="ground height [m]")
    colours = leg_colours(traj.legs)
    for i, leg in enumerate(traj.legs):
        on = traj.contact[:, i] > 0.5
        # markers of one line per foot (not a scatter): one path to draw, however long the walk
        ax.plot(traj.foot_pos[on, i, 0], traj.foot_pos[on, i, 1], "o", ms=1.2, mew=0, color=colours[leg],
                label=f"foot {leg}", alpha=0.6)
    ax.plot(traj.pos[:, 0], traj.pos[:, 1], color="k", lw=1.5, label="body (pen)")
    ax.plot(*traj.pos[0, :2], "o", color="tab:green", ms=8, label="start")
    ax.plot(*traj.pos[-1, :2], "s", color="tab:red", ms=8, label="end")
    if circle is not None:
        th = np.linspace(0, 2 * np.pi, 300)
        ax.plot(circle["cx"] + circle["radius"] * np.cos(th), circle["cy"] + circle["radius"] * np.sin(th),
                "--", color="tab:purple", lw=1, label=f"fitted circle r = {circle['radius']:.2f} m")
    ax.set(xlabel="x [m] (initial heading)", ylabel="y [m]", title=title or "Body path and foot marks, from above")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="upper left", fontsize=7, ncol=5, markerscale=4)
    if side:
        ax2 = axes[1, 0]
        xs = np.linspace(min(traj.pos[:, 0].min(), 0) - 0.2, max(traj.pos[:, 0].max(), terrain.top_start) + 0.5, 800)
        ground = terrain.height_at(xs)
        ax2.fill_between(xs, ground, min(-0.02, float(ground.min())), color="0.7", step="mid", label=f"{terrain.kind}")
        ax2.plot(traj.pos[:, 0], traj.pos[:, 2], color="k", lw=1.2, label="body height")
        ax2.set(xlabel="x [m]", ylabel="z [m]", title="Side view" + (" (ground along y = 0)" if view is not None else ""))
        ax2.legend(loc="upper left", fontsize=8)
    # fixed margins (the layout never changes): tight_layout would cost more than drawing the figure
    if side:
        fig.subplots_adjust(left=0.09, right=0.97 if view is None else 0.93, bottom=0.08, top=0.95, hspace=0.3)
    else:
        fig.subplots_adjust(left=0.09, right=0.98, bottom=0.11, top=0.92)
    return fig
