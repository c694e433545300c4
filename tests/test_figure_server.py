"""The figure server (hexcpg.app.figures.pool): figures drawn by forked
drawers are the figures drawn here, errors come back as the caller's own, a
drawer that dies is replaced by drawing here, and nothing outlives its parent."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from hexcpg.app.figures.pool import draw, figures_in_parallel
from hexcpg.core.errors import HexcpgError


def sine_figure(freq: float, title: str, pid_file: str | None = None):
    """A small figure; with pid_file it writes the process that drew it."""
    import matplotlib.pyplot as plt

    if pid_file:
        with open(pid_file, "a") as fh:
            fh.write(f"{os.getpid()}\n")
    fig, ax = plt.subplots(figsize=(3, 2))
    t = np.linspace(0, 1, 200)
    ax.plot(t, np.sin(2 * np.pi * freq * t))
    ax.set(xlabel="time [s]", ylabel="y [1]", title=title)
    return fig


def failing_figure():
    raise HexcpgError("the figure's data is empty")


def figure_that_dies_outside(parent: int, title: str):
    if os.getpid() != parent:
        os.kill(os.getpid(), signal.SIGKILL)  # a drawer killed (out of memory, say) mid-figure
    return sine_figure(2.0, title)


def test_drawers_write_the_same_pictures_as_drawing_here_several_at_once(tmp_path):
    here = [draw(sine_figure, tmp_path / f"here{i}.png", freq=1.0 + i, title=f"f {i}") for i in range(3)]
    pids = tmp_path / "pids"
    with figures_in_parallel():
        there = [draw(sine_figure, tmp_path / f"there{i}.png", freq=1.0 + i, title=f"f {i}", pid_file=str(pids))
                 for i in range(3)]
        written = [d.wait() for d in there]
    assert [p[0].name for p in written] == ["there0.png", "there1.png", "there2.png"]
    for i in range(3):
        assert (tmp_path / f"there{i}.png").read_bytes() == (tmp_path / f"here{i}.png").read_bytes()
        assert here[i].wait() == [tmp_path / f"here{i}.png"]
    drawers = {int(x) for x in pids.read_text().split()}
    assert len(drawers) == 3 and os.getpid() not in drawers  # one forked drawer per figure


def test_an_error_in_a_drawer_is_raised_by_the_caller(tmp_path):
    with figures_in_parallel():
        d = draw(failing_figure, tmp_path / "x.png")
        with pytest.raises(HexcpgError, match="data is empty"):
            d.wait()
        ok = draw(sine_figure, tmp_path / "after.png", freq=1.0, title="after")  # the server goes on
        assert ok.wait() == [tmp_path / "after.png"]
    assert not (tmp_path / "x.png").exists()


def test_a_drawer_that_dies_is_replaced_by_drawing_here(tmp_path):
    with figures_in_parallel():
        d = draw(figure_that_dies_outside, tmp_path / "y.png", parent=os.getpid(), title="drawn here")
        assert d.wait() == [tmp_path / "y.png"]
    assert (tmp_path / "y.png").stat().st_size > 1000


def test_something_that_does_not_pickle_is_drawn_here(tmp_path):
    with figures_in_parallel():
        d = draw(lambda title: sine_figure(1.0, title), tmp_path / "z.png", title="a lambda")
        assert d.wait() == [tmp_path / "z.png"]


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_the_server_and_its_drawers_die_with_their_parent(tmp_path):
    # A parent killed while a figure is being drawn: nothing it forked lives on.
    script = textwrap.dedent(f"""
        import os, sys, time
        sys.path.insert(0, {os.path.dirname(__file__)!r})
        from test_figure_server import slow_figure
        from hexcpg.app.figures.pool import draw, figures_in_parallel
        with figures_in_parallel():
            draw(slow_figure, {str(tmp_path / "s.png")!r}, pid_file={str(tmp_path / "pids")!r})
            time.sleep(120)
    """)
    parent = subprocess.Popen([sys.executable, "-c", script])
    pids = tmp_path / "pids"
    deadline = time.time() + 60
    while time.time() < deadline and not (pids.exists() and pids.read_text().endswith("\n")):
        time.sleep(0.1)
    assert pids.exists(), "the drawer never started"
    server, drawer = (int(x) for x in pids.read_text().split())
    assert _alive(server) and _alive(drawer)
    parent.kill()
    parent.wait()
    deadline = time.time() + 10
    while time.time() < deadline and (_alive(server) or _alive(drawer)):
        time.sleep(0.1)
    assert not _alive(server) and not _alive(drawer)


def slow_figure(pid_file: str):
    with open(pid_file, "w") as fh:
        fh.write(f"{os.getppid()} {os.getpid()}\n")
    time.sleep(120)
