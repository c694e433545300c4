"""Figures: pass/fail outcomes as shares with Wilson intervals (never below
0 or above 1), a metric on the x axis drawn as points (not joined in the
order of some parameter), points without the hue left out and said so,
units on the axes, legends beside the curves, and every picture the docs
show at >= 200 dpi (or, for a render or screenshot, >= 1600 px wide)."""
from __future__ import annotations

from pathlib import Path

import pytest

from hexcpg.app.figures.sweep import axis_label, bar_figure, line_figure, wilson_interval

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("k, n, lo, hi", [(0, 20, 0.0, 0.1611), (10, 20, 0.2993, 0.7007), (20, 20, 0.8389, 1.0),
                                          (1, 10, 0.0179, 0.4042)])
def test_wilson_interval_matches_published_values(k, n, lo, hi):
    # reference values: Wilson (1927) score interval at z = 1.96 (e.g. Newcombe 1998, Table I method 3)
    got = wilson_interval(k, n)
    assert got == pytest.approx((lo, hi), abs=6e-4)


def test_an_outcome_is_a_share_with_its_interval_and_a_metric_axis_is_points():
    import matplotlib

    matplotlib.use("Agg", force=False)
    rows = [{"slope": s, "gait": g, "reached_top": int(s < lim), "speed": 0.1 + 0.01 * s, "cot": 1.0 - 0.01 * s}
            for g, lim in (("wave", 7), ("tripod", 15)) for s in (4.0, 8.0, 12.0, 16.0) for _ in range(3)]
    fig = line_figure(rows, "slope", "reached_top", hue="gait")
    ax = fig.axes[0]
    lo, hi = ax.get_ylim()
    assert lo >= -0.06 and hi <= 1.06 and "Wilson" in ax.get_ylabel()
    segments = [seg for c in ax.collections for seg in c.get_segments()]  # the error bars
    assert segments and all(0.0 <= p[1] <= 1.0 for seg in segments for p in seg)
    assert not [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 1 and ln.get_linestyle() not in ("None", "")]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[0].startswith("gait = wave") and "n = 3 walks per point" in labels[0]  # gaits in their order
    bars = bar_figure(rows, "gait", "reached_top", None, [None])
    assert "Wilson" in bars.axes[0].get_ylabel()
    with_schedule = rows + [{"slope": 4.0, "gait": None, "reached_top": 1, "speed": 0.2, "cot": 0.5}]
    fig = line_figure(with_schedule, "speed", "cot", hue="gait")
    ax = fig.axes[0]
    assert "1 point(s) without a gait left out" in ax.get_title()
    assert all(ln.get_linestyle() in ("None", "") for ln in ax.get_lines())  # points, never joined
    assert "None" not in " ".join(t.get_text() for t in ax.get_legend().get_texts())


def test_axes_name_their_units():
    assert axis_label("turn") == "turn [-]" and axis_label("slope") == "slope [deg]"
    assert axis_label("speed").endswith("[m/s]") and axis_label("gait") == "gait"


def test_every_picture_in_the_docs_is_sharp():
    from PIL import Image

    for png in sorted((ROOT / "docs" / "img").glob("*.png")):
        im = Image.open(png)
        dpi = (im.info.get("dpi") or (0, 0))[0]
        assert dpi >= 199 or im.size[0] >= 1600, (png.name, im.size, dpi)


def test_a_walk_writes_its_figures_at_200_dpi(tmp_path):
    from PIL import Image

    import hexcpg
    hexcpg.walk(tmp_path / "w", duration=3, video=False, viewer=False)
    for name in ("path.png", "gait.png", "phases.png"):
        assert Image.open(tmp_path / "w" / name).info["dpi"][0] >= 199, name


def test_the_command_line_chooses_agg_for_itself_without_touching_the_environment(hexcpg_run, tmp_path, monkeypatch):
    monkeypatch.delenv("MPLBACKEND", raising=False)
    rc, _out, err = hexcpg_run("walk", "--duration", "2", "--no-video", "--no-viewer", "--out", str(tmp_path / "w"))
    assert rc == 0, err
    import matplotlib
    assert matplotlib.get_backend().lower() == "agg"
    assert "MPLBACKEND" not in __import__("os").environ  # a notebook kernel started later keeps its inline backend
